"""glTF (``.gltf``, ``.glb``) → USD (``.usda``, ``.usdc``, ``.usd``, ``.usdz``).

Layout of the stage (``upAxis`` Y, ``metersPerUnit`` 1, ``defaultPrim`` /World):

- ``/World/<node>``: one Xform per glTF node of the scene drawn, nested as in glTF; its
  transform as ``xformOp:translate``/``orient``/``scale`` (double precision, so the TRS
  numbers are kept exactly) or one ``xformOp:transform`` for a ``matrix``.
- under it, a ``Mesh`` per primitive of the node's mesh (``<mesh>`` or ``<mesh>_<k>``),
  a ``Camera`` and a light (:mod:`burnish.tools.usd.lights_cameras`), then the child nodes.
  Meshes: triangles (``faceVertexCounts`` all 3), ``subdivisionScheme = "none"``,
  ``normals``, ``primvars:st``/``st1``… = (u, 1 − v), ``primvars:tangents`` and
  ``primvars:bitangentSigns`` (all ``vertex`` interpolation: glTF vertices are already split
  where attributes differ), ``extent``, ``doubleSided`` from the material, the material
  binding. A mesh drawn by several nodes is written under each of them.
- ``/World/Looks/<material>``: every material of the document
  (:mod:`burnish.tools.usd.materials`).
- Images: files beside the glTF stay where they are when the USD file goes to the same
  folder, else they are copied beside it under the same relative path (or, with
  ``copy_images=False``, referenced where they are by a path relative to the USD file, such
  as ``../textures/x.png``, for a stage that is kept beside its glTF original); embedded images
  (GLB buffer views, data URIs) are written as ``<stem>_image<i>.png|jpg``. ``.usdz`` packs
  the stage (as usdc) and its images.

The glTF asset goes through ``burnish.scene.gltf.load`` first (validation, the structure
checks, the loader's warnings); what is not converted is added as a warning with its JSON
pointer.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from burnish.errors import UsageError
from burnish.outputs import NewFiles, replace_from_temporary
from burnish.tools.usd.conventions import JSON_KEY

KHR_LIGHTS_PUNCTUAL = "KHR_lights_punctual"
MIME_SUFFIXES = {"image/png": ".png", "image/jpeg": ".jpg"}


class GltfSource:
    """A validated glTF asset: its JSON, decoded meshes (per mesh index) and the loader's warnings."""

    def __init__(self, path: Path):
        from burnish.scene import gltf
        from burnish.scene.accessors import Buffers
        from burnish.scene.document import Document
        from burnish.scene.meshes import Meshes
        from burnish.tools.validate.reading import read_container

        self.path, self.file = path, str(path)
        scene = gltf.load(path)                      # raises SceneError (exit 2) on anything unsafe
        self.warnings = list(scene.warnings)
        container = read_container(path.read_bytes(), path, self.file)   # gltf.load has checked it
        self.json, self.glb_bin = container.document, container.glb_bin
        self.doc = Document(self.json, file=self.file, folder=path.parent, glb_bin=self.glb_bin)
        self.buffers = Buffers(self.doc)
        self.meshes = Meshes(self.doc, self.buffers, scene.materials)
        self.materials = scene.materials

    def array(self, key: str) -> list:
        return self.json.get(key, [])

    def image_bytes(self, index: int) -> tuple[bytes, str]:
        """An embedded image's bytes and file suffix."""
        from burnish.scene.images import sniff
        from burnish.scene.uris import decode_data_uri

        image = self.array("images")[index]
        if "uri" in image:
            data = decode_data_uri(image["uri"])[0]
        else:
            data = bytes(self.buffers.buffer_view(image["bufferView"], f"/images/{index}/bufferView")[0])
        return data, {"png": ".png", "jpeg": ".jpg"}.get(sniff(data[:8]) or "", ".png")

    def roots(self) -> list[int]:
        scenes = self.array("scenes")
        if "scene" in self.json:
            return list(scenes[self.json["scene"]].get("nodes", []))
        if scenes:
            return list(scenes[0].get("nodes", []))
        children = {child for node in self.array("nodes") for child in node.get("children", [])}
        return [index for index in range(len(self.array("nodes"))) if index not in children]


