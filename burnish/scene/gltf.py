"""Load a glTF 2.0 asset (``.gltf`` with external or data-URI resources, or ``.glb``) into a Scene.

What is read
------------
- The node hierarchy (TRS or ``matrix``) of the default scene, else scene 0, else every root
  node; meshes (:mod:`burnish.scene.meshes`), materials and textures
  (:mod:`burnish.scene.materials`), cameras (perspective and orthographic) and
  KHR_lights_punctual lights, in depth-first order of the nodes that place them.
- Extensions: KHR_lights_punctual, KHR_texture_transform, KHR_materials_anisotropy,
  KHR_materials_emissive_strength, KHR_mesh_quantization (integer vertex data) and
  EXT_materials_scratched_anisotropy.

What is refused or reported
---------------------------
- Before anything is decoded, the JSON goes through ``burnish.tools.validate`` (the schema and
  the spec's rules for the extension, NaN/Infinity anywhere, the GLB container): its errors
  are the loader's errors, its warnings go to ``Scene.warnings``.
- Errors raise :class:`~burnish.scene.errors.SceneError` (exit 2 on the command line), one
  line: ``FILE: /json/pointer: message``. Among them: a required extension that is not
  supported, URIs that leave the asset's folder (:mod:`burnish.scene.uris`), missing files,
  truncated buffers, out-of-range accessors, bad indices, non-finite vertex data, attribute
  counts that disagree, malformed values of any kind.
- Warnings, ``FILE: /json/pointer: message`` strings in ``Scene.warnings``, name what is
  ignored: unsupported extensions in ``extensionsUsed``, animations, skins, morph targets,
  other attributes, point and line primitives; and what is made up: flat normals.

Examples
--------
>>> scene = load("samples/sphere.gltf", environment="samples/studio.hdr")  # doctest: +SKIP
>>> [material.scratched.distribution for material in scene.materials if material.scratched]  # doctest: +SKIP
['ashikhmin-shirley']
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from burnish.tools.validate.reading import GlbError, read_container
from burnish.tools.validate.report import ERROR, EXTENSION, WARNING
from burnish.tools.validate.rules import validate_json
from burnish.tools.validate.values import index_message, pointer_join, preview

from . import limits
from .accessors import Buffers
from .confine import MAX_DECODED_BYTES, ConfinementError, read_file
from .document import Document
from .environment import attach_environment
from .errors import SceneError
from .materials import KHR_MATERIALS_ANISOTROPY, KHR_MATERIALS_EMISSIVE_STRENGTH, KHR_TEXTURE_TRANSFORM, load_materials
from .meshes import Meshes
from .model import Camera, Environment, Instance, Light, Scene

KHR_LIGHTS_PUNCTUAL = "KHR_lights_punctual"
KHR_MESH_QUANTIZATION = "KHR_mesh_quantization"
SUPPORTED_EXTENSIONS = (EXTENSION, KHR_LIGHTS_PUNCTUAL, KHR_MATERIALS_ANISOTROPY, KHR_MATERIALS_EMISSIVE_STRENGTH,
                        KHR_MESH_QUANTIZATION, KHR_TEXTURE_TRANSFORM)
LIGHT_TYPES = ("directional", "point", "spot")
CAMERA_TYPES = ("perspective", "orthographic")
# A JSON matrix must be affine (glTF 2.0 §3.5.3: decomposable to TRS); rounding in exporters
# leaves the last row within this of (0, 0, 0, 1).
AFFINE_TOLERANCE = 1e-6
# Below this length a rotation quaternion has no direction to normalize to.
MIN_QUATERNION_LENGTH = 1e-6


def load(path: str | os.PathLike, *, environment: Environment | str | os.PathLike | None = None) -> Scene:
    """Read a ``.gltf`` or ``.glb`` file into a :class:`~burnish.scene.model.Scene`.

    Parameters
    ----------
    path : the asset. Messages name it as given (keep it relative for short messages).
    environment : an :class:`Environment`, or the path of an equirectangular ``.hdr``/``.exr``
        loaded with :func:`~burnish.scene.environment.load_environment` (rotation 0, intensity 1),
        or None.

    Returns
    -------
    Scene
        Instances, all materials of the document (indexed as in the file), cameras and lights
        as placed by the scene's nodes, the environment, and the warnings.

    Raises
    ------
    SceneError
        The file cannot be read, is not valid glTF, uses what cannot be drawn safely, or
        refers to something outside its folder. The message is one line naming the file and
        the JSON pointer.
    """
    path = Path(path)
    file = str(path)
    document, glb_bin, notes = _read(path, file)
    scene = load_document(document, file=file, folder=path.parent, glb_bin=glb_bin, notes=notes)
    attach_environment(scene, environment)
    return scene


def load_document(document: dict, *, file: str, folder: Path, glb_bin: bytes | None = None,
                  notes=()) -> Scene:
    """The scene of a parsed glTF document that ``burnish.tools.validate.rules.validate_json`` passed.

    The part of :func:`load` after reading and validating the JSON; ``burnish validate`` runs
    it too (``burnish.tools.validate.core``), so a file it passes is one this loader loads.
    ``notes``: validator warnings to keep among the scene's warnings. No environment is attached.
    """
    doc = Document(document, file=file, folder=folder, glb_bin=glb_bin)
    if glb_bin is not None:
        doc.charge("", len(glb_bin), "the GLB's BIN chunk")
    for note in notes:
        doc.warn(note.pointer, note.message)
    _check_asset(doc)
    _check_extensions(doc)
    buffers = Buffers(doc)
    materials = load_materials(doc, buffers)
    scene = Scene(materials=materials, source=file)
    _place_nodes(doc, scene, Meshes(doc, buffers, materials))
    _warn_unsupported(doc)
    scene.warnings = doc.warnings()
    return scene


def _read(path: Path, file: str):
    """The document, the GLB BIN chunk (or None) and the validator's warnings; its errors raise."""
    if path.is_dir():
        raise SceneError(f"{file}: is a folder, not a .gltf or .glb file")
    if not path.exists():
        raise SceneError(f"{file}: file not found")
    try:   # the asset file itself is bounded too (a .glb holds its BIN chunk)
        data = read_file(path.resolve(), MAX_DECODED_BYTES, name="the file")
    except ConfinementError as error:
        raise SceneError(f"{file}: {error}") from None
    try:
        container = read_container(data, path, file)
    except GlbError as error:
        raise SceneError(f"{file}: {error}") from None
    document, diagnostics, glb_bin = container.document, container.diagnostics, container.glb_bin
    if document is not None:
        diagnostics += validate_json(document, file=file, kind=container.kind, bin_chunk_bytes=container.bin_length)
    errors = [d for d in diagnostics if d.severity == ERROR]
    if errors:
        more = f" (and {len(errors) - 1} more; `burnish validate {file}` lists them)" if len(errors) > 1 else ""
        raise SceneError(errors[0].format() + more)
    return document, glb_bin, [d for d in diagnostics if d.severity == WARNING]


