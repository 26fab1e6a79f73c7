"""glTF mesh primitives into :class:`~burnish.scene.model.Primitive` (triangles, decoded attributes).

Read: POSITION, NORMAL, TANGENT and every TEXCOORD_n from 0 up (float or normalized-integer
accessors, any byte stride, sparse or not), indexed or not. Modes 4 (TRIANGLES), 5
(TRIANGLE_STRIP) and 6 (TRIANGLE_FAN) become triangle lists; points and lines (modes 0–3) are
skipped with a warning naming the primitive.

- No NORMAL: flat normals are computed, as glTF 2.0 §3.7.2.1 asks, by giving every triangle
  its own three vertices; a warning says so.
- No TANGENT with a normal map or KHR_materials_anisotropy: a warning (a renderer may derive
  a frame from UV derivatives). With EXT_materials_scratched_anisotropy a missing NORMAL or
  TANGENT makes the asset invalid; ``burnish.tools.validate`` reports it before this runs.
- Every index must be below the vertex count and every attribute must have POSITION's count.
"""

from __future__ import annotations

import re

import numpy as np

from burnish.tools.validate.values import pointer_join

from .accessors import INDEX_COMPONENTS, Buffers
from .document import Document
from .model import Material, Primitive

MODES = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 4: "TRIANGLES",
         5: "TRIANGLE_STRIP", 6: "TRIANGLE_FAN"}
TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN = 4, 5, 6
TEXCOORD = re.compile(r"TEXCOORD_(0|[1-9][0-9]*)")
SKINNING = re.compile(r"(JOINTS|WEIGHTS)_(0|[1-9][0-9]*)")
# Quantized tangents decode w = ±1 exactly; this leaves room for exporters that round.
TANGENT_W_TOLERANCE = 1e-3
# A zero-area triangle rasterizes to no fragments; any unit normal will do for it.
DEGENERATE_NORMAL = (0.0, 0.0, 1.0)


