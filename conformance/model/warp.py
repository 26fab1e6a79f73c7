"""The MDF deformation of the spec (§3.5): forward warps T, inverses, Jacobians, and D'.

Points live on the unit disk of projected half vectors in the (T, B) tangent frame.
C = 0 is the centre of the undeformed distribution, C' = Δ the deformed centre, and
R / R' the points where the ray from C through p (from C' through p') meets the rim.

Shapes: ``p`` and ``delta`` are (..., 2) float64 and broadcast; ``h`` is (..., 3)
float64, a unit half vector in the tangent frame (its z feeds the cancellation-free
ray ratio of spec eq. (26)). |Δ| < 1 is assumed (callers clamp with
:func:`burnish.conformance.model.texels.clamp_delta`, spec eq. (22)).
"""

from __future__ import annotations

import numpy as np

from ._common import as_real, dot2, norm2, quiet, rotate2

MODES = ("none", "linear", "smooth")
#: Deformation variants for accuracy studies only: "smooth-exact" is D(T_smooth⁻¹(h))
#: with the Newton inverse of spec eq. (33).
NONNORMATIVE_MODES = ("smooth-exact",)

#: Cone-point radius of the energy factor (spec §3.5, "Cone points"): where |p' − Δ| ≤ this,
#: computed from the implementation's own h and Δ, the factor is the direction average
#: (1 for linear, ∇q = 0 for smooth). Float32 rounding puts p' = C' within ~1e-7 of Δ, so a
#: radius 100 times that decides the same side in float32 and float64; the disk it covers
#: is under 1e-5 of the narrowest lobe's area (e = 1e5, width ~3e-3).
CONE_RADIUS = 1e-5


def at_cone_point(h, delta):
    """|p' − Δ| ≤ CONE_RADIUS: the cone-point rule of spec §3.5 applies. (...) bool."""
    w = h[..., :2] - delta
    return norm2(w) <= CONE_RADIUS * CONE_RADIUS


def _unit(p):
    """p / |p|, with the zero vector at p = 0 (the direction is undefined there)."""
    r = np.sqrt(norm2(p))
    safe = np.where(r > 0.0, r, 1.0)
    return np.where((r > 0.0)[..., None], p / safe[..., None], 0.0), r


@quiet
def warp_linear(p, delta):
    """Linear warp T(p) = p + (1 - |p|) Δ; paper eq. 3, spec eq. (23).

    A bijection of the closed disk onto itself for |Δ| < 1: the segment C→R maps
    linearly onto C'→R. Returns (..., 2) float64.
    """
    p, delta = as_real(p, delta)
    r = np.sqrt(norm2(p))
    return p + (1.0 - r)[..., None] * delta


@quiet
def warp_smooth(p, delta):
    """Smooth warp T(p) = p + sqrt(1 - |p|) Δ; paper eq. 4, spec eq. (24).

    Not a bijection: it folds where 1 - |p| < (Δ·p̂)²/4 and pushes a band of the
    disk past the rim (DESIGN §4). Points with |p| > 1 are outside its domain and
    give NaN. Returns (..., 2) float64.
    """
    p, delta = as_real(p, delta)
    r = np.sqrt(norm2(p))
    g = np.sqrt(1.0 - r)
    return p + g[..., None] * delta


@quiet
def ray_ratio(h, delta):
    """t(p') = |R'p'| / |R'C'| in the cancellation-free form of spec eq. (26).

    With w = p' - Δ, c = h.z², k = 1 - |Δ|²:
    t = c / (k - Δ·w + sqrt((Δ·w)² + k |w|²)).
    The denominator is ≥ k > 0, so t is finite everywhere: t = 1 at p' = C' (where
    the literal ratio is 0/0) and t = 0 on the rim. c comes from the 3D vector, not
    from 1 - |p'|², which loses all digits near the rim.

    Parameters
    ----------
    h : (..., 3) float64
        Unit half vector in the tangent frame (p' = h.xy).
    delta : (..., 2) float64
        Perturbation Δ, |Δ| < 1.

    Returns
    -------
    (...) float64 in [0, 1] for h in the upper hemisphere.
    """
    h, delta = as_real(h, delta)
    w = h[..., :2] - delta
    c = h[..., 2] * h[..., 2]
    k = 1.0 - norm2(delta)
    a = dot2(delta, w)
    return c / (k - a + np.sqrt(a * a + k * norm2(w)))


