"""Half-vector sampling with pdfs, undeformed and deformed; spec §3.7 and eq. (37).

Every sampler maps ``u`` (..., 2) in [0, 1)² to a unit half vector h (..., 3) in the
frame the distribution is defined in (the anisotropy frame) and comes with the pdf
per solid angle of the h it draws. The deformed sampler draws p from D, pushes it
through the forward warp and returns the pdf of the pushed point (spec eq. (37)).
"""

from __future__ import annotations

import numpy as np

from ._common import as_real, norm2, quiet, rotate2
from .distributions import floor_widths
from .warp import (jacobian_linear, jacobian_smooth, unwarp_linear, unwarp_smooth_exact,
                   warp_linear, warp_smooth)

TWO_PI = 2.0 * np.pi


def _lift(p):
    """Disk point (..., 2) → upper-hemisphere unit vector (..., 3) (NaN outside the disk)."""
    with np.errstate(invalid="ignore"):
        z = np.sqrt(1.0 - norm2(p))
    return np.concatenate((p, z[..., None]), axis=-1)


def _from_spherical(cos_theta, phi):
    sin_theta = np.sqrt(np.clip(1.0 - cos_theta * cos_theta, 0.0, 1.0))
    return np.stack((sin_theta * np.cos(phi), sin_theta * np.sin(phi), cos_theta), axis=-1)


@quiet
def sample_ashikhmin_shirley(u, ex, ey):
    """Draw h with density D_AS per solid angle; Ashikhmin & Shirley 2000 §3, spec eq. (34).

    φ = atan2(sqrt(ex+1) sin 2πu₁, sqrt(ey+1) cos 2πu₁) (their quadrant-wise
    tan φ = sqrt((ex+1)/(ey+1)) tan(πξ/2) in one expression), and
    cos θ = (1 - u₂)^(1 / (ex cos²φ + ey sin²φ + 1)).

    Returns (..., 3) float64; the pdf is :func:`pdf_ashikhmin_shirley`.
    """
    u, ex, ey = as_real(u, ex, ey)
    angle = TWO_PI * u[..., 0]
    phi = np.arctan2(np.sqrt(ex + 1.0) * np.sin(angle), np.sqrt(ey + 1.0) * np.cos(angle))
    exponent = ex * np.cos(phi) ** 2 + ey * np.sin(phi) ** 2
    # (1 - u₂)^(1/(ε+1)) through exp/log1p keeps precision for u₂ near 0 and large ε.
    cos_theta = np.exp(np.log1p(-u[..., 1]) / (exponent + 1.0))
    return _from_spherical(cos_theta, phi)


@quiet
def pdf_ashikhmin_shirley(h, ex, ey):
    """pdf_ω(h) = D_AS(h.xy) (the AS sampler draws h with density D; DESIGN §4)."""
    from .distributions import d_ashikhmin_shirley

    h = as_real(h)
    return np.where(h[..., 2] > 0.0, d_ashikhmin_shirley(h[..., :2], ex, ey), 0.0)


def _sample_slope_distribution(u, ax, ay, tan2_theta):
    """Shared φ of the Ward and GGX samplers: φ = atan2(α_y sin 2πu₁, α_x cos 2πu₁)."""
    angle = TWO_PI * u[..., 0]
    phi = np.arctan2(ay * np.sin(angle), ax * np.cos(angle))
    scale = np.cos(phi) ** 2 / (ax * ax) + np.sin(phi) ** 2 / (ay * ay)
    t2 = tan2_theta(scale)
    cos_theta = 1.0 / np.sqrt(1.0 + t2)
    return _from_spherical(cos_theta, phi)


@quiet
def sample_ward(u, ax, ay):
    """Draw h with density D_Ward · h.z; Walter 2005 (Ward sampling), spec eq. (35).

    tan²θ = -log(1 - u₂) / (cos²φ/α_x² + sin²φ/α_y²). Returns (..., 3) float64.
    """
    u, ax, ay = as_real(u, ax, ay)
    ax, ay = floor_widths(ax, ay)                  # spec §3.2, smallest widths
    return _sample_slope_distribution(u, ax, ay, lambda scale: -np.log1p(-u[..., 1]) / scale)


@quiet
def sample_ggx(u, at, ab):
    """Draw h with density D_GGX · h.z; Walter et al. 2007 eq. 35–36, spec eq. (36).

    tan²θ = u₂ / ((1 - u₂)(cos²φ/α_t² + sin²φ/α_b²)). Returns (..., 3) float64.
    """
    u, at, ab = as_real(u, at, ab)
    at, ab = floor_widths(at, ab)                  # spec §3.2, smallest widths
    return _sample_slope_distribution(u, at, ab, lambda scale: u[..., 1] / ((1.0 - u[..., 1]) * scale))


