"""The deformation: bijectivity and exact inverse of the linear warp, the stable ray
ratio against the literal eq. 5, the smooth warp's fold and its approximate and exact
inverses, Jacobians against finite differences, and the energy-conserving flag."""

import numpy as np
import pytest

from burnish.conformance.model.brdf import Material
from burnish.conformance.model.distributions import d_ashikhmin_shirley
from burnish.conformance.model.energy import energy, integrate_disk, lobe_aspect, table_materials
from burnish.conformance.model.warp import (d_deformed, jacobian_linear, jacobian_smooth,
                                            jacobian_unwarp_smooth, ray_ratio, ray_ratio_literal,
                                            unwarp_linear, unwarp_smooth, unwarp_smooth_exact,
                                            warp_linear, warp_smooth)

from .conftest import disk_points, lift

MAGNITUDES = (0.05, 0.2, 0.4, 0.8, 0.99)


def delta_at(magnitude, angle=0.5):
    return magnitude * np.array([np.cos(angle), np.sin(angle)])


@pytest.mark.parametrize("magnitude", MAGNITUDES)
def test_linear_warp_round_trip(magnitude, rng):
    delta = delta_at(magnitude)
    p = disk_points(rng, 100_000)
    p_prime = warp_linear(p, delta)
    assert (np.sum(p_prime**2, -1) <= 1.0 + 1e-15).all(), "the linear warp keeps the disk"
    error = np.abs(unwarp_linear(lift(p_prime), delta) - p).max()
    # 1e-12 is the bound; measured 2e-14 at |Δ| = 0.99.
    assert error <= 1e-12


@pytest.mark.parametrize("magnitude", MAGNITUDES)
def test_stable_ray_ratio_equals_literal_eq5_away_from_centre(magnitude, rng):
    delta = delta_at(magnitude)
    p_prime = disk_points(rng, 50_000, 0.999)
    far = np.linalg.norm(p_prime - delta, axis=-1) > 1e-3
    stable = ray_ratio(lift(p_prime[far]), delta)
    literal = ray_ratio_literal(p_prime[far], delta)
    np.testing.assert_allclose(stable, literal, rtol=1e-12, atol=1e-13)


def test_ray_ratio_hard_cases(no_warnings):
    delta = delta_at(0.6)
    assert ray_ratio(lift(delta), delta) == 1.0, "p' = C': the literal form is 0/0, t must be 1"
    assert np.isnan(ray_ratio_literal(delta, delta))
    assert np.allclose(unwarp_linear(lift(delta), delta), 0.0, atol=1e-16)
    assert np.allclose(unwarp_smooth(lift(delta), delta), 0.0, atol=1e-16)
    rim = np.array([np.cos(2.0), np.sin(2.0), 0.0])
    assert ray_ratio(rim, delta) == 0.0, "the rim is fixed by every warp"
    np.testing.assert_array_equal(unwarp_smooth(rim, delta), rim[:2])
    near_rim = np.array([np.cos(2.0), np.sin(2.0), 1e-9])
    near_rim /= np.linalg.norm(near_rim)
    # With c = h.z² from the 3D vector, t stays proportional to h.z² near the rim;
    # 1 - |p'|² would have lost every digit of this 1e-18.
    assert 0 < ray_ratio(near_rim, delta) < 1e-17
    clamp = delta_at(0.99)
    assert np.isfinite(ray_ratio(lift(disk_points(np.random.default_rng(1), 1000)), clamp)).all()


@pytest.mark.parametrize("magnitude,outside", [(0.1, 0.005), (0.4, 0.078), (0.8, 0.29)])
def test_smooth_warp_pushes_band_past_the_rim(magnitude, outside, rng):
    """DESIGN §4: 0.5 % of the disk at |Δ| = 0.1, 7.8 % at 0.4, 29 % at 0.8 (area fractions)."""
    p = disk_points(rng, 400_000)
    pushed = np.sum(warp_smooth(p, delta_at(magnitude)) ** 2, -1) >= 1.0
    assert pushed.mean() == pytest.approx(outside, rel=0.05)


