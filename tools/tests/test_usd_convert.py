"""Tests of ``burnish convert`` (glTF ⇄ USD): what the stage holds, and the round trip glTF → USD → glTF.

The stage side is checked against CONTRACT.md's USD binding (primvar names and types, the
render context, the fallback, the scratch map's decode); the round trip against the issue's
bound: every extension property bit for bit (the JSON objects compare equal, floats included)
and the geometry within 1e-6, on the builder's assets and on every sample under ``samples/``.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pxr import Gf, Sdf, Usd, UsdGeom, UsdLux, UsdShade

from burnish.errors import UsageError
from burnish.scene import gltf
from burnish.tools.usd.conventions import fallback_roughness, get_exact, uv_to_st
from burnish.tools.usd.convert import convert
from burnish.tools.usd.registry import NODE_ID, RENDER_CONTEXT
from burnish.tools.validate.check import validate_path
from burnish.tools.validate.report import EXTENSION
from burnish.tools.tests.test_usd_loader import (GEOMETRY_TOLERANCE, SAMPLE_ASSETS, featured, featured_builder,
                                                 scene_differences)
from burnish.viewer.tests.gltf_builder import quad, scratched_quad

T = Sdf.ValueTypeNames


def extension_objects(path: Path) -> list:
    """The EXT_materials_scratched_anisotropy object of each material (None where absent), from .gltf or .glb.

    ``scratchTexture.index`` is a reference, renumbered when textures are written in first-use
    order; it is replaced by ``"<texture>"`` here, and the texture it names is compared by
    content (image and sampler) in :func:`scene_differences`.
    """
    from burnish.tools.validate.reading import decode_json, parse_glb

    data = path.read_bytes()
    document = decode_json(parse_glb(data).json_bytes if path.suffix == ".glb" else data, str(path))[0]
    objects = [(m.get("extensions") or {}).get(EXTENSION) for m in document.get("materials", [])]
    for extension in objects:
        if extension and "scratchTexture" in extension:
            extension["scratchTexture"]["index"] = "<texture>"
    return objects


def round_trip(source: Path, folder: Path, middle: str = ".usda", back: str = ".gltf") -> Path:
    stage, result = folder / f"{source.stem}{middle}", folder / f"{source.stem}.back{back}"
    convert(source, stage)
    convert(stage, result)
    return result


def assert_round_trip(source: Path, result: Path) -> None:
    assert extension_objects(result) == extension_objects(source)           # bit for bit, presence included
    problems = scene_differences(gltf.load(source), gltf.load(result))
    assert not problems, "; ".join(problems[:8])
    assert not [d for d in validate_path(result) if d.severity == "error"]


# ----------------------------------------------------------------- glTF → USD


@pytest.fixture(scope="module")
def featured_stage(tmp_path_factory):
    folder = tmp_path_factory.mktemp("featured")
    source = featured(folder)
    target = folder / "featured.usda"
    warnings = convert(source, target)
    return source, Usd.Stage.Open(str(target)), warnings


def test_stage_is_y_up_metres_with_world_as_default_prim(featured_stage):
    _, stage, _ = featured_stage
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetDefaultPrim().GetPath() == Sdf.Path("/World")


def test_mesh_carries_points_normals_st_and_the_contract_tangent_primvars(featured_stage):
    _, stage, _ = featured_stage
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/World/plate/plate"))
    expected = quad()
    np.testing.assert_array_equal(np.array(mesh.GetPointsAttr().Get()), expected.positions)
    assert list(mesh.GetFaceVertexCountsAttr().Get()) == [3, 3]
    assert list(mesh.GetFaceVertexIndicesAttr().Get()) == expected.indices.tolist()
    assert mesh.GetSubdivisionSchemeAttr().Get() == UsdGeom.Tokens.none
    assert mesh.GetNormalsInterpolation() == UsdGeom.Tokens.vertex
    primvars = UsdGeom.PrimvarsAPI(mesh)
    st = primvars.GetPrimvar("st")
    assert st.GetTypeName() == T.TexCoord2fArray and st.GetInterpolation() == UsdGeom.Tokens.vertex
    # st = (u, 1 − v): glTF's top-left uv (0, 0) is USD's (0, 1).
    np.testing.assert_array_equal(np.array(st.Get()), [[0, 1], [1, 1], [1, 0], [0, 0]])
    second = np.array([[0.1, 0.2], [0.9, 0.25], [0.8, 0.95], [0.05, 0.7]], np.float32)   # featured_builder's
    np.testing.assert_array_equal(np.array(primvars.GetPrimvar("st1").Get()), uv_to_st(second))
    tangents, signs = primvars.GetPrimvar("tangents"), primvars.GetPrimvar("bitangentSigns")
    assert tangents.GetTypeName() == T.Float3Array and signs.GetTypeName() == T.FloatArray
    assert tangents.GetInterpolation() == signs.GetInterpolation() == mesh.GetNormalsInterpolation()
    np.testing.assert_array_equal(np.array(tangents.Get()), expected.tangents[:, :3])
    np.testing.assert_array_equal(np.array(signs.Get()), expected.tangents[:, 3])


def test_material_has_the_node_on_its_render_context_and_preview_surface_as_fallback(featured_stage):
    _, stage, _ = featured_stage
    material = UsdShade.Material(stage.GetPrimAtPath("/World/Looks/brushed_steel"))
    node, _, _ = material.ComputeSurfaceSource(RENDER_CONTEXT)
    preview, _, _ = material.ComputeSurfaceSource()
    assert node.GetShaderId() == NODE_ID and preview.GetShaderId() == "UsdPreviewSurface"
    assert material.GetPrim().GetDisplayName() == "brushed steel"
    assert node.GetInput("distribution").Get() == "ashikhmin-shirley"
    assert node.GetInput("deformation").Get() == "linear" and node.GetInput("energyConserving").Get() is True
    assert node.GetInput("exponents").GetTypeName() == T.Float2                 # the node's input types …
    assert get_exact(node.GetInput("rotation")) == 0.1 + 0.2                    # … and the exact glTF double
    assert node.GetInput("rotation").Get() == pytest.approx(0.3, abs=1e-7)
    assert node.GetInput("scratchScale").Get() == pytest.approx(0.7)
    assert material.GetPrim().GetPath().AppendChild("ScratchedAnisotropy") == node.GetPath()
    # Fallback roughness: spec eq. (40) for Ashikhmin–Shirley (1234.5, 17.25).
    ax, ay = math.sqrt(2 / 1236.5), math.sqrt(2 / 19.25)
    assert preview.GetInput("roughness").Get() == pytest.approx((ax * ay) ** 0.25, rel=1e-6)
    assert fallback_roughness("ashikhmin-shirley", (1234.5, 17.25), (0.2, 0.2), 0.3) == pytest.approx((ax * ay) ** 0.25)
    # Only the properties present in glTF are authored on the node.
    assert not node.GetInput("wardRoughness")


def test_scratch_map_is_a_raw_uv_texture_decoded_to_minus_one_one(featured_stage):
    _, stage, _ = featured_stage
    node = UsdShade.Shader(stage.GetPrimAtPath("/World/Looks/brushed_steel/ScratchedAnisotropy"))
    source, output, _ = node.GetInput("scratchTexture").GetConnectedSource()
    texture = UsdShade.Shader(source.GetPrim())
    assert texture.GetShaderId() == "UsdUVTexture" and output == "rgb"
    assert texture.GetInput("sourceColorSpace").Get() == "raw"
    assert texture.GetInput("scale").Get() == Gf.Vec4f(2, 2, 2, 1)
    assert texture.GetInput("bias").Get() == Gf.Vec4f(-1, -1, -1, 0)
    assert texture.GetInput("file").Get().resolvedPath.endswith("scratch.png")
    transform_source, _, _ = texture.GetInput("st").GetConnectedSource()
    transform = UsdShade.Shader(transform_source.GetPrim())
    assert transform.GetShaderId() == "UsdTransform2d"
    reader_source, _, _ = transform.GetInput("in").GetConnectedSource()
    assert UsdShade.Shader(reader_source.GetPrim()).GetInput("varname").Get() == "st1"   # texCoord 1


def test_base_color_texture_is_srgb_with_the_factor_in_scale_and_wrap_modes(featured_stage):
    _, stage, _ = featured_stage
    texture = UsdShade.Shader(stage.GetPrimAtPath("/World/Looks/brushed_steel/BaseColorTexture"))
    assert texture.GetInput("sourceColorSpace").Get() == "sRGB"
    assert texture.GetInput("scale").Get() == Gf.Vec4f(0.9, 0.8, 0.7, 1.0)
    assert (texture.GetInput("wrapS").Get(), texture.GetInput("wrapT").Get()) == ("clamp", "mirror")
    normal = UsdShade.Shader(stage.GetPrimAtPath("/World/Looks/brushed_steel/NormalTexture"))
    assert normal.GetInput("scale").Get() == Gf.Vec4f(1.2, 1.2, 2, 1)          # normalTexture.scale 0.6
    assert normal.GetInput("bias").Get() == Gf.Vec4f(-0.6, -0.6, -1, 0)


def test_cameras_map_yfov_aspect_and_clipping(featured_stage):
    _, stage, _ = featured_stage
    camera = UsdGeom.Camera(stage.GetPrimAtPath("/World/camera/Camera"))
    focal, h, v = (camera.GetFocalLengthAttr().Get(), camera.GetHorizontalApertureAttr().Get(),
                   camera.GetVerticalApertureAttr().Get())
    assert 2 * math.atan(v / 2 / focal) == pytest.approx(0.61, rel=1e-6)
    assert h / v == pytest.approx(1.777, rel=1e-6)
    assert tuple(camera.GetClippingRangeAttr().Get()) == pytest.approx((0.05, 50.0))
    gf = camera.GetCamera(Usd.TimeCode.Default())
    assert gf.GetFieldOfView(Gf.Camera.FOVVertical) == pytest.approx(math.degrees(0.61), rel=1e-5)
    ortho = UsdGeom.Camera(stage.GetPrimAtPath("/World/top/Camera"))
    assert ortho.GetProjectionAttr().Get() == "orthographic"
    assert (ortho.GetHorizontalApertureAttr().Get(), ortho.GetVerticalApertureAttr().Get()) == (30.0, 15.0)


def test_lights_map_lux_and_candela_to_usdlux(featured_stage):
    _, stage, warnings = featured_stage
    sun = UsdLux.DistantLight(stage.GetPrimAtPath("/World/sun/Light"))
    assert sun.GetIntensityAttr().Get() == 2.5 and sun.GetAngleAttr().Get() == 0 and sun.GetNormalizeAttr().Get()
    bulb = UsdLux.SphereLight(next(prim for prim in stage.Traverse() if prim.GetName() == "bulb"))
    assert bulb.GetTreatAsPointAttr().Get() and bulb.GetNormalizeAttr().Get()
    assert bulb.GetIntensityAttr().Get() == 160.0                      # 40 cd × 4 (normalized sphere: I = k / 4)
    spot = stage.GetPrimAtPath("/World/spot/Light")
    shaping = UsdLux.ShapingAPI(spot)
    assert spot.HasAPI(UsdLux.ShapingAPI)
    assert shaping.GetShapingConeAngleAttr().Get() == pytest.approx(math.degrees(0.6), rel=1e-6)
    assert shaping.GetShapingConeSoftnessAttr().Get() == pytest.approx(1 - 0.2 / 0.6, rel=1e-6)
    assert any("range 12.0 has no UsdLux equivalent" in w for w in warnings)


def test_what_is_not_converted_is_named_in_a_warning(tmp_path):
    builder = featured_builder()
    builder.json["materials"][0]["extensions"][EXTENSION]["futureProperty"] = 1
    builder.json["materials"][1]["extensions"]["KHR_materials_clearcoat"] = {"clearcoatFactor": 1.0}
    builder.use_extension("KHR_materials_clearcoat")
    builder.json["nodes"][0]["extras"] = {"note": 1}
    builder.json["scenes"].append({"nodes": [0]})
    source = builder.write_gltf(tmp_path / "extra.gltf")
    warnings = convert(source, tmp_path / "extra.usda")
    text = "\n".join(warnings)
    for expected in ("/materials/0: EXT_materials_scratched_anisotropy property 'futureProperty' is not a node input",
                     "/materials/1: extension KHR_materials_clearcoat is not converted",
                     "/nodes/0: extras of nodes, meshes and materials are not converted",
                     "/scenes: only the scene drawn is converted"):
        assert expected in text, text


# ----------------------------------------------------------------- USD → glTF


def test_usd_to_gltf_writes_the_extension_and_its_fallback(tmp_path, featured_stage):
    source, stage, _ = featured_stage
    result = tmp_path / "back.gltf"
    convert(stage.GetRootLayer().realPath, result)
    document = json.loads(result.read_text(encoding="utf-8"))
    assert EXTENSION in document["extensionsUsed"] and EXTENSION not in document.get("extensionsRequired", [])
    steel = document["materials"][0]
    assert steel["pbrMetallicRoughness"]["roughnessFactor"] == 0.3 and steel["name"] == "brushed steel"
    assert steel["extensions"][EXTENSION]["exponents"] == [1234.5, 17.25]
    assert steel["extensions"]["KHR_materials_emissive_strength"] == {"emissiveStrength": 3.5}
    # The layout written the other way comes back: node "plate" holds mesh "plate", child node "box".
    plate = next(node for node in document["nodes"] if node.get("name") == "plate")
    assert "mesh" in plate and [document["nodes"][c]["name"] for c in plate["children"]] == ["box"]


def test_usd_to_gltf_derives_a_fallback_from_a_stage_without_customdata(tmp_path):
    """A node written by hand (no kept glTF numbers): floats come back as their shortest decimals."""
    path = tmp_path / "hand.usda"
    from burnish.viewer.tests.gltf_builder import constant_normal_map, write_png

    write_png(tmp_path / "s.png", constant_normal_map((0.1, 0.2)))
    path.write_text("""#usda 1.0
