"""Moments of the scratch perturbation Δ per mip level; spec §4.10 eq. (F1)–(F3).

LEAN mapping (Olano & Baker 2010) keeps, per texel, the first and second moments of the normal's
slopes, because moments average linearly: the box filter of a mip chain (or any linear texture
filter) of E[Δ] and E[ΔΔᵀ] is again the mean and second moment of Δ over the filter's footprint,
and Σ = E[ΔΔᵀ] − μμᵀ is its covariance. Filtering the encoded normal instead and decoding the
average gives neither.

Conventions: ``delta`` is a (H, W, 2) float64 image of the decoded, scaled and clamped Δ_texel of
spec eq. (18), (19), (22), *before* the KHR_texture_transform rotation and mirror of eq. (21)
(:func:`transform_moments` applies those to the statistics). Second moments are stored as
(E[Δx²], E[Δy²], E[ΔxΔy]) and covariances as (Σxx, Σyy, Σxy).
"""

from __future__ import annotations

import numpy as np

from ..model._common import as_real, quiet


@quiet
def delta_moments(delta):
    """First and second moments of one Δ image, per texel; spec eq. (F1).

    Parameters
    ----------
    delta : (H, W, 2) float64
        Δ_texel per base texel (eq. (18)–(22) without the rotation of eq. (21)). A non-finite
        texel counts as invalid and contributes Δ = 0, as eq. (19) maps invalid texels.

    Returns
    -------
    first : (H, W, 2) float64, (Δx, Δy)
    second : (H, W, 3) float64, (Δx², Δy², ΔxΔy)
    """
    delta = as_real(delta)
    finite = np.all(np.isfinite(delta), axis=-1, keepdims=True)
    delta = np.where(finite, delta, 0.0)
    x, y = delta[..., 0], delta[..., 1]
    return delta.copy(), np.stack((x * x, y * y, x * y), axis=-1)


