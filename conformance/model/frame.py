"""The shading frame (T, B, N) of spec §3.1: vertex frame, back faces, core normal map, guards.

Every renderer builds this frame before anything of the extension is evaluated; the test
vectors' ``frames`` section (spec §6.2) holds its inputs and outputs. Vectors are in any one
orthonormal frame (world space in a renderer); the result is expressed in the same frame.
"""

from __future__ import annotations

import numpy as np

from ._common import as_real, quiet

#: Degenerate-tangent test of spec §3.1: the tangent made orthogonal to N is degenerate when
#: |T0 − (T0·N) N|² ≤ TANGENT_DEGENERATE2 · |T0|² (T0 within 1e-4 rad of ±N, or zero). Float32
#: rounding leaves |T0 − (T0·N)N| ≈ 1e-7 |T0| for T0 parallel to N, far inside the bound.
TANGENT_DEGENERATE2 = 1e-8
#: |N.x| below this picks the x axis for the fallback tangent, else the y axis (the axis
#: least aligned with N keeps |a − (a·N) N|² ≥ 0.19).
FALLBACK_AXIS_SWITCH = 0.9


def _unit(v):
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(length > 0.0, length, 1.0)


@quiet
def orthogonal_tangent(n, t0):
    """T = normalize(T0 − (T0·N) N), or the fallback of spec §3.1 where that is degenerate.

    Parameters
    ----------
    n : (..., 3) float64, unit normal.
    t0 : (..., 3) float64, the interpolated TANGENT.xyz (any length, zero allowed).

    Returns
    -------
    (..., 3) float64 unit tangent orthogonal to n. Fallback: a = (1, 0, 0) where |n.x| < 0.9,
    else (0, 1, 0), made orthogonal to n the same way.
    """
    n, t0 = as_real(n, t0)
    t = t0 - n * np.sum(t0 * n, axis=-1, keepdims=True)
    degenerate = ~(np.sum(t * t, axis=-1) > TANGENT_DEGENERATE2 * np.sum(t0 * t0, axis=-1))
    axis = np.where((np.abs(n[..., 0]) < FALLBACK_AXIS_SWITCH)[..., None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    fallback = axis - n * np.sum(axis * n, axis=-1, keepdims=True)
    return _unit(np.where(degenerate[..., None], fallback, t))


@quiet
def shading_frame(n0, t0, w, front=True, normal_ts=None):
    """The shading frame (T, B, N) of spec eq. (1) and (2).

    Parameters
    ----------
    n0 : (..., 3) float64, interpolated NORMAL (any nonzero length; normalized here).
    t0 : (..., 3) float64, interpolated TANGENT.xyz (any length; see :func:`orthogonal_tangent`).
    w : (...) float64, interpolated TANGENT.w; the sign used is −1 where w < 0, else +1.
    front : (...) bool, the front face is seen. On a back face (of a double-sided material)
        N0, T0 and w are all reversed, so T, B and N all change sign.
    normal_ts : (..., 3) float64 or None, the decoded core normal-map texel with the core
        ``scale`` applied to x and y (glTF 2.0 §3.9.3), not necessarily unit.

    Returns
    -------
    t, b, n : (..., 3) float64 each, orthonormal; b = (n × t) w.
    """
    n0, t0 = as_real(n0, t0)
    sign = np.where(np.asarray(w) < 0.0, -1.0, 1.0)
    flip = np.where(np.asarray(front), 1.0, -1.0)
    # The front frame first, then reflected through the origin (so the degenerate-tangent
    # fallback, which does not depend on the sign of N, is reversed with it).
    n = _unit(n0)
    t = orthogonal_tangent(n, t0)
    n, t, sign = n * flip[..., None], t * flip[..., None], sign * flip
    if normal_ts is not None:
        normal_ts = as_real(normal_ts)
        b = np.cross(n, t) * sign[..., None]
        tilted = t * normal_ts[..., :1] + b * normal_ts[..., 1:2] + n * normal_ts[..., 2:3]
        # A zero-length texel (corrupt data) keeps the unperturbed normal, as glTF viewers do.
        ok = np.sum(tilted * tilted, axis=-1) > 0.0
        n = np.where(ok[..., None], _unit(tilted), n)
        t = orthogonal_tangent(n, t)
    b = np.cross(n, t) * sign[..., None]
    return t, b, n