def Mesh "Plate" (prepend apiSchemas = ["MaterialBindingAPI"]) {
    int[] faceVertexCounts = [4]
    int[] faceVertexIndices = [0, 1, 2, 3]
    point3f[] points = [(0,0,0), (1,0,0), (1,1,0), (0,1,0)]
    normal3f[] normals = [(0,0,1), (0,0,1), (0,0,1), (0,0,1)] (interpolation = "vertex")
    texCoord2f[] primvars:st = [(0,0), (1,0), (1,1), (0,1)] (interpolation = "vertex")
    float3[] primvars:tangents = [(1,0,0), (1,0,0), (1,0,0), (1,0,0)] (interpolation = "vertex")
    float[] primvars:bitangentSigns = [1, 1, 1, 1] (interpolation = "vertex")
    rel material:binding = </M>
}
def Material "M" {
    token outputs:scratchedAnisotropy:surface.connect = </M/N.outputs:surface>
    def Shader "N" {
        uniform token info:id = "EXT_materials_scratched_anisotropy"
        float2 inputs:exponents = (300, 0.3)
        float3 inputs:scratchTexture.connect = </M/Tex.outputs:rgb>
        token outputs:surface
    }
    def Shader "Tex" {
        uniform token info:id = "UsdUVTexture"
        asset inputs:file = @s.png@
        token inputs:sourceColorSpace = "raw"
        float4 inputs:scale = (2, 2, 2, 1)
        float4 inputs:bias = (-1, -1, -1, 0)
        float2 inputs:st.connect = </M/UV.outputs:result>
        float3 outputs:rgb
    }
    def Shader "UV" {
        uniform token info:id = "UsdPrimvarReader_float2"
        string inputs:varname = "st"
        float2 outputs:result
    }
}
""", encoding="utf-8")
    result = tmp_path / "hand.glb"
    convert(path, result)
    (extension,) = extension_objects(result)
    assert extension == {"exponents": [300, 0.3], "scratchTexture": {"index": "<texture>"}}
    (material,) = gltf.load(result).materials
    # No inputs:roughness on the node: the core fallback is spec eq. (40) of the exponents.
    assert material.roughness == pytest.approx(fallback_roughness("ashikhmin-shirley", (300, 0.3), (0.2, 0.2), 1.0))
    assert not [d for d in validate_path(result) if d.severity == "error"]


# ------------------------------------------------------------------ round trip


def test_round_trip_keeps_every_extension_property_bit_for_bit_on_the_featured_asset(tmp_path):
    source = featured(tmp_path)
    assert_round_trip(source, round_trip(source, tmp_path))


@pytest.mark.parametrize("middle, back", [(".usdc", ".glb"), (".usdz", ".gltf")])
def test_round_trip_through_binary_and_packaged_usd(tmp_path, middle, back):
    source = featured(tmp_path, glb=True)
    assert_round_trip(source, round_trip(source, tmp_path, middle, back))


def test_round_trip_of_the_scratched_quad_and_its_texture_transform(tmp_path):
    source = scratched_quad(tmp_path, scratched={"rotation": math.pi / 7, "scratchTexture": {
        "index": 0, "scale": 0.3, "extensions": {"KHR_texture_transform": {"rotation": 2.0, "offset": [0.5, 0.25]}}}})
    assert_round_trip(source, round_trip(source, tmp_path))


@pytest.mark.parametrize("sample", SAMPLE_ASSETS, ids=lambda p: p.name)
def test_round_trip_keeps_every_extension_property_bit_for_bit_on_sample(tmp_path, sample):
    assert_round_trip(sample, round_trip(sample, tmp_path))


def test_geometry_round_trip_error_is_within_float32_st_rounding(tmp_path):
    source = featured(tmp_path)
    a, b = gltf.load(source), gltf.load(round_trip(source, tmp_path))
    errors = [np.max(np.abs(x.primitive.texcoords[n] - y.primitive.texcoords[n]))
              for x, y in zip(a.instances, b.instances) for n in range(len(x.primitive.texcoords))]
    assert max(errors) <= GEOMETRY_TOLERANCE
    for x, y in zip(a.instances, b.instances):
        np.testing.assert_array_equal(x.primitive.positions, y.primitive.positions)   # points are exact


def test_edited_usd_values_win_over_the_kept_gltf_numbers(tmp_path):
    """customData is a cache of the exact double: once the attribute changes, the attribute is the truth."""
    source = scratched_quad(tmp_path)
    stage_path = tmp_path / "quad.usda"
    convert(source, stage_path)
    stage = Usd.Stage.Open(str(stage_path))
    node = UsdShade.Shader(stage.GetPrimAtPath("/World/Looks/Material_0/ScratchedAnisotropy"))
    node.GetInput("exponents").Set(Gf.Vec2f(800.0, 0.3))
    stage.GetRootLayer().Save()
    result = tmp_path / "edited.gltf"
    convert(stage_path, result)
    assert extension_objects(result)[0]["exponents"] == [800, 0.3]


# ----------------------------------------------------------------- command line


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "burnish", *args], capture_output=True, text=True, timeout=120)


def test_cli_converts_and_reports_warnings_on_stderr(tmp_path):
    source = featured(tmp_path)
    done = run_cli("convert", str(source), str(tmp_path / "out.usda"))
    assert done.returncode == 0, done.stderr
    assert "warning:" in done.stderr and "wrote" in done.stderr and (tmp_path / "out.usda").is_file()


@pytest.mark.parametrize("source, target, message", [
    ("a.gltf", "b.glb", "both are glTF"),
    ("a.gltf", "b.obj", "unknown suffix '.obj'"),
    ("missing.gltf", "b.usda", "file not found"),
])
def test_convert_refuses_bad_arguments(tmp_path, source, target, message):
    (tmp_path / "a.gltf").write_text("{}", encoding="utf-8")
    with pytest.raises(UsageError, match=message):
        convert(tmp_path / source, tmp_path / target)


def test_cli_exit_code_2_for_an_asset_that_does_not_load(tmp_path):
    (tmp_path / "bad.gltf").write_text('{"asset": {"version": "2.0"}, "nodes": [{"mesh": 3}]}', encoding="utf-8")
    done = run_cli("convert", str(tmp_path / "bad.gltf"), str(tmp_path / "bad.usda"))
    assert done.returncode == 2 and "bad.gltf" in done.stderr
