"""The reference renderer's adaptive pass (``render(..., refine=...)``) and the conformance
runner's rule for it (``references.refine_rule``).

Scene: the flat quad of test_reference_montecarlo (orthographic view from 50° above its plane)
with a narrow anisotropic Ashikhmin–Shirley metal under a noisy sky (independent gamma-distributed
texels), so that the estimate's variance differs from pixel to pixel; 12 × 12 pixels, 2 × 2 rays
each, 64 samples per pixel.
"""

from __future__ import annotations

import numpy as np
import pytest

from burnish.conformance.reference import render
from burnish.conformance.reference.render import MAX_REFINE_SCALE, ReferenceImage
from burnish.conformance.runner.compare import BACKGROUND, EDGE, INTERIOR
from burnish.conformance.runner.references import ADAPTIVE_INTERIOR_SHARE, ADAPTIVE_NOISE_SHARE, refine_rule
from burnish.scene.model import Environment, Material, ScratchedAnisotropy

from .test_reference_montecarlo import quad_scene, view_camera

SIZE = 12
SAMPLES = 64


def noisy_scene():
    rng = np.random.default_rng(11)
    sky = rng.gamma(0.5, 2.0, (16, 32, 3)).astype(np.float32)
    material = Material(base_color=(0.9, 0.8, 0.7, 1.0), metallic=1.0, roughness=0.5,
                        scratched=ScratchedAnisotropy(distribution="ashikhmin-shirley", exponents=(200.0, 20.0)))
    return quad_scene(material, Environment(image=sky))


def draw(refine=None, workers=1, seed=5):
    return render(noisy_scene(), camera=view_camera(50.0), size=(SIZE, SIZE), supersample=2, env_samples=SAMPLES,
                  seed=seed, workers=workers, refine=refine)


def checkerboard(scale):
    """A refine rule: ``scale`` on the pixels of one checkerboard colour, 1 on the others."""
    def rule(first):
        jj, ii = np.indices(first.radiance.shape[:2])
        return np.where((ii + jj) % 2 == 0, scale, 1).astype(np.int64)
    return rule


def test_scale_one_everywhere_leaves_the_first_pass_bit_for_bit():
    plain, ones = draw(), draw(refine=lambda first: np.ones(first.radiance.shape[:2], np.int64))
    for name in ("radiance", "variance", "plain_variance", "coverage"):
        np.testing.assert_array_equal(getattr(plain, name), getattr(ones, name), err_msg=name)
    assert ones.metadata["refined"] is None


def test_refined_pixels_are_fresh_estimates_at_the_scaled_samples():
    """Scale 8 on half of the pixels: there the estimate is a new one (it differs from the first
    pass by what both variances predict: the RMS of the z-scores within 0.6–1.6 over 216 pixel
    channels), its variance is at most about an eighth (median ratio ≤ 0.2; randomized QMC may
    converge faster than 1/N, measured 0.078), and the stored plain variance, brought to the
    nominal samples, stays that of the first pass (plain Monte Carlo variance is exactly 1/N:
    median ratio within 0.6–1.6); the other pixels are the first pass's, bit for bit."""
    first, refined = draw(), draw(refine=checkerboard(8))
    jj, ii = np.indices((SIZE, SIZE))
    chosen = (ii + jj) % 2 == 0
    assert refined.metadata["refined"] == {"8": int(chosen.sum())}
    np.testing.assert_array_equal(refined.radiance[~chosen], first.radiance[~chosen])
    np.testing.assert_array_equal(refined.variance[~chosen], first.variance[~chosen])
    a, b = first.radiance[chosen], refined.radiance[chosen]
    assert not np.array_equal(a, b)
    z = (b - a) / np.sqrt(first.variance[chosen] + refined.variance[chosen])
    assert 0.6 <= float(np.sqrt(np.mean(z * z))) <= 1.6
    assert 0.0 < float(np.median(refined.variance[chosen] / first.variance[chosen])) <= 0.2
    assert 0.6 <= float(np.median(refined.plain_variance[chosen] / first.plain_variance[chosen])) <= 1.6


