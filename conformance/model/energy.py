"""Energy of the deformed distribution: ∫ D' (h·n) dω and ∫ D' dω (DESIGN §4, spec §3.6).

Both integrals are taken over the projected disk, where dA = (h·n) dω:
∫ D' (h·n) dω = ∫_disk D' dA and ∫ D' dω = ∫_disk D' / z dA. The quadrature is polar
around the lobe centre C' = Δ, with

- an elliptical change of the polar angle, φ = θ + atan2(k sin ψ, cos ψ), that makes
  the angular marginal of an anisotropic lobe nearly uniform in ψ (it is exactly
  uniform for the undeformed Ashikhmin–Shirley lobe with k = sqrt((e_x+1)/(e_y+1)));
  the trapezoid rule in ψ is then spectrally accurate;
- Gauss–Legendre panels in the radius that shrink geometrically towards C', so a
  lobe of width 1/sqrt(1e5) is resolved as well as a flat one;
- the substitution r = s - (s/2)(1 - v)² on the outer half of each ray, which removes
  the 1/z singularity of ∫ D' dω at the rim.

One integral does not exist: with the energy-conserving flag the smooth mode's factor grows like
1/h_z at the rim (spec eq. (32)), so where D does not vanish at the rim (GGX; Ashikhmin–Shirley
with an exponent 0) ∫ D' dω = ∫ D' / z dA diverges logarithmically, while ∫ D' dA stays finite
(spec §3.5, §3.6). :func:`solid_angle_diverges` says when; :func:`energy` then returns inf for it
instead of a quadrature value that only grows with the rim resolution.
"""

from __future__ import annotations

import numpy as np

from ._common import as_real
from .brdf import Material
from .warp import d_deformed

#: Radial panels between C' and half way to the rim, each half as long as the next.
#: 24 halvings reach 6e-8 of the ray length, far inside a lobe of width 3e-3.
GEOMETRIC_PANELS = 24
#: Panels on the outer half of each ray (after the rim substitution), shrinking
#: geometrically towards the rim: a lobe with e_x = 0 behaves like z^ε with small ε
#: there, which a single panel cannot resolve (measured: 6e-6 error at e = (0, 1e5)
#: with 4 uniform panels, 1e-9 with 16 geometric ones).
RIM_PANELS = 16
#: Gauss–Legendre nodes per radial panel.
RADIAL_NODES = 16


def lobe_aspect(material):
    """k of the elliptical angle change: the ratio of the lobe's widths along y and x."""
    a, b = material.params
    if material.distribution == "ashikhmin-shirley":
        return float(np.sqrt((a + 1.0) / (b + 1.0)))
    return float(b / a)  # Ward and GGX: widths scale with α_x, α_y


