"""Meshes from elsewhere (OBJ, PLY, STL, OFF, … anything ``trimesh.load`` reads) as a glTF asset.

:func:`mesh_asset` reads the file with trimesh (merged into one mesh, vertex order kept), takes
its UVs, or makes them by box projection, computes smooth normals where the file has none
(trimesh's area-weighted vertex normals), and writes one primitive with MikkTSpace tangents and
one metallic material, ready for :func:`burnish.tools.material.edit.apply_extension`. Positions
are taken as metres (glTF's unit); ``scale`` converts (0.001 for a file in millimetres).

Box projection (``uv="box"``): each triangle is projected along the axis its normal is closest
to, UV = the other two coordinates in metres, so one UV unit is one metre of surface and a
scratch map sized by density keeps its size across faces. Vertices are split where the
projection axis changes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from burnish.errors import UsageError
from burnish.tools.material.asset import Asset

UV_MODES = ("auto", "mesh", "box")


def read_mesh(path: str | Path, *, scale: float = 1.0):
    """(positions (N, 3), normals (N, 3), uv (N, 2) or None, triangles (M, 3)) of a mesh file."""
    try:
        import trimesh
    except ImportError:
        raise UsageError("importing meshes needs trimesh (pip install trimesh)") from None
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"{path}: file not found")
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as error:   # trimesh raises many types for unreadable files
        raise UsageError(f"{path}: trimesh cannot read it: {error}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise UsageError(f"{path}: no triangles in it")
    uv = getattr(mesh.visual, "uv", None)
    uv = None if uv is None or len(uv) != len(mesh.vertices) else np.asarray(uv, np.float64)
    positions = np.asarray(mesh.vertices, np.float64) * scale
    return positions, np.asarray(mesh.vertex_normals, np.float64), uv, np.asarray(mesh.faces, np.int64)


def box_uv(positions: np.ndarray, normals: np.ndarray, triangles: np.ndarray):
    """Box-projected (positions, normals, uv, triangles), vertices split per projection axis."""
    p = positions[triangles]
    face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    axis = np.argmax(np.abs(face), axis=1)                    # the axis each face looks along
    keys = triangles * 3 + axis[:, None]                       # (vertex, axis) pairs
    unique, inverse = np.unique(keys.reshape(-1), return_inverse=True)
    vertex, along = unique // 3, unique % 3
    # UV = the two other coordinates, ordered so the projection keeps a right-handed (u, v).
    others = np.array([[2, 1], [0, 2], [0, 1]])[along]
    uv = np.take_along_axis(positions[vertex], others, axis=1)
    uv[:, 1] = -uv[:, 1]                                       # glTF's v grows downwards
    return positions[vertex], normals[vertex], uv, inverse.reshape(-1, 3)


def mesh_asset(path: str | Path, *, uv: str = "auto", scale: float = 1.0, name: str = "scratched-metal",
               base_color=(0.9, 0.9, 0.9), roughness: float = 0.4, out: Path) -> tuple[Asset, list[str]]:
    """A new in-memory glTF (GLB when ``out`` ends in .glb) of the mesh file, with tangents and one material.

    ``roughness`` is the core roughnessFactor: what ``ggx`` reads; for ashikhmin-shirley and ward
    :func:`~burnish.tools.material.edit.apply_extension` replaces it by the eq. (29) fallback.
    """
    from burnish.tools.samples.gltf_writer import GltfBuilder
    from burnish.tools.samples.mikktspace import with_tangents

    if uv not in UV_MODES:
        raise UsageError(f"--uv {uv!r} is not one of {', '.join(UV_MODES)}")
    positions, normals, uvs, triangles = read_mesh(path, scale=scale)
    notes = []
    if uv == "mesh" and uvs is None:
        raise UsageError(f"{path}: the mesh has no UVs (use --uv box to project some)")
    if uv == "box" or uvs is None:
        positions, normals, uvs, triangles = box_uv(positions, normals, triangles)
        notes.append(f"{path}: UVs by box projection, 1 UV unit = 1 m")
    else:
        uvs = np.column_stack([uvs[:, 0], 1.0 - uvs[:, 1]])   # trimesh keeps OBJ's v-up; glTF's v is down
    stem = Path(path).stem
    mesh, = with_tangents([(positions, normals, uvs, triangles, stem)])
    builder = GltfBuilder(stem)
    builder.asset["generator"] = "burnish material import"
    material = builder.material({"name": name, "pbrMetallicRoughness": {
        "baseColorFactor": [*map(float, base_color), 1.0], "metallicFactor": 1.0, "roughnessFactor": roughness}})
    builder.node(name=stem, mesh=builder.mesh(stem, [(builder.geometry(mesh), material)]))
    out = Path(out)
    if out.suffix.lower() == ".glb":
        data = builder.to_glb()
    else:
        data, binary = builder.to_gltf(f"{out.stem}.bin")
        (out.parent).mkdir(parents=True, exist_ok=True)
        (out.parent / f"{out.stem}.bin").write_bytes(binary)
    notes.append(f"{path}: {mesh.vertex_count} vertices, {len(mesh.indices) // 3} triangles, MikkTSpace tangents")
    return Asset.from_bytes(data, out), notes
