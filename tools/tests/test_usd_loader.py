"""Tests of the USD loader (``burnish.scene.usd``): it gives the glTF loader's Scene for a converted asset.

The first half converts glTF assets (built with ``viewer/tests/gltf_builder``, and every
sample under ``samples/``) to USD and compares ``usd.load`` with ``gltf.load``: positions,
normals, tangents and uv within 1e-6 (uv passes through 1 − v twice), world matrices within
1e-9, materials, cameras and lights exactly. The second half loads hand-written stages for
what the converter never writes: polygons, faceVarying primvars, left-handed winding, Z-up
centimetres, GeomSubsets, plain UsdPreviewSurface materials.

usd-core is a dev dependency: these tests import it and fail, not skip, without it.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from burnish.scene import gltf, usd
from burnish.scene.errors import SceneError
from burnish.scene.loading import load_any
from burnish.scene.model import Texture
from burnish.tools.usd.convert import convert
from burnish.viewer.tests.gltf_builder import GltfBuilder, constant_normal_map, cube, quad

SAMPLES = Path(__file__).resolve().parents[2] / "samples"
SAMPLE_ASSETS = sorted(p for p in SAMPLES.glob("*") if p.suffix in (".gltf", ".glb")) if SAMPLES.is_dir() else []
GEOMETRY_TOLERANCE = 1e-6   # the bound; st = 1 − v costs ≤ 6e-8 per pass in float32
MATRIX_TOLERANCE = 1e-9     # node transforms are written as doubles

RGBA = np.array([[[200, 10, 20, 100], [0, 255, 128, 255]], [[1, 2, 3, 4], [5, 6, 7, 8]]], np.uint8)
RGB16 = (np.arange(4 * 4 * 3, dtype=np.uint16).reshape(4, 4, 3) * 1000)


# ------------------------------------------------------------------ helpers


def differences(a, b, path: str = "", tolerance: float = 0.0) -> list[str]:
    """Every field where ``a`` and ``b`` (scene-model objects) differ; names and texture names skipped."""
    if isinstance(a, Texture) and isinstance(b, Texture):
        out = [] if np.array_equal(a.image, b.image) else [f"{path}.image"]
        return out + [f"{path}.{f}: {getattr(a, f)} vs {getattr(b, f)}"
                      for f in ("wrap_s", "wrap_t", "mag_filter", "min_filter") if getattr(a, f) != getattr(b, f)]
    if dataclasses.is_dataclass(a) and dataclasses.is_dataclass(b):
        return [d for f in dataclasses.fields(a) if f.name not in ("name", "node")
                for d in differences(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}", tolerance)]
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return [f"{path}: shape {a.shape} vs {b.shape}"]
        error = float(np.max(np.abs(a.astype(np.float64) - b.astype(np.float64)), initial=0.0))
        return [] if error <= tolerance else [f"{path}: differs by {error:g}"]
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            return [f"{path}: {len(a)} vs {len(b)} items"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{path}[{i}]", tolerance)]
    if a != b:   # exact, floats included: the materials' numbers are kept bit for bit
        return [f"{path}: {a!r} vs {b!r}"]
    return []


def scene_differences(a, b) -> list[str]:
    """Materials, cameras' and lights' numbers exactly; geometry within 1e-6; transforms within 1e-9."""
    out = differences(a.materials, b.materials, "materials")
    if len(a.instances) != len(b.instances):
        return out + [f"instances: {len(a.instances)} vs {len(b.instances)}"]
    for i, (x, y) in enumerate(zip(a.instances, b.instances)):
        out += differences(x.world, y.world, f"instances[{i}].world", MATRIX_TOLERANCE)
        out += differences(x.primitive, y.primitive, f"instances[{i}].primitive", GEOMETRY_TOLERANCE)
    for key in ("cameras", "lights"):
        for i, (x, y) in enumerate(zip(getattr(a, key), getattr(b, key))):
            out += differences(x.world, y.world, f"{key}[{i}].world", MATRIX_TOLERANCE)
            out += differences(dataclasses.replace(x, world=np.eye(4)), dataclasses.replace(y, world=np.eye(4)),
                               f"{key}[{i}]")
        if len(getattr(a, key)) != len(getattr(b, key)):
            out.append(f"{key}: {len(getattr(a, key))} vs {len(getattr(b, key))}")
    return out


def featured_builder(*, embed: str = "file") -> GltfBuilder:
    """Every feature the converter maps: four materials, textures with transforms, TRS and matrix nodes,
    both camera types, three light types, two TEXCOORD sets, samplers with filters."""
    builder = GltfBuilder()
    builder.use_extension("KHR_texture_transform")
    builder.use_extension("KHR_materials_emissive_strength")
    scratch = builder.texture(builder.image(constant_normal_map((0.25, -0.1)), embed=embed, name="scratch.png"))
    base = builder.texture(builder.image(RGBA, embed=embed, name="base.png"),
                           sampler={"wrapS": 33071, "wrapT": 33648, "magFilter": 9728, "minFilter": 9987})
    packed = builder.texture(builder.image(RGB16, embed=embed, name="packed.png"))
    transform = {"offset": [0.1, -0.35], "rotation": 0.7853981633974483, "scale": [2.5, -1.5], "texCoord": 1}
    steel = builder.material(
        name="brushed steel",
        pbrMetallicRoughness={"baseColorFactor": [0.9, 0.8, 0.7, 1.0], "baseColorTexture": {"index": base},
                              "metallicFactor": 0.95, "roughnessFactor": 0.3,
                              "metallicRoughnessTexture": {"index": packed}},
        normalTexture={"index": packed, "scale": 0.6}, occlusionTexture={"index": packed, "strength": 0.4},
        emissiveFactor=[0.2, 0.1, 0.05], emissiveTexture={"index": base},
        scratched={"distribution": "ashikhmin-shirley", "exponents": [1234.5, 17.25], "rotation": 0.1 + 0.2,
                   "deformation": "linear", "energyConserving": True,
                   "scratchTexture": {"index": scratch, "texCoord": 0, "scale": 0.7,
                                      "extensions": {"KHR_texture_transform": transform}}})
    builder.json["materials"][steel]["extensions"]["KHR_materials_emissive_strength"] = {"emissiveStrength": 3.5}
    ward = builder.material(name="ward", alphaMode="MASK", alphaCutoff=0.3, doubleSided=True,
                            pbrMetallicRoughness={"baseColorFactor": [1.0, 1.0, 1.0, 0.6]},
                            scratched={"distribution": "ward", "wardRoughness": [0.05, 0.7], "deformation": "smooth",
                                       "scratchTexture": {"index": scratch}})
    ggx = builder.material(pbrMetallicRoughness={"roughnessFactor": 0.45},
                           scratched={"distribution": "ggx", "deformation": "none"},
                           anisotropy={"anisotropyStrength": 0.6, "anisotropyRotation": -0.4})
    plain = builder.material(name="plain glass", alphaMode="BLEND",
                             pbrMetallicRoughness={"baseColorFactor": [0.2, 0.4, 0.6, 0.3], "metallicFactor": 0.0,
                                                   "baseColorTexture": {"index": base, "extensions": {
                                                       "KHR_texture_transform": {"scale": [3.0, 3.0]}}}},
                             anisotropy={"anisotropyStrength": 0.25})
    two_sets = quad()
    two_sets.texcoords.append(np.array([[0.1, 0.2], [0.9, 0.25], [0.8, 0.95], [0.05, 0.7]], np.float32))
    plate = builder.mesh(two_sets, material=steel, name="plate")
    box = builder.mesh(cube(0.5), material=ward, name="box")
    split = builder.mesh(cube(0.25), material=ggx)
    glass = builder.mesh(quad(0.5), material=plain, name="glass")
    builder.json["meshes"][split]["primitives"].append(dict(builder.json["meshes"][glass]["primitives"][0]))
    perspective = builder.perspective(yfov=0.61, znear=0.05, zfar=50.0, aspect=1.777)
    infinite = builder.perspective(yfov=1.1, znear=0.2, zfar=None)
    ortho = builder.orthographic(xmag=1.5, ymag=0.75, znear=0.0, zfar=20.0)
    sun = builder.light("directional", intensity=2.5, color=[1.0, 0.9, 0.8])
    bulb = builder.light("point", intensity=40.0, range=12.0, name="bulb")
    spot = builder.light("spot", intensity=80.0, spot={"innerConeAngle": 0.2, "outerConeAngle": 0.6})
    half = math.sqrt(0.5)
    child = builder.node(mesh=box, name="box", translation=[0.3, -0.2, 0.1], rotation=[0.0, half, 0.0, half],
                         scale=[1.0, 2.0, 0.5])
    builder.scene([
        builder.node(mesh=plate, name="plate", children=[child]),
        builder.node(mesh=split, name="split", matrix=[1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 2, 1, -3, 1]),
        builder.node(mesh=glass, name="glass", translation=[0, 0, 0.5]),
        builder.node(camera=perspective, name="camera", translation=[0, 0.5, 4]),
        builder.node(camera=infinite, translation=[1, 0, 4]),
        builder.node(camera=ortho, name="top", translation=[0, 5, 0], rotation=[-half, 0, 0, half]),
        builder.node(light=sun, name="sun", rotation=[-0.3826834, 0, 0, 0.9238795]),
        builder.node(light=bulb, translation=[1, 2, 3]),
        builder.node(light=spot, name="spot", translation=[-1, 2, 1], rotation=[-half, 0, 0, half]),
    ])
    return builder


def featured(folder: Path, *, glb: bool = False) -> Path:
    builder = featured_builder(embed="buffer-view" if glb else "file")
    return builder.write_glb(folder / "featured.glb") if glb else builder.write_gltf(folder / "featured.gltf")


def assert_usd_matches_gltf(source: Path, folder: Path, suffix: str = ".usda") -> Path:
    target = folder / f"{source.stem}{suffix}"
    convert(source, target)
    problems = scene_differences(gltf.load(source), usd.load(target))
    assert not problems, f"{source.name}: " + "; ".join(problems[:8])
    return target


# ------------------------------------------------ converted assets: USD = glTF


def test_usd_loader_equals_gltf_loader_on_the_featured_asset(tmp_path):
    target = assert_usd_matches_gltf(featured(tmp_path), tmp_path)
    scene = usd.load(target)
    assert [m.scratched.distribution if m.scratched else None for m in scene.materials] == \
        ["ashikhmin-shirley", "ward", "ggx", None]
    assert scene.materials[0].scratched.scratch.texcoord == 1          # KHR_texture_transform's texCoord
    assert scene.materials[3].anisotropy.strength == 0.25               # kept for a plain material too


def test_usd_loader_equals_gltf_loader_on_a_glb_with_embedded_images(tmp_path):
    assert_usd_matches_gltf(featured(tmp_path, glb=True), tmp_path)


@pytest.mark.parametrize("suffix", [".usdc", ".usdz"])
def test_usd_loader_reads_binary_and_packaged_stages(tmp_path, suffix):
    assert_usd_matches_gltf(featured(tmp_path), tmp_path, suffix)
    if suffix == ".usdz":
        assert not list(tmp_path.glob("featured_image*"))   # the images travel inside the package


@pytest.mark.parametrize("sample", SAMPLE_ASSETS, ids=lambda p: p.name)
def test_usd_loader_equals_gltf_loader_on_sample(tmp_path, sample):
    assert_usd_matches_gltf(sample, tmp_path)


def test_load_any_dispatches_by_suffix(tmp_path):
    source = featured(tmp_path)
    target = tmp_path / "featured.usda"
    convert(source, target)
    assert not scene_differences(load_any(source), load_any(target))
    with pytest.raises(SceneError, match=r"unknown scene format '\.obj'.*\.usdz"):
        load_any(tmp_path / "x.obj")


# --------------------------------------------------- hand-written stages


def stage_file(folder: Path, text: str, name: str = "scene.usda") -> Path:
    path = folder / name
    path.write_text("#usda 1.0\n" + text, encoding="utf-8")
    return path


def test_usd_loader_triangulates_polygons_and_keeps_shared_points(tmp_path):
    path = stage_file(tmp_path, """