def _check_asset(doc: Document) -> None:
    asset = doc.obj(doc.json, "asset", "", required=True)
    if "minVersion" in asset:
        version = doc.string(asset, "minVersion", "/asset")
        if version != "2.0":
            doc.fail("/asset/minVersion", f'{preview(version)} is newer than this loader reads (allowed: "2.0")')


def _check_extensions(doc: Document) -> None:
    """Unsupported required extensions are errors; unsupported used ones, warnings."""
    supported = ", ".join(SUPPORTED_EXTENSIONS)
    for key in ("extensionsRequired", "extensionsUsed"):
        for position, name in enumerate(doc.array(key)):
            where = f"/{key}/{position}"
            if not isinstance(name, str):
                doc.fail(where, f"{preview(name)} is not an extension name (a string)")
            if name in SUPPORTED_EXTENSIONS:
                continue
            if key == "extensionsRequired":
                doc.fail(where, f'extension "{name}" is required but not supported (supported: {supported})')
            doc.warn(where, f'extension "{name}" is not supported and is ignored')


def _warn_unsupported(doc: Document) -> None:
    for key, effect in (("animations", "the scene is drawn in its rest pose"),
                        ("skins", "skinned meshes are drawn as stored, unskinned")):
        count = len(doc.array(key))
        if count:
            doc.warn(f"/{key}", f"{count} {key[:-1]}{'s are' if count > 1 else ' is'} not supported; {effect}")


# ------------------------------------------------------------------- nodes


