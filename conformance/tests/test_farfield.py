"""The far-field model of the scratch map (burnish.conformance.farfield; spec §4.10), float64.

Pinned values, Σ = 0 reducing to the per-texel model exactly, the PSD and non-finite guards,
broadcasting, the moments' mip chain and texture-transform rule, the approximation's error
bound against the exact expectation over Gaussian Δ (itself checked by seeded Monte Carlo), and
the two-part far field (flat core + widened rest, eq. (F11)–(F13)) against the exact expectation
over a footprint whose Δ is half flat, and the rest's two lines (eq. (F14)): their algebra, and
that they come closer than one widened lobe to the exact expectation over real scratch maps'
footprints; the smooth unwarp's mass ratio (eq. (F15)): that it is the narrow lobe's mass through
the unwarp, and that it gives the far field the footprint average's mass.
"""

from __future__ import annotations

import numpy as np
import pytest

from pathlib import Path

from burnish.conformance.farfield import (FLAT_DELTA, HALO_WEIGHT, LINE_NARROWING, covariance, d_far_field,
                                          d_far_field_mixture, delta_moments, far_field_lobe, footprint_statistics,
                                          halo_split, mixture_moments, moment_mip_chain, symmetric_eigen2,
                                          transform_mixture_moments, transform_moments, warp_mass_ratio)
from burnish.conformance.model._common import rotate2
from burnish.conformance.model.lookup import bilinear
from burnish.conformance.model.distributions import d_ashikhmin_shirley, d_ggx, d_ward
from burnish.conformance.model.texels import rotate_delta, scratch_delta
from burnish.png import read_png
from burnish.conformance.model.warp import d_deformed

DISTRIBUTIONS = {"ashikhmin-shirley": d_ashikhmin_shirley, "ward": d_ward, "ggx": d_ggx}
TEXTURES = Path(__file__).resolve().parents[2] / "samples" / "textures"
PARAMS = {"ashikhmin-shirley": (120.0, 900.0), "ward": (0.08, 0.2), "ggx": (0.1, 0.25)}


def _disk_points(rng, n, radius=0.95):
    p = rng.uniform(-radius, radius, (n, 2))
    p = p[np.linalg.norm(p, axis=1) < radius]
    return np.column_stack((p, np.sqrt(1.0 - np.sum(p * p, 1))))


@pytest.mark.parametrize("distribution", list(DISTRIBUTIONS))
@pytest.mark.parametrize("mode, ec", [("linear", False), ("smooth", False), ("linear", True), ("smooth", True)])
def test_far_field_sigma_zero_is_the_per_texel_model(distribution, mode, ec):
    """Σ = 0: P' = P, φ = 0, scale 1, so D_far is d_deformed(h, μ) of the material's own lobe
    (no pop when the footprint blend reaches 0). Same code path on one machine: 1e-13."""
    rng = np.random.default_rng(1)
    mu = rng.uniform(-0.5, 0.5, (400, 2))
    p = mu + rng.normal(0.0, 0.1, mu.shape)          # around the shifted lobe, some past the rim
    h = np.column_stack((p, np.sqrt(np.maximum(1.0 - np.sum(p * p, 1), 0.0))))
    params, rotation = np.array(PARAMS[distribution]), 0.6
    d = DISTRIBUTIONS[distribution]
    want = d_deformed(h, mu, lambda p: d(p, params[0], params[1]), mode, rotation, ec)
    got = d_far_field(h, mu, np.zeros((len(h), 3)), distribution, params, rotation, mode, ec)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=0.0)
    assert np.count_nonzero(want > 1e-3) > 20, "the probes must see the lobe"


def test_far_field_lobe_pinned_values():
    """Closed forms: e' = 1/(1/e + σ²) on an axis (AS), α'² = α² + 2σ² (Ward, GGX), and a
    covariance along the diagonal of an isotropic AS lobe turns the axes by 45°."""
    params, rotation, scale = far_field_lobe("ashikhmin-shirley", np.array([100.0, 400.0]), 0.0,
                                             np.array([0.01, 0.0, 0.0]))
    np.testing.assert_allclose(params, (50.0, 400.0), rtol=1e-14)
    assert rotation == 0.0
    mass = lambda e: np.sqrt((e[0] + 1) * (e[1] + 1) / ((e[0] + 2) * (e[1] + 2)))  # noqa: E731
    np.testing.assert_allclose(scale, mass((100.0, 400.0)) / mass((50.0, 400.0)), rtol=1e-14)
    for distribution in ("ward", "ggx"):
        params, rotation, scale = far_field_lobe(distribution, np.array([0.1, 0.2]), 0.0, np.array([0.0, 0.005, 0.0]))
        np.testing.assert_allclose(params, (0.1, np.sqrt(0.04 + 0.01)), rtol=1e-14)
        assert scale == 1.0
    # Σ = 0.01 along (1, 1)/√2: precision 1/(0.01 + 0.01) = 50 there, 100 across.
    params, rotation, _ = far_field_lobe("ashikhmin-shirley", np.array([100.0, 100.0]), 0.0,
                                         np.array([0.005, 0.005, 0.005]))
    np.testing.assert_allclose(params, (100.0, 50.0), rtol=1e-13)
    np.testing.assert_allclose(rotation, -np.pi / 4, rtol=1e-14)


