"""The reference's random numbers (conformance/reference/sequences.py): Sobol' points with random
digital shifts in independent replicates."""

import numpy as np
import pytest

from burnish.conformance.reference.sequences import (REPLICATES, replicate_variance, replicated_uniforms,
                                                      replicates_for, samples_per_ray, sobol_points)


def test_sobol_points_are_joe_kuo_sobol():
    """The first 2^k points are, as a set, SciPy's unscrambled Sobol' points (Joe & Kuo's direction
    numbers; SciPy orders them by Gray code, we by the index's bits)."""
    from scipy.stats import qmc

    for k in (3, 8, 12):
        ours = sobol_points(2 ** k).astype(np.float64) / 2.0 ** 32
        theirs = qmc.Sobol(d=6, scramble=False).random_base2(k)
        np.testing.assert_array_equal(ours[np.lexsort(ours.T[::-1])], theirs[np.lexsort(theirs.T[::-1])])


def _elementary_cells(points, a, b, k, bits=8):
    """Distinct cells of shape 2^-k × 2^-(bits−k) that the points' coordinates (a, b) occupy."""
    return len(np.unique((points[:, a] * 2 ** k).astype(int) * 2 ** (bits - k)
                         + (points[:, b] * 2 ** (bits - k)).astype(int)))


def test_points_are_stratified():
    """256 points: every coordinate puts one point in each of its 256 strata; the lobe's pair
    (the first two coordinates) is a (0, 8, 2)-net, one point in every elementary cell of area
    1/256 whatever its shape; the map's and the cosine pairs come close (at least 64 of the 256
    cells of each shape occupied; measured: 128 or 256)."""
    points = sobol_points(256).astype(np.float64) / 2.0 ** 32
    for a in range(6):
        assert len(np.unique((points[:, a] * 256).astype(int))) == 256
    assert all(_elementary_cells(points, 0, 1, k) == 256 for k in range(9))
    for a in (2, 4):
        assert min(_elementary_cells(points, a, a + 1, k) for k in range(9)) >= 64


def test_shifted_points_are_uniform_and_replicates_independent():
    rng = np.random.default_rng(4)
    u = replicated_uniforms(rng, 2000, 64)
    assert u.shape == (2000, 64, 6) and u.min() >= 0.0 and u.max() < 1.0
    # a digital shift makes each point uniform: over 2000 rays the first point's mean is 0.5 ± 0.02
    assert np.abs(u[:, 0].mean(axis=0) - 0.5).max() < 0.02
    # the first point of replicate 0 and of replicate 1 are independent: correlation ~ 0 (± 0.07)
    m = 64 // REPLICATES
    assert abs(np.corrcoef(u[:, 0, 0], u[:, m, 0])[0, 1]) < 0.07
    # within a replicate the points keep the net: its 8 first coordinates fall in 8 distinct strata
    assert all(len(np.unique((u[i, :m, 0] * m).astype(int))) == m for i in range(50))


def test_sample_counts_and_replicates():
    assert [samples_per_ray(k) for k in (1, 2, 3, 15, 16, 17, 256)] == [2, 2, 4, 16, 16, 24, 256]
    assert replicates_for(256) == REPLICATES and replicates_for(4) == 2
    with pytest.raises(ValueError):
        replicates_for(3)


def test_replicate_variance_is_the_spread_of_replicate_means():
    values = np.arange(32.0).reshape(2, 16, 1)          # 2 rays × 16 samples: R = 8 replicates of 2
    for ray in range(2):
        means = values[ray, :, 0].reshape(8, 2).mean(axis=1)
        assert replicate_variance(values)[ray, 0] == pytest.approx(means.var(ddof=1) / 8)