class _Names:
    """Valid, unique USD prim names per parent path."""

    def __init__(self):
        self._taken: dict[str, set[str]] = {}

    def unique(self, parent, wanted: str | None, fallback: str) -> str:
        from pxr import Tf

        # glTF names are strings, but the asset is untrusted: any other value gets the fallback name.
        base = Tf.MakeValidIdentifier(wanted) if isinstance(wanted, str) and wanted else fallback
        taken = self._taken.setdefault(str(parent), set())
        name, n = base, 1
        while name in taken:
            name, n = f"{base}_{n}", n + 1
        taken.add(name)
        return name


class UsdWriter:
    """Writes one :class:`GltfSource` as a USD stage at ``target`` (images beside ``image_folder``)."""

    def __init__(self, source: GltfSource, target: Path, image_folder: Path, *, copy_images: bool = True):
        self.source, self.target, self.image_folder = source, target, image_folder
        self.copy_images = copy_images
        self.names = _Names()
        self.warnings: list[str] = []
        self._assets: dict[int, str] = {}
        self.created = NewFiles()   # images and folders written, removed again if the conversion fails

    def warn(self, pointer: str, message: str) -> None:
        self.warnings.append(f"{self.source.file}: {pointer}: {message}" if pointer else
                             f"{self.source.file}: {message}")

    # --------------------------------------------------------------- images

    def image_asset(self, index: int) -> str:
        """The asset path of ``images[index]`` relative to the USD file (copying or extracting it,
        or, without ``copy_images``, pointing at the glTF's own image file)."""
        from burnish.scene.uris import is_data_uri, resolve_path

        if index in self._assets:
            return self._assets[index]
        image = self.source.array("images")[index]
        if "uri" in image and not is_data_uri(image["uri"]):
            path = resolve_path(image["uri"], self.source.path.parent)
            if not self.copy_images:
                relative = Path(os.path.relpath(path.resolve(), self.image_folder.resolve()))
                prefix = "" if relative.parts[0] == os.pardir else "./"   # both anchor to the layer
                self._assets[index] = f"{prefix}{relative.as_posix()}"
                return self._assets[index]
            relative = path.resolve().relative_to(self.source.path.parent.resolve())
            destination = self.image_folder / relative
            if destination.resolve() != path.resolve():
                copy_once(path.read_bytes(), destination, self.created)
        else:
            data, suffix = self.source.image_bytes(index)
            relative = Path(f"{self.target.stem}_image{index}{suffix}")
            copy_once(data, self.image_folder / relative, self.created)
        self._assets[index] = f"./{relative.as_posix()}"
        return self._assets[index]

    # ---------------------------------------------------------------- stage

    def write(self, layer_path: Path) -> None:
        from pxr import Sdf, Usd, UsdGeom

        from burnish.tools.usd.materials import write_material

        stage = Usd.Stage.CreateInMemory()
        UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
        UsdGeom.SetStageMetersPerUnit(stage, 1.0)
        world = UsdGeom.Xform.Define(stage, "/World")
        stage.SetDefaultPrim(world.GetPrim())
        layer_data = {"generator": "burnish convert", "source": self.source.path.name}
        kept = {key: value for key, value in (("extras", self.source.json.get("extras")),
                                              ("copyright", self.source.json["asset"].get("copyright")))
                if value is not None}
        if kept:   # the asset's extras and copyright, verbatim, for the glTF round trip
            layer_data[JSON_KEY] = json.dumps(kept, sort_keys=True)
        stage.GetRootLayer().customLayerData = layer_data
        self.stage = stage
        looks = Sdf.Path("/World/Looks")
        self.material_paths = []
        if self.source.array("materials"):
            UsdGeom.Scope.Define(stage, looks)
        for index, material in enumerate(self.source.array("materials")):
            path = looks.AppendChild(self.names.unique(looks, material.get("name"), f"Material_{index}"))
            self.material_paths.append(path)
            write_material(stage, path, material, image_asset=self.image_asset, document=self.source.json,
                           warn=lambda message, i=index: self.warn(f"/materials/{i}", message),
                           decoded=self.source.materials[index])
        roots = self.source.roots()
        self._nodes(world.GetPath(), roots)
        self._warn_unconverted(roots)
        with replace_from_temporary(layer_path) as partial:
            if not stage.GetRootLayer().Export(str(partial)):
                raise UsageError(f"cannot write {layer_path}")

    def _nodes(self, parent, roots: list[int]) -> None:
        """Every node under ``roots``, parents before children, depth first in the order of the
        JSON; a loop, not recursion (an asset may nest thousands of nodes)."""
        stack = [(parent, index) for index in reversed(roots)]
        while stack:
            parent, index = stack.pop()
            path = self._node(parent, index)
            children = self.source.array("nodes")[index].get("children", [])
            stack.extend((path, child) for child in reversed(children))

    def _node(self, parent, index: int):
        """Write node ``index`` (not its children) under ``parent``; returns its prim path."""
        from pxr import Gf, UsdGeom

        node = self.source.array("nodes")[index]
        where = f"/nodes/{index}"
        path = parent.AppendChild(self.names.unique(parent, node.get("name"), f"Node_{index}"))
        xform = UsdGeom.Xform.Define(self.stage, path)
        if "matrix" in node:
            xform.AddTransformOp().Set(Gf.Matrix4d(*node["matrix"]))   # column-major = Gf's row-vector rows
        else:
            double = UsdGeom.XformOp.PrecisionDouble
            if "translation" in node:
                xform.AddTranslateOp(double).Set(Gf.Vec3d(*node["translation"]))
            if "rotation" in node:
                # glTF readers normalize the quaternion (exporters round it); USD would not.
                x, y, z, w = np.array(node["rotation"], np.float64) / np.linalg.norm(node["rotation"])
                xform.AddOrientOp(double).Set(Gf.Quatd(float(w), float(x), float(y), float(z)))
            if "scale" in node:
                xform.AddScaleOp(double).Set(Gf.Vec3d(*node["scale"]))
        if "mesh" in node:
            mesh = self.source.array("meshes")[node["mesh"]]
            primitives = self.source.meshes.primitives(node["mesh"], f"{where}/mesh")
            base = mesh.get("name") or "Mesh"
            for k, primitive in enumerate(primitives):
                name = self.names.unique(path, base if len(primitives) == 1 else f"{base}_{k}", f"Mesh_{k}")
                self._mesh(path.AppendChild(name), primitive)
        if "camera" in node:
            from burnish.tools.usd.lights_cameras import write_camera

            camera = self.source.array("cameras")[node["camera"]]
            write_camera(self.stage, path.AppendChild(self.names.unique(path, camera.get("name"), "Camera")), camera)
        light_ref = (node.get("extensions") or {}).get(KHR_LIGHTS_PUNCTUAL)
        if light_ref is not None:
            from burnish.tools.usd.lights_cameras import write_light

            lights = (self.source.json.get("extensions") or {}).get(KHR_LIGHTS_PUNCTUAL, {}).get("lights", [])
            light = lights[light_ref["light"]]
            pointer = f"/extensions/{KHR_LIGHTS_PUNCTUAL}/lights/{light_ref['light']}"
            write_light(self.stage, path.AppendChild(self.names.unique(path, light.get("name"), "Light")), light,
                        lambda message: self.warn(pointer, message))
        return path

    def _mesh(self, path, primitive) -> None:
        from pxr import Sdf, UsdGeom, UsdShade, Vt

        from burnish.tools.usd.conventions import BITANGENT_SIGNS, TANGENTS, st_name, uv_to_st

        mesh = UsdGeom.Mesh.Define(self.stage, path)
        mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        positions = np.ascontiguousarray(primitive.positions, np.float32)
        mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(positions))
        triangles = len(primitive.indices) // 3
        mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(triangles, 3, np.int32)))
        mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(primitive.indices.astype(np.int32)))
        mesh.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(np.stack((positions.min(0), positions.max(0)))))
        mesh.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(primitive.normals, np.float32)))
        mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
        primvars = UsdGeom.PrimvarsAPI(mesh)
        for n, uv in enumerate(primitive.texcoords):
            primvars.CreatePrimvar(st_name(n), Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.vertex).Set(
                Vt.Vec2fArray.FromNumpy(uv_to_st(uv)))
        if primitive.tangents is not None:
            tangents = np.ascontiguousarray(primitive.tangents[:, :3], np.float32)
            signs = np.ascontiguousarray(primitive.tangents[:, 3], np.float32)
            primvars.CreatePrimvar(TANGENTS.split(":", 1)[1], Sdf.ValueTypeNames.Float3Array,
                                   UsdGeom.Tokens.vertex).Set(Vt.Vec3fArray.FromNumpy(tangents))
            primvars.CreatePrimvar(BITANGENT_SIGNS.split(":", 1)[1], Sdf.ValueTypeNames.FloatArray,
                                   UsdGeom.Tokens.vertex).Set(Vt.FloatArray.FromNumpy(signs))
        if primitive.material is not None:
            material = UsdShade.Material(self.stage.GetPrimAtPath(self.material_paths[primitive.material]))
            UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(material)
            if self.source.materials[primitive.material].double_sided:
                mesh.CreateDoubleSidedAttr(True)

    def _warn_unconverted(self, roots: list[int]) -> None:
        scenes = self.source.array("scenes")
        if len(scenes) > 1:
            self.warn("/scenes", f"only the scene drawn is converted ({len(scenes) - 1} other scene(s) are not)")
        reached, stack = set(), list(roots)
        while stack:
            index = stack.pop()
            reached.add(index)
            stack.extend(self.source.array("nodes")[index].get("children", []))
        unused = len(self.source.array("nodes")) - len(reached)
        if unused:
            self.warn("/nodes", f"{unused} node(s) outside the scene drawn are not converted")
        for key in ("animations", "skins"):
            if self.source.array(key):
                self.warn(f"/{key}", f"{key} are not converted")
        extras = [f"/{key}/{i}" for key in ("nodes", "materials", "meshes") for i, item in
                  enumerate(self.source.array(key)) if "extras" in item]
        if extras:
            self.warn(extras[0], f"extras of nodes, meshes and materials are not converted ({len(extras)} place(s); "
                                 "the asset's own extras are kept in customLayerData)")


