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
ENVIRONMENT_ONLY = [c for c in CASES if c.monte_carlo and not c.data["lights"] and c.id not in VIEWER_ENVIRONMENT_BIAS]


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


@pytest.mark.parametrize("mutant", [m for m in ALL_MUTANTS if m.environment], ids=lambda m: m.name)
def test_planted_bug_fails_an_environment_only_case(mutant):
    assert len(ENVIRONMENT_ONLY) >= 4
    assert _first_failure(mutant, ENVIRONMENT_ONLY), (
        f"mutant {mutant.name} changes environment shading yet passes every environment-only case")