def test_smooth_warp_folds_only_past_the_rim(rng):
    """Inside the disk the forward smooth warp is locally invertible: J ≥ 0.5 wherever T(p) lands inside."""
    for magnitude in MAGNITUDES:
        delta = delta_at(magnitude)
        p = disk_points(rng, 200_000)
        inside = np.sum(warp_smooth(p, delta) ** 2, -1) < 1.0
        assert jacobian_smooth(p[inside], delta).min() >= 0.5 - 1e-9


@pytest.mark.parametrize("magnitude", MAGNITUDES)
def test_unwarp_smooth_exact_newton_steps(magnitude, rng):
    """Safeguarded Newton from the eq. 5 guess: median 1e-10 after 3 steps, float64 after 12.

    Measured (4e5 points): max |Δp| after 8 steps ≤ 5e-5, after 12 steps ≤ 3.2e-15.
    """
    delta = delta_at(magnitude)
    p = disk_points(rng, 100_000)
    p_prime = warp_smooth(p, delta)
    inside = np.sum(p_prime**2, -1) < 1.0
    h = lift(p_prime[inside])
    assert np.abs(unwarp_smooth_exact(h, delta) - p[inside]).max() <= 1e-13
    median3 = np.median(np.abs(unwarp_smooth_exact(h, delta, steps=3) - p[inside]).max(-1))
    assert median3 <= 1e-9


@pytest.mark.parametrize("magnitude", (0.2, 0.4))
def test_normative_smooth_unwarp_is_an_approximate_inverse(magnitude, rng):
    """A (eq. 5) is not the inverse of eq. 4; its L1 error of D' is 0.3–0.8 |Δ|² (DESIGN §4)."""
    delta = delta_at(magnitude)
    material = Material("ashikhmin-shirley", (10.0, 100.0))
    normative = lambda h: d_deformed(h, delta, material.d, "smooth")        # noqa: E731
    exact = lambda h: d_deformed(h, delta, material.d, "smooth-exact")      # noqa: E731
    kwargs = dict(center=delta, aspect=lobe_aspect(material))
    l1 = integrate_disk(lambda h: np.abs(normative(h) - exact(h)), **kwargs)
    mass = integrate_disk(exact, **kwargs)
    assert 0.2 * magnitude**2 <= l1 / mass <= 0.9 * magnitude**2


def finite_difference_det(f, p, step=1e-6):
    dx = (f(p + [step, 0]) - f(p - [step, 0])) / (2 * step)
    dy = (f(p + [0, step]) - f(p - [0, step])) / (2 * step)
    return dx[..., 0] * dy[..., 1] - dx[..., 1] * dy[..., 0]


@pytest.mark.parametrize("magnitude", (0.05, 0.4, 0.8))
def test_jacobians_match_finite_differences(magnitude, rng):
    delta = delta_at(magnitude)
    p = disk_points(rng, 5000, 0.9)
    p = p[np.linalg.norm(p, axis=-1) > 1e-3]           # away from the cone point at C
    np.testing.assert_allclose(jacobian_linear(p, delta),
                               finite_difference_det(lambda q: warp_linear(q, delta), p), rtol=1e-6)
    np.testing.assert_allclose(jacobian_smooth(p, delta),
                               finite_difference_det(lambda q: warp_smooth(q, delta), p), rtol=1e-6)
    p_prime = p[np.linalg.norm(p - delta, axis=-1) > 1e-3]   # away from the cone point at C'
    np.testing.assert_allclose(jacobian_unwarp_smooth(lift(p_prime), delta),
                               finite_difference_det(lambda q: unwarp_smooth(lift(q), delta), p_prime),
                               rtol=1e-5)