@quiet
def ray_ratio_literal(p_prime, delta):
    """t = |R'p'| / |R'C'| computed literally from the ray–circle intersection (paper eq. 5).

    For tests only: it is 0/0 (NaN) at p' = C' and loses digits near the rim.
    """
    p_prime, delta = as_real(p_prime, delta)
    w = p_prime - delta
    u, wlen = _unit(w)
    du = dot2(delta, u)
    s = -du + np.sqrt(du * du + 1.0 - norm2(delta))  # |R'C'|
    return np.where(wlen > 0.0, (s - wlen) / s, np.nan)


@quiet
def unwarp_linear(h, delta):
    """Exact inverse of the linear warp, T⁻¹(p') = p' - t Δ; paper eq. 5, spec eq. (27).

    Returns the undeformed disk point p, (..., 2) float64.
    """
    h, delta = as_real(h, delta)
    return h[..., :2] - ray_ratio(h, delta)[..., None] * delta


@quiet
def unwarp_smooth(h, delta):
    """The normative smooth unwarp A(p') = p' - sqrt(t) Δ; paper eq. 5, spec eq. (28).

    Only an approximation of the inverse of :func:`warp_smooth` (L1 error of D'
    about 0.3–0.8 |Δ|², DESIGN §4); the spec makes it normative because it is what
    the paper renders. Points A sends outside the disk give D' = 0 in
    :func:`d_deformed`. Returns (..., 2) float64.
    """
    h, delta = as_real(h, delta)
    t = np.clip(ray_ratio(h, delta), 0.0, None)
    return h[..., :2] - np.sqrt(t)[..., None] * delta


@quiet
def unwarp_smooth_exact(h, delta, steps=12):
    """Exact inverse of the smooth warp by safeguarded Newton; spec eq. (33), non-normative.

    Solves f(s) = s² + |p' - sΔ| - 1 = 0 for s = sqrt(1 - |p|) and returns
    p = p' - sΔ. f is convex with f(0) = |p'| - 1 < 0 and f(1) = |p' - Δ| ≥ 0, so the
    root in [0, 1] is unique (inside the disk the warp does not fold: its Jacobian
    stays ≥ 0.5 there). The iteration starts at sqrt(t) of the normative
    approximation, keeps a bracket [lo, hi] around the root and bisects whenever a
    Newton step leaves it.

    Measured over 4·10⁵ forward-warped points per |Δ| ∈ {0.05, 0.4, 0.99}: the median
    error is 1e-10 after 3 steps, but points within 1e-3 of the rim (where the
    starting guess is poor) need more; 8 steps give max |Δp| ≤ 5e-5, 12 steps reach
    float64 rounding (≤ 3.2e-15) everywhere. The default is 12.

    Parameters
    ----------
    h : (..., 3) float64
        Unit half vector in the tangent frame.
    delta : (..., 2) float64
    steps : int

    Returns
    -------
    (..., 2) float64
    """
    h, delta = as_real(h, delta)
    p_prime = h[..., :2]
    shape = np.broadcast_shapes(p_prime.shape, delta.shape)[:-1]
    lo, hi = np.zeros(shape), np.ones(shape)
    s = np.sqrt(np.clip(ray_ratio(h, delta), 0.0, 1.0)) * np.ones(shape)
    for _ in range(steps):
        q = p_prime - s[..., None] * delta
        qlen = np.sqrt(norm2(q))
        f = s * s + qlen - 1.0
        lo = np.where(f < 0.0, s, lo)
        hi = np.where(f > 0.0, s, hi)
        # f is not differentiable where q = 0 (p at the centre); use the left slope.
        df = 2.0 * s - np.where(qlen > 0.0, dot2(delta, q) / np.where(qlen > 0.0, qlen, 1.0), 0.0)
        step = np.where(f == 0.0, s, s - f / df)
        inside = (step >= lo) & (step <= hi) & np.isfinite(step)
        s = np.where(inside, step, 0.5 * (lo + hi))
    return p_prime - s[..., None] * delta


@quiet
def jacobian_linear(p, delta):
    """det DT of the linear warp at p: J = 1 - Δ·p̂; spec eq. (31) and (37).

    J is direction-dependent at p = 0 (a cone point); the value returned there is 1,
    the mean over directions. Returns (...) float64.
    """
    p, delta = as_real(p, delta)
    u, _ = _unit(p)
    return 1.0 - dot2(delta, u)


@quiet
def jacobian_smooth(p, delta):
    """det DT of the smooth warp at p: J = 1 - Δ·p̂ / (2 sqrt(1 - |p|)); spec eq. (37).

    Negative in the fold band 1 - |p| < (Δ·p̂)²/4; -inf on the rim unless Δ·p̂ = 0.
    Returns (...) float64.
    """
    p, delta = as_real(p, delta)
    u, r = _unit(p)
    return 1.0 - dot2(delta, u) / (2.0 * np.sqrt(1.0 - r))