def _halve_starts(starts, n):
    """Block starts (in base texels) of the next level along one axis of n base texels.

    Level k has len(starts) texels; the next has floor(len/2) (at least 1), texel i covering the
    level-k texels 2i and 2i + 1, the last one also 2i + 2 when the count is odd: every base
    texel is counted once.
    """
    count = len(starts)
    if count == 1:
        return starts
    return starts[0:2 * (count // 2):2]


def _level(image, starts_y, starts_x):
    """Mean of the base texels of each block (exact: block sums over counts)."""
    h, w = image.shape[:2]
    sums = np.add.reduceat(np.add.reduceat(image, starts_y, axis=0), starts_x, axis=1)
    cy = np.diff(np.append(starts_y, h)).astype(np.float64)
    cx = np.diff(np.append(starts_x, w)).astype(np.float64)
    return sums / (cy[:, None, None] * cx[None, :, None])


def moment_mip_chain(image):
    """The mip chain of a moment image by box averaging; spec eq. (F2).

    Parameters
    ----------
    image : (H, W, C) float64
        A moment image of :func:`delta_moments` (first or second moments, or both stacked).

    Returns
    -------
    list of (H_k, W_k, C) float64
        Level 0 is ``image``; each next level halves each side (floor, at least 1) down to 1 × 1.
        Even sides give the 2 × 2 box of a GL mip chain; on an odd side the last texel also takes
        the third texel. Every texel is the exact mean of the base texels it covers, so each
        level's texels are the moments of Δ over their footprints.
    """
    image = as_real(image)
    h, w = image.shape[:2]
    starts_y, starts_x = np.arange(h), np.arange(w)
    levels = [image]
    while len(starts_y) > 1 or len(starts_x) > 1:
        starts_y, starts_x = _halve_starts(starts_y, h), _halve_starts(starts_x, w)
        levels.append(_level(image, starts_y, starts_x))
    return levels


@quiet
def covariance(first, second):
    """Σ = E[ΔΔᵀ] − μμᵀ, clamped to the positive semi-definite cone; spec eq. (F3).

    Rounding (float32 or float16 moments, a filter's weights) can leave the difference slightly
    indefinite: the variances are raised to ≥ 0 and the covariance limited to
    |Σxy| ≤ √(Σxx Σyy). Non-finite inputs give Σ = 0 (the per-texel model).

    Parameters
    ----------
    first : (..., 2) float64, (E[Δx], E[Δy])
    second : (..., 3) float64, (E[Δx²], E[Δy²], E[ΔxΔy])

    Returns
    -------
    (..., 3) float64, (Σxx, Σyy, Σxy)
    """
    first, second = as_real(first, second)
    mx, my = first[..., 0], first[..., 1]
    sxx = np.maximum(second[..., 0] - mx * mx, 0.0)
    syy = np.maximum(second[..., 1] - my * my, 0.0)
    limit = np.sqrt(sxx * syy)
    sxy = np.clip(second[..., 2] - mx * my, -limit, limit)
    sigma = np.stack((sxx, syy, sxy), axis=-1)
    finite = np.all(np.isfinite(sigma), axis=-1, keepdims=True) & np.all(np.isfinite(first), axis=-1, keepdims=True)
    return np.where(finite, sigma, 0.0)


@quiet
def transform_moments(mu, sigma, rotation=0.0, scale_sign=(1.0, 1.0)):
    """The statistics in (T, B): μ' = M μ, Σ' = M Σ Mᵀ with M = diag(sgn s) R(−r); spec eq. (21), (F4).

    Eq. (21) turns every texel's Δ by the same linear map M, so the mean turns with M and the
    covariance with M · Mᵀ; the |Δ| clamp of eq. (22) commutes with M (M is orthogonal).

    Parameters
    ----------
    mu : (..., 2) float64
    sigma : (..., 3) float64, (Σxx, Σyy, Σxy)
    rotation : float, KHR_texture_transform.rotation (radians)
    scale_sign : (2,) signs of KHR_texture_transform.scale

    Returns
    -------
    mu' : (..., 2) float64, sigma' : (..., 3) float64
    """
    mu, sigma = as_real(mu, sigma)
    c, s = np.cos(rotation), np.sin(rotation)
    sx, sy = float(np.sign(scale_sign[0]) or 1.0), float(np.sign(scale_sign[1]) or 1.0)
    m = np.array([[c * sx, s * sx], [-s * sy, c * sy]])  # diag(sx, sy) · R(−r)
    mu_t = mu @ m.T
    big = np.stack((np.stack((sigma[..., 0], sigma[..., 2]), -1), np.stack((sigma[..., 2], sigma[..., 1]), -1)), -2)
    turned = m @ big @ m.T
    return mu_t, np.stack((turned[..., 0, 0], turned[..., 1, 1], turned[..., 0, 1]), axis=-1)



#: Spec eq. (F11): a point of the reconstruction with |Δ| ≤ FLAT_DELTA belongs to the footprint's
#: flat core, which the far field renders with Δ = 0. 0.01 lies above the flat 8-bit texel
#: (128, 128): Δ = (1, 1)/255, |Δ| = 0.0055, and far below the scratches (the ladder's map: 52 % of
#: the texels at 0.0055, the rest mostly 0.1–0.9). Treating the core as Δ = 0 moves its lobe by at
#: most FLAT_DELTA, one σ of the narrowest lobe the far field serves (AS e = 10⁴).
FLAT_DELTA = 0.01


@quiet
def mixture_moments(delta):
    """The moments of the two-part far field per point; spec eq. (F11).

    The footprint's distribution of Δ is split into its flat core (|Δ| ≤ FLAT_DELTA, indicator f)
    and the rest; the core keeps only its mass, the rest its mass-weighted moments, all of them
    linear in the points, so a box-filtered chain (:func:`moment_mip_chain`) holds them over every
    footprint, exactly like (F1).

    Parameters
    ----------
    delta : (..., 2) float64, Δ at points of the reconstruction (non-finite: Δ = 0, as eq. (19))

    Returns
    -------
    (..., 6) float64: (E[(1−f)Δx], E[(1−f)Δy], E[(1−f)Δx²], E[(1−f)Δy²], E[(1−f)ΔxΔy], w = E[f]),
    the order of the viewer's two textures (viewer/scratch_moments.py).
    """
    delta = as_real(delta)
    finite = np.all(np.isfinite(delta), axis=-1, keepdims=True)
    delta = np.where(finite, delta, 0.0)
    x, y = delta[..., 0], delta[..., 1]
    flat = (x * x + y * y <= FLAT_DELTA * FLAT_DELTA).astype(np.float64)
    rest = 1.0 - flat
    return np.stack((rest * x, rest * y, rest * x * x, rest * y * y, rest * x * y, flat), axis=-1)


#: Spec eq. (F12): a rest mass below this holds no point of the footprint (float32 filtering of
#: masses that are exactly 1 leaves 1 − w ≈ 1e-7); its lobe is then the core's, unwidened.
REST_MASS_MIN = 1e-6


@quiet
def footprint_statistics(moments, texel_delta, blend):
    """The two parts of eq. (F12) at one footprint: the core's share, the rest's μ and Σ.

    The blend b of eq. (F10) mixes the per-texel point mass at Δ_texel (weight 1 − b) with the
    footprint's two parts (weight b); the texel and the rest merge into one part by their first
    two moments, so b = 0 is exactly the per-texel model and b = 1 the footprint's two parts.

    Parameters
    ----------
    moments : (..., 6) float64, :func:`mixture_moments` filtered over the footprint, in the frame of
        ``texel_delta`` (:func:`transform_mixture_moments`); non-finite moments give b = 0
    texel_delta : (..., 2) float64, the per-texel Δ of eq. (18)–(22)
    blend : (...) float64 in [0, 1]

    Returns
    -------
    core_share : (...) float64, c = b·w
    mu : (..., 2) float64, the rest's mean
    sigma : (..., 3) float64, the rest's covariance (PSD, :func:`covariance`)
    """
    moments, texel_delta, blend = as_real(moments, texel_delta, blend)
    finite = np.all(np.isfinite(moments), axis=-1)
    moments = np.where(finite[..., None], moments, 0.0)
    blend = np.where(finite, blend, 0.0)
    core_share = blend * np.clip(moments[..., 5], 0.0, 1.0)
    keep = (1.0 - blend)[..., None]
    tx, ty = texel_delta[..., 0], texel_delta[..., 1]
    first = keep * texel_delta + blend[..., None] * moments[..., 0:2]
    second = keep * np.stack((tx * tx, ty * ty, tx * ty), axis=-1) + blend[..., None] * moments[..., 2:5]
    mass = 1.0 - core_share
    empty = mass <= REST_MASS_MIN
    safe_mass = np.where(empty, 1.0, mass)[..., None]
    mu = np.where(empty[..., None], 0.0, first / safe_mass)
    sigma = np.where(empty[..., None], 0.0, covariance(mu, second / safe_mass))
    return core_share, mu, sigma


def transform_mixture_moments(moments, rotation=0.0, scale_sign=(1.0, 1.0)):
    """:func:`mixture_moments` turned by eq. (21) into (T, B): the rest's first moment turns with M,
    its second moment with M · Mᵀ (as :func:`transform_moments`), the core's mass stays.

    moments : (..., 6) float64. Returns (..., 6) float64.
    """
    moments = as_real(moments)
    first, second = transform_moments(moments[..., 0:2], moments[..., 2:5], rotation, scale_sign)
    return np.concatenate((first, second, moments[..., 5:6]), axis=-1)
