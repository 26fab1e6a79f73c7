"""MikkTSpace tangents where the extension needs them: ``burnish tangents`` and ``burnish material set``.

Primitives whose corners need different tangents at one vertex (UV seams, mirrored UVs) get that
vertex split; NORMAL is added (smooth) where missing. MikkTSpace runs in glTF-Transform
(:mod:`burnish.tools.samples.mikktspace`).
"""

from __future__ import annotations

import numpy as np

from burnish.errors import UsageError
from burnish.scene.meshes import smooth_normals
from burnish.tools.material.asset import ELEMENT_ARRAY_BUFFER, Asset
from burnish.tools.material.edit import TRIANGLES, primitives, scratch_texcoord

# Corners of one vertex whose MikkTSpace tangents differ by more than this (per component)
# need the vertex split; MikkTSpace's own float32 noise is ~1e-7.
TANGENT_AGREEMENT = 1e-4


def ensure_tangents(asset: Asset, materials: list[int] | None = None) -> list[str]:
    """MikkTSpace TANGENT (and, where missing, smooth NORMAL) on primitives of ``materials``.

    ``materials`` None: every primitive. Returns one note per primitive changed. A primitive
    whose vertices need different tangents at different corners (UV seams, mirrored UVs) gets
    its vertices split: every attribute and the indices are written anew (the old accessors stay
    in the file, unused); otherwise only a TANGENT accessor is added.
    """
    from burnish.scene.accessors import Buffers
    from burnish.tools.samples.mikktspace import mikktspace_tangents

    doc = asset.scene_document()
    buffers = Buffers(doc)
    jobs = []
    for mesh_index, primitive_index, primitive in primitives(asset):
        material = primitive.get("material")
        if materials is not None and material not in materials:
            continue
        attributes = primitive.get("attributes", {})
        if "TANGENT" in attributes:
            continue
        where = f"/meshes/{mesh_index}/primitives/{primitive_index}"
        if primitive.get("mode", TRIANGLES) != TRIANGLES:
            raise UsageError(f"{asset.path}: {where}: mode {primitive['mode']} is not triangles; "
                             "MikkTSpace tangents need triangles (mode 4)")
        set_ = scratch_texcoord(asset.json["materials"][material]) if isinstance(material, int) else 0
        if f"TEXCOORD_{set_}" not in attributes:
            raise UsageError(f"{asset.path}: {where}/attributes: no TEXCOORD_{set_}, so there are no tangents to "
                             "derive; give the mesh UVs first (burnish material import --uv box makes some)")
        at = where + "/attributes"
        positions = buffers.accessor(attributes["POSITION"], at + "/POSITION", types=("VEC3",), what="POSITION")
        uv = buffers.accessor(attributes[f"TEXCOORD_{set_}"], f"{at}/TEXCOORD_{set_}", types=("VEC2",),
                              what=f"TEXCOORD_{set_}")
        if "indices" in primitive:
            indices = buffers.accessor(primitive["indices"], where + "/indices", types=("SCALAR",), what="indices",
                                       components={5121: "UNSIGNED_BYTE", 5123: "UNSIGNED_SHORT",
                                                   5125: "UNSIGNED_INT"}).reshape(-1)
        else:
            indices = np.arange(len(positions), dtype=np.uint32)
        if "NORMAL" in attributes:
            normals = buffers.accessor(attributes["NORMAL"], at + "/NORMAL", types=("VEC3",), what="NORMAL")
        else:
            normals = smooth_normals(positions, indices.reshape(-1, 3))
        jobs.append((where, primitive, positions, normals, uv, indices, "NORMAL" not in attributes))
    if not jobs:
        return []
    corner_tangents = mikktspace_tangents([(p[i], n[i], t[i]) for _, _, p, n, t, i, _ in jobs])
    notes = []
    for (where, primitive, positions, normals, uv, indices, new_normals), corners in zip(jobs, corner_tangents):
        split = _vertex_tangents(len(positions), indices, corners)
        attributes = primitive["attributes"]
        if split is None:
            tangents = np.zeros((len(positions), 4), np.float32)
            tangents[:, 0] = tangents[:, 3] = 1.0                       # unreferenced vertices: any unit tangent
            tangents[indices] = corners
            if new_normals:
                attributes["NORMAL"] = asset.add_accessor(normals.astype(np.float32))
            attributes["TANGENT"] = asset.add_accessor(tangents)
            notes.append(f"{where}: added MikkTSpace TANGENT ({len(positions)} vertices)")
            continue
        source, new_indices, tangents = split
        for name, accessor in list(attributes.items()):
            attributes[name] = _copy_accessor(asset, buffers, accessor, source, f"{where}/attributes/{name}",
                                              bounds=name == "POSITION")
        if new_normals:
            attributes["NORMAL"] = asset.add_accessor(normals[source].astype(np.float32))
        attributes["TANGENT"] = asset.add_accessor(tangents)
        index_array = new_indices.astype(np.uint16 if len(source) < 2**16 else np.uint32)
        primitive["indices"] = asset.add_accessor(index_array, target=ELEMENT_ARRAY_BUFFER)
        notes.append(f"{where}: added MikkTSpace TANGENT; {len(source) - len(positions)} vertices split at UV "
                     f"seams ({len(positions)} → {len(source)}), attributes and indices rewritten")
    return notes


def _vertex_tangents(count: int, indices: np.ndarray, corners: np.ndarray):
    """None when every vertex's corners agree; else (source vertex per new vertex, new indices, tangents)."""
    first = np.full(count, -1, np.int64)
    order = np.arange(len(indices))
    first[indices[::-1]] = order[::-1]
    reference = corners[first[indices]]
    if np.all(np.abs(corners - reference) <= TANGENT_AGREEMENT):
        return None
    # One new vertex per distinct (old vertex, tangent rounded to the agreement tolerance).
    rounded = np.round(corners / TANGENT_AGREEMENT).astype(np.int64)
    keys = np.concatenate([indices[:, None].astype(np.int64), rounded], axis=1)
    _, first_corner, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first_corner, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    keep = first_corner[order]
    return indices[keep].astype(np.int64), rank[inverse.reshape(-1)], corners[keep].astype(np.float32)


def _copy_accessor(asset: Asset, buffers, index: int, source: np.ndarray, pointer: str, *, bounds: bool) -> int:
    """A new accessor holding elements ``source`` of accessor ``index``, same component type and normalization."""
    accessor = asset.json["accessors"][index]
    kind = accessor["type"]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[kind]
    values = buffers.accessor(index, pointer, types=(kind,), what=pointer.rsplit("/", 1)[-1])[source]
    component = accessor["componentType"]
    dtype = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}[component]
    if component != 5126 and accessor.get("normalized"):
        # Inverse of glTF 2.0 §3.11's table: c = round(f · (2^b − 1)) (unsigned), round(f · (2^(b−1) − 1)).
        info = np.iinfo(dtype)
        values = np.round(values.astype(np.float64) * info.max)
    values = values.astype(dtype).reshape(len(source), width) if width > 1 else values.astype(dtype).reshape(-1)
    return asset.add_accessor(values, component_type=component, normalized=bool(accessor.get("normalized")),
                              bounds=bounds or "min" in accessor)