@quiet
def jacobian_unwarp_smooth(h, delta):
    """det DA(p') of the normative smooth unwarp, 1 - Δ·∇sqrt(t); spec eq. (31).

    With m = k - Δ·w + q, q = sqrt((Δ·w)² + k|w|²) and c = 1 - |p'|²:
    ∇t = (-2p' m - c ∇m) / m², ∇m = -Δ + ((Δ·w) Δ + k w) / q, ∇sqrt(t) = ∇t / (2 sqrt(t)).
    At p' = C' (q = 0) t has a cone point; within ``CONE_RADIUS`` of it the value
    returned is the one for ∇q = 0 (direction average, spec §3.5). Grows like 1/sqrt(c)
    towards the rim.
    Returns (...) float64.
    """
    h, delta = as_real(h, delta)
    p_prime = h[..., :2]
    w = p_prime - delta
    c = h[..., 2] * h[..., 2]
    k = 1.0 - norm2(delta)
    a = dot2(delta, w)
    q = np.sqrt(a * a + k * norm2(w))
    m = k - a + q
    regular = (q > 0.0) & ~at_cone_point(h, delta)
    safe_q = np.where(regular, q, 1.0)
    grad_q = np.where(regular[..., None],
                      (a[..., None] * delta + k[..., None] * w) / safe_q[..., None], 0.0)
    grad_m = -delta + grad_q
    grad_t = (-2.0 * p_prime * m[..., None] - c[..., None] * grad_m) / (m * m)[..., None]
    t = c / m
    grad_sqrt_t = grad_t / (2.0 * np.sqrt(t))[..., None]
    return 1.0 - dot2(delta, grad_sqrt_t)


@quiet
def unwarp(h, delta, mode):
    """U(p') of spec eq. (29) for ``mode`` in {"none", "linear", "smooth"}."""
    if mode == "none":
        return as_real(h)[..., :2]
    if mode == "linear":
        return unwarp_linear(h, delta)
    if mode == "smooth":
        return unwarp_smooth(h, delta)
    if mode == "smooth-exact":
        return unwarp_smooth_exact(h, delta)
    raise ValueError(f"deformation mode {mode!r} is not one of {MODES + NONNORMATIVE_MODES}")


@quiet
def energy_factor(h, delta, mode):
    """The energy-conserving factor of spec eq. (31) at h (1 for mode "none").

    linear: 1 / J_lin(T⁻¹(p')); smooth: |det DA(p')|; smooth-exact (non-normative):
    1 / |J_smooth(T_smooth⁻¹(p'))|. Returns (...) float64.
    """
    if mode == "none":
        return np.ones(np.shape(h)[:-1])
    if mode == "linear":
        h, delta = as_real(h, delta)
        p = unwarp_linear(h, delta)
        # Near p' = C', T⁻¹ gives 0 only up to rounding of t, and the direction of that
        # rounding residue would pick an arbitrary side of the cone point; the spec fixes
        # J = 1 (the mean of J over directions) within CONE_RADIUS of C' (§3.5).
        return np.where(at_cone_point(h, delta), 1.0, 1.0 / jacobian_linear(p, delta))
    if mode == "smooth":
        return np.abs(jacobian_unwarp_smooth(h, delta))
    if mode == "smooth-exact":
        return 1.0 / np.abs(jacobian_smooth(unwarp_smooth_exact(h, delta), delta))
    raise ValueError(f"deformation mode {mode!r} is not one of {MODES + NONNORMATIVE_MODES}")


@quiet
def d_deformed(h, delta, d, mode, rotation=0.0, energy_conserving=False):
    """The deformed distribution D'(h) = D(R(-θ) U(p')); spec eq. (29) (and (30) when flagged).

    Parameters
    ----------
    h : (..., 3) float64
        Unit half vector in the tangent frame.
    delta : (..., 2) float64
        Clamped perturbation Δ in the tangent frame (spec eq. (18)–(22)).
    d : callable
        A distribution of :mod:`.distributions` with its parameters bound, ``d(p)``,
        where p is in the anisotropy frame.
    mode : {"none", "linear", "smooth"} (or the non-normative "smooth-exact")
    rotation : float or (...) float64
        Anisotropy rotation θ (radians, counter-clockwise from T).
    energy_conserving : bool

    Returns
    -------
    (...) float64
        0 for h.z ≤ 0 and where U(p') falls on or outside the rim.
    """
    h, delta = as_real(h, delta)
    p = unwarp(h, delta, mode)
    value = d(rotate2(p, -np.asarray(rotation, dtype=np.float64)))
    if energy_conserving:
        value = value * energy_factor(h, delta, mode)
    hz = h[..., 2]
    below = hz <= 0.0
    return np.where(below, 0.0, value)
