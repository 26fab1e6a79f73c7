"""Microfacet distributions D of the spec, evaluated on the projected disk (spec §3.2).

Every D here takes ``p``, the point of the unit disk that a unit half vector h
projects to (``p = h.xy`` in the anisotropy frame, spec eq. (4)), because the
deformation of spec eq. (29) hands D a warped disk point, not a half vector.
``z = sqrt(1 - |p|^2)`` is h.z. Every D is a density per solid angle of h.

Conventions shared by all functions:

- ``p`` : (..., 2) float64; parameters broadcast against ``p[..., 0]``.
- Points with ``|p| >= 1`` (on or past the horizon) give D = 0.
- NaN in ``p`` gives NaN; infinite coordinates lie outside the disk and give 0.
"""

from __future__ import annotations

import numpy as np

from ._common import as_real, quiet

TWO_PI = 2.0 * np.pi


@quiet
def log1p_ratio(s):
    """L(s) = log1p(-s) / s with its limit L(0) = -1; spec eq. (6).

    Parameters
    ----------
    s : (...) float64, in [0, 1)

    Notes
    -----
    log1p keeps full precision for small s, so the ratio is exact except at s = 0,
    where 0/0 is replaced by the limit.
    """
    s = as_real(s)
    ratio = np.log1p(-s) / s
    return np.where(s == 0.0, -1.0, ratio)


@quiet
def d_ashikhmin_shirley(p, ex, ey):
    """Ashikhmin–Shirley anisotropic Phong distribution; paper eq. 1, spec eq. (5) in the form (6).

    D = sqrt((ex+1)(ey+1)) / (2π) · z^((ex x² + ey y²)/(x² + y²)), evaluated as
    N · exp(½ (ex x² + ey y²) · L(x² + y²)), which needs neither pow nor atan2 and is
    exact at the pole (any azimuth gives z^ε = 1 there).

    Parameters
    ----------
    p : (..., 2) float64
        Disk point in the anisotropy frame.
    ex, ey : float or (...) float64, ≥ 0
        Exponents along the anisotropy x and y axes.

    Returns
    -------
    (...) float64
        Density per solid angle; ∫ D dω = 1 (Ashikhmin & Shirley 2000).
    """
    p, ex, ey = as_real(p, ex, ey)
    x2, y2 = p[..., 0] ** 2, p[..., 1] ** 2
    rho2 = x2 + y2
    outside = rho2 >= 1.0
    inside_rho2 = np.where(outside, 0.0, rho2)  # keeps log1p finite; masked below
    norm = np.sqrt((ex + 1.0) * (ey + 1.0)) / TWO_PI
    d = norm * np.exp(0.5 * (ex * x2 + ey * y2) * log1p_ratio(inside_rho2))
    return np.where(outside, 0.0, d)


#: Smallest Ward or GGX width α (spec §3.2, "Smallest widths"): widths below it are raised to
#: it before eq. (7), (8), (15) and the samplers (35), (36) are evaluated. Below ~1e-19 the
#: product α_x α_y underflows float32 and D becomes ∞ · 0; GGX at roughness 0 is a delta
#: function. 1e-4 is far narrower than any texel-resolved highlight.
ALPHA_MIN = 1e-4


def floor_widths(a, b):
    """(max(a, α_min), max(b, α_min)) of spec §3.2; NaN stays NaN. float or (...) arrays."""
    return np.maximum(a, ALPHA_MIN), np.maximum(b, ALPHA_MIN)


@quiet
def d_ward(p, ax, ay):
    """Ward's anisotropic Gaussian distribution in its Beckmann-normalized form; spec eq. (7).

    D = exp(-(x²/αx² + y²/αy²) / z²) / (π αx αy z⁴)  (Ward 1992; Walter 2005), with
    ∫ D z dω = 1.

    Parameters
    ----------
    p : (..., 2) float64
        Disk point in the anisotropy frame.
    ax, ay : float or (...) float64, > 0
        Roughness along the anisotropy x and y axes (raised to ``ALPHA_MIN`` first).

    Returns
    -------
    (...) float64
        Density per solid angle.
    """
    p, ax, ay = as_real(p, ax, ay)
    ax, ay = floor_widths(ax, ay)
    x2, y2 = p[..., 0] ** 2, p[..., 1] ** 2
    z2 = 1.0 - (x2 + y2)
    outside = ~(z2 > 0.0) & ~np.isnan(z2)
    z2 = np.where(outside, 1.0, z2)
    # exp underflows to 0 well before z2 → 0 (its argument ≤ -ρ²/(α² z²)).
    d = np.exp(-(x2 / (ax * ax) + y2 / (ay * ay)) / z2) / (np.pi * ax * ay * z2 * z2)
    return np.where(outside, 0.0, d)


@quiet
def d_ggx(p, at, ab):
    """Anisotropic GGX (Trowbridge–Reitz) distribution; spec eq. (8).

    D = 1 / (π αt αb (x²/αt² + y²/αb² + z²)²)  (Walter et al. 2007; Burley 2012;
    KHR_materials_anisotropy), with ∫ D z dω = 1.

    Parameters
    ----------
    p : (..., 2) float64
        Disk point in the anisotropy frame.
    at, ab : float or (...) float64, > 0
        Roughness α along the anisotropy x (tangent) and y (bitangent) axes (raised to
        ``ALPHA_MIN`` first).

    Returns
    -------
    (...) float64
        Density per solid angle.
    """
    p, at, ab = as_real(p, at, ab)
    at, ab = floor_widths(at, ab)
    x2, y2 = p[..., 0] ** 2, p[..., 1] ** 2
    z2 = 1.0 - (x2 + y2)
    outside = ~(z2 > 0.0) & ~np.isnan(z2)
    q = x2 / (at * at) + y2 / (ab * ab) + np.where(outside, 1.0, z2)
    d = 1.0 / (np.pi * at * ab * q * q)
    return np.where(outside, 0.0, d)


@quiet
def d_tilted(h, n_tilted, d):
    """Naive normal mapping (paper eq. 2; spec eq. (42)): D with h·n replaced by h·ñ.

    The azimuth φ stays that of h in the unperturbed frame; only the polar angle is
    measured from the tilted normal ñ. Comparison technique only, not conformant.

    Parameters
    ----------
    h : (..., 3) float64
        Unit half vector in the anisotropy frame.
    n_tilted : (..., 3) float64
        Unit tilted normal ñ in the same frame.
    d : callable
        One of the distributions above with its parameters bound, ``d(p)``.

    Returns
    -------
    (...) float64
        D(p̃) with p̃ = sqrt(1 - (h·ñ)²) · h.xy / |h.xy|; 0 where h·ñ ≤ 0.
    """
    h, n_tilted = as_real(h, n_tilted)
    cos_t = np.sum(h * n_tilted, axis=-1)
    sin_t = np.sqrt(np.clip(1.0 - cos_t * cos_t, 0.0, 1.0))
    rho = np.hypot(h[..., 0], h[..., 1])
    # At the pole of the original frame φ is undefined; any azimuth is as good
    # as another for a point at sinθ̃ (choose the x axis).
    safe = rho > 0.0
    ux = np.where(safe, h[..., 0] / np.where(safe, rho, 1.0), 1.0)
    uy = np.where(safe, h[..., 1] / np.where(safe, rho, 1.0), 0.0)
    p_tilde = np.stack((sin_t * ux, sin_t * uy), axis=-1)
    return np.where(cos_t > 0.0, d(p_tilde), np.where(np.isnan(cos_t), np.nan, 0.0))