def _place_nodes(doc: Document, scene: Scene, meshes: Meshes) -> None:
    """Walk the scene's trees depth first, multiplying transforms, placing meshes, cameras, lights."""
    nodes = doc.array("nodes")
    parents: dict[int, int] = {}
    for index in range(len(nodes)):
        where = f"/nodes/{index}"
        node = doc.element("nodes", index, where, "node")
        for position, child in enumerate(doc.list(node, "children", where)):
            at = pointer_join(where, "children", position)
            doc.element("nodes", child, at, "node")
            if child == index:
                doc.fail(at, f"node {index} lists itself as a child")
            if child in parents:
                doc.fail(at, f"node {child} is already a child of node {parents[child]} "
                             "(a node has at most one parent)")
            parents[child] = index

    stack = [(root, np.eye(4)) for root in reversed(_roots(doc, parents, len(nodes)))]
    visited: set[int] = set()
    while stack:
        index, parent_world = stack.pop()
        where = f"/nodes/{index}"
        if index in visited:  # unreachable after the parent checks, kept as a guard against loops
            doc.fail(where, "the node hierarchy has a cycle")
        visited.add(index)
        node = nodes[index]
        with np.errstate(over="ignore", invalid="ignore"):   # an overflow is reported just below
            world = parent_world @ _local_matrix(doc, node, where)
        if problem := limits.world_problem(world):
            doc.fail(where, problem)
        name = doc.name(node, where)
        if "mesh" in node:
            mesh = doc.integer(node, "mesh", where, minimum=0)
            primitives = meshes.primitives(mesh, pointer_join(where, "mesh"))
            if limits.squashed(world):
                doc.warn(where, "its world transform has a zero (or below 1e-9) scale: its mesh is not drawn")
                primitives = []
            for primitive in primitives:
                if problem := limits.reach_problem(primitive.positions, world):
                    doc.fail(where, problem)
                scene.instances.append(Instance(primitive=primitive, world=world, node=name))
        if ("camera" in node or doc.extension(node, KHR_LIGHTS_PUNCTUAL, where) is not None) and \
                (problem := limits.frame_problem(world, "camera" if "camera" in node else "light")):
            doc.fail(where, problem)
        if "camera" in node:
            scene.cameras.append(camera_at(doc, node["camera"], pointer_join(where, "camera"), world, name))
        light = doc.extension(node, KHR_LIGHTS_PUNCTUAL, where)
        if light is not None:
            at = pointer_join(where, "extensions", KHR_LIGHTS_PUNCTUAL)
            scene.lights.append(light_at(doc, doc.integer(light, "light", at, minimum=0),
                                       pointer_join(at, "light"), world, name))
        if "weights" in node:
            doc.warn_grouped(pointer_join(where, "weights"), "morph target weights are not supported and are ignored")
        stack.extend((child, world) for child in reversed(node.get("children", [])))
    if not scene.instances:
        doc.warn("", "the scene draws no mesh")


def _roots(doc: Document, parents: dict[int, int], count: int) -> list[int]:
    """The root nodes drawn: ``scene``, else scene 0, else every node without a parent."""
    scenes = doc.array("scenes")
    if "scene" in doc.json:
        chosen = doc.index(doc.json, "scene", "", "scenes", "scene")
    elif scenes:
        chosen = 0
        if len(scenes) > 1:
            doc.warn("/scenes", f"no default scene (\"scene\"): scene 0 of {len(scenes)} is drawn")
    else:
        return [index for index in range(count) if index not in parents]
    where = f"/scenes/{chosen}"
    roots = doc.list(doc.element("scenes", chosen, where, "scene"), "nodes", where)
    for position, root in enumerate(roots):
        at = pointer_join(where, "nodes", position)
        doc.element("nodes", root, at, "node")
        if root in parents:
            doc.fail(at, f"node {root} is a child of node {parents[root]}, so it cannot be a root of scene {chosen}")
        if root in roots[:position]:
            doc.fail(at, f"node {root} is listed twice")
    return roots