class Meshes:
    """``meshes[i]`` as lists of primitives, each decoded once however many nodes draw it."""

    def __init__(self, doc: Document, buffers: Buffers, materials: list[Material]):
        self.doc, self.buffers, self.materials = doc, buffers, materials
        self._meshes: dict[int, list[Primitive]] = {}

    def primitives(self, index: int, pointer: str) -> list[Primitive]:
        """Mesh ``index`` (read at ``pointer``); skipped primitives are left out."""
        doc = self.doc
        mesh = doc.element("meshes", index, pointer, "mesh")
        if index not in self._meshes:
            where = f"/meshes/{index}"
            primitives = doc.list(mesh, "primitives", where, required=True)
            if not primitives:
                doc.fail(pointer_join(where, "primitives"), "a mesh needs at least one primitive")
            result = []
            for position, primitive in enumerate(primitives):
                at = pointer_join(where, "primitives", position)
                if not isinstance(primitive, dict):
                    doc.fail(at, "a primitive is an object")
                loaded = self._primitive(primitive, at)
                if loaded is not None:
                    result.append(loaded)
            self._meshes[index] = result
        return self._meshes[index]

    def _primitive(self, primitive: dict, where: str) -> Primitive | None:
        doc = self.doc
        attributes = doc.obj(primitive, "attributes", where, required=True)
        at = pointer_join(where, "attributes")
        mode = doc.enum(primitive, "mode", where, MODES, TRIANGLES)
        material_index = doc.index(primitive, "material", where, "materials", "material")
        if mode not in (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN):
            doc.warn(where, f"mode {mode} ({MODES[mode]}) is not supported, the primitive is skipped "
                            "(supported: 4 TRIANGLES, 5 TRIANGLE_STRIP, 6 TRIANGLE_FAN)")
            return None
        if "POSITION" not in attributes:
            doc.warn(at, "no POSITION, the primitive is skipped")
            return None
        if "targets" in primitive:
            doc.warn_grouped(pointer_join(where, "targets"), "morph targets are not supported; the base mesh is drawn")

        positions = self._attribute(attributes, at, "POSITION", "VEC3")
        count = len(positions)
        normals = self._attribute(attributes, at, "NORMAL", "VEC3", count)
        tangents = self._attribute(attributes, at, "TANGENT", "VEC4", count)
        texcoords = [self._attribute(attributes, at, f"TEXCOORD_{n}", "VEC2", count)
                     for n in self._texcoord_sets(attributes, at)]
        self._warn_ignored_attributes(attributes, at)
        indices = self._indices(primitive, where, count, mode)
        if not len(indices):
            doc.warn(where, f"mode {mode} ({MODES[mode]}) with {count} vertices makes no triangle, "
                            "the primitive is skipped")
            return None

        if tangents is not None:
            tangents = self._tangent_signs(tangents, pointer_join(at, "TANGENT"))
        material = self.materials[material_index] if material_index is not None else Material(name="default")
        if normals is None:
            doc.warn(at, "no NORMAL: flat normals are computed (glTF 2.0 §3.7.2.1)")
            # One vertex per corner: float64 corner positions and cross products, then float32
            # positions, normals, tangents and uvs, and new indices (charged before _flat allocates).
            per_corner = 3 * 8 * 2 + 12 + 12 + (16 if tangents is not None else 0) + 8 * len(texcoords) + 4
            doc.charge(at, len(indices) * per_corner, "the flat-shaded vertices")
            positions, normals, tangents, texcoords, indices = _flat(positions, tangents, texcoords, indices)
        if tangents is None and (material.normal_texture is not None or material.anisotropy is not None):
            uses = "normalTexture" if material.normal_texture is not None else "KHR_materials_anisotropy"
            doc.warn(at, f"no TANGENT but material {material_index} uses {uses}: the renderer derives "
                         "tangents from UV derivatives, which may differ from MikkTSpace")
        self._check_texcoords(material, material_index, len(texcoords), at)
        return Primitive(positions=positions, indices=indices, normals=normals, tangents=tangents,
                         texcoords=texcoords, material=material_index)

    def _attribute(self, attributes: dict, at: str, name: str, kind: str, count: int | None = None):
        if name not in attributes:
            return None
        where = pointer_join(at, name)
        index = self.doc.integer(attributes, name, at, minimum=0)
        values = self.buffers.accessor(index, where, types=(kind,), what=name)
        if count is not None and len(values) != count:
            self.doc.fail(where, f"accessor {index} has {len(values)} elements but POSITION (accessor "
                                 f"{attributes['POSITION']}) has {count} (every attribute of a primitive "
                                 "has the same count)")
        return values

    def _texcoord_sets(self, attributes: dict, at: str) -> list[int]:
        """TEXCOORD_0, TEXCOORD_1, … up to the first gap (glTF requires consecutive sets)."""
        sets = sorted(int(match.group(1)) for match in map(TEXCOORD.fullmatch, attributes) if match)
        consecutive = [n for position, n in enumerate(sets) if n == position]
        for n in sets[len(consecutive):]:
            self.doc.warn(pointer_join(at, f"TEXCOORD_{n}"),
                          f"TEXCOORD_{n} is ignored: sets must be consecutive from TEXCOORD_0")
        return consecutive

    def _warn_ignored_attributes(self, attributes: dict, at: str) -> None:
        for name in attributes:
            if name in ("POSITION", "NORMAL", "TANGENT") or TEXCOORD.fullmatch(name):
                continue
            if SKINNING.fullmatch(name):
                message = f"attribute {name} is ignored: skinning is not supported"
            else:
                message = f"attribute {name} is not supported and is ignored"
            self.doc.warn_grouped(pointer_join(at, name), message)

    def _indices(self, primitive: dict, where: str, count: int, mode: int) -> np.ndarray:
        """The triangle list, three uint32 per triangle."""
        doc = self.doc
        if "indices" in primitive:
            at = pointer_join(where, "indices")
            index = doc.integer(primitive, "indices", where, minimum=0)
            indices = self.buffers.accessor(index, at, types=("SCALAR",), what="indices",
                                            components=INDEX_COMPONENTS)[:, 0]
            bad = np.flatnonzero(indices >= count)
            if len(bad):
                doc.fail(at, f"index {indices[bad[0]]} at position {bad[0]} of accessor {index} is not "
                             f"below the vertex count {count} (allowed: 0 … {count - 1})")
            what = f"accessor {index} has {len(indices)} indices"
        else:
            doc.charge(where, 4 * count, "the generated indices")    # the asset's budget (burnish.scene.confine)
            at, indices = where, np.arange(count, dtype=np.uint32)
            what = f"POSITION has {count} vertices and there are no indices"
        if mode == TRIANGLES:
            if len(indices) % 3:
                doc.fail(at, f"{what}, not a multiple of 3 (mode 4, TRIANGLES)")
            return indices
        triangles = max(len(indices) - 2, 0)
        doc.charge(where, triangles * 3 * (8 + 8 + 4), "the strip or fan's triangle list")
        i = np.arange(triangles)
        if mode == TRIANGLE_STRIP:
            # glTF 2.0 §3.7.2.1: p_i = {v_i, v_(i + 1 + i%2), v_(i + 2 − i%2)} keeps the winding.
            corners = np.stack((i, i + 1 + i % 2, i + 2 - i % 2), axis=1)
        else:
            # TRIANGLE_FAN: p_i = {v_(i+1), v_(i+2), v_0}.
            corners = np.stack((i + 1, i + 2, np.zeros_like(i)), axis=1)
        return indices[corners.reshape(-1)].astype(np.uint32)

    def _tangent_signs(self, tangents: np.ndarray, where: str) -> np.ndarray:
        """TANGENT.w is the bitangent sign, ±1 (glTF 2.0 §3.7.2.1); other values are snapped to it."""
        w = tangents[:, 3]
        off = np.abs(np.abs(w) - 1.0) > TANGENT_W_TOLERANCE
        if off.any():
            first = int(np.flatnonzero(off)[0])
            self.doc.warn(where, f"TANGENT w is not ±1 at {int(off.sum())} vertices (first: vertex {first}, "
                                 f"w = {w[first]:g}); its sign is used (0 counts as +1)")
            tangents = tangents.copy()
            tangents[:, 3] = np.where(w < 0, -1.0, 1.0)
        return tangents

    def _check_texcoords(self, material: Material, material_index: int | None, sets: int, at: str) -> None:
        if problem := texcoord_problem(material, sets):
            self.doc.fail(at, f"material {material_index} {problem}")