def test_far_field_lobe_is_the_same_lobe_in_any_frame():
    """The widened lobe depends on the material's lobe and Σ, not on how the lobe's axes are
    named: (e_x, e_y) at θ and (e_y, e_x) at θ + π/2 widen to the same D."""
    rng = np.random.default_rng(2)
    h = _disk_points(rng, 500, 0.5)
    sigma = np.array([0.004, 0.001, 0.0015])
    a = d_far_field(h, (0.1, 0.0), sigma, "ashikhmin-shirley", np.array([300.0, 50.0]), 0.3, "linear")
    b = d_far_field(h, (0.1, 0.0), sigma, "ashikhmin-shirley", np.array([50.0, 300.0]), 0.3 + np.pi / 2, "linear")
    np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-12)


def test_symmetric_eigen2_reconstructs_and_never_swaps_axes():
    """R(φ) diag(λ) R(φ)ᵀ = A for random symmetric A (1e-12 of the entries), |φ| ≤ π/4, and b = 0
    gives φ = 0 with (λx, λy) = (a, d) exactly, whichever of a, d is larger."""
    rng = np.random.default_rng(3)
    a, b, d = rng.normal(size=(3, 1000)) * np.array([[10.0], [3.0], [1.0]])
    lx, ly, c, s = symmetric_eigen2(a, b, d)
    rec_a = c * c * lx + s * s * ly
    rec_b = c * s * (lx - ly)
    rec_d = s * s * lx + c * c * ly
    np.testing.assert_allclose(np.stack((rec_a, rec_b, rec_d)), np.stack((a, b, d)), atol=1e-12 * 30)
    assert np.all(np.abs(np.arctan2(s, c)) <= np.pi / 4 + 1e-15)
    lx, ly, c, s = symmetric_eigen2(np.array([1.0, 5.0]), np.array([0.0, 0.0]), np.array([5.0, 1.0]))
    np.testing.assert_array_equal(np.stack((lx, ly, c, s)), [[1.0, 5.0], [5.0, 1.0], [1.0, 1.0], [0.0, 0.0]])


def test_covariance_guards_psd_and_non_finite():
    """Σ from E[ΔΔᵀ] − μμᵀ: negative variances (rounding) → 0, |Σxy| ≤ √(ΣxxΣyy), NaN or Inf
    moments → Σ = 0; the result is PSD for random perturbed moments."""
    first = np.array([[0.3, 0.1], [0.0, 0.0], [np.nan, 0.0], [0.1, np.inf]])
    second = np.array([[0.08, 0.02, 0.5], [-1e-9, 0.01, 0.0], [0.1, 0.1, 0.0], [0.1, 0.1, 0.0]])
    sigma = covariance(first, second)
    np.testing.assert_allclose(sigma[0], (0.0, 0.01, 0.0), atol=1e-15)
    np.testing.assert_allclose(sigma[1], (0.0, 0.01, 0.0), atol=1e-15)
    np.testing.assert_array_equal(sigma[2:], 0.0)
    rng = np.random.default_rng(4)
    mu = rng.uniform(-0.5, 0.5, (2000, 2))
    second = np.column_stack((mu[:, 0] ** 2, mu[:, 1] ** 2, mu[:, 0] * mu[:, 1])) + rng.normal(0, 1e-4, (2000, 3))
    s = covariance(mu, second)
    assert np.all(s[:, 0] >= 0) and np.all(s[:, 1] >= 0)
    assert np.all(s[:, 2] ** 2 <= s[:, 0] * s[:, 1] * (1.0 + 1e-12))   # the clip's own rounding


def test_far_field_non_finite_and_extreme_inputs():
    """NaN h propagates (as every model D); h below the horizon gives 0; an enormous Σ gives the
    widest lobe of the family (e' → 0, α' = 1), finite; e = 0 stays the uniform lobe."""
    sigma = np.array([1e30, 1e30, 0.0])
    for distribution in DISTRIBUTIONS:
        value = d_far_field(np.array([0.1, 0.2, np.sqrt(0.95)]), (0.1, 0.0), sigma, distribution,
                            np.array(PARAMS[distribution]), 0.2, "linear")
        assert np.isfinite(value) and value > 0.0
        assert np.isnan(d_far_field(np.array([np.nan, 0.0, 1.0]), (0.1, 0.0), np.zeros(3), distribution,
                                    np.array(PARAMS[distribution])))
        assert d_far_field(np.array([0.0, 0.6, -0.8]), (0.1, 0.0), np.zeros(3), distribution,
                           np.array(PARAMS[distribution])) == 0.0
    params, _, scale = far_field_lobe("ward", np.array([0.1, 0.2]), 0.0, sigma)
    np.testing.assert_array_equal(params, (1.0, 1.0))
    params, _, scale = far_field_lobe("ashikhmin-shirley", np.array([0.0, 0.0]), 0.4, np.array([0.01, 0.02, 0.005]))
    np.testing.assert_array_equal(params, 0.0)
    assert scale == 1.0