@quiet
def pdf_projected(h, d):
    """pdf_ω(h) = D(h.xy) · h.z, the density of the Ward and GGX samplers."""
    h = as_real(h)
    return np.where(h[..., 2] > 0.0, d(h[..., :2]) * h[..., 2], 0.0)


class Sampler:
    """A distribution's sampler and pdf with the anisotropy rotation applied.

    Parameters
    ----------
    material : burnish.conformance.model.brdf.Material

    ``sample(u)`` returns h (..., 3) in the tangent frame; ``pdf(h)`` the density per
    solid angle of those h.
    """

    def __init__(self, material):
        self.material = material
        a, b = material.params
        if material.distribution == "ashikhmin-shirley":
            self._sample = lambda u: sample_ashikhmin_shirley(u, a, b)
            self._pdf = lambda h: pdf_ashikhmin_shirley(h, a, b)
        elif material.distribution == "ward":
            self._sample = lambda u: sample_ward(u, a, b)
            self._pdf = lambda h: pdf_projected(h, material.d)
        else:
            self._sample = lambda u: sample_ggx(u, a, b)
            self._pdf = lambda h: pdf_projected(h, material.d)

    def sample(self, u):
        h = self._sample(as_real(u))
        xy = rotate2(h[..., :2], self.material.rotation)
        return np.concatenate((xy, h[..., 2:]), axis=-1)

    def pdf(self, h):
        h = as_real(h)
        xy = rotate2(h[..., :2], -self.material.rotation)
        return self._pdf(np.concatenate((xy, h[..., 2:]), axis=-1))


@quiet
def sample_deformed(u, sampler, delta, mode):
    """Sample the deformed MDF: draw p from D, push it through the forward warp; spec eq. (37).

    Parameters
    ----------
    u : (..., 2) float64 in [0, 1)²
    sampler : Sampler
    delta : (..., 2) float64, |Δ| < 1
    mode : {"none", "linear", "smooth"}

    Returns
    -------
    h_prime : (..., 3) float64
        The pushed half vector; NaN where the smooth warp pushed p past the rim.
    pdf : (...) float64
        pdf_ω(h') = pdf_ω(h) z(p') / (z(p) |J_T(p)|); 0 for the lost samples.

    Notes
    -----
    For ``mode="smooth"`` the samples have the density of the *forward* warp, not of
    the normative D(A(h)) (DESIGN §4); an estimator that evaluates the normative D'
    and divides by this pdf stays unbiased wherever the pdf is nonzero.
    """
    h = sampler.sample(u)
    pdf_h = sampler.pdf(h)
    if mode == "none":
        return h, pdf_h
    delta = as_real(delta)
    p = h[..., :2]
    if mode == "linear":
        p_prime, jac = warp_linear(p, delta), jacobian_linear(p, delta)
    elif mode == "smooth":
        p_prime, jac = warp_smooth(p, delta), jacobian_smooth(p, delta)
    else:
        raise ValueError(f"deformation mode {mode!r} is not one of ('none', 'linear', 'smooth')")
    h_prime = _lift(p_prime)
    lost = ~(norm2(p_prime) < 1.0)
    pdf = pdf_h * h_prime[..., 2] / (h[..., 2] * np.abs(jac))
    h_prime = np.where(lost[..., None], np.nan, h_prime)
    return h_prime, np.where(lost, 0.0, pdf)


@quiet
def pdf_deformed(h_prime, sampler, delta, mode):
    """Density per solid angle of :func:`sample_deformed` at given h' (..., 3).

    Inverts the forward warp exactly (linear: spec eq. (27); smooth: the Newton
    inverse of spec eq. (33)) and applies spec eq. (37). 0 for h'.z ≤ 0.
    """
    h_prime, delta = as_real(h_prime, delta)
    if mode == "none":
        return sampler.pdf(h_prime)
    if mode == "linear":
        p = unwarp_linear(h_prime, delta)
        jac = jacobian_linear(p, delta)
    elif mode == "smooth":
        p = unwarp_smooth_exact(h_prime, delta)
        jac = jacobian_smooth(p, delta)
    else:
        raise ValueError(f"deformation mode {mode!r} is not one of ('none', 'linear', 'smooth')")
    h = _lift(p)
    pdf = sampler.pdf(h) * h_prime[..., 2] / (h[..., 2] * np.abs(jac))
    # Within ~1e-4 of the rim |p| rounds to 1 under the smooth warp: z(p) = 0 and J = ∞ give
    # 0/0 there, where the true density is 0 (the warp fixes the rim and D vanishes or is finite).
    return np.where((h_prime[..., 2] > 0.0) & np.isfinite(pdf), pdf, 0.0)
