"""The far-field lobe: E_Δ[D(T⁻¹(h; Δ))] for Δ ~ N(μ, Σ) in closed form; spec §4.10 eq. (F5)–(F9).

Near its centre every distribution of spec §3.2 is Gaussian-like in the disk point p, with a
precision matrix P = diag(p_x, p_y) in the anisotropy frame (eq. (F5)): Ashikhmin–Shirley
P = diag(e_x, e_y), Ward 2/α² (both the curvature of −log D at the centre), GGX 2/α² (see
LOBE_PRECISION_SCALE). Near the lobe centre the warps are a shift, T⁻¹(p'; Δ) ≈ p' − Δ, so the expectation over Δ ~ N(μ, Σ) is the
lobe convolved with N(0, Σ) and shifted by μ. Convolving Gaussians adds covariances (Toksvig 2005;
LEAN mapping, Olano & Baker 2010): P' = (P⁻¹ + Σ_a)⁻¹, eq. (F6), written without P⁻¹ so that
e = 0 stays finite. P' is eigen-decomposed (eq. (F7), one Jacobi rotation) into new widths and a
rotation φ added to the material's θ; the far-field D is the distribution of the same family
with those parameters, renormalized to keep ∫D dA (eq. (F8)), evaluated through the spec's own
warp with Δ = μ (eq. (F9)). Σ = 0 gives P' = P, φ = 0 and scale 1: exactly D(T⁻¹(h; μ)).
"""

from __future__ import annotations

import numpy as np

from ..model._common import as_real, quiet
from ..model.distributions import ALPHA_MIN, d_ashikhmin_shirley, d_ggx, d_ward
from ..model.warp import d_deformed

#: k of eq. (F5): precision p = k / α² for Ward and GGX (Ashikhmin–Shirley: p = e). Ward's
#: exp(−x²/α²) has variance α²/2. GGX takes the same k (α² + 2σ², as in specular antialiasing):
#: the curvature match of (1 + x²/α²)⁻², 4/α², measured about twice the L1 error (spec §4.10).
LOBE_PRECISION_SCALE = {"ashikhmin-shirley": 1.0, "ward": 2.0, "ggx": 2.0}
#: Widths past 1 leave the range of spec §3.2 (α ∈ (0, 1]); at α = 1 GGX is uniform on the disk.
ALPHA_MAX = 1.0
#: w of eq. (F14): the halo's share of the rest's mass. A footprint's rest is mostly a line through
#: its mean along Σ's major axis (a pit's long walls put Δ across the scratch, so along one axis),
#: with a thin halo around it (the pits' rounded ends and the crossings of scratches put Δ off that
#: axis): across the major axis its Δ is peaked with heavy tails, which one Gaussian of variance
#: λ_min is not (its Gaussian tails are too bright a little way out, too dark far out).
HALO_WEIGHT = 0.1
#: β of eq. (F14): the line keeps (1 − β) λ_min across it; the halo carries the rest of λ_min, so the
#: two keep Σ exactly. Chosen on the ladder (spec §4.10): over w ∈ {0.05 … 0.3} × β ∈ {0.5 … 0.9} the
#: punctual distance case passes, and the punctual FLIP at 16 : 1 is least, along a ridge whose fourth
#: moment across, 3 (1 + β² (1 − w)/w) λ_min², is 13–17 (w = 0.1: β = 0.65–0.7), on the reference's own
#: rays (``footprint_models --halo``) and in the viewer alike; along it the viewer's studio relative L1 grows with w and β (share of mipmapped Δ's
#: at 8 : 1, 2 × 2 lookups: 0.330 at (0.07, 0.6), 0.331 at (0.1, 0.65), 0.334 at (0.1, 0.7), against
#: the issue's bar of a third), so (0.1, 0.65).
LINE_NARROWING = 0.65

_DISTRIBUTIONS = {"ashikhmin-shirley": d_ashikhmin_shirley, "ward": d_ward, "ggx": d_ggx}


def _check(distribution):
    if distribution not in LOBE_PRECISION_SCALE:
        raise ValueError(f"distribution {distribution!r} is not one of {tuple(LOBE_PRECISION_SCALE)}")


@quiet
def lobe_precision(distribution, params):
    """The centre precision (p_x, p_y) of eq. (F5) in the anisotropy frame.

    params : (..., 2) float64: (e_x, e_y) Ashikhmin–Shirley, (α_x, α_y) Ward, (α_t, α_b) GGX
    (widths floored at α_min as spec §3.2 does). Returns (..., 2) float64.
    """
    _check(distribution)
    params = as_real(params)
    if distribution == "ashikhmin-shirley":
        return np.maximum(params, 0.0)
    alpha = np.maximum(params, ALPHA_MIN)
    return LOBE_PRECISION_SCALE[distribution] / (alpha * alpha)