def test_far_field_broadcasts():
    """h (4, 5, 3), μ (5, 2), Σ (3,) broadcast like the model's other functions."""
    rng = np.random.default_rng(5)
    h = _disk_points(rng, 200, 0.6)[:20].reshape(4, 5, 3)
    mu = rng.uniform(-0.2, 0.2, (5, 2))
    got = d_far_field(h, mu, np.array([0.002, 0.001, 0.0]), "ggx", np.array([0.2, 0.3]), 0.1, "smooth")
    assert got.shape == (4, 5)
    one = d_far_field(h[2, 3], mu[3], np.array([0.002, 0.001, 0.0]), "ggx", np.array([0.2, 0.3]), 0.1, "smooth")
    np.testing.assert_allclose(got[2, 3], one, rtol=1e-14)


def test_moment_mip_chain_keeps_the_mean_and_counts_every_texel():
    """A 13 × 6 image: levels 6×3, 3×1, 1×1 (floor), each texel counted once (odd axes give their
    last block 3 texels), so every level's weighted mean is the base mean; non-finite Δ → 0."""
    rng = np.random.default_rng(6)
    delta = rng.uniform(-0.5, 0.5, (13, 6, 2))
    delta[0, 0] = np.nan
    first, second = delta_moments(delta)
    assert np.all(first[0, 0] == 0.0) and np.all(second[0, 0] == 0.0)
    levels = moment_mip_chain(np.concatenate((first, second), -1))
    assert [lv.shape[:2] for lv in levels] == [(13, 6), (6, 3), (3, 1), (1, 1)]
    np.testing.assert_allclose(levels[-1][0, 0], levels[0].reshape(-1, 5).mean(0), rtol=0, atol=1e-15 * 20)
    np.testing.assert_allclose(levels[1][-1, -1], levels[0][10:, 4:].reshape(-1, 5).mean(0), atol=1e-15 * 20)
    s = covariance(levels[-1][0, 0, :2], levels[-1][0, 0, 2:])
    np.testing.assert_allclose(s[:2], first.reshape(-1, 2).var(0), rtol=1e-12)


def test_transform_moments_matches_transforming_every_texel():
    """Spec eq. (21) turns each Δ by M = diag(sgn s) R(−r): the statistics of the turned texels
    equal M μ and M Σ Mᵀ (linear algebra: 1e-15)."""
    rng = np.random.default_rng(7)
    delta = rng.normal(0.1, 0.2, (500, 2)) * (1.0, 0.4)
    for rotation, signs in ((0.7, (-1.0, 1.0)), (-2.1, (1.0, -1.0)), (0.0, (1.0, 1.0))):
        turned = rotate_delta(delta, rotation, signs)
        first, second = delta_moments(delta)
        mu, sigma = transform_moments(first.mean(0), covariance(first.mean(0), second.mean(0)), rotation, signs)
        f2, s2 = delta_moments(turned)
        np.testing.assert_allclose(mu, f2.mean(0), atol=1e-15)
        np.testing.assert_allclose(sigma, covariance(f2.mean(0), s2.mean(0)), atol=1e-15)


# --- the approximation's error bound ------------------------------------------------------------

def _gaussian(d, mu, sigma):
    s = np.array([[sigma[0], sigma[2]], [sigma[2], sigma[1]]])
    x = d - mu
    q = np.einsum("...i,ij,...j->...", x, np.linalg.inv(s), x)
    return np.exp(-0.5 * q) / (2.0 * np.pi * np.sqrt(np.linalg.det(s)))


