"""Load a USD stage (``.usda``, ``.usdc``, ``.usd``, ``.usdz``) into the same Scene as a glTF asset.

The package: this module walks the stage; :mod:`.confine` confines every layer and texture the
stage names (spec §4.9), :mod:`.meshes` reads a Mesh prim into primitives.

What is read
------------
- Every active, defined, visible ``Mesh`` (instance proxies included; ``guide`` and ``proxy``
  purposes skipped): points, faceVertexCounts/Indices (polygons fan-triangulated; a
  ``leftHanded`` orientation reversed), normals (``primvars:normals`` first), ``st``, ``st1``,
  … as TEXCOORD_0, 1, … with the V flip undone (uv = (s, 1 − t)), and the tangents
  ``primvars:tangents`` + ``primvars:bitangentSigns`` as TANGENT (CONTRACT.md "USD binding").
  ``vertex``/``varying``/``constant`` primvars keep the points shared; a ``faceVarying`` or
  ``uniform`` one splits the mesh into one vertex per face corner. Material GeomSubsets become
  one primitive per material.
- Materials through :func:`burnish.tools.usd.material_reader.read_material`: the extension's node
  on the ``scratchedAnisotropy`` render context, else the UsdPreviewSurface on
  ``outputs:surface``. They are read into glTF material JSON and through the glTF loader's own
  material code, so both formats mean the same thing; every Material prim of the stage is a
  scene material, in stage order.
- ``Camera`` prims and UsdLux ``DistantLight``/``SphereLight`` (spot with ShapingAPI) in the
  units of the scene model (:mod:`burnish.tools.usd.lights_cameras`).
- World transforms at the earliest time code, multiplied by the stage's up axis and
  ``metersPerUnit`` correction into the model's +Y-up metres.

Warnings name the prim path: other gprims, point instancers, animation, unsupported lights,
computed normals, missing tangents. Errors (:class:`~burnish.scene.errors.SceneError`, exit 2)
name the file and the prim: a stage that does not open, face indices out of range, counts that
disagree, non-finite points, a texture that does not decode.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from burnish.tools.usd.conventions import BITANGENT_SIGNS, TANGENTS

from .. import limits
from ..confine import Budget
from ..errors import SceneError
from ..meshes import texcoord_problem
from ..model import Environment, Instance, Scene, Texture
from .meshes import MeshPart, read_mesh

USD_SUFFIXES = (".usda", ".usdc", ".usd", ".usdz")


def load(path: str | os.PathLike, *, environment: Environment | str | os.PathLike | None = None) -> Scene:
    """Read a USD stage into a :class:`~burnish.scene.model.Scene`.

    Parameters
    ----------
    path : the root layer. Messages name it as given.
    environment : as for :func:`burnish.scene.gltf.load`.

    Raises
    ------
    SceneError
        The stage does not open, or a mesh or texture cannot be read safely.
    """
    from burnish.scene.environment import attach_environment

    reader = StageReader(path)
    scene = reader.scene()
    attach_environment(scene, environment)
    return scene


def open_stage(path: str | os.PathLike, budget: Budget | None = None):
    """Open a stage for reading, with the node registered; :class:`SceneError` if it does not open.

    Every layer the stage composes is checked by :func:`burnish.scene.usd.confine.open_confined_stage`
    (inside the stage's folder or an ``--allow-dir`` folder, a regular file, within ``budget``).
    """
    from burnish.tools.usd.registry import register_shader_node

    from ..confine import BudgetError, ConfinementError
    from .confine import open_confined_stage

    file = str(path)
    if not Path(path).is_file():
        raise SceneError(f"{file}: file not found" if not Path(path).exists() else f"{file}: is not a file")
    register_shader_node()
    try:
        return open_confined_stage(Path(path), file, Budget() if budget is None else budget)
    except (ConfinementError, BudgetError) as error:
        raise SceneError(f"{file}: {error}") from None
    except RuntimeError as error:
        raise SceneError(f"{file}: cannot open the USD stage: {error}") from None


def _first_line(text: str) -> str:
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "unknown error"


def root_correction(stage) -> np.ndarray:
    """4×4 matrix taking the stage's up axis and units to the scene model's +Y up, metres."""
    from pxr import UsdGeom

    correction = np.eye(4)
    if UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z:
        correction[:3, :3] = [[1, 0, 0], [0, 0, 1], [0, -1, 0]]   # R_x(−90°): +Z up becomes +Y up
    meters = UsdGeom.GetStageMetersPerUnit(stage)
    return np.diag([meters, meters, meters, 1.0]) @ correction


def world_matrix(cache, prim, correction: np.ndarray) -> np.ndarray:
    """The prim's local-to-world matrix in column-vector form (Gf matrices act on row vectors)."""
    return correction @ np.array(cache.GetLocalToWorldTransform(prim), np.float64).T


# ============================================================ the stage


class StageReader:
    """Walks one stage; :meth:`scene` gives the Scene, the USD → glTF converter reuses the parts."""

    def __init__(self, path: str | os.PathLike, *, opened=None, extensions_checked: bool = False):
        """``opened``: (stage, budget) that ``burnish validate`` already opened under the same rule;
        ``extensions_checked``: the extension nodes already passed the schema (validate ran it),
        so that validating a stage opens it and schema-checks each material once."""
        from pxr import Usd, UsdGeom

        self.file = str(path)
        self.folder = Path(path).resolve().parent
        self.budget = Budget() if opened is None else opened[1]
        self.stage = open_stage(path, self.budget) if opened is None else opened[0]
        self.extensions_checked = extensions_checked
        self.time = Usd.TimeCode.EarliestTime()
        self.cache = UsdGeom.XformCache(self.time)
        self.correction = root_correction(self.stage)
        self._warnings: dict[str, None] = {}
        self._check_value_types()
        if self.stage.HasAuthoredTimeCodeRange():
            self.warn(f"the stage is animated (time codes {self.stage.GetStartTimeCode():g} … "
                      f"{self.stage.GetEndTimeCode():g}); it is drawn at its earliest time")

    def _check_value_types(self) -> None:
        """Every authored attribute has a known value type, and the type its schema defines.

        The reader trusts the schema: ``focalLength`` is a float, ``points`` a point3f[]. A stage
        that authors ``token focalLength`` or a type USD does not know would hand the reader a
        value of another type, so it is refused here, naming the attribute.
        """
        from pxr import Usd

        for prim in Usd.PrimRange.Stage(self.stage, Usd.TraverseInstanceProxies(Usd.PrimAllPrimsPredicate)):
            definition = prim.GetPrimDefinition()
            for attribute in prim.GetAuthoredAttributes():
                where = f"<{prim.GetPath()}>.{attribute.GetName()}"
                defined = definition.GetAttributeDefinition(attribute.GetName()) if definition else None
                # The composed attribute reports the schema's type; each authored spec keeps its own.
                for spec in attribute.GetPropertyStack(Usd.TimeCode.Default()):
                    type_name = spec.typeName
                    if not type_name or type_name.type.isUnknown:
                        self.fail(f"{where}: {str(type_name)!r} is not a value type USD knows")
                    if defined and defined.GetTypeName() and defined.GetTypeName() != type_name:
                        self.fail(f"{where}: authored as {type_name}, but {prim.GetTypeName()} defines it as "
                                  f"{defined.GetTypeName()}")

    # ------------------------------------------------------------ messages

    def warn(self, message: str) -> None:
        self._warnings[f"{self.file}: {message}"] = None

    def fail(self, message: str):
        raise SceneError(f"{self.file}: {message}")

    def warnings(self) -> list[str]:
        return list(self._warnings)

    # -------------------------------------------------------------- walking

    def prims(self):
        """(prim, kind) for each prim drawn or placed: kind "mesh", "camera", "light"; pruned where invisible."""
        from pxr import Usd, UsdGeom, UsdLux

        predicate = Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)
        iterator = iter(Usd.PrimRange.Stage(self.stage, predicate))
        for prim in iterator:
            imageable = UsdGeom.Imageable(prim)
            if imageable:
                if imageable.ComputeVisibility(self.time) == UsdGeom.Tokens.invisible:
                    iterator.PruneChildren()
                    continue
                if imageable.ComputePurpose() in (UsdGeom.Tokens.guide, UsdGeom.Tokens.proxy):
                    iterator.PruneChildren()
                    continue
            if prim.IsA(UsdGeom.Mesh):
                yield prim, "mesh"
            elif prim.IsA(UsdGeom.Camera):
                yield prim, "camera"
            elif prim.HasAPI(UsdLux.LightAPI):
                yield prim, "light"
            elif prim.IsA(UsdGeom.PointInstancer):
                self.warn(f"<{prim.GetPath()}>: PointInstancer is not supported; its instances are not drawn")
                iterator.PruneChildren()
            elif prim.IsA(UsdGeom.Gprim):
                self.warn(f"<{prim.GetPath()}>: {prim.GetTypeName()} is not supported and is not drawn "
                          "(supported: Mesh)")

    def material_prims(self) -> list:
        """Every UsdShade.Material of the stage, in stage order."""
        from pxr import Usd, UsdShade

        predicate = Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)
        return [UsdShade.Material(prim) for prim in Usd.PrimRange.Stage(self.stage, predicate)
                if prim.IsA(UsdShade.Material)]

    def world(self, prim) -> np.ndarray:
        return world_matrix(self.cache, prim, self.correction)

    def mesh_parts(self, prim) -> list[MeshPart]:
        return read_mesh(prim, self.time, self.warn, self.fail, self.budget)

    def materials_json(self, double_sided: set[str]):
        """(glTF materials JSON list, TextureTable, material path → index)."""
        from burnish.tools.usd.material_reader import TextureTable, read_material

        table, materials, index = TextureTable(), [], {}
        for material in self.material_prims():
            path = str(material.GetPath())
            index[path] = len(materials)
            materials.append(read_material(material, table, double_sided=path in double_sided, warn=self.warn))
        self._check_textures(table)
        return materials, table, index

    def _check_textures(self, table) -> None:
        """Every texture file under the rule of :mod:`burnish.scene.confine`, before any is read."""
        from ..confine import ConfinementError
        from .confine import check_texture

        for source in table.sources:
            try:
                check_texture(source.asset, source.authored, self.folder)
            except ConfinementError as error:
                self.fail(str(error))

    # ---------------------------------------------------------------- scene

    def scene(self) -> Scene:
        from pxr import UsdGeom

        from burnish.tools.usd.lights_cameras import read_camera, read_light

        placed = list(self.prims())
        meshes = [(prim, self.mesh_parts(prim)) for prim, kind in placed if kind == "mesh"]
        double_sided = {part.material for prim, parts in meshes for part in parts
                        if part.material and UsdGeom.Mesh(prim).GetDoubleSidedAttr().Get(self.time)}
        materials_json, table, material_index = self.materials_json(double_sided)
        scene = Scene(materials=_materials(self, materials_json, table), source=self.file)
        parts_of = {str(prim.GetPath()): parts for prim, parts in meshes}
        for prim, kind in placed:
            world, name = self.world(prim), prim.GetName()
            self._check_placement(prim, kind, world, parts_of.get(str(prim.GetPath()), []))
            if kind == "mesh" and limits.squashed(world):
                self.warn(f"<{prim.GetPath()}>: its world transform has a zero (or below 1e-9) scale: not drawn")
            elif kind == "mesh":
                for part in parts_of[str(prim.GetPath())]:
                    part.primitive.material = material_index.get(part.material)
                    if part.primitive.material is not None and (problem := texcoord_problem(
                            scene.materials[part.primitive.material], len(part.primitive.texcoords))):
                        self.fail(f"<{prim.GetPath()}>: the material <{part.material}>'s {problem}")
                    scene.instances.append(Instance(primitive=part.primitive, world=world, node=str(prim.GetPath())))
                    self._check_tangents(prim, part, scene)
            elif kind == "camera":
                scene.cameras.append(self.as_gltf(prim, "camera", read_camera(prim, self.warn, self.fail), world))
            else:
                light = read_light(prim, self.warn)
                if light is not None:
                    scene.lights.append(self.as_gltf(prim, "light", light, world))
        if not scene.instances:
            self.warn("the stage draws no mesh")
        scene.warnings = self.warnings()
        return scene

    def as_gltf(self, prim, kind: str, value: dict, world: np.ndarray):
        """The glTF camera or KHR light ``value`` that ``prim`` maps to, read by the glTF loader's own code.

        So a USD camera or light is held to exactly the glTF rules (a field of view in (0, π),
        znear below zfar, intensities 0 … 1e10 after ``exposure``, colours 0 … 1, spot cones
        ordered), and ``burnish validate`` refuses what either loader refuses.
        """
        from ..document import Document
        from ..gltf import KHR_LIGHTS_PUNCTUAL, camera_at, light_at

        if kind == "camera":
            json, inside, read = {"cameras": [value]}, "/cameras/0", camera_at
        else:
            json = {"extensions": {KHR_LIGHTS_PUNCTUAL: {"lights": [value]}}}
            inside, read = f"/extensions/{KHR_LIGHTS_PUNCTUAL}/lights/0", light_at
        try:
            return read(Document(json, file=self.file, folder=self.folder), 0, inside, world, prim.GetName())
        except SceneError as error:
            pointer = getattr(error, "pointer", "").removeprefix(inside)
            units = " (intensity × 2^exposure, in glTF units)" if pointer == "/intensity" else ""
            self.fail(f"<{prim.GetPath()}> as a glTF {kind}: {pointer.lstrip('/') or kind}{units}: "
                      f"{getattr(error, 'detail', error)}")

    def _check_placement(self, prim, kind: str, world: np.ndarray, parts: list[MeshPart]) -> None:
        """The numeric rules of :mod:`burnish.scene.limits` (the glTF loader's too), by prim path."""
        problem = limits.world_problem(world)
        if problem is None and kind in ("camera", "light"):
            problem = limits.frame_problem(world, kind)
        if problem is None and kind == "mesh" and not limits.squashed(world):
            problem = next(filter(None, (limits.reach_problem(part.primitive.positions, world)
                                         for part in parts)), None)
        if problem:
            self.fail(f"<{prim.GetPath()}>: {problem}")

    def _check_tangents(self, prim, part: MeshPart, scene: Scene) -> None:
        material = scene.materials[part.primitive.material] if part.primitive.material is not None else None
        # Spec §3.1 and §6.6: an asset that fails validation is refused, glTF and USD alike; a
        # renderer MUST NOT derive tangents for the extension (the glTF loader refuses the same
        # asset through the validator).
        if material is not None and material.scratched is not None and part.primitive.tangents is None:
            self.fail(f"<{prim.GetPath()}>.{TANGENTS}: missing (the material <{part.material}> uses "
                      "EXT_materials_scratched_anisotropy, which needs the asset's tangents; export "
                      f"{TANGENTS} and {BITANGENT_SIGNS}, e.g. with `burnish convert` from a glTF with TANGENT)")


