"""USD Mesh prims → triangulated primitives of the scene model, one per material GeomSubset.

Points, faceVertexCounts/Indices (polygons fan-triangulated; ``leftHanded`` reversed), normals,
``st``/``st<n>`` as TEXCOORD_n (V flip undone) and the tangents ``primvars:tangents`` +
``primvars:bitangentSigns`` (CONTRACT.md "USD binding"); ``faceVarying``/``uniform`` primvars
split the mesh into one vertex per face corner. :mod:`burnish.scene.usd` walks the stage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnish.tools.usd.conventions import BITANGENT_SIGNS, TANGENTS, st_name, st_to_uv

from ..confine import Budget
from ..meshes import smooth_normals
from ..model import Primitive

# Snapping of bitangent signs stored as floats (the same tolerance as the glTF loader's TANGENT.w).
SIGN_TOLERANCE = 1e-3
MAX_TEXCOORD_SETS = 8        # st, st1, … st7: more than any renderer here samples


@dataclass
class MeshPart:
    """A triangulated piece of a USD Mesh with one material (``material`` a prim path or None)."""

    primitive: Primitive
    material: str | None


def read_mesh(prim, time, warn, fail, budget: Budget | None = None) -> list[MeshPart]:
    """The triangles of a ``UsdGeom.Mesh`` prim, split by material GeomSubset.

    ``warn(message)`` and ``fail(message)`` receive messages that start with ``<prim path>``.
    Normals are computed (area-weighted, per point) when absent. ``budget`` (the stage's,
    :mod:`burnish.scene.confine`) is charged with what the mesh decodes to before the
    triangulation allocates it.
    """
    from pxr import UsdGeom, UsdShade

    mesh, where = UsdGeom.Mesh(prim), f"<{prim.GetPath()}>"
    points = _array(mesh.GetPointsAttr().Get(time), np.float32, 3)
    counts = _array(mesh.GetFaceVertexCountsAttr().Get(time), np.int64)
    corners = _array(mesh.GetFaceVertexIndicesAttr().Get(time), np.int64)
    if not len(points) or not len(counts):
        warn(f"{where}: the mesh has no points or faces and is skipped")
        return []
    if not np.isfinite(points).all():
        fail(f"{where}.points: a point is NaN or infinite")
    if counts.min() < 0 or counts.sum() != len(corners):
        fail(f"{where}.faceVertexCounts: the counts add up to {int(counts.sum())} but faceVertexIndices has "
             f"{len(corners)} entries")
    if len(corners) and (corners.min() < 0 or corners.max() >= len(points)):
        bad = int(np.flatnonzero((corners < 0) | (corners >= len(points)))[0])
        fail(f"{where}.faceVertexIndices[{bad}]: {int(corners[bad])} is not a point index "
             f"(allowed: 0 … {len(points) - 1})")
    if (counts < 3).any():
        warn(f"{where}.faceVertexCounts: {int((counts < 3).sum())} face(s) with fewer than 3 corners are skipped")
    if mesh.GetSubdivisionSchemeAttr().Get(time) not in (None, UsdGeom.Tokens.none):
        warn(f"{where}.subdivisionScheme: {mesh.GetSubdivisionSchemeAttr().Get(time)!r} surfaces are drawn as "
             "their control mesh")

    primvars = UsdGeom.PrimvarsAPI(prim)
    attributes = {}
    normals = primvars.GetPrimvar("normals")
    if normals and normals.HasAuthoredValue():
        attributes["normal"] = (normals.ComputeFlattened(time), normals.GetInterpolation(), "primvars:normals", 3)
    elif mesh.GetNormalsAttr().HasAuthoredValue():
        attributes["normal"] = (mesh.GetNormalsAttr().Get(time), mesh.GetNormalsInterpolation(), "normals", 3)
    for name, key in ((TANGENTS, "tangent"), (BITANGENT_SIGNS, "sign")):
        primvar = primvars.GetPrimvar(name[len("primvars:"):])
        if primvar and primvar.HasAuthoredValue():
            width = 3 if key == "tangent" else 1
            attributes[key] = (primvar.ComputeFlattened(time), primvar.GetInterpolation(), name, width)
    for n in range(MAX_TEXCOORD_SETS):
        primvar = primvars.GetPrimvar(st_name(n))
        if not (primvar and primvar.HasAuthoredValue()):
            break
        attributes[f"st{n}"] = (primvar.ComputeFlattened(time), primvar.GetInterpolation(), f"primvars:{st_name(n)}", 2)

    if budget is not None:
        from ..confine import BudgetError

        triangles_count = int(np.maximum(counts - 2, 0).sum())
        # float32 points, normals, tangents and uvs per face corner at most, and int64 index work arrays.
        per_corner = 4 * (3 + 3 + 4 + 2 * MAX_TEXCOORD_SETS)
        try:
            budget.charge(len(corners) * per_corner + triangles_count * 3 * 8 * 6, f"mesh {where}")
        except BudgetError as error:
            fail(f"{where}: {error}")

    expanded, welded = {}, True
    sizes = {"vertex": len(points), "varying": len(points), "faceVarying": len(corners), "uniform": len(counts),
             "constant": 1}
    for key, (values, interpolation, name, width) in list(attributes.items()):
        values = _array(values, np.float32, width)
        if interpolation not in sizes:
            warn(f"{where}.{name}: interpolation {interpolation!r} is not supported; the primvar is ignored")
            continue
        if len(values) != sizes[interpolation]:
            warn(f"{where}.{name}: {len(values)} values for {interpolation} interpolation (expected "
                 f"{sizes[interpolation]}); the primvar is ignored")
            continue
        if not np.isfinite(values).all():
            fail(f"{where}.{name}: a value is NaN or infinite")
        expanded[key] = (values, interpolation)
        welded = welded and interpolation in ("vertex", "varying", "constant")
    if ("tangent" in expanded) != ("sign" in expanded):
        missing = BITANGENT_SIGNS if "tangent" in expanded else TANGENTS
        warn(f"{where}.{missing}: missing, so the tangents are ignored (glTF TANGENT needs both)")
        expanded.pop("tangent", None)
        expanded.pop("sign", None)

    # Per-vertex arrays: the points themselves (welded) or one vertex per face corner.
    def per_vertex(values, interpolation):
        if interpolation == "constant":
            return np.repeat(values, len(points) if welded else len(corners), axis=0)
        if welded:
            return values
        if interpolation in ("vertex", "varying"):
            return values[corners]
        if interpolation == "uniform":
            return np.repeat(values, counts, axis=0)
        return values

    positions = points if welded else points[corners]
    data = {key: per_vertex(values, interpolation) for key, (values, interpolation) in expanded.items()}

    # Fan triangulation in face-corner numbering, then to vertex numbers.
    fans = np.where(counts >= 3, counts - 2, 0)          # triangles per face
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    face_of_triangle = np.repeat(np.arange(len(counts)), fans)
    first = np.repeat(starts, fans)
    step = np.arange(len(face_of_triangle)) - np.repeat(np.cumsum(fans) - fans, fans)   # j-th triangle of its face
    triangles = np.stack((first, first + step + 1, first + step + 2), axis=1)
    if mesh.GetOrientationAttr().Get(time) == UsdGeom.Tokens.leftHanded:
        triangles = triangles[:, [0, 2, 1]]
    triangles = corners[triangles] if welded else triangles

    if "normal" in data:
        normal_values = data["normal"]
    else:
        warn(f"{where}: no normals; smooth normals are computed")
        normal_values = smooth_normals(positions, triangles)
    tangents = None
    if "tangent" in data:
        signs = data["sign"].reshape(-1)
        off = np.abs(np.abs(signs) - 1.0) > SIGN_TOLERANCE
        if off.any():
            warn(f"{where}.{BITANGENT_SIGNS}: {int(off.sum())} value(s) are not ±1; their sign is used")
        tangents = np.concatenate((data["tangent"], np.where(signs < 0, -1.0, 1.0)[:, None]), axis=1).astype(np.float32)
    texcoords = []
    for n in range(MAX_TEXCOORD_SETS):
        if f"st{n}" not in data:
            break
        texcoords.append(st_to_uv(data[f"st{n}"]))

    # Material per face: the mesh's binding, overridden by material-bind GeomSubsets.
    binding = UsdShade.MaterialBindingAPI(prim)
    materials = [_bound(binding)]
    face_material = np.zeros(len(counts), np.int64)
    for subset in binding.GetMaterialBindSubsets():
        faces = _array(subset.GetIndicesAttr().Get(time), np.int64)
        materials.append(_bound(UsdShade.MaterialBindingAPI(subset.GetPrim())))
        face_material[faces[(faces >= 0) & (faces < len(counts))]] = len(materials) - 1
    triangle_material = face_material[face_of_triangle]
    parts = []
    for group in np.unique(triangle_material):
        indices = triangles[triangle_material == group].reshape(-1).astype(np.uint32)
        parts.append(MeshPart(Primitive(positions=np.ascontiguousarray(positions, np.float32), indices=indices,
                                        normals=np.ascontiguousarray(normal_values, np.float32), tangents=tangents,
                                        texcoords=texcoords), materials[group]))
    return parts


def _bound(binding) -> str | None:
    material, _ = binding.ComputeBoundMaterial()
    return str(material.GetPath()) if material else None


def _array(values, dtype, width: int | None = None) -> np.ndarray:
    if values is None:
        return np.zeros((0, width) if width else (0,), dtype)
    array = np.array(values, dtype)
    if width is not None:
        array = array.reshape(-1, width)
    return array