@quiet
def symmetric_eigen2(a, b, d):
    """Eigen-decomposition of [[a, b], [b, d]] by one Jacobi rotation; spec eq. (F7).

    Returns (λ_x, λ_y, cos φ, sin φ) with R(φ)ᵀ A R(φ) = diag(λ_x, λ_y) and |φ| ≤ π/4: the axes
    are never swapped, so b = 0 gives φ = 0 and (λ_x, λ_y) = (a, d) exactly (no pop at Σ = 0).
    t = tan φ is the root of t² − 2τt − 1 = 0, τ = (a − d)/(2b), of smaller magnitude, formed as
    2b·sgn(a − d)/(|a − d| + √((a − d)² + 4b²)) (no division by b; sgn(0) = +1).
    """
    a, b, d = as_real(a, b, d)
    diff = a - d
    sign = np.where(diff < 0.0, -1.0, 1.0)
    denominator = np.abs(diff) + np.hypot(diff, 2.0 * b)
    t = np.where(denominator > 0.0, 2.0 * b * sign / np.where(denominator > 0.0, denominator, 1.0), 0.0)
    c = 1.0 / np.sqrt(1.0 + t * t)
    return a + b * t, d - b * t, c, t * c


def _as_mass(e):
    """∫ D_AS dA = √((e_x+1)(e_y+1)/((e_x+2)(e_y+2))) (spec §3.2, Normalization)."""
    return np.sqrt((e[..., 0] + 1.0) * (e[..., 1] + 1.0) / ((e[..., 0] + 2.0) * (e[..., 1] + 2.0)))


@quiet
def far_field_lobe(distribution, params, rotation, sigma):
    """The widened lobe of eq. (F6)–(F8): new parameters, new rotation and the mass scale.

    Parameters
    ----------
    distribution : {"ashikhmin-shirley", "ward", "ggx"}
    params : (..., 2) float64, the material's (e_x, e_y) or (α_x, α_y)
    rotation : float or (...) float64, the anisotropy rotation θ (radians)
    sigma : (..., 3) float64, (Σxx, Σyy, Σxy) of Δ in (T, B) (PSD: :func:`.moments.covariance`)

    Returns
    -------
    params' : (..., 2) float64, rotation' : (...) float64, scale : (...) float64
        scale is f(e)/f(e') with f = ∫D_AS dA for Ashikhmin–Shirley (Ward and GGX keep
        ∫D dA = 1 by their own normalization: 1).
    """
    _check(distribution)
    params, rotation, sigma = as_real(params, rotation, sigma)
    precision = lobe_precision(distribution, params)
    px, py = precision[..., 0], precision[..., 1]
    # Σ in the anisotropy frame: R(−θ) Σ R(θ).
    c, s = np.cos(rotation), np.sin(rotation)
    sxx, syy, sxy = sigma[..., 0], sigma[..., 1], sigma[..., 2]
    axx = c * c * sxx + 2.0 * c * s * sxy + s * s * syy
    ayy = s * s * sxx - 2.0 * c * s * sxy + c * c * syy
    axy = (c * c - s * s) * sxy + c * s * (syy - sxx)
    # P' = (P⁻¹ + Σ_a)⁻¹ = P (I + Σ_a P)⁻¹, eq. (F6); det ≥ 1 for PSD Σ.
    det = (1.0 + axx * px) * (1.0 + ayy * py) - axy * axy * px * py
    det = np.maximum(det, 1.0)
    qxx = px * (1.0 + ayy * py) / det
    qyy = py * (1.0 + axx * px) / det
    qxy = -px * py * axy / det
    lx, ly, cphi, sphi = symmetric_eigen2(qxx, qxy, qyy)
    lx, ly = np.maximum(lx, 0.0), np.maximum(ly, 0.0)
    new_rotation = rotation + np.arctan2(sphi, cphi)
    if distribution == "ashikhmin-shirley":
        new_params = np.stack((lx, ly), axis=-1)
        scale = _as_mass(np.maximum(params, 0.0)) / _as_mass(new_params)
    else:
        k = LOBE_PRECISION_SCALE[distribution]
        lx, ly = np.maximum(lx, k), np.maximum(ly, k)   # α' ≤ ALPHA_MAX = 1
        new_params = np.stack((np.sqrt(k / lx), np.sqrt(k / ly)), axis=-1)
        at_zero = np.all(sigma == 0.0, axis=-1)[..., None]
        new_params = np.where(at_zero, np.maximum(params, ALPHA_MIN), new_params)  # Σ = 0: the very same α
        scale = np.ones(np.shape(lx))
    return new_params, new_rotation, scale


