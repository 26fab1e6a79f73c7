"""The planted-bug table of conformance/README.md is the measured one, and the measured one is current.

conformance/mutants/table.json is what ``python -m burnish.conformance.mutants.table
--environment-only --json …`` measured (every bug rendered on every case). This test holds the
README's rows to it (``--markdown`` prints them), holds it to the bugs and cases that exist now
(a bug added or renamed, or a measured case removed, fails here until the table is measured
again), and checks that each bug's named proof case is one the table saw it fail. No GL: the
renders behind the proofs are test_conform_run's.
"""

import json

from burnish.conformance.mutants import ALL_MUTANTS
from burnish.conformance.mutants.table import STORED, markdown_rows
from burnish.conformance.runner.cases import ROOT, load_cases

README = ROOT / "conformance" / "README.md"
TABLE = json.loads(STORED.read_text(encoding="utf-8"))


def _readme_rows():
    section = README.read_text(encoding="utf-8").split("## Proving that the budget discriminates", 1)[1]
    section = section.split("\n## ", 1)[0]
    return [line.strip() for line in section.splitlines() if line.startswith("| `")]


def test_readme_table_is_the_stored_measurement():
    assert _readme_rows() == markdown_rows(TABLE), (
        "conformance/README.md's planted-bug table differs from conformance/mutants/table.json: paste the output of "
        "`python -m burnish.conformance.mutants.table --from conformance/mutants/table.json --markdown`")


def test_stored_measurement_covers_every_bug_and_existing_cases():
    """Every bug is in the table, and every case it judged still exists as the same kind (a case
    added later, e.g. by another issue, is not in the counts until the table is measured again)."""
    assert list(TABLE["bugs"]) == [m.name for m in ALL_MUTANTS], "the planted bugs changed: measure the table again"
    cases = {c.id: c for c in load_cases(twins=False)}
    assert TABLE["environmentOnly"]
    for case in TABLE["punctualCases"]:
        assert case in cases and not cases[case].monte_carlo, f"{case}: gone or no longer punctual"
    for case in TABLE["environmentCases"]:
        assert case in cases and cases[case].monte_carlo and not cases[case].data["lights"], (
            f"{case}: gone or no longer environment-only")
    for mutant in ALL_MUTANTS:
        assert set(TABLE["bugs"][mutant.name]) <= set(TABLE["punctualCases"]) | set(TABLE["environmentCases"])


def test_named_proofs_are_failures_the_table_measured():
    for mutant in ALL_MUTANTS:
        row = TABLE["bugs"][mutant.name]
        for case in (mutant.punctual_proof, mutant.environment_proof):
            if case is not None:
                assert row.get(case) is not None, f"{mutant.name}: the table saw it pass {case}, its named proof"