def copy_once(data: bytes, destination: Path, created: NewFiles) -> None:
    """Write ``data`` to ``destination`` unless the same bytes are there; refuse to overwrite others.

    The file and any folder made for it are recorded in ``created``.
    """
    if destination.exists():
        if hashlib.sha256(destination.read_bytes()).digest() == hashlib.sha256(data).digest():
            return
        raise UsageError(f"{destination} exists with other contents; convert into another folder or remove it")
    created.file(destination)
    with replace_from_temporary(destination) as partial:
        partial.write_bytes(data)


def gltf_to_usd(source: Path, target: Path, *, copy_images: bool = True) -> list[str]:
    """Convert; returns the warnings (the loader's and the converter's).

    copy_images : False references the glTF's image files where they are (relative to
    ``target``) instead of copying them beside it; ignored for ``.usdz``, which packs them.
    """
    from pxr import Tf

    gltf = GltfSource(source)
    if target.suffix.lower() == ".usdz":
        from pxr import Sdf, UsdUtils

        with tempfile.TemporaryDirectory(prefix="burnish-usdz-") as folder:
            layer = Path(folder) / f"{target.stem}.usdc"
            writer = UsdWriter(gltf, layer, Path(folder))
            writer.write(layer)
            with replace_from_temporary(target) as partial:
                if not UsdUtils.CreateNewUsdzPackage(Sdf.AssetPath(str(layer)), str(partial)):
                    raise UsageError(f"cannot write the package {target}")
    else:
        writer = UsdWriter(gltf, target, target.parent, copy_images=copy_images)
        with writer.created:   # a failure removes the images and folders written so far
            try:
                writer.write(target)
            except Tf.ErrorException as error:   # a value USD cannot hold: one line, not a traceback
                detail = str(error).strip().splitlines()[-1].strip()
                raise UsageError(f"{source}: cannot convert to USD: {detail}") from None
    return gltf.warnings + writer.warnings