def far_field_scale(distribution, params, rotation, sigma):
    """Only the mass scale of :func:`far_field_lobe` (for tests and reports)."""
    return far_field_lobe(distribution, params, rotation, sigma)[2]


@quiet
def halo_split(sigma, weight=HALO_WEIGHT, narrowing=LINE_NARROWING):
    """The rest's covariance as a line and a halo of the same mean; spec eq. (F14).

    With u the minor axis of Σ (eigenvalue λ_min; the y axis where Σ is round),
    Σ_line = Σ − β λ_min u uᵀ and Σ_halo = Σ + β λ_min (1 − w)/w u uᵀ: both keep Σ's major axis
    and λ_max; across it the line is (1 − β) λ_min wide and the halo λ_min (1 + β (1 − w)/w), so the
    mixture (1 − w) N(μ, Σ_line) + w N(μ, Σ_halo) has the rest's mean and covariance exactly and
    a fourth moment across of 3 λ_min² (1 + β² (1 − w)/w) (a Gaussian's is 3 λ_min²).
    u uᵀ = ½ (1 − a, 1 + a, −b) in (xx, yy, xy) with a = (Σxx − Σyy)/(λ_max − λ_min),
    b = 2Σxy/(λ_max − λ_min): no angle is formed. β = 0 or Σ = 0 give Σ_line = Σ_halo = Σ.

    Parameters
    ----------
    sigma : (..., 3) float64, (Σxx, Σyy, Σxy), PSD (:func:`.moments.covariance`)
    weight : w in (0, 1), the halo's share of the rest's mass
    narrowing : β in [0, 1]

    Returns
    -------
    (Σ_line, Σ_halo) : two (..., 3) float64, each PSD
    """
    if not 0.0 < weight < 1.0 or not 0.0 <= narrowing <= 1.0:
        raise ValueError(f"the halo needs 0 < w < 1 and 0 ≤ β ≤ 1, got w = {weight!r}, β = {narrowing!r}")
    sigma = as_real(sigma)
    sxx, syy, sxy = sigma[..., 0], sigma[..., 1], sigma[..., 2]
    spread = np.hypot(sxx - syy, 2.0 * sxy)                  # λ_max − λ_min
    minor = np.maximum(0.5 * (sxx + syy - spread), 0.0)      # λ_min
    round_ = spread <= 0.0
    safe = np.where(round_, 1.0, spread)
    a = np.where(round_, 1.0, (sxx - syy) / safe)
    b = np.where(round_, 0.0, 2.0 * sxy / safe)
    across = 0.5 * np.stack((1.0 - a, 1.0 + a, -b), axis=-1)   # u uᵀ
    k = (narrowing * minor)[..., None]
    return sigma - k * across, sigma + k * ((1.0 - weight) / weight) * across


@quiet
def d_far_field(h, mu, sigma, distribution, params, rotation=0.0, mode="linear", energy_conserving=False):
    """The far-field deformed distribution, eq. (F9): scale · D_{params'}(R(−θ') U(p'; μ)).

    Parameters
    ----------
    h : (..., 3) float64, unit half vector in the tangent frame
    mu : (..., 2) float64, mean Δ in (T, B), |μ| ≤ 0.99
    sigma : (..., 3) float64, covariance of Δ in (T, B), PSD
    distribution, params, rotation : the material's lobe (as :func:`far_field_lobe`)
    mode : {"none", "linear", "smooth"}: the warp that shifts the lobe by μ ("none": no scratch
        map in effect, the undeformed D; μ and Σ are ignored)
    energy_conserving : the spec's flag: the energy factor of eq. (31) for Δ = μ

    Returns
    -------
    (...) float64; Σ = 0 gives exactly the per-texel d_deformed(h, μ, …).
    """
    _check(distribution)
    h, mu, sigma = as_real(h, mu, sigma)
    d = _DISTRIBUTIONS[distribution]
    params = as_real(params)
    if mode == "none":
        return d_deformed(h, np.zeros_like(mu), lambda p: d(p, params[..., 0], params[..., 1]), "none", rotation)
    new_params, new_rotation, scale = far_field_lobe(distribution, params, rotation, sigma)
    value = d_deformed(h, mu, lambda p: d(p, new_params[..., 0], new_params[..., 1]), mode, new_rotation,
                       energy_conserving)
    return scale * value



