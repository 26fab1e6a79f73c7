"""Both directions of the budget: every planted bug fails at least one case the unmodified viewer
passes, and every bug that changes environment shading fails at least one environment-only case
(lights off). The viewer passing every case is test_conform_route's implementer's route. Needs GL
(EGL; CI installs Mesa)."""

import pytest

from burnish.conformance.mutants import ALL_MUTANTS, MUTANTS, candidate_function
from burnish.conformance.runner.cases import load_cases
from burnish.conformance.runner.compare import compare
from burnish.conformance.runner.references import load_reference
from burnish.conformance.runner.viewer import VIEWER_ENVIRONMENT_BIAS

CASES = load_cases(twins=False)
PUNCTUAL = [c for c in CASES if not c.monte_carlo]
#: Cheapest first (pixels × sub-samples): a bug usually fails the first case it meets, and the
#: viewer's environment path (MIS, 512 samples) makes each render seconds on llvmpipe; the set of
#: cases judged is unchanged.
ENVIRONMENT_ONLY = sorted((c for c in CASES if c.monte_carlo and not c.data["lights"] and c.id not in VIEWER_ENVIRONMENT_BIAS),
                          key=lambda c: (c.size[0] * c.size[1] * c.data["supersample"] ** 2, c.id))


def _first_failure(mutant, cases):
    render = candidate_function(mutant)
    for case in cases:
        ref = load_reference(case)
        if not compare(case.id, ref.radiance, render(case), ref.coverage, case.tolerance, ref.variance,
                       with_flip=False).passed:
            return case.id
    return None


@pytest.mark.parametrize("mutant", MUTANTS, ids=lambda m: m.name)
def test_planted_bug_fails_a_punctual_case(mutant):
    assert _first_failure(mutant, PUNCTUAL), f"mutant {mutant.name} passes every punctual case: the budget is too loose"


#: Bugs that change environment shading but that no environment-only case proves yet. Strict
#: xfail: the test errors as soon as the proof goes through, so an entry cannot outlive its cause.
#: - dropped-clamp matters only where |Δ| reaches the clamp, i.e. in
#:   hard-delta-near-clamp-outdoor-env-only; the viewer passes that case since issue 14 (0.016 %
#:   of the interior failing), and so does the mutant (measured at the viewer's default): under
#:   the environment budget this case does not tell a clamped Δ from an unclamped one.
#: - missing-fresnel: every sample is a metal with a grey or white base colour (F0 ≥ 0.9), so
#:   Schlick's rise adds at most (1 − F0)(1 − VoH)⁵ ≈ 4 % even at the grazing view of
#:   hard-grazing-camera-outdoor-env-only (which it passes), below the 5 % estimator latitude; a
#:   case with a dielectric or a dark metal (issue 12 item 8, the coverage matrix) would prove it.
#: - lod-off-by-one changes filtered importance sampling only; the viewer's default environment
#:   path since issue 14 is multiple importance sampling with level-0 lookups (no LOD), so the
#:   cases, all rendered at the default, cannot see it.
ENVIRONMENT_PROOF_BLOCKED = {
    "lod-off-by-one": "the default environment path (MIS, level 0) has no LOD (issue 14)",
    "dropped-clamp": "hard-delta-near-clamp-outdoor-env-only does not show the clamp (passes with the mutant)",
    "missing-fresnel": "needs a low-F0 material under environment light only (issue 12 item 8)",
}


def _environment_params():
    for m in ALL_MUTANTS:
        if m.environment:
            blocked = ENVIRONMENT_PROOF_BLOCKED.get(m.name)
            yield pytest.param(m, id=m.name, marks=[pytest.mark.xfail(strict=True, reason=blocked)] if blocked else [])


@pytest.mark.parametrize("mutant", list(_environment_params()))
def test_planted_bug_fails_an_environment_only_case(mutant):
    assert len(ENVIRONMENT_ONLY) >= 6
    assert _first_failure(mutant, ENVIRONMENT_ONLY), (
        f"mutant {mutant.name} changes environment shading yet passes every environment-only case")