@pytest.mark.parametrize("material", table_materials(), ids=lambda m: m.distribution)
@pytest.mark.parametrize("mode", ["linear", "smooth"])
@pytest.mark.parametrize("magnitude", (0.05, 0.2, 0.8))
def test_energy_conserving_flag_restores_projected_integral(material, mode, magnitude):
    """With the flag, ∫ D' (h·n) dω stays within 1e-4 of the undeformed lobe.

    Measured: ≤ 1e-12 for Ashikhmin–Shirley and Ward in both modes; GGX's long
    tail reaches the rim, where the normative smooth unwarp folds: 3.2e-5 at |Δ| = 0.8.
    """
    undeformed, _ = energy(material, mode="none")
    deformed, _ = energy(material, delta_at(magnitude, np.radians(30)), mode, True)
    assert deformed / undeformed == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("material", table_materials(), ids=lambda m: m.distribution)
@pytest.mark.parametrize("magnitude", (0.05, 0.4, 0.8))
def test_exact_smooth_energy_loss_is_the_mass_pushed_past_the_horizon(material, magnitude):
    """With the exact inverse of eq. 4 and the flag, the only loss is the lobe mass whose
    forward image leaves the disk; measured independently over the undeformed disk."""
    delta = delta_at(magnitude, np.radians(30))
    undeformed, _ = energy(material, mode="none")
    deformed, _ = energy(material, delta, "smooth-exact", True)
    pushed = lambda h: material.d(h[..., :2]) * (np.sum(warp_smooth(h[..., :2], delta) ** 2, -1) >= 1.0)  # noqa: E731
    lost = integrate_disk(pushed, aspect=lobe_aspect(material), angles=2048)
    assert (undeformed - deformed) == pytest.approx(lost, abs=2e-4 * undeformed)
    # Measured loss relative to the undeformed lobe at |Δ| = 0.05 / 0.4 / 0.8: AS 1e-16 /
    # 1.7e-5 / 6.4 % (0.061 of 0.953), Ward 0 / 4e-10 / 5.5 %, GGX (whose tail reaches the
    # rim) 1.6e-4 / 1.3 % / 12.3 %. The bound is the measured value rounded up, so a warp
    # that loses more mass than the forward map explains fails.
    bound = {"ashikhmin-shirley": 0.07, "ward": 0.06, "ggx": 0.13}[material.distribution]
    assert lost <= bound * undeformed


def test_linear_deformation_keeps_projected_integral_without_flag():
    """DESIGN §4: the linear warp keeps ∫ D dA exactly for a point-symmetric lobe."""
    material = Material("ashikhmin-shirley", (10.0, 100.0))
    undeformed, _ = energy(material, mode="none")
    deformed, _ = energy(material, delta_at(0.6), "linear", False)
    assert deformed == pytest.approx(undeformed, rel=1e-10)


def test_deformed_distribution_hard_cases(no_warnings):
    d = lambda p: d_ashikhmin_shirley(p, 1e5, 1e5)  # noqa: E731
    delta = delta_at(0.99)
    h = np.array([lift(delta), [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.6, -0.8], [np.nan, 0, 1]])
    for mode in ("none", "linear", "smooth"):
        for ec in (False, True):
            value = d_deformed(h, delta, d, mode, 0.3, ec)
            assert np.isfinite(value[:4]).all()
            assert value[3] == 0.0, "below the horizon D' = 0"
            assert np.isnan(value[4])
    peak = d(np.zeros(2))
    assert d_deformed(h[0], delta, d, "linear") == pytest.approx(peak), "C' maps to the peak"
    assert d_deformed(h[0], delta, d, "smooth") == pytest.approx(peak)


#: Worst float32 error of the stable unwarps (absolute, on the unit disk). Measured
#: with 2e5 points: 3e-8 at |Δ| = 0.05, 8e-8 at 0.5, 4.1e-7 at 0.99 (DESIGN §3 quotes
#: 2e-6 at the clamp for a float32 GPU implementation; numpy's float32 is tighter).
UNWARP_FLOAT32_ERROR = 5e-7


