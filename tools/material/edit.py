"""Put EXT_materials_scratched_anisotropy on an existing asset: the library behind ``burnish material``.

What an author needs and what each function does:

* :func:`material_table` lists the materials (index, name, metallic, roughness, extensions).
* :func:`select_materials` picks them by name, index or "all metallic ones".
* :func:`~burnish.tools.material.tangents.ensure_tangents` writes MikkTSpace TANGENT accessors where a primitive that will
  use the extension has none (glTF-Transform's ``tangents()`` with the ``mikktspace`` module,
  through :mod:`burnish.tools.samples.mikktspace`); ``burnish tangents`` is this alone.
* :func:`uv_scale` measures metres of surface per UV unit of a material's primitives
  (√(Σ world triangle area / Σ UV triangle area), node transforms applied; glTF units are metres).
* :func:`apply_anisotropy` adds KHR_materials_anisotropy (strength, rotation, direction texture),
  which the extension's ``ggx`` distribution reads.
* :func:`apply_extension` adds or updates the extension object, attaches a scratch map,
  sizes it by KHR_texture_transform from a physical density, writes the eq. (29) fallback
  roughness (:func:`burnish.conformance.model.brdf.fallback_roughness`) and ``extensionsUsed``.

Nothing else of the asset changes: other materials, other extensions, existing buffers and
images keep their bytes (:class:`burnish.tools.material.asset.Asset`).

Scratch density
---------------
A scratch map of W × H texels repeats once per UV unit at KHR_texture_transform scale 1.
With m metres of surface per UV unit (measured) and a wanted density, the scale is

* ``texels_per_metre`` ρ: s = ρ · m / W (and ρ · m / H along v);
* ``scratches_per_metre`` N: a map with P pits (its JSON sidecar records P) covers P / N² square
  metres, so one tile is √P / N metres wide and s = m · N / √P. N is a linear density: N² pits
  lie on each square metre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from burnish.errors import UsageError
from burnish.tools.material.asset import Asset
from burnish.tools.validate.report import EXTENSION, KHR_MATERIALS_ANISOTROPY, KHR_TEXTURE_TRANSFORM
from burnish.tools.validate.schema import validate_extension_object

# A material counts as metallic for --all-metallic when its metallicFactor (glTF default 1)
# is at least this: the glTF metal/dielectric split is binary, authored values sit at 0 or 1.
METALLIC_THRESHOLD = 0.5
# Sampler for a scratch map: trilinear, repeating (a scratch map tiles seamlessly).
LINEAR, LINEAR_MIPMAP_LINEAR, REPEAT = 9729, 9987, 10497
TRIANGLES = 4


@dataclass
class MaterialRow:
    index: int
    name: str
    metallic: float
    roughness: float
    extensions: list[str]
    primitives: int

    def format(self) -> str:
        names = ", ".join(self.extensions) or "-"
        return (f"{self.index:3d}  {self.name or '(unnamed)':28s} metallic {self.metallic:<5g} "
                f"roughness {self.roughness:<6.4g} primitives {self.primitives:<3d} extensions: {names}")


def material_table(asset: Asset) -> list[MaterialRow]:
    """One row per material, in file order."""
    counts: dict[int, int] = {}
    for _, _, primitive in primitives(asset):
        material = primitive.get("material")
        if isinstance(material, int):
            counts[material] = counts.get(material, 0) + 1
    rows = []
    for index, material in enumerate(asset.json.get("materials", [])):
        pbr = material.get("pbrMetallicRoughness", {})
        rows.append(MaterialRow(index, material.get("name", ""), pbr.get("metallicFactor", 1.0),
                                pbr.get("roughnessFactor", 1.0), sorted(material.get("extensions", {})),
                                counts.get(index, 0)))
    return rows


def select_materials(asset: Asset, names: list[str], *, all_metallic: bool = False) -> list[int]:
    """Material indices chosen by name or index (``names``) and/or all metallic ones.

    With neither, the asset's only material; an asset without materials gets a new metallic
    one, assigned to every primitive that has none (meshes exported by trimesh and the like).
    """
    materials = asset.json.get("materials", [])
    if not materials:
        asset.array("materials").append({"name": "scratched-metal",
                                         "pbrMetallicRoughness": {"metallicFactor": 1.0}})
        for _, _, primitive in primitives(asset):
            primitive.setdefault("material", 0)
        return [0]
    chosen: list[int] = []
    listing = ", ".join(f"{i} {m.get('name', '(unnamed)')!r}" for i, m in enumerate(materials))
    for name in names:
        matches = [i for i, m in enumerate(materials) if m.get("name") == name]
        if not matches and name.isdigit() and int(name) < len(materials):
            matches = [int(name)]
        if not matches:
            raise UsageError(f"{asset.path}: no material named or numbered {name!r} (materials: {listing})")
        chosen += [i for i in matches if i not in chosen]
    if all_metallic:
        metallic = [i for i, m in enumerate(materials)
                    if m.get("pbrMetallicRoughness", {}).get("metallicFactor", 1.0) >= METALLIC_THRESHOLD]
        if not metallic:
            raise UsageError(f"{asset.path}: no material has metallicFactor >= {METALLIC_THRESHOLD} "
                             f"(materials: {listing}); name them with --material")
        chosen += [i for i in metallic if i not in chosen]
    if not chosen:
        if len(materials) > 1:
            raise UsageError(f"{asset.path} has {len(materials)} materials; choose with --material NAME|INDEX "
                             f"(repeatable) or --all-metallic (materials: {listing})")
        chosen = [0]
    return chosen


def primitives(asset: Asset):
    """(mesh index, primitive index, primitive object) for every primitive."""
    for mesh_index, mesh in enumerate(asset.json.get("meshes", [])):
        for primitive_index, primitive in enumerate(mesh.get("primitives", [])):
            yield mesh_index, primitive_index, primitive


def scratch_texcoord(material: dict) -> int:
    info = (material.get("extensions", {}).get(EXTENSION) or {}).get("scratchTexture") or {}
    transform = (info.get("extensions") or {}).get(KHR_TEXTURE_TRANSFORM) or {}
    return transform.get("texCoord", info.get("texCoord", 0))


# ------------------------------------------------------------------ UV scale


def _node_matrices(document: dict) -> list[tuple[int, np.ndarray]]:
    """(mesh index, world matrix) for every node with a mesh in the default scene (else every root)."""
    nodes = document.get("nodes", [])
    scenes = document.get("scenes", [])
    if scenes:
        roots = scenes[document.get("scene", 0)].get("nodes", [])
    else:
        children = {child for node in nodes for child in node.get("children", [])}
        roots = [i for i in range(len(nodes)) if i not in children]
    placed = []
    stack = [(root, np.eye(4)) for root in roots]
    while stack:
        index, parent = stack.pop()
        node = nodes[index]
        world = parent @ _local_matrix(node)
        if "mesh" in node:
            placed.append((node["mesh"], world))
        stack += [(child, world) for child in node.get("children", [])]
    return placed


def _local_matrix(node: dict) -> np.ndarray:
    if "matrix" in node:
        return np.array(node["matrix"], float).reshape(4, 4).T      # glTF stores column-major
    x, y, z, w = node.get("rotation", (0.0, 0.0, 0.0, 1.0))
    rotation = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    matrix = np.eye(4)
    matrix[:3, :3] = rotation * np.array(node.get("scale", (1.0, 1.0, 1.0)), float)
    matrix[:3, 3] = node.get("translation", (0.0, 0.0, 0.0))
    return matrix


def uv_scale(asset: Asset, material: int) -> float:
    """Metres of surface per UV unit over the primitives of ``material``, as placed by the scene.

    √(Σ world-space triangle area / Σ UV-space triangle area) over every drawn triangle; the UV
    set is the scratch map's. UsageError when no drawn primitive uses the material or its UVs
    have no area.
    """
    from burnish.scene.accessors import Buffers

    buffers = Buffers(asset.scene_document())
    set_ = scratch_texcoord(asset.json["materials"][material])
    meshes = asset.json.get("meshes", [])
    world_area = uv_area = 0.0
    for mesh_index, world in _node_matrices(asset.json):
        for primitive_index, primitive in enumerate(meshes[mesh_index].get("primitives", [])):
            if primitive.get("material") != material:
                continue
            at = f"/meshes/{mesh_index}/primitives/{primitive_index}"
            attributes = primitive["attributes"]
            if f"TEXCOORD_{set_}" not in attributes:
                continue
            p = buffers.accessor(attributes["POSITION"], at + "/attributes/POSITION", types=("VEC3",),
                                 what="POSITION").astype(np.float64)
            uv = buffers.accessor(attributes[f"TEXCOORD_{set_}"], at, types=("VEC2",),
                                  what=f"TEXCOORD_{set_}").astype(np.float64)
            if "indices" in primitive:
                tri = buffers.accessor(primitive["indices"], at + "/indices", types=("SCALAR",), what="indices",
                                       components={5121: "UNSIGNED_BYTE", 5123: "UNSIGNED_SHORT",
                                                   5125: "UNSIGNED_INT"}).reshape(-1, 3)
            else:
                tri = np.arange(len(p)).reshape(-1, 3)
            q = p @ world[:3, :3].T + world[:3, 3]
            world_area += 0.5 * np.linalg.norm(np.cross(q[tri[:, 1]] - q[tri[:, 0]], q[tri[:, 2]] - q[tri[:, 0]]),
                                               axis=1).sum()
            d1, d2 = uv[tri[:, 1]] - uv[tri[:, 0]], uv[tri[:, 2]] - uv[tri[:, 0]]
            uv_area += 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum()
    if world_area <= 0 or uv_area <= 0:
        raise UsageError(f"{asset.path}: material {material} is drawn by no primitive with TEXCOORD_{set_} "
                         "and area, so a density in metres cannot be converted to a texture scale")
    return math.sqrt(world_area / uv_area)


# ------------------------------------------------------------------ the extension


@dataclass
class ScratchMap:
    """A scratch map to attach: PNG bytes, size, pit count (None when unknown) and a name."""

    png: bytes
    width: int
    height: int
    pits: int | None
    name: str

    @classmethod
    def from_file(cls, path: str | Path) -> "ScratchMap":
        from burnish.tools.scratches import files as scratch_io
        from burnish.png import PNGError, decode_png

        path = Path(path)
        try:
            data = path.read_bytes()
            pixels = decode_png(data)
        except OSError as error:
            raise UsageError(f"cannot read {path}: {error.strerror or error}") from None
        except PNGError as error:
            raise UsageError(f"{path}: {error} (a scratch map is a PNG normal map)") from None
        pits = None
        sidecar = scratch_io.sidecar_path(path)
        if sidecar.is_file():
            params, _ = scratch_io.load_sidecar(sidecar)
            pits = params.pit_count
        return cls(data, pixels.shape[1], pixels.shape[0], pits, path.stem)

    @classmethod
    def generate(cls, preset: str, *, size: int, seed: int) -> "ScratchMap":
        from burnish.tools.scratches import generator as scratches
        from burnish.png import encode_png

        params = scratches.preset(preset, size=size, seed=seed)
        scratches.validate(params)
        scratch = scratches.generate(params, bits=16, progress=False)
        return cls(encode_png(scratch.normal), size, size, params.pit_count, f"scratches-{preset}-{seed}")


def texture_scale(metres_per_uv: float, scratch: ScratchMap, *, texels_per_metre: float | None = None,
                  scratches_per_metre: float | None = None) -> tuple[float, float]:
    """KHR_texture_transform ``scale`` for a physical density (see the module docstring)."""
    if texels_per_metre is not None:
        if not texels_per_metre > 0:
            raise UsageError(f"--texels-per-metre must be > 0, got {texels_per_metre}")
        return (texels_per_metre * metres_per_uv / scratch.width, texels_per_metre * metres_per_uv / scratch.height)
    if not scratches_per_metre > 0:
        raise UsageError(f"--scratches-per-metre must be > 0, got {scratches_per_metre}")
    if not scratch.pits:
        raise UsageError(f"the scratch map {scratch.name} has no sidecar recording its pit count, so "
                         "--scratches-per-metre cannot size it; use --texels-per-metre")
    tile = math.sqrt(scratch.pits) / scratches_per_metre          # metres per tile
    s = metres_per_uv / tile
    return (s, s * scratch.width / scratch.height)


def _add_texture(asset: Asset, image: ScratchMap) -> int:
    """A new texture (trilinear, repeating sampler) for a PNG; returns its index."""
    sampler = {"magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR, "wrapS": REPEAT, "wrapT": REPEAT}
    samplers = asset.array("samplers")
    if sampler not in samplers:
        samplers.append(sampler)
    textures = asset.array("textures")
    textures.append({"sampler": samplers.index(sampler), "source": asset.add_image(image.png, image.name),
                     "name": image.name})
    return len(textures) - 1


def apply_anisotropy(asset: Asset, materials: list[int], *, strength: float | None = None,
                     rotation: float | None = None, texture: ScratchMap | None = None) -> list[str]:
    """Add or update KHR_materials_anisotropy (what the ``ggx`` distribution reads) on ``materials``."""
    if strength is None and rotation is None and texture is None:
        return []
    if strength is not None and not 0 <= strength <= 1:
        raise UsageError(f"--anisotropy-strength {strength} is outside 0 … 1 (KHR_materials_anisotropy)")
    index = _add_texture(asset, texture) if texture is not None else None
    for material in materials:
        anisotropy = asset.json["materials"][material].setdefault("extensions", {}).setdefault(
            KHR_MATERIALS_ANISOTROPY, {})
        if strength is not None:
            anisotropy["anisotropyStrength"] = strength
        if rotation is not None:
            anisotropy["anisotropyRotation"] = rotation
        if index is not None:
            anisotropy["anisotropyTexture"] = {"index": index}
    asset.use_extension(KHR_MATERIALS_ANISOTROPY)
    return [f"materials {', '.join(map(str, materials))}: {KHR_MATERIALS_ANISOTROPY} set (read by distribution ggx)"]


def apply_extension(asset: Asset, materials: list[int], properties: dict, *, scratch: ScratchMap | None = None,
                    scratch_scale: float | None = None, texcoord: int | None = None,
                    texels_per_metre: float | None = None, scratches_per_metre: float | None = None) -> list[str]:
    """Add or update the extension on ``materials``; returns notes for the user.

    ``properties`` holds extension properties to set (distribution, exponents, ...); absent
    ones keep their value (update) or the spec default (new). The result of each material is
    checked against the schema before anything is written (UsageError with every problem).
    """
    notes = []
    texture = _add_texture(asset, scratch) if scratch is not None else None
    for index in materials:
        material = asset.json["materials"][index]
        extensions = material.setdefault("extensions", {})
        extension = dict(extensions.get(EXTENSION) or {})
        extension.update(properties)
        if texture is not None:
            info = dict(extension.get("scratchTexture") or {})
            info["index"] = texture
            extension["scratchTexture"] = info
        if scratch_scale is not None or texcoord is not None:
            if "scratchTexture" not in extension:
                raise UsageError("--scratch-scale and --texcoord need a scratch map: give --scratch-map or "
                                 "--scratch-preset")
            if scratch_scale is not None:
                extension["scratchTexture"]["scale"] = scratch_scale
            if texcoord is not None:
                extension["scratchTexture"]["texCoord"] = texcoord
        where = f"/materials/{index}/extensions/{EXTENSION}"
        problems = [d for d in validate_extension_object(extension, file=str(asset.path), pointer=where)
                    if d.severity == "error"]
        if problems:
            raise UsageError("the extension would not be valid:\n  " + "\n  ".join(d.format() for d in problems))
        extensions[EXTENSION] = extension
        if texels_per_metre is not None or scratches_per_metre is not None:
            if "scratchTexture" not in extension:
                raise UsageError("a density needs a scratch map: give --scratch-map or --scratch-preset")
            notes.append(_size_scratch_map(asset, index, extension["scratchTexture"], scratch,
                                           texels_per_metre, scratches_per_metre))
        notes.append(_fallback(material, extension, index))
    asset.use_extension(EXTENSION)
    return notes


def _size_scratch_map(asset, index, info, scratch, texels_per_metre, scratches_per_metre) -> str:
    if scratch is None:
        scratch = _attached_scratch_map(asset, info["index"])
    metres = uv_scale(asset, index)
    scale = texture_scale(metres, scratch, texels_per_metre=texels_per_metre,
                          scratches_per_metre=scratches_per_metre)
    extensions = info.setdefault("extensions", {})
    transform = dict(extensions.get(KHR_TEXTURE_TRANSFORM) or {})
    transform["scale"] = [float(scale[0]), float(scale[1])]
    extensions[KHR_TEXTURE_TRANSFORM] = transform
    asset.use_extension(KHR_TEXTURE_TRANSFORM)
    return (f"material {index}: {metres:.4g} m of surface per UV unit; scratch map {scratch.width}x{scratch.height} "
            f"repeats {scale[0]:.4g} x {scale[1]:.4g} times per UV unit (KHR_texture_transform scale)")


def _attached_scratch_map(asset: Asset, texture: int) -> ScratchMap:
    """The scratch map already attached (its size only; pit count unknown)."""
    from burnish.scene.materials import Textures
    from burnish.scene.accessors import Buffers

    doc = asset.scene_document()
    decoded = Textures(doc, Buffers(doc)).texture(texture, f"/textures/{texture}")
    if decoded is None:
        raise UsageError(f"{asset.path}: texture {texture} has no PNG or JPEG source to size")
    height, width = decoded.image.shape[:2]
    return ScratchMap(b"", width, height, None, decoded.name)


def _fallback(material: dict, extension: dict, index: int) -> str:
    """Spec §3.9: the core roughness an unaware renderer shows; eq. (29) for ashikhmin-shirley and ward."""
    from burnish.conformance.model.brdf import fallback_roughness

    distribution = extension.get("distribution", "ashikhmin-shirley")
    if distribution == "ggx":
        return f"material {index}: ggx reads its roughness from the core material, which is left as it is"
    pbr = material.setdefault("pbrMetallicRoughness", {})
    roughness = fallback_roughness(distribution, extension.get("exponents", (100.0, 100.0)),
                                   extension.get("wardRoughness", (0.2, 0.2)))
    pbr["roughnessFactor"] = roughness
    return f"material {index}: fallback roughnessFactor {roughness:.6g} (spec eq. (29), {distribution})"