def integrate_disk(g, center=(0.0, 0.0), aspect=1.0, rotation=0.0, angles=1024, rim_panels=RIM_PANELS):
    """∫_disk g dA by the polar quadrature described in the module docstring.

    Parameters
    ----------
    g : callable (..., 3) float64 → (...) or (..., K) float64
        Integrand as a function of the unit vector h over the disk point p' = h.xy;
        h.z is computed without cancellation near the rim. With a trailing axis of
        K integrands, K integrals come back.
    center : (2,) float, |center| < 1
        Centre of the polar coordinates (put it at the lobe's peak).
    aspect : float
        k of the elliptical angle change (1: plain polar angle).
    rotation : float
        Rotation of the ellipse's x axis from the tangent.
    angles : int
        Trapezoid nodes in ψ.
    rim_panels : int
        Geometric panels on the outer half of each ray; the last one ends 2^-rim_panels of
        the half-ray's (1 − v) parameter from the rim.

    Returns
    -------
    float, or (K,) float64
    """
    center = as_real(center)
    psi = (np.arange(angles) + 0.5) * (2.0 * np.pi / angles)
    phi = rotation + np.arctan2(aspect * np.sin(psi), np.cos(psi))
    dphi_dpsi = aspect / (np.cos(psi) ** 2 + (aspect * np.sin(psi)) ** 2)
    u = np.stack((np.cos(phi), np.sin(phi)), axis=-1)                      # (A, 2)
    cu = u @ center
    k = 1.0 - center @ center
    s = -cu + np.sqrt(cu * cu + k)                                          # distance to the rim

    nodes, weights = np.polynomial.legendre.leggauss(RADIAL_NODES)
    # Inner half: panels [0, a_0], [a_0, 2 a_0], …, [s/4, s/2] in units of s.
    edges = np.concatenate(([0.0], 0.5 * 2.0 ** -np.arange(GEOMETRIC_PANELS, -1, -1)))
    lo, hi = edges[:-1, None], edges[1:, None]
    inner_x = (0.5 * (lo + hi) + 0.5 * (hi - lo) * nodes).ravel()           # fraction of s
    inner_w = (0.5 * (hi - lo) * weights).ravel()
    # Outer half: r = s - (s/2)(1 - v)², v ∈ [0, 1], dr = s (1 - v) dv.
    v_edges = np.append(1.0 - 2.0 ** -np.arange(rim_panels, dtype=np.float64), 1.0)
    vlo, vhi = v_edges[:-1, None], v_edges[1:, None]
    v = (0.5 * (vlo + vhi) + 0.5 * (vhi - vlo) * nodes).ravel()
    v_w = (0.5 * (vhi - vlo) * weights).ravel()
    outer_x = 1.0 - 0.5 * (1.0 - v) ** 2
    outer_w = v_w * (1.0 - v)
    x = np.concatenate((inner_x, outer_x))                                  # (R,)
    wx = np.concatenate((inner_w, outer_w))

    r = s[:, None] * x[None, :]                                             # (A, R)
    p = center + r[..., None] * u[:, None, :]
    # 1 - |p|² = (s - r)(s + r + 2 c·u) exactly along the ray, no cancellation at the rim.
    z2 = (s[:, None] - r) * (s[:, None] + r + 2.0 * cu[:, None])
    h = np.concatenate((p, np.sqrt(np.clip(z2, 0.0, None))[..., None]), axis=-1)
    values = g(h)
    values = np.where(np.isfinite(values), values, 0.0)
    # dA = r dr dφ, dr = s · wx, dφ = dφ/dψ · 2π/A.
    weight = r * s[:, None] * wx[None, :] * dphi_dpsi[:, None] * (2.0 * np.pi / angles)
    if values.ndim == weight.ndim:
        return float(np.sum(values * weight))
    return np.einsum("ar...,ar->...", values, weight)


def d_vanishes_at_rim(material):
    """Whether D(p) → 0 as |p| → 1 in every direction (spec §3.2's distributions).

    Ashikhmin–Shirley: z^ε with ε between the exponents, so unless an exponent is 0. Ward:
    exp(−…/z²) always. GGX: never (D(rim) = 1/(π α_t α_b (x²/α_t² + y²/α_b²)²) > 0).
    """
    if material.distribution == "ashikhmin-shirley":
        return min(material.params) > 0.0
    return material.distribution == "ward"


def solid_angle_diverges(material, delta, mode, energy_conserving):
    """∫ D' dω is infinite: the flagged smooth factor (~1/h_z) on a D that does not vanish at the rim.

    Then D' / z ~ 1/z² near the rim, and with dA = r dr dφ = z dz dφ / r the integral of
    1/z² dA behaves like ∫ dz / z: a logarithmic divergence (spec §3.5, §3.6). ∫ D' dA
    (~ ∫ dz) stays finite. Every other mode and flag keeps the factor bounded.
    """
    return (mode == "smooth" and bool(energy_conserving) and bool(np.any(np.asarray(delta) != 0.0))
            and not d_vanishes_at_rim(material))