def Mesh "Pentagon" {
    int[] faceVertexCounts = [5, 3]
    int[] faceVertexIndices = [0, 1, 2, 3, 4, 0, 4, 5]
    point3f[] points = [(0,0,0), (1,0,0), (1.3,1,0), (0.5,1.6,0), (-0.3,1,0), (-1,0,0)]
    normal3f[] normals = [(0,0,1), (0,0,1), (0,0,1), (0,0,1), (0,0,1), (0,0,1)] (interpolation = "vertex")
}
""")
    primitive = usd.load(path).instances[0].primitive
    assert primitive.indices.tolist() == [0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 5]
    assert len(primitive.positions) == 6


def test_usd_loader_splits_face_varying_primvars_and_reverses_left_handed_faces(tmp_path):
    path = stage_file(tmp_path, """
def Mesh "Quad" {
    uniform token orientation = "leftHanded"
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    point3f[] points = [(0,0,0), (0,1,0), (1,1,0), (1,0,0)]
    normal3f[] normals = [(0,0,1), (0,0,1), (0,0,1), (0,0,1)] (interpolation = "faceVarying")
    texCoord2f[] primvars:st = [(0,0), (1,0), (1,1)] (interpolation = "faceVarying")
    int[] primvars:st:indices = [0, 1, 2, 1]
}
""")
    scene = usd.load(path)
    primitive = scene.instances[0].primitive
    assert primitive.indices.tolist() == [0, 2, 1, 0, 3, 2]
    # st (0,0) (1,0) (1,1) (1,0) → uv = (s, 1 − t)
    np.testing.assert_array_equal(primitive.texcoords[0], [[0, 1], [1, 1], [1, 0], [1, 1]])
    p = primitive.positions[primitive.indices[:3]].astype(float)
    assert np.cross(p[1] - p[0], p[2] - p[0])[2] > 0     # counter-clockwise seen from +Z, as glTF wants


def test_usd_loader_turns_z_up_centimetres_into_y_up_metres(tmp_path):
    path = stage_file(tmp_path, """(
    upAxis = "Z"
    metersPerUnit = 0.01
)
def Mesh "Tri" {
    double3 xformOp:translate = (0, 0, 100)
    uniform token[] xformOpOrder = ["xformOp:translate"]
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 2]
    point3f[] points = [(0,0,0), (100,0,0), (0,100,0)]
}
""")
    scene = usd.load(path)
    world = scene.instances[0].world
    point = world @ np.array([0.0, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(point[:3], [0, 1, 0], atol=1e-12)     # 100 cm up the Z axis = 1 m up +Y
    assert any("no normals" in w for w in scene.warnings)


def test_usd_loader_splits_geom_subsets_by_material_and_falls_back_to_preview_surface(tmp_path):
    path = stage_file(tmp_path, """