def exact_expectation(p_prime, mu, sigma, distribution, params, rotation, span, nq=64):
    """E over Δ ~ N(μ, Σ) (|Δ| < 0.99) of D(T_lin⁻¹(p'; Δ)), by the substitution q = T⁻¹(p'; Δ):
    Δ = (p' − q)/(1 − |q|), dΔ = |1 − q̂·Δ| (1 − |q|)⁻² dq (the linear warp is a bijection for
    every |Δ| < 1, spec §3.5), on an nq² grid over the lobe (|q| ≤ span): the narrow lobe is
    resolved however wide Σ is. (n,) float64."""
    d = DISTRIBUTIONS[distribution]
    g = np.linspace(-span, span, nq)
    q = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    r = np.linalg.norm(q, axis=-1)
    dq = np.where(r < 0.999, d(rotate2(q, -rotation), params[0], params[1]), 0.0) * (g[1] - g[0]) ** 2
    q_hat = q / np.maximum(r, 1e-300)[:, None]
    out = np.empty(len(p_prime))
    for i, p in enumerate(p_prime):
        delta = (p - q) / (1.0 - r)[:, None]
        jacobian = np.abs(1.0 - np.sum(q_hat * delta, -1)) / (1.0 - r) ** 2
        inside = np.linalg.norm(delta, axis=-1) < 0.99
        out[i] = np.sum(dq * _gaussian(delta, mu, sigma) * jacobian * inside)
    return out


def _grid(mu, half_width, n=21):
    g = np.linspace(-half_width, half_width, n)
    p = np.stack(np.meshgrid(g + mu[0], g + mu[1]), -1).reshape(-1, 2)
    return p[np.linalg.norm(p, axis=-1) < 0.98]


#: Configurations of the bound (spec §4.10 table): μ = (0.2, 0.1), σ_Δ = 0.05 with correlation,
#: lobes about as wide as the spread. (distribution, params, measured relative L1 with 41² points
#: and nq = 96: 0.036, 0.024, 0.036; the threshold 0.05 leaves room for this test's coarser grids.)
BOUND_CASES = [("ashikhmin-shirley", (100.0, 100.0)), ("ward", (0.2, 0.3)), ("ggx", (0.2, 0.3))]
BOUND_SIGMA = np.array([0.0025, 0.00125, 0.00075])
BOUND_MU = np.array([0.2, 0.1])


@pytest.mark.parametrize("distribution, params", BOUND_CASES, ids=[c[0] for c in BOUND_CASES])
def test_far_field_error_bound_against_the_exact_expectation(distribution, params):
    """Relative L1 over the disk, ∫|D_far − E[D']| dA / ∫E[D'] dA, at most 0.05 (spec §4.10), and
    below the error of ignoring Σ (the per-texel lobe at μ, what mipmapping the moments' mean alone
    would give) by a factor 0.6 (measured on these grids: 0.035/0.105 = 0.33 AS, 0.020/0.042 = 0.47
    Ward, 0.028/0.050 = 0.56 GGX, whose heavy tails are
    least Gaussian): the covariance is what makes the far field right."""
    params = np.array(params)
    rotation = 0.4
    p = _grid(BOUND_MU, 0.35)
    want = exact_expectation(p, BOUND_MU, BOUND_SIGMA, distribution, params, rotation, span=0.45)
    h = np.column_stack((p, np.sqrt(1.0 - np.sum(p * p, 1))))
    got = d_far_field(h, BOUND_MU, BOUND_SIGMA, distribution, params, rotation, "linear")
    without = d_far_field(h, BOUND_MU, np.zeros(3), distribution, params, rotation, "linear")
    error = np.sum(np.abs(got - want)) / np.sum(want)
    error_without = np.sum(np.abs(without - want)) / np.sum(want)
    assert error <= 0.05, f"relative L1 {error:.4f}"
    assert error <= 0.6 * error_without, f"far field {error:.4f}, Σ ignored {error_without:.4f}"


def test_exact_expectation_agrees_with_monte_carlo_over_delta():
    """The bound's reference against brute force: 20000 seeded Gaussian Δ samples averaged at 5
    points; agreement within 4 standard errors of the Monte Carlo mean."""
    rng = np.random.default_rng(8)
    params, rotation = np.array([100.0, 100.0]), 0.4
    p = np.array([[0.2, 0.1], [0.26, 0.12], [0.15, 0.02], [0.3, 0.2], [0.1, 0.15]])
    want = exact_expectation(p, BOUND_MU, BOUND_SIGMA, "ashikhmin-shirley", params, rotation, span=0.45)
    s = np.array([[BOUND_SIGMA[0], BOUND_SIGMA[2]], [BOUND_SIGMA[2], BOUND_SIGMA[1]]])
    deltas = BOUND_MU + rng.standard_normal((20000, 2)) @ np.linalg.cholesky(s).T
    h = np.column_stack((p, np.sqrt(1.0 - np.sum(p * p, 1))))
    samples = d_deformed(h[:, None, :], deltas[None, :, :], lambda q: d_ashikhmin_shirley(q, 100.0, 100.0),
                         "linear", rotation)
    mean, error = samples.mean(1), samples.std(1) / np.sqrt(samples.shape[1])
    assert np.all(np.abs(mean - want) <= 4.0 * error + 1e-12), f"MC {mean}, exact {want}, σ {error}"


# --- the two-part far field (spec eq. (F11)–(F13)) ----------------------------------------------