@pytest.mark.parametrize("mode", ["linear", "smooth"])
@pytest.mark.parametrize("exponents", [(10.0, 100.0), (1e3, 1e3), (1e5, 1e4)])
@pytest.mark.parametrize("magnitude", (0.05, 0.5, 0.99))
def test_float32_deformed_distribution(mode, exponents, magnitude, rng):
    """The unwarp in numpy float32 stays within UNWARP_FLOAT32_ERROR of float64, and D(U(h))
    in float32 within 1e-5 of float64 plus what that error costs a lobe this sharp.

    D is ill-conditioned in p for large exponents: a shift δp changes log D by
    |∇ log D| δp ≈ e |p| δp, which reaches 5e-4 for e = 1e5 at |Δ| = 0.99. That part
    is the problem's conditioning, not the implementation's, so the bound adds it.
    Inputs are the same float32 values in both runs; points sample the lobe around C'.
    """
    delta = delta_at(magnitude)
    width = 4.0 / np.sqrt(max(exponents))
    p = delta + disk_points(rng, 20_000, width)
    p = p[np.sum(p**2, -1) < 1.0]
    h32 = lift(p).astype(np.float32)
    d32 = delta.astype(np.float32)
    unwarp = unwarp_linear if mode == "linear" else unwarp_smooth
    u32, u64 = unwarp(h32, d32), unwarp(h32.astype(np.float64), d32.astype(np.float64))
    assert np.abs(u32 - u64).max() <= UNWARP_FLOAT32_ERROR
    ex, ey = exponents
    got = d_ashikhmin_shirley(u32, np.float32(ex), np.float32(ey))
    assert got.dtype == np.float32
    want = d_ashikhmin_shirley(u64, ex, ey)
    mask = want > 1e-3 * want.max()
    grad_log_d = np.hypot(ex * u64[:, 0], ey * u64[:, 1])   # |∇ log D| to first order
    rel = np.abs(got[mask] - want[mask]) / want[mask]
    assert (rel <= 1e-5 + grad_log_d[mask] * UNWARP_FLOAT32_ERROR).all(), rel.max()


def test_flagged_smooth_ggx_solid_angle_integral_diverges_and_projected_converges():
    """Spec §3.5, §3.6: GGX × smooth × flag has ∫D′dA finite but ∫D′dω infinite (log at the rim).

    Refining the radial resolution next to the rim by 4 geometric panels (each halves the
    rim substitution's 1 − v, so the distance left to the rim shrinks 256-fold) adds the same
    amount to ∫D′dω each time (the signature of ∫dz/z; measured +0.0737 per step at |Δ| = 0.4)
    while ∫D′dA does not move. (Beyond ~18 panels float64 can no longer place nodes closer to
    the rim.) The table once printed 2.54378 for this cell, the value of
    the quadrature's cut-off, not of the integral. Ashikhmin–Shirley e = (10, 100) vanishes at
    the rim, so its flagged smooth ∫D′dω converges under the same refinement.
    """
    from burnish.conformance.model.energy import solid_angle_diverges

    as_material, _, ggx = table_materials()
    delta = delta_at(0.4, np.radians(30))
    coarse = energy(ggx, delta, "smooth", True, angles=256, rim_panels=6, finite_only=False)
    fine = energy(ggx, delta, "smooth", True, angles=256, rim_panels=10, finite_only=False)
    finer = energy(ggx, delta, "smooth", True, angles=256, rim_panels=14, finite_only=False)
    assert abs(finer[0] - fine[0]) < 1e-8 * fine[0]                    # ∫D′dA converged
    step1, step2 = fine[1] - coarse[1], finer[1] - fine[1]
    # A convergent integral's increments would shrink geometrically; these stay equal (1 %).
    assert step1 > 0.03 * coarse[1] and abs(step2 - step1) < 0.01 * step1, (coarse, fine, finer)
    assert solid_angle_diverges(ggx, delta, "smooth", True)
    assert energy(ggx, delta, "smooth", True, angles=256)[1] == np.inf
    as_coarse = energy(as_material, delta, "smooth", True, angles=256, rim_panels=6)
    as_fine = energy(as_material, delta, "smooth", True, angles=256, rim_panels=14)
    assert abs(as_fine[1] - as_coarse[1]) < 1e-6 * as_coarse[1]
    assert not solid_angle_diverges(as_material, delta, "smooth", True)
    assert not solid_angle_diverges(ggx, delta, "linear", True) and not solid_angle_diverges(ggx, delta, "smooth", False)