def _smooth_mass(mean_square):
    """r(x) = (1 + √(1 − x))/2: the mass of a narrow lobe through the normative smooth unwarp at
    |Δ|² = x, against its mass at Δ = 0 (spec eq. (F15))."""
    return 0.5 * (1.0 + np.sqrt(1.0 - np.clip(mean_square, 0.0, 1.0)))


@quiet
def warp_mass_ratio(mu, sigma, mode="linear", energy_conserving=False):
    """The rest's mass through the warp, E[r(|Δ|²)], over its widened lobes' at μ, r(|μ|²); spec eq. (F15).

    The normative smooth unwarp (spec eq. (28)) does not keep a lobe's mass: a narrow lobe at Δ keeps
    r(|Δ|²) = (1 + √(1 − |Δ|²))/2 of it (measured by integrating D' over the disk, AS e = 2·10⁴:
    within 1e-4 up to |Δ| = 0.5, 0.4 % at 0.7, 4 % at 0.9, where the lobe keeps more than r; wider
    lobes lose about as much, 0.28 |Δ|² at e = 20 against 0.25 |Δ|²). The footprint average loses
    E[r] over the rest; the far field shifts its lobes by μ alone, so they lose only r(|μ|²), and
    the rest is scaled by E[r]/r(|μ|²), with E[r] ≈ r(E|Δ|²) = r(tr Σ + |μ|²) (r is concave: this
    over-estimates E[r], by less than its tangent 1 − E|Δ|²/4 would). The linear warp is a shift
    and keeps the mass; with the energy factor (eq. (31)) every lobe keeps it.

    Parameters
    ----------
    mu : (..., 2) float64, sigma : (..., 3) float64: the rest's statistics
    mode : {"none", "linear", "smooth"}, energy_conserving : as :func:`d_far_field`

    Returns
    -------
    (...) float64 in (0.5, 1]; exactly 1 for Σ = 0 and for every mode but smooth without the energy factor
    """
    mu, sigma = as_real(mu, sigma)
    centre = np.sum(mu * mu, axis=-1)
    if mode != "smooth" or energy_conserving:
        return np.ones(np.shape(centre))
    return _smooth_mass(centre + sigma[..., 0] + sigma[..., 1]) / _smooth_mass(centre)


@quiet
def d_far_field_mixture(h, core_share, mu, sigma, distribution, params, rotation=0.0, mode="linear",
                        energy_conserving=False, halo_weight=HALO_WEIGHT, narrowing=LINE_NARROWING,
                        mass_ratio=True):
    """The two-part far field, eq. (F13)–(F15):
    c D(h) + (1 − c) m ((1 − w) D_far(h; μ, Σ_line) + w D_far(h; μ, Σ_halo)), m = :func:`warp_mass_ratio`.

    The footprint's flat core (share c, |Δ| ≤ FLAT_DELTA) keeps the material's own lobe, undeformed
    (Δ = 0: the warp and the energy factor are the identity); the rest is the widened lobe of
    :func:`d_far_field`. The split is exact (the expectation is linear in the footprint's
    distribution of Δ); the core's Δ = 0 moves it by at most FLAT_DELTA, the rest is approximated.

    Parameters
    ----------
    h : (..., 3) float64
    core_share : (...) float64 in [0, 1]
    mu, sigma : the rest's mean and covariance (:func:`.moments.footprint_statistics`)
    distribution, params, rotation, mode, energy_conserving : as :func:`d_far_field`
    halo_weight, narrowing : w and β of :func:`halo_split` (β = 0: the rest is one widened lobe, eq. (F9))
    mass_ratio : scale the rest by :func:`warp_mass_ratio` (eq. (F15)); False only for studies of the
        model without it

    Returns
    -------
    (...) float64; c = 0 with β = 0 is :func:`d_far_field`, and c = 0 with Σ = 0 the per-texel model
    (Σ_line = Σ_halo = 0 then).
    """
    _check(distribution)
    h, core_share = as_real(h, core_share)
    line, halo = halo_split(sigma, halo_weight, narrowing)
    rest = ((1.0 - halo_weight) * d_far_field(h, mu, line, distribution, params, rotation, mode, energy_conserving)
            + halo_weight * d_far_field(h, mu, halo, distribution, params, rotation, mode, energy_conserving))
    if mass_ratio:
        rest = rest * warp_mass_ratio(mu, sigma, mode, energy_conserving)
    if mode == "none":
        return rest
    d = _DISTRIBUTIONS[distribution]
    params = as_real(params)
    core = d_deformed(h, np.zeros(np.shape(h)[:-1] + (2,)), lambda p: d(p, params[..., 0], params[..., 1]), "none",
                      rotation)
    return core_share * core + (1.0 - core_share) * rest