def _half_flat_deltas(rng, n=4000, share=0.5):
    """Δ of a footprint like the ladder's map: ``share`` of the points flat (|Δ| ≤ 0.006, 8-bit
    flat texels), the rest Gaussian scratches, μ = (0.2, 0.1), correlated."""
    flat = rng.uniform(-0.004, 0.004, (int(n * share), 2))
    s = np.array([[0.01, -0.006], [-0.006, 0.02]])
    rest = np.array([0.2, 0.1]) + rng.standard_normal((n - len(flat), 2)) @ np.linalg.cholesky(s).T
    return flat, rest


def test_mixture_moments_recover_the_core_share_and_the_rest():
    """Blend 1: the core's share is the flat points' share and μ, Σ are the sample mean and
    covariance of the rest alone (float64 sums: 1e-12); the flat points' own small Δ is not in
    the rest. Blend 0: exactly the per-texel point mass (c = 0, μ = Δ_texel, Σ = 0)."""
    rng = np.random.default_rng(5)
    flat, rest = _half_flat_deltas(rng)
    assert np.all(np.linalg.norm(flat, axis=-1) <= FLAT_DELTA) and np.all(np.linalg.norm(rest, axis=-1) > FLAT_DELTA)
    moments = mixture_moments(np.concatenate((flat, rest))).mean(0)
    core, mu, sigma = footprint_statistics(moments, np.array([0.5, -0.3]), 1.0)
    np.testing.assert_allclose(core, len(flat) / (len(flat) + len(rest)), atol=1e-12)
    np.testing.assert_allclose(mu, rest.mean(0), atol=1e-12)
    want = np.cov(rest.T, bias=True)
    np.testing.assert_allclose(sigma, (want[0, 0], want[1, 1], want[0, 1]), atol=1e-12)
    texel = np.array([0.5, -0.3])
    core0, mu0, sigma0 = footprint_statistics(moments, texel, 0.0)
    assert core0 == 0.0 and np.array_equal(mu0, texel) and np.array_equal(sigma0, np.zeros(3))
    # Between: continuous in the blend, and the rest's mass never vanishes before b = 1.
    cores = [footprint_statistics(moments, texel, b)[0] for b in np.linspace(0.0, 1.0, 11)]
    assert np.all(np.diff(cores) > 0.0)


def test_footprint_statistics_guards():
    """A footprint of flat points only (w = 1) leaves no rest: μ = 0, Σ = 0, c = 1 (its lobe is
    then the material's own); non-finite moments fall back to the per-texel point mass."""
    moments = mixture_moments(np.zeros((10, 2))).mean(0)
    core, mu, sigma = footprint_statistics(moments, np.array([0.1, 0.1]), 1.0)
    assert core == 1.0 and np.array_equal(mu, np.zeros(2)) and np.array_equal(sigma, np.zeros(3))
    bad = np.array([np.nan, 0.0, 0.0, 0.0, 0.0, 0.5])
    core, mu, sigma = footprint_statistics(bad, np.array([0.1, 0.2]), 1.0)
    assert core == 0.0 and np.array_equal(mu, (0.1, 0.2)) and np.array_equal(sigma, np.zeros(3))


def test_transform_mixture_moments_matches_transforming_every_point():
    rng = np.random.default_rng(6)
    delta = np.concatenate(_half_flat_deltas(rng, 600))
    for rotation, signs in ((0.7, (-1.0, 1.0)), (-2.1, (1.0, -1.0))):
        got = transform_mixture_moments(mixture_moments(delta).mean(0), rotation, signs)
        np.testing.assert_allclose(got, mixture_moments(rotate_delta(delta, rotation, signs)).mean(0), atol=1e-15)


@pytest.mark.parametrize("distribution, params", [("ashikhmin-shirley", (1000.0, 200.0)), ("ward", (0.05, 0.1))],
                         ids=["ashikhmin-shirley", "ward"])