def Scope "Looks" {
    def Material "Red" {
        token outputs:surface.connect = </Looks/Red/Preview.outputs:surface>
        def Shader "Preview" {
            uniform token info:id = "UsdPreviewSurface"
            color3f inputs:diffuseColor = (0.8, 0.1, 0.1)
            float inputs:metallic = 0.25
            float inputs:roughness = 0.3
            float inputs:opacity = 0.5
            token outputs:surface
        }
    }
    def Material "Blue" {
        token outputs:surface.connect = </Looks/Blue/Preview.outputs:surface>
        def Shader "Preview" {
            uniform token info:id = "UsdPreviewSurface"
            color3f inputs:diffuseColor = (0.1, 0.1, 0.8)
            token outputs:surface
        }
    }
}
def Mesh "Two" (prepend apiSchemas = ["MaterialBindingAPI"]) {
    int[] faceVertexCounts = [3, 3]
    int[] faceVertexIndices = [0, 1, 2, 0, 2, 3]
    point3f[] points = [(0,0,0), (1,0,0), (1,1,0), (0,1,0)]
    rel material:binding = </Looks/Red>
    def GeomSubset "Second" (prepend apiSchemas = ["MaterialBindingAPI"]) {
        uniform token elementType = "face"
        uniform token familyName = "materialBind"
        int[] indices = [1]
        rel material:binding = </Looks/Blue>
    }
}
""")
    scene = usd.load(path)
    red, blue = scene.materials
    assert red.scratched is None and red.base_color == (0.8, 0.1, 0.1, 0.5) and red.alpha_mode == "BLEND"
    assert (red.metallic, red.roughness) == (0.25, 0.3)
    by_material = {instance.primitive.material: instance.primitive.indices.tolist() for instance in scene.instances}
    assert by_material == {0: [0, 1, 2], 1: [0, 2, 3]}


def test_usd_loader_reports_bad_face_indices_with_the_prim_path(tmp_path):
    path = stage_file(tmp_path, """
