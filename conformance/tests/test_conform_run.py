"""Both directions of the budget: every planted bug fails the punctual case it names, and every bug
that changes environment shading fails the environment-only case (lights off) it names, while the
unmodified viewer passes both (that is test_conform_route's implementer's route). Needs GL (EGL;
CI installs Mesa).

Each bug names its proof cases (``punctual_proof``, ``environment_proof`` in
burnish.conformance.mutants, chosen from the measured table conformance/mutants/table.json, which
renders every bug on every case) and each test renders that one case: "fails its named case"
implies "fails at least one case", at a fraction of the cost of searching all of them (at the
viewer's MIS 512 default an environment render takes seconds on llvmpipe).
"""

import pytest

from burnish.conformance.mutants import ALL_MUTANTS, candidate_function
from burnish.conformance.runner.cases import load_cases
from burnish.conformance.runner.compare import compare
from burnish.conformance.runner.references import load_reference
from burnish.conformance.runner.viewer import VIEWER_ENVIRONMENT_BIAS

CASES = {c.id: c for c in load_cases(twins=False)}
PUNCTUAL = {i for i, c in CASES.items() if not c.monte_carlo}
ENVIRONMENT_ONLY = {i for i, c in CASES.items() if c.monte_carlo and not c.data["lights"] and i not in VIEWER_ENVIRONMENT_BIAS}


def test_every_planted_bug_names_proof_cases_of_the_right_kind():
    """No bug without its proofs: a punctual case for each bug that changes punctual shading, an
    environment-only case the viewer passes for each that changes environment shading, and a reason
    for each that cannot change it. No GL."""
    for mutant in ALL_MUTANTS:
        if mutant.punctual:
            assert mutant.punctual_proof in PUNCTUAL, f"{mutant.name}: punctual_proof {mutant.punctual_proof!r}"
        else:
            assert mutant.punctual_proof is None, mutant.name
        if mutant.environment:
            assert mutant.environment_proof in ENVIRONMENT_ONLY, (
                f"{mutant.name}: environment_proof {mutant.environment_proof!r} is not an environment-only case "
                f"the viewer passes ({sorted(ENVIRONMENT_ONLY)})")
        else:
            assert mutant.environment_proof is None and mutant.no_environment_proof, mutant.name


def _fails(mutant, case_id):
    case = CASES[case_id]
    ref = load_reference(case)
    result = compare(case.id, ref.radiance, candidate_function(mutant)(case), ref.coverage, case.tolerance,
                     ref.variance, with_flip=False, candidate_variance=ref.candidate_variance(case.tolerance))
    return not result.passed


@pytest.mark.parametrize("mutant", [m for m in ALL_MUTANTS if m.punctual], ids=lambda m: m.name)
def test_planted_bug_fails_its_punctual_case(mutant):
    assert _fails(mutant, mutant.punctual_proof), (
        f"mutant {mutant.name} passes {mutant.punctual_proof}: the budget is too loose there")


@pytest.mark.parametrize("mutant", [m for m in ALL_MUTANTS if m.environment], ids=lambda m: m.name)
def test_planted_bug_fails_its_environment_only_case(mutant):
    assert _fails(mutant, mutant.environment_proof), (
        f"mutant {mutant.name} changes environment shading yet passes {mutant.environment_proof}")