def _local_matrix(doc: Document, node: dict, where: str) -> np.ndarray:
    """The node's 4×4 local transform: ``matrix`` (column-major in JSON) or T · R · S."""
    if "matrix" in node:
        matrix = np.array(doc.numbers(node, "matrix", where, 16), float).reshape(4, 4).T
        if not np.allclose(matrix[3], (0, 0, 0, 1), rtol=0, atol=AFFINE_TOLERANCE):
            doc.fail(pointer_join(where, "matrix"), "is not an affine transform (its last row, elements 3, 7, "
                                                    "11 and 15, must be 0, 0, 0, 1)")
        if {"translation", "rotation", "scale"} & node.keys():
            doc.warn(where, "has both matrix and translation/rotation/scale; the matrix is used")
        return matrix
    translation = doc.numbers(node, "translation", where, 3, (0.0, 0.0, 0.0))
    x, y, z, w = doc.numbers(node, "rotation", where, 4, (0.0, 0.0, 0.0, 1.0))
    scale = doc.numbers(node, "scale", where, 3, (1.0, 1.0, 1.0))
    length = math.sqrt(x * x + y * y + z * z + w * w)
    if length < MIN_QUATERNION_LENGTH:
        doc.fail(pointer_join(where, "rotation"), "is not a rotation: the quaternion has zero length")
    x, y, z, w = x / length, y / length, z / length, w / length
    rotation = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    matrix = np.eye(4)
    matrix[:3, :3] = rotation * np.array(scale)   # R · S: scale the columns
    matrix[:3, 3] = translation
    return matrix


# ------------------------------------------------------------ cameras, lights


def camera_at(doc: Document, index, pointer: str, world: np.ndarray, node_name: str) -> Camera:
    """``cameras[index]`` (the index read at ``pointer``) checked and placed by ``world``; the USD loader runs it too."""
    camera = doc.element("cameras", index, pointer, "camera")
    where = f"/cameras/{index}"
    kind = doc.string(camera, "type", where, allowed=CAMERA_TYPES)
    body = doc.obj(camera, kind, where, required=True)
    at = pointer_join(where, kind)
    name = camera["name"] if isinstance(camera.get("name"), str) and camera["name"] else node_name
    if kind == "perspective":
        result = Camera(world=world, type=kind, name=name,
                        yfov=doc.number(body, "yfov", at, above=0, below=math.pi),
                        aspect=doc.number(body, "aspectRatio", at, None, above=0),
                        znear=doc.number(body, "znear", at, above=0),
                        zfar=doc.number(body, "zfar", at, None, above=0))
    else:
        result = Camera(world=world, type=kind, name=name,
                        xmag=doc.number(body, "xmag", at), ymag=doc.number(body, "ymag", at),
                        znear=doc.number(body, "znear", at, minimum=0),
                        zfar=doc.number(body, "zfar", at, above=0))
        for key in ("xmag", "ymag"):
            if body[key] == 0:
                doc.fail(pointer_join(at, key), "0 is not allowed (a zero-size view)")
    if result.zfar is not None and result.zfar <= result.znear:
        doc.fail(pointer_join(at, "zfar"), f"{preview(result.zfar)} is not above znear {preview(result.znear)}")
    return result


def light_at(doc: Document, index: int, pointer: str, world: np.ndarray, node_name: str) -> Light:
    """KHR_lights_punctual light ``index`` checked and placed by ``world``; the USD loader runs it too."""
    root = f"/extensions/{KHR_LIGHTS_PUNCTUAL}"
    extension = doc.extension(doc.json, KHR_LIGHTS_PUNCTUAL, "") or {}
    lights = doc.list(extension, "lights", root)
    if index >= len(lights):
        doc.fail(pointer, index_message(index, lights, "light"))
    where = pointer_join(root, "lights", index)
    light = lights[index]
    if not isinstance(light, dict):
        doc.fail(where, f"{preview(light)} is not an object")
    kind = doc.string(light, "type", where, allowed=LIGHT_TYPES)
    name = light["name"] if isinstance(light.get("name"), str) and light["name"] else node_name
    result = Light(type=kind, world=world, name=name,
                   color=doc.numbers(light, "color", where, 3, (1.0, 1.0, 1.0), minimum=0, maximum=1),
                   intensity=doc.number(light, "intensity", where, 1.0, minimum=0, maximum=limits.MAX_INTENSITY),
                   range=doc.number(light, "range", where, None, above=0))
    if kind == "spot":
        spot = doc.obj(light, "spot", where, required=True)
        at = pointer_join(where, "spot")
        result.inner_cone = doc.number(spot, "innerConeAngle", at, 0.0, minimum=0, maximum=math.pi / 2)
        result.outer_cone = doc.number(spot, "outerConeAngle", at, math.pi / 4, above=0, maximum=math.pi / 2)
        if result.inner_cone >= result.outer_cone:
            doc.fail(pointer_join(at, "innerConeAngle"), f"{preview(result.inner_cone)} is not below "
                                                         f"outerConeAngle {preview(result.outer_cone)}")
    return result