# ---------------------------------------------------------- glTF JSON → model


class _UsdTextures:
    """``texture(index, pointer)`` for the glTF loader's material code, decoding the stage's texture files."""

    def __init__(self, reader: StageReader, table):
        self.reader, self.table = reader, table
        self._textures: dict[int, Texture] = {}
        self._images: dict[str, np.ndarray] = {}

    def texture(self, index: int, pointer: str) -> Texture:
        if index not in self._textures:
            source = self.table.sources[index]
            if source.asset not in self._images:
                self._images[source.asset] = decode_asset(source.asset, source.authored, self.reader.fail,
                                                          self.reader.budget)
            self._textures[index] = Texture(image=self._images[source.asset], wrap_s=source.wrap_s,
                                            wrap_t=source.wrap_t, mag_filter=source.filters.get("magFilter"),
                                            min_filter=source.filters.get("minFilter"), name=source.authored)
        return self._textures[index]


def decode_asset(asset: str, authored: str, fail, budget: Budget) -> np.ndarray:
    """Decode a texture file, or an image inside a ``.usdz`` package (``package.usdz[inner.png]``).

    ``asset`` has passed :func:`burnish.scene.usd.confine.check_texture`; ``budget`` bounds
    what is read and decoded.
    """
    from ..images import ImageError, decode_bytes, decode_file

    try:
        if asset.endswith("]") and "[" in asset:
            return decode_bytes(read_asset_bytes(asset, budget.left), budget)
        return decode_file(Path(asset), budget)
    except ImageError as error:
        fail(f"texture @{authored}@ {error}")
    except OSError as error:
        fail(f"texture @{authored}@: cannot read: {error.strerror or error}")