def test_two_part_far_field_against_the_exact_expectation_over_a_half_flat_footprint(distribution, params):
    """Footprint: half the points at Δ = 0, half Gaussian scratches (μ = (0.2, 0.1), σ ≈ (0.1,
    0.14), correlated), a lobe narrower than the spread (the ladder's e = (1000, 200)). The exact
    expectation is w·D(h) + (1 − w)·E_rest (the latter by substitution, as the bound above; the same
    to 4 digits at nq = 160). The two-part far field must stay within the rest's own Gaussian-lobe
    error (relative L1 ≤ 0.2, measured 0.177 AS, 0.171 Ward with the line and halo of eq. (F14),
    0.119, 0.121 with one widened rest lobe, 0.104, 0.105 with an earlier eq. (F14)'s two lines: this
    rest is Gaussian, which one lobe models and the halo, a shape for real scratch maps, does not),
    at most a third of the error of the single widened lobe
    fitted to all points' moments (measured 0.72 AS, 0.67 Ward: it spreads the flat half's bright
    core over the scratches' width), and hold the core's peak within 5 % (measured +0.5 %; the
    single lobe: −80 %)."""
    params = np.array(params)
    rotation, share = 0.3, 0.5
    mu = np.array([0.2, 0.1])
    sigma_rest = np.array([0.01, 0.02, -0.006])
    g = np.linspace(-0.55, 0.55, 41)
    p = np.stack(np.meshgrid(g + 0.1, g + 0.05), -1).reshape(-1, 2)
    p = p[np.linalg.norm(p, axis=-1) < 0.95]
    h = np.column_stack((p, np.sqrt(1.0 - np.sum(p * p, 1))))
    d = DISTRIBUTIONS[distribution]
    core = d_deformed(h, np.zeros(2), lambda q: d(q, params[0], params[1]), "none", rotation)
    want = share * core + (1.0 - share) * exact_expectation(p, mu, sigma_rest, distribution, params, rotation,
                                                            span=0.35, nq=96)
    got = d_far_field_mixture(h, share, mu, sigma_rest, distribution, params, rotation, "linear")
    # The one-lobe far field of the same footprint: all points' mean and covariance.
    mean_all = (1.0 - share) * mu
    second_all = (1.0 - share) * (sigma_rest + np.array([mu[0] ** 2, mu[1] ** 2, mu[0] * mu[1]]))
    one = d_far_field(h, mean_all, covariance(mean_all, second_all), distribution, params, rotation, "linear")
    error = np.sum(np.abs(got - want)) / np.sum(want)
    error_one = np.sum(np.abs(one - want)) / np.sum(want)
    peak = np.argmax(want)
    assert error <= 0.2, f"two-part relative L1 {error:.4f}"
    assert error <= error_one / 3.0, f"two-part {error:.4f}, one lobe {error_one:.4f}"
    assert abs(got[peak] / want[peak] - 1.0) <= 0.05, f"peak {got[peak]:.3f} against {want[peak]:.3f}"