def texcoord_problem(material: Material, sets: int) -> str | None:
    """Why ``material`` cannot be mapped onto a primitive with ``sets`` TEXCOORD sets, or None.

    A texture that names a set the primitive lacks is refused (glTF-Validator's error
    MESH_PRIMITIVE_TOO_FEW_TEXCOORDS): the renderers would otherwise disagree on it (the GL
    viewer reads (0, 0), the reference renderer has no coordinates at all). Both loaders use it.
    """
    slots = {"baseColorTexture": material.base_color_texture,
             "metallicRoughnessTexture": material.metallic_roughness_texture,
             "normalTexture": material.normal_texture, "occlusionTexture": material.occlusion_texture,
             "emissiveTexture": material.emissive_texture,
             "anisotropyTexture": material.anisotropy.texture if material.anisotropy else None,
             "scratchTexture": material.scratched.scratch if material.scratched else None}
    for slot, ref in slots.items():
        if ref is not None and ref.texcoord >= sets:
            return (f"{slot} reads TEXCOORD_{ref.texcoord}, which the primitive does not have (it has "
                    f"{sets} set{'s' if sets != 1 else ''}; add the attribute or set the texture's texCoord)")
    return None


def _flat(positions, tangents, texcoords, indices):
    """Unweld: three vertices per triangle, each with its triangle's normal (right-handed winding)."""
    corners = indices.reshape(-1, 3)
    p = positions[corners].astype(np.float64)
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.where(length > 0, normal / np.where(length > 0, length, 1.0), DEGENERATE_NORMAL)
    normals = np.repeat(normal, 3, axis=0).astype(np.float32)
    flat = corners.reshape(-1)
    return (positions[flat], normals, tangents[flat] if tangents is not None else None,
            [t[flat] for t in texcoords], np.arange(len(flat), dtype=np.uint32))


def smooth_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (N, 3) float32 of triangles (M, 3); (0, 0, 1) where undefined."""
    p = positions.astype(np.float64)
    face = np.cross(p[triangles[:, 1]] - p[triangles[:, 0]], p[triangles[:, 2]] - p[triangles[:, 0]])
    normals = np.zeros_like(p)
    for corner in range(3):
        np.add.at(normals, triangles[:, corner], face)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(length > 0, normals / np.where(length > 0, length, 1.0), [0.0, 0.0, 1.0])
    return normals.astype(np.float32)