def energy(material, delta=(0.0, 0.0), mode=None, energy_conserving=None, angles=1024, rim_panels=RIM_PANELS,
           finite_only=True):
    """(∫ D' (h·n) dω, ∫ D' dω) of a material's deformed distribution.

    Parameters
    ----------
    material : Material
    delta : (2,) float, the constant perturbation Δ
    mode, energy_conserving : override the material's deformation settings
    rim_panels : radial resolution next to the rim (see :func:`integrate_disk`)
    finite_only : return inf for ∫ D' dω where :func:`solid_angle_diverges` (False: the
        quadrature's value at this rim resolution, which grows without bound with it)

    Returns
    -------
    (float, float)
    """
    mode = material.deformation if mode is None else mode
    ec = material.energy_conserving if energy_conserving is None else energy_conserving
    delta = as_real(delta)
    d_prime = lambda h: d_deformed(h, delta, material.d, mode, material.rotation, ec)  # noqa: E731
    center = delta if mode != "none" else np.zeros(2)
    kwargs = dict(center=center, aspect=lobe_aspect(material), rotation=material.rotation, angles=angles,
                  rim_panels=rim_panels)
    def both(h):
        value = d_prime(h)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.stack((value, value / h[..., 2]), axis=-1)

    projected, solid = integrate_disk(both, **kwargs)
    if finite_only and solid_angle_diverges(material, delta, mode, ec):
        solid = np.inf
    return float(projected), float(solid)


def ashikhmin_shirley_closed_forms(ex, ey):
    """(∫ D (h·n) dω, ∫ D dω) of the undeformed AS lobe in closed form (DESIGN §4).

    ∫ D dω = 1 and ∫ D (h·n) dω = sqrt((e_x+1)(e_y+1) / ((e_x+2)(e_y+2))).
    """
    return float(np.sqrt((ex + 1.0) * (ey + 1.0) / ((ex + 2.0) * (ey + 2.0)))), 1.0


#: The materials of the energy table: highlight widths matched through
#: α = sqrt(2/(e+2)) (spec eq. (40)), e = (10, 100).
TABLE_EXPONENTS = (10.0, 100.0)
TABLE_DELTAS = (0.05, 0.1, 0.2, 0.4, 0.6, 0.8)
#: Direction of Δ in the table: 30° from the tangent, so neither lobe axis is special.
TABLE_DELTA_ANGLE = np.radians(30.0)


def table_materials():
    alphas = tuple(float(np.sqrt(2.0 / (e + 2.0))) for e in TABLE_EXPONENTS)
    return (Material("ashikhmin-shirley", TABLE_EXPONENTS), Material("ward", alphas),
            Material("ggx", alphas))


def energy_table(progress=None):
    """Rows of the energy table: distribution × mode × |Δ| × energy-conserving flag.

    Returns a list of dicts with keys distribution, params, mode, delta,
    energy_conserving, projected, solid, projected_ratio, solid_ratio (ratios to the
    undeformed lobe). ``solid`` and ``solid_ratio`` are inf where ∫ D' dω diverges
    (GGX, smooth, with the flag: :func:`solid_angle_diverges`).
    """
    rows = []
    modes = ("linear", "smooth", "smooth-exact")
    for material in table_materials():
        base_projected, base_solid = energy(material, mode="none", energy_conserving=False)
        rows.append(dict(distribution=material.distribution, params=material.params, mode="none",
                         delta=0.0, energy_conserving=False, projected=base_projected,
                         solid=base_solid, projected_ratio=1.0, solid_ratio=1.0))
        for mode in modes:
            for ec in (False, True):
                for magnitude in TABLE_DELTAS:
                    delta = magnitude * np.array([np.cos(TABLE_DELTA_ANGLE), np.sin(TABLE_DELTA_ANGLE)])
                    projected, solid = energy(material, delta, mode, ec)
                    rows.append(dict(distribution=material.distribution, params=material.params,
                                     mode=mode, delta=magnitude, energy_conserving=ec,
                                     projected=projected, solid=solid,
                                     projected_ratio=projected / base_projected,
                                     solid_ratio=solid / base_solid))
                    if progress is not None:
                        progress()
    return rows
