"""The cases at a distance (issue 15 item 4; conformance/runner/distance.py): valid budgets whose
boxes tile the image, stored footprint-average references made at their stated ray count, and
discrimination: mipmapped Δ (what every engine does today) and the planted far field without
its covariance fail every case, while the reference viewer's far field passes both. GL tests need
EGL (CI installs Mesa)."""

import json

import numpy as np
import pytest

from burnish.conformance.runner.compare import compare
from burnish.conformance.runner.distance import load_distance_cases
from burnish.conformance.runner.references import is_current, load_reference, reference_paths

CASES = load_distance_cases()

#: Measured with the two-part far field (flat core + the rest as a line and a halo, scaled by the
#: smooth unwarp's mass ratio, spec §4.10 eq. (F11)–(F15)): boxes outside the budget, of 16, and the
#: range of the box means' relative error, mipmapped Δ for comparison. Studio: 0 of 16, −21 % … +13 %
#: within its Monte Carlo budget (mip: 16, −99 % … −40 %). Punctual: 0 of 16, −7.5 % … +7.0 % (mip: 15,
#: −98 % … +78 %); before the halo, with the rest as two lines turned about Σ's major axis, 6 of 16
#: failed where the light is seen in the lobe's tail (the left column, +23 % … +40 %): a Gaussian across
#: the scratches' line is too bright a little way out, where a footprint's Δ is peaked with heavy
#: tails (`python -m burnish.viewer.tradeoff.footprint_models --decompose`: the footprint's own Δ
#: through the far field's warp keeps all 16 boxes within −6 % … 0 %, so the error was the model of
#: Δ's distribution, not the warp).


def _render(case, scratch_filter, farfield_taps=1):
    """The viewer's image of ``case`` with one scratch filter ("farfield", "mip", "base"), 1 sample a
    pixel (the far field with ``farfield_taps`` × ``farfield_taps`` moment lookups)."""
    from burnish.viewer.camera import choose_view
    from burnish.viewer.renderer import Renderer, RenderSettings, headless_context

    scene = case.scene()
    width, height = case.size
    settings = RenderSettings(width, height, supersample=case.data["supersample"], scratch_filter=scratch_filter,
                              farfield_taps=farfield_taps,
                              samples=case.data.get("viewer", {}).get("samples", 256),
                              use_environment=scene.environment is not None)
    renderer = Renderer(headless_context(), scene)
    try:
        return renderer.render(choose_view(scene, width / height, case.data["camera"]), settings)[..., :3].copy()
    finally:
        renderer.release()


def _judge(case, image):
    ref = load_reference(case)
    return compare(case.id, ref.radiance, image, ref.coverage, case.tolerance, ref.variance, with_flip=False,
                   candidate_variance=ref.candidate_variance(case.tolerance))


def test_distance_cases_have_a_footprint_and_boxes_that_tile_the_image():
    """Each case says its reference ray count and why; its regions cover every pixel exactly once,
    so no pixel is judged alone against a footprint average it cannot reproduce pixel by pixel."""
    from burnish.conformance.runner.budget import missing_parts

    assert len(CASES) >= 2 and any(c.monte_carlo for c in CASES) and any(not c.monte_carlo for c in CASES)
    for case in CASES:
        footprint = case.data["footprint"]
        assert footprint["referenceSupersample"] >= 16 and len(footprint["reason"]) >= 40
        assert not missing_parts(case.tolerance, case.monte_carlo)
        width, height = case.size
        cover = np.zeros((height, width), int)
        for region in case.tolerance["regions"]:
            x0, y0, x1, y1 = region["box"]
            cover[y0:y1, x0:x1] += 1
            assert len(region["reason"]) >= 40
        assert np.all(cover == 1), case.id


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_distance_reference_is_the_footprint_average_at_its_ray_count(case):
    paths = reference_paths(case.id)
    meta = json.loads(paths["metadata"].read_text())
    assert meta["renderer"] == "burnish.conformance.reference" and meta["case"] == case.id
    assert meta["supersample"] == case.data["footprint"]["referenceSupersample"]
    assert paths["variance"].is_file() == case.monte_carlo
    assert is_current(case), "stale reference: python -m burnish.conformance.runner.distance"


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_mipmapped_delta_fails_the_distance_case(case):
    """Today's trilinear-filtered Δ (the mean Δ over the footprint) loses the scratches' spread."""
    result = _judge(case, _render(case, "mip"))
    assert not result.passed and any(r.startswith("region") for r in result.reasons)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_far_field_without_covariance_fails_the_distance_case(case):
    from burnish.conformance.mutants import candidate_function
    from burnish.conformance.mutants.distance import FARFIELD_WITHOUT_COVARIANCE

    assert not _judge(case, candidate_function(FARFIELD_WITHOUT_COVARIANCE)(case)).passed


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_viewer_far_field_passes_the_distance_case(case):
    """The viewer by the route (render_case: its default scratch filter, the far field)."""
    from burnish.conformance.runner.viewer import render_case

    result = _judge(case, render_case(case))
    assert result.passed, result.reasons


def test_far_field_taps_bring_the_studio_case_closer_to_its_footprint_average():
    """The far field's 2 × 2 moment lookups (spec eq. (F10)) give the moments the pixel box's shape:
    against the stored footprint average of the 8 : 1 studio case, per-pixel relative L1 fell from
    0.339 (one lookup) to 0.312 (measured on llvmpipe, viewer at the case's 512 samples); 0.335 and
    0.307 since eq. (F15), 0.335 and 0.315 since the halo of eq. (F14). Both pass the case. 0.95 ×
    keeps the order with room for another GL's rounding and the viewer's noise."""
    case = next(c for c in CASES if c.id == "minification-8to1-studio-env-only")
    reference = load_reference(case).radiance
    errors = {}
    for taps in (1, 2):
        image = _render(case, "farfield", farfield_taps=taps)
        assert _judge(case, image).passed, f"{taps} × {taps} taps"
        errors[taps] = float(np.abs(image - reference).sum() / np.abs(reference).sum())
    assert errors[2] <= 0.95 * errors[1], errors