def Mesh "Broken" {
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 7]
    point3f[] points = [(0,0,0), (1,0,0), (0,1,0)]
}
""")
    with pytest.raises(SceneError, match=r"scene\.usda: </Broken>\.faceVertexIndices\[2\]: 7 is not a point index"):
        usd.load(path)


def test_usd_loader_refuses_a_file_that_is_not_a_stage(tmp_path):
    path = tmp_path / "junk.usda"
    path.write_text("not usd at all", encoding="utf-8")
    with pytest.raises(SceneError, match=r"junk\.usda: cannot open the USD stage"):
        usd.load(path)


def test_usd_loader_reads_the_extension_node_written_by_hand(tmp_path):
    """A minimal stage with the node, as the spec's example writes it, without the converter's customData."""
    image = tmp_path / "scratches.png"
    from burnish.viewer.tests.gltf_builder import write_png

    write_png(image, constant_normal_map((0.3, 0.0)))
    path = stage_file(tmp_path, """
def Material "Steel" {
    token outputs:scratchedAnisotropy:surface.connect = </Steel/Scratched.outputs:surface>
    token outputs:surface.connect = </Steel/Preview.outputs:surface>
    def Shader "Scratched" {
        uniform token info:id = "EXT_materials_scratched_anisotropy"
        token inputs:distribution = "ward"
        float2 inputs:wardRoughness = (0.3, 0.05)
        float inputs:rotation = 0.5
        color3f inputs:diffuseColor = (0.8, 0.8, 0.8)
        float3 inputs:scratchTexture.connect = </Steel/Map.outputs:rgb>
        token outputs:surface
    }
    def Shader "Map" {
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @scratches.png@
        token inputs:sourceColorSpace = "raw"
        float4 inputs:scale = (2, 2, 2, 1)
        float4 inputs:bias = (-1, -1, -1, 0)
        float2 inputs:st.connect = </Steel/UV.outputs:result>
        float3 outputs:rgb
    }
    def Shader "UV" {
        uniform token info:id = "UsdPrimvarReader_float2"
        string inputs:varname = "st1"
        float2 outputs:result
    }
    def Shader "Preview" {
        uniform token info:id = "UsdPreviewSurface"
        token outputs:surface
    }
}
""")
    material = usd.load(path).materials[0]
    assert material.base_color == (0.8, 0.8, 0.8, 1.0)
    assert material.scratched.distribution == "ward"
    assert material.scratched.ward_roughness == (0.3, 0.05)       # float32 read back as the shortest decimal
    assert material.scratched.rotation == 0.5
    assert material.scratched.scratch.texcoord == 1
    assert material.scratched.scratch.texture.image.dtype == np.uint16


def test_usd_loader_refuses_a_mesh_without_tangents_bound_to_the_extension(tmp_path):
    """Spec §3.1 "Assets that fail validation": the stage is refused, as the same glTF without TANGENT is.

    Before issue 12 the USD loader rendered such a mesh with tangents derived from st (a
    warning), which §3.1 forbids, while the glTF loader refused the asset.
    """
    path = stage_file(tmp_path, """
def Material "Steel" {
    token outputs:scratchedAnisotropy:surface.connect = </Steel/Scratched.outputs:surface>
    def Shader "Scratched" {
        uniform token info:id = "EXT_materials_scratched_anisotropy"
        token inputs:distribution = "ashikhmin-shirley"
        token outputs:surface
    }
}
def Mesh "Plate" (prepend apiSchemas = ["MaterialBindingAPI"]) {
    int[] faceVertexCounts = [3]
    int[] faceVertexIndices = [0, 1, 2]
    point3f[] points = [(0,0,0), (1,0,0), (0,1,0)]
    normal3f[] normals = [(0,0,1), (0,0,1), (0,0,1)] (interpolation = "vertex")
    texCoord2f[] primvars:st = [(0,0), (1,0), (0,1)] (interpolation = "vertex")
    rel material:binding = </Steel>
}
""")
    with pytest.raises(SceneError, match=r"scene\.usda: </Plate>\.primvars:tangents: missing \(the material "
                                         r"</Steel> uses EXT_materials_scratched_anisotropy"):
        usd.load(path)