def read_asset_bytes(asset: str, limit: int) -> bytes:
    """The bytes of a resolved asset path through Ar (files and package members alike), at most ``limit``.

    The size is known before reading (``ArAsset.GetSize``); a larger asset raises ``OSError``.
    """
    from pxr import Ar

    opened = Ar.GetResolver().OpenAsset(Ar.ResolvedPath(asset))
    if opened is None:
        raise OSError(f"cannot open {os.path.basename(asset)}")
    if opened.GetSize() > limit:
        raise OSError(f"is {opened.GetSize()} bytes, more than the asset's remaining budget of {limit} bytes")
    return bytes(opened.GetBuffer())


def _materials(reader: StageReader, materials_json: list[dict], table) -> list:
    """Material objects through the glTF loader's material reading (the same defaults and checks)."""
    from burnish.tools.validate.schema import validate_extension_object

    from ..document import Document
    from ..materials import _material

    document = Document({"asset": {"version": "2.0"}, "materials": materials_json}, file=reader.file,
                        folder=Path(reader.file).parent)
    textures = _UsdTextures(reader, table)
    paths = [str(material.GetPath()) for material in reader.material_prims()]
    result = []
    for index, material in enumerate(materials_json):
        extension = (material.get("extensions") or {}).get("EXT_materials_scratched_anisotropy")
        if extension is not None and not reader.extensions_checked:
            errors = [d for d in validate_extension_object(extension, file=reader.file) if d.severity == "error"]
            if errors:
                reader.fail(f"<{paths[index]}>: the {errors[0].pointer or 'extension'} value: {errors[0].message} "
                            f"(`burnish validate {reader.file}` names the attribute)")
        try:
            result.append(_material(document, textures, index))
        except SceneError as error:
            text = str(error).replace(f"{reader.file}: /materials/{index}", f"{reader.file}: <{paths[index]}> as glTF")
            raise SceneError(text) from None
    return result