def test_refined_render_does_not_depend_on_the_workers():
    one, two = draw(refine=checkerboard(4), workers=1), draw(refine=checkerboard(4), workers=2)
    for name in ("radiance", "variance", "plain_variance"):
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name), err_msg=name)


@pytest.mark.parametrize("scales", [3, 0, 2 * MAX_REFINE_SCALE])
def test_refine_rejects_scales_that_are_not_powers_of_two_in_range(scales):
    with pytest.raises(ValueError, match="powers of two"):
        draw(refine=checkerboard(scales))


def test_refine_rejects_a_wrong_shape():
    with pytest.raises(ValueError, match="integer sample scales"):
        draw(refine=lambda first: np.ones((SIZE, SIZE + 1), np.int64))


class _Case:
    """The part of a conformance case the rule reads: its tolerance (interior 5 % of |r|)."""

    tolerance = {"parts": {"float32": {"abs": 0.0, "rel": 0.05}, "filtering": {"abs": 0.0, "rel": 0.0},
                           "edgeCoverage": {"abs": 0.0, "rel": 0.0},
                           "referenceNoise": {"k": 4.0, "candidateSamples": 1024}}}


def test_runner_rule_refines_by_need_and_leaves_the_neediest_share():
    """σ/budget q on a 50 × 40 interior ramp from 0.1 to 3: pixels at q ≤ 0.22 keep scale 1; the
    others get the power of two that brings q to 0.22 or below, up to the 92nd percentile of need
    (beyond it: scale 1, they would cost the most); background pixels are never refined."""
    h, w = 40, 50
    q = np.linspace(0.1, 3.0, h * w).reshape(h, w)
    radiance = np.ones((h, w, 3))
    variance = np.repeat((q * 0.05)[..., None] ** 2, 3, axis=-1)   # σ = q × the 5 % budget
    coverage = np.full((h, w), INTERIOR, np.uint8)
    coverage[0, :5] = BACKGROUND
    coverage[1, :5] = EDGE
    first = ReferenceImage(radiance, variance, coverage, {}, variance.copy())
    scale = refine_rule(_Case())(first)
    assert scale.dtype == np.int64 and np.all((scale & (scale - 1)) == 0)
    assert np.all(scale[coverage == BACKGROUND] == 1)
    need = (q / ADAPTIVE_NOISE_SHARE) ** 2
    limit = np.quantile(need[coverage == INTERIOR], ADAPTIVE_INTERIOR_SHARE)
    chosen = (need > 1) & (need <= limit) & (coverage != BACKGROUND)
    assert np.all(scale[~chosen] == 1)
    after = q[chosen] / np.sqrt(scale[chosen])
    capped = scale[chosen] == MAX_REFINE_SCALE
    assert np.all(after[~capped] <= ADAPTIVE_NOISE_SHARE * (1 + 1e-12))
    assert np.all(scale[chosen][~capped] < 2 * need[chosen][~capped])     # the smallest power of two that does


def test_sample_counts_of_a_refined_reference():
    """The noise table's mean samples and refined share: 100 pixels at a nominal 1024, 10 of them at
    8 × and 5 at 64 ×: (85 + 80 + 320) / 100 × 1024, 15 %."""
    from burnish.conformance.runner.noise import sample_counts

    mean, share = sample_counts({"spp": 1024, "refined": {"8": 10, "64": 5}}, 100)
    assert mean == pytest.approx(1024 * (85 + 80 + 320) / 100) and share == pytest.approx(0.15)
    assert sample_counts({"spp": 1024, "refined": None}, 100) == (1024.0, 0.0)


def test_stored_environment_references_meet_the_noise_aim_at_the_90th_percentile():
    """conformance/README.md's aim for the stored references: σ_ref at most ¼ of the budget without
    its noise part at the 90th percentile of every environment case's interior (the adaptive pass
    aims at 0.22 for the 92 % of pixels that need the fewest samples)."""
    from burnish.conformance.runner.noise import noise_table

    rows = noise_table()
    assert len(rows) >= 25
    missed = {cid: round(p90, 3) for cid, _, _, _, _, p90, _, _ in rows if not p90 <= 0.25}
    assert not missed, missed