def test_halo_split_keeps_sigma_and_narrows_only_across_the_major_axis():
    """Eq. (F14): (1 − w) Σ_line + w Σ_halo = Σ exactly (the rest keeps its second moments), both are
    PSD and keep Σ's major axis and λ_max; across it the line has (1 − β) λ_min and the halo
    λ_min (1 + β (1 − w)/w), so the mixture's fourth moment across is 3 λ_min² (1 + β² (1 − w)/w)
    (checked by sampling it). β = 0 and Σ = 0 give Σ_line = Σ_halo = Σ; a round Σ narrows along y;
    w outside (0, 1) and β outside [0, 1] are refused."""
    rng = np.random.default_rng(21)
    a = rng.normal(0.0, 0.2, (200, 2, 2))
    m = a @ np.swapaxes(a, 1, 2)
    sigma = np.stack((m[:, 0, 0], m[:, 1, 1], m[:, 0, 1]), -1)
    lam, vec = np.linalg.eigh(m)
    for weight, beta in ((HALO_WEIGHT, 0.0), (HALO_WEIGHT, LINE_NARROWING), (0.3, 1.0)):
        line, halo = halo_split(sigma, weight, beta)
        np.testing.assert_allclose((1.0 - weight) * line + weight * halo, sigma, rtol=0, atol=1e-15)
        wide = lam[:, 0] * (1.0 + beta * (1.0 - weight) / weight)
        for part, across in ((line, (1.0 - beta) * lam[:, 0]), (halo, wide)):
            mat = np.stack((np.stack((part[:, 0], part[:, 2]), -1), np.stack((part[:, 2], part[:, 1]), -1)), -2)
            # Σ's own axes diagonalize it: the major axis and λ_max stay, the minor variance moves.
            turned = np.swapaxes(vec, 1, 2) @ mat @ vec
            np.testing.assert_allclose(turned[:, 0, 1], 0.0, atol=1e-15)
            np.testing.assert_allclose(turned[:, 0, 0], across, rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(turned[:, 1, 1], lam[:, 1], rtol=1e-12, atol=1e-15)
        if beta == 0.0:
            np.testing.assert_array_equal(line, sigma)
            np.testing.assert_array_equal(halo, sigma)
    np.testing.assert_array_equal(halo_split(np.zeros(3)), (np.zeros(3), np.zeros(3)))
    line, halo = halo_split(np.array([0.04, 0.04, 0.0]), 0.2, 0.5)
    np.testing.assert_allclose(line, (0.04, 0.02, 0.0), atol=1e-17)
    np.testing.assert_allclose(halo, (0.04, 0.12, 0.0), atol=1e-17)
    # The mixture's moments across the major axis, by sampling it (x: the minor axis here).
    lmin, weight, beta = 0.01, HALO_WEIGHT, LINE_NARROWING
    line, halo = halo_split(np.array([lmin, 0.09, 0.0]), weight, beta)
    n = 2_000_000
    wide = rng.random(n) < weight
    x = rng.standard_normal(n) * np.sqrt(np.where(wide, halo[0], line[0]))
    np.testing.assert_allclose(np.mean(x * x), lmin, rtol=0.01)
    kurtosis = np.mean(x ** 4) / lmin ** 2
    np.testing.assert_allclose(kurtosis, 3.0 * (1.0 + beta * beta * (1.0 - weight) / weight), rtol=0.05)
    for bad in ((0.0, 0.5), (1.0, 0.5), (0.1, -0.1), (0.1, 1.5)):
        with pytest.raises(ValueError, match="halo"):
            halo_split(sigma, *bad)


def _footprint_points(image, bits, x0, y0, width, per_texel):
    """Δ at per_texel² points of each texel of a width² footprint from texel (x0, y0): the stored
    values filtered bilinearly at the base level, then eq. (18)–(22), as the reference renders them."""
    h, w = image.shape[:2]
    s = (np.arange(width * per_texel) + 0.5) / per_texel
    x, y = np.meshgrid((x0 + s) / w, (y0 + s) / h)
    return scratch_delta(bilinear(image, np.stack((x, y), -1)), bits=bits).reshape(-1, 2)


#: Measured over the 30 footprints below (relative L1, one rest lobe → the line and halo; an earlier
#: eq. (F14)'s two lines at β = 0.3 beside them, footprint_models.two_lines): directional 0.183 → 0.158
#: (0.86 ×; lines 0.163), random 0.195 → 0.178 (0.91 ×; lines 0.186), mixed 0.292 → 0.250 (0.86 ×;
#: lines 0.283), brushed 0.154 → 0.154 (1.00 ×: its scratches are parallel and long, so the rest has
#: almost no minor variance to move). Bounds: about half the measured gain, and no worse on the brushed
#: map (1 % for rounding of the means).
HALO_GAIN = {"scratch-directional": 0.93, "scratch-random": 0.95, "scratch-mixed": 0.93, "scratch-brushed": 1.01}


@pytest.mark.parametrize("texture", sorted(HALO_GAIN))
def test_line_and_halo_come_closer_than_one_lobe_over_real_footprints(texture):
    """Thirty 24 × 24-texel footprints of a sample scratch map (2 × 2 bilinear points a texel), the
    ladder's lobe (AS e = (1000, 200), smooth warp): the far field with the rest as a line and a halo
    (eq. (F14) at HALO_WEIGHT, LINE_NARROWING) against the exact expectation (the mean of D' over
    the points), relative L1 over the disk, against the same far field with one widened rest lobe
    (β = 0), both with eq. (F15). The bounds are in HALO_GAIN, with what was measured."""
    stored = read_png(TEXTURES / f"{texture}.png")
    bits = 16 if stored.dtype == np.uint16 else 8
    image = stored[..., :3].astype(np.float64)
    params = np.array((1000.0, 200.0))
    d = lambda q: d_ashikhmin_shirley(q, params[0], params[1])  # noqa: E731 - the bound lobe
    g = np.linspace(-0.9, 0.9, 41)
    p = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    p = p[np.linalg.norm(p, axis=-1) < 0.95]
    h = np.column_stack((p, np.sqrt(1.0 - np.sum(p * p, 1))))
    rng = np.random.default_rng(3)
    errors = {0.0: [], LINE_NARROWING: []}
    for _ in range(30):
        x0, y0 = rng.integers(0, image.shape[0], 2)
        points = _footprint_points(image, bits, x0, y0, 24, 2)
        exact = d_deformed(h[:, None, :], points[None], d, "smooth").mean(1)
        core, mu, sigma = footprint_statistics(mixture_moments(points).mean(0), np.zeros(2), 1.0)
        for beta in errors:
            got = d_far_field_mixture(h, core, mu, sigma, "ashikhmin-shirley", params, 0.0, "smooth",
                                      halo_weight=HALO_WEIGHT, narrowing=beta)
            errors[beta].append(np.sum(np.abs(got - exact)) / np.sum(exact))
    one, halo = np.mean(errors[0.0]), np.mean(errors[LINE_NARROWING])
    assert halo <= HALO_GAIN[texture] * one, f"line and halo {halo:.4f}, one lobe {one:.4f}"


def _lobe_mass(delta, d, half=0.08, n=801):
    """∫ D'(h) dA over the disk for a narrow lobe through the smooth unwarp at ``delta``: a window of
    ±half around its peak (the lobe is 0.007 wide there), n² midpoints."""
    coarse = np.linspace(-0.99, 0.99, 397)
    x, y = np.meshgrid(coarse, coarse)
    inside = x * x + y * y < 1.0
    h = np.column_stack((x[inside], y[inside], np.sqrt(1.0 - x[inside] ** 2 - y[inside] ** 2)))
    centre = h[np.argmax(d_deformed(h, np.broadcast_to(delta, (len(h), 2)), d, "smooth")), :2]
    g = (np.arange(n) + 0.5) / n * 2.0 - 1.0
    x, y = np.meshgrid(centre[0] + half * g, centre[1] + half * g)
    inside = x * x + y * y < 1.0
    h = np.column_stack((x[inside], y[inside], np.sqrt(1.0 - x[inside] ** 2 - y[inside] ** 2)))
    return float(d_deformed(h, np.broadcast_to(delta, (len(h), 2)), d, "smooth").sum()) * (2.0 * half / n) ** 2


def test_warp_mass_ratio_is_the_mass_that_the_smooth_unwarp_keeps():
    """Eq. (F15)'s r(|Δ|²) = (1 + √(1 − |Δ|²))/2 against the mass of a narrow lobe (AS e = 2·10⁴)
    through the normative smooth unwarp at Δ, integrated over the disk: measured within 1e-4 up to
    |Δ| = 0.5, 0.36 % at 0.7. Bounds 5e-4 and 5e-3. warp_mass_ratio(0, Σ) is r(tr Σ); it is exactly 1
    for Σ = 0 (the per-texel model), for the linear warp (a shift) and with the energy factor."""
    d = lambda q: d_ashikhmin_shirley(q, 2e4, 2e4)  # noqa: E731 - the narrow lobe
    at_zero = _lobe_mass(np.zeros(2), d)
    for length, bound in ((0.1, 5e-4), (0.3, 5e-4), (0.5, 5e-4), (0.7, 5e-3)):
        delta = length * np.array([0.6, 0.8])
        kept = _lobe_mass(delta, d) / at_zero
        ratio = warp_mass_ratio(np.zeros(2), np.array([length * length, 0.0, 0.0]), "smooth")
        assert abs(ratio - kept) <= bound * kept, (length, ratio, kept)
    mu, sigma = np.array([0.3, -0.2]), np.array([0.05, 0.02, 0.01])
    assert warp_mass_ratio(mu, np.zeros(3), "smooth") == 1.0
    assert warp_mass_ratio(mu, sigma, "linear") == 1.0
    assert warp_mass_ratio(mu, sigma, "smooth", energy_conserving=True) == 1.0
    assert 0.9 < warp_mass_ratio(mu, sigma, "smooth") < 1.0


@pytest.mark.parametrize("texture", ["scratch-directional", "scratch-random", "scratch-mixed"])
def test_warp_mass_ratio_gives_the_far_field_the_footprint_averages_mass(texture):
    """Six 24 × 24-texel footprints of each sample map (2 × 2 bilinear points a texel), the ladder's
    lobe (AS e = (1000, 200)) through the smooth unwarp: ∫D dA of the far field against that of the
    exact expectation (the mean of D' over the points) on one grid. Without eq. (F15) the far field
    kept 1.8 %, 1.3 %, 0.7 % too much (directional, random, mixed: mean |error|); with it 0.11 %,
    0.08 %, 0.04 %. Bounds: a quarter of the error without it, and 0.3 %."""
    stored = read_png(TEXTURES / f"{texture}.png")
    bits = 16 if stored.dtype == np.uint16 else 8
    image = stored[..., :3].astype(np.float64)
    params = np.array((1000.0, 200.0))
    d = lambda q: d_ashikhmin_shirley(q, params[0], params[1])  # noqa: E731 - the ladder's lobe
    g = (np.arange(81) + 0.5) / 81 * 2.0 - 1.0
    p = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    p = p[np.sum(p * p, 1) < 1.0]
    h = np.column_stack((p, np.sqrt(1.0 - np.sum(p * p, 1))))
    rng = np.random.default_rng(3)
    without, with_ = [], []
    for _ in range(6):
        x0, y0 = rng.integers(0, image.shape[0], 2)
        points = _footprint_points(image, bits, x0, y0, 24, 2)
        exact = d_deformed(h[:, None, :], points[None], d, "smooth").mean(1).sum()
        core, mu, sigma = footprint_statistics(mixture_moments(points).mean(0), np.zeros(2), 1.0)
        for mass_ratio, errors in ((True, with_), (False, without)):
            far = d_far_field_mixture(h, core, mu, sigma, "ashikhmin-shirley", params, 0.0, "smooth",
                                      mass_ratio=mass_ratio)
            errors.append(abs(far.sum() / exact - 1.0))
    assert np.mean(with_) <= 0.25 * np.mean(without) and np.mean(with_) <= 3e-3, (np.mean(with_), np.mean(without))
