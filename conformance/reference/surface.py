"""Attributes at ray hits: barycentric interpolation of an instance's world-space vertex data.

Normals and tangents are interpolated as transformed (not normalized per vertex: that is what
a vertex shader hands the rasterizer), then normalized; T is made orthogonal to N by
Gram–Schmidt (spec eq. (1) takes B = cross(N, T) · w from there). The sign w is the
interpolated TANGENT.w (times the sign of the node's determinant, see :mod:`.geometry`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnish.conformance.model.frame import orthogonal_tangent

from .geometry import SceneGeometry


@dataclass
class SurfaceSample:
    """Interpolated attributes at hit points of one instance (world space, float64)."""

    position: np.ndarray      # (n, 3)
    normal: np.ndarray        # (n, 3) unit shading normal (front side of the triangle's winding)
    tangent: np.ndarray       # (n, 3) unit, orthogonal to normal
    sign: np.ndarray          # (n,) bitangent sign: B = cross(N, T) · sign
    geometric: np.ndarray     # (n, 3) unit geometric normal (counter-clockwise front)
    texcoords: list[np.ndarray]


def interpolate(geometry: SceneGeometry, instance_index: int, local, b1, b2) -> SurfaceSample:
    """Barycentric interpolation of an instance's attributes at hits on its triangles ``local``.

    See the module docstring. Without TANGENT the tangent follows dP/du of the triangle's
    TEXCOORD_0 (a flat, per-triangle frame; not MikkTSpace), or any perpendicular when there
    are no UVs.
    """
    inst = geometry.instances[instance_index]
    corners = inst.corners[local]
    b0 = 1.0 - b1 - b2
    weights = np.stack((b0, b1, b2), axis=-1)[..., None]          # (n, 3, 1)

    def lerp(values):
        return np.sum(values[corners] * weights, axis=1)

    position = lerp(inst.positions)
    p = inst.positions[corners]
    geometric = _unit(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]))
    normal = _unit(lerp(inst.normals))
    texcoords = [lerp(uv) for uv in inst.texcoords]
    if inst.tangents is not None:
        tangent = lerp(inst.tangents)
        sign = np.where(lerp(inst.signs[:, None])[:, 0] < 0.0, -1.0, 1.0)
    else:
        tangent = _uv_tangent(p, [uv[corners] for uv in inst.texcoords[:1]])
        sign = np.ones(len(local))
    # Made orthogonal to N, with the degenerate-tangent fallback of spec §3.1 (T0 parallel to N
    # or zero, as MikkTSpace emits for degenerate UVs).
    tangent = orthogonal_tangent(normal, tangent)
    return SurfaceSample(position, normal, tangent, sign, geometric, texcoords)


def _unit(v):
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(length > 0.0, length, 1.0)


def _uv_tangent(p, uv):
    """dP/du of each triangle from its corners (n, 3, 3) and UVs (n, 3, 2); zero when undefined."""
    if not uv:
        return np.zeros((len(p), 3))
    uv = uv[0]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 0.0
    r = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
    return (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
