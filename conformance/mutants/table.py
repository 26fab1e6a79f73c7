"""The table planted bug × cases failed (run by hand: ``python -m burnish.conformance.mutants.table``).

For every planted bug of :data:`~burnish.conformance.mutants.ALL_MUTANTS`: how many punctual cases
and how many environment cases (with ``--environment-only``: of them, the ones lit by the
environment alone) it fails, among the cases the unmodified viewer passes, and each (bug, case)
verdict with its interior fail share. Renders every bug on every case: tens of minutes on two
cores. ``--json FILE`` writes the measured table (``conformance/mutants/table.json`` is the
stored one), ``--markdown`` prints the rows of conformance/README.md's table, which
conformance/tests/test_mutant_table.py holds to the stored table and the bugs' named proof cases.

Examples::

    python -m burnish.conformance.mutants.table --environment-only --json conformance/mutants/table.json
    python -m burnish.conformance.mutants.table --environment-only --json conformance/mutants/table.json --resume
    python -m burnish.conformance.mutants.table --from conformance/mutants/table.json --markdown
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

#: Where the measured table is kept (the README's table is printed from it).
STORED = Path(__file__).with_name("table.json")


def measure(environment_only: bool, progress=None, known: dict | None = None, save=None, only=None) -> dict:
    """{"environmentOnly", "punctualCases", "environmentCases", "bugs": {name: {case: share or None}}}.

    A case's entry is its interior fail share when the bug fails it, None when the bug passes it;
    cases a bug cannot change (environment bugs on punctual cases) are left out of its row.
    known : a partial table of an interrupted run; its verdicts are kept, not rendered again.
    save : called with the table after every verdict (so an interrupted run can resume).
    only : names of the bugs to measure (default: all), e.g. to split the work between processes.
    Each bug's named proof cases are judged first.
    """
    from burnish.conformance.runner.cases import load_cases
    from burnish.conformance.runner.compare import compare
    from burnish.conformance.runner.references import load_reference
    from burnish.conformance.runner.viewer import VIEWER_ENVIRONMENT_BIAS

    from . import ALL_MUTANTS, candidate_function

    cases = [c for c in load_cases(twins=False) if c.id not in VIEWER_ENVIRONMENT_BIAS]
    punctual = [c for c in cases if not c.monte_carlo]
    environment = [c for c in cases if c.monte_carlo and (not environment_only or not c.data["lights"])]
    table = {"environmentOnly": environment_only, "punctualCases": [c.id for c in punctual],
             "environmentCases": [c.id for c in environment], "bugs": {}}
    known = (known or {}).get("bugs", {})
    for mutant in ALL_MUTANTS:
        if only and mutant.name not in only:
            continue
        render = candidate_function(mutant)
        row = table["bugs"][mutant.name] = {}
        judged = (punctual if mutant.punctual else []) + environment
        proofs = (mutant.punctual_proof, mutant.environment_proof)
        for case in sorted(judged, key=lambda c: c.id not in proofs):
            if case.id in known.get(mutant.name, {}):
                row[case.id] = known[mutant.name][case.id]
                continue
            ref = load_reference(case)
            result = compare(case.id, ref.radiance, render(case), ref.coverage, case.tolerance, ref.variance,
                             with_flip=False, candidate_variance=ref.candidate_variance(case.tolerance))
            row[case.id] = None if result.passed else round(result.stats.get("fail_share_interior", 1.0), 5)
            if progress:
                progress(mutant.name, case.id, row[case.id])
            if save:
                save(table)
        table["bugs"][mutant.name] = {c.id: row[c.id] for c in judged}   # in case order
    return table


def counts(table: dict, name: str) -> tuple[str, str]:
    """("failed/judged" over punctual cases or "—", the same over environment cases) of one bug."""
    row = table["bugs"][name]
    out = []
    for group in ("punctualCases", "environmentCases"):
        judged = [c for c in table[group] if c in row]
        out.append(f"{sum(row[c] is not None for c in judged)}/{len(judged)}" if judged else "—")
    return out[0], out[1]


def markdown_rows(table: dict) -> list[str]:
    """The README rows: bug, punctual failed, environment-only failed, the cases its tests render."""
    from . import ALL_MUTANTS

    rows = []
    for mutant in ALL_MUTANTS:
        punctual, environment = counts(table, mutant.name)
        proofs = " · ".join(f"`{case}`" for case in (mutant.punctual_proof, mutant.environment_proof) if case)
        if not mutant.environment:
            proofs += f" (no environment proof: {mutant.no_environment_proof})"
        rows.append(f"| `{mutant.name}` | {punctual} | {environment} | {proofs} |")
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    parser.add_argument("--environment-only", action="store_true",
                        help="judge environment cases lit by the environment alone (lights: false)")
    parser.add_argument("--json", type=Path, metavar="FILE", help="write the measured table here")
    parser.add_argument("--from", dest="source", type=Path, metavar="FILE",
                        help="print a stored table instead of measuring")
    parser.add_argument("--markdown", action="store_true", help="print the README's rows")
    parser.add_argument("--only", nargs="+", metavar="BUG", help="measure only these bugs (merge the files after)")
    parser.add_argument("--resume", action="store_true",
                        help="keep the verdicts already in the --json file (an interrupted run) and measure the rest")
    args = parser.parse_args(argv)
    if args.source:
        table = json.loads(args.source.read_text(encoding="utf-8"))
    else:
        def save(partial):
            if args.json:
                args.json.write_text(json.dumps(partial, indent=1) + "\n", encoding="utf-8")

        known = json.loads(args.json.read_text(encoding="utf-8")) if args.resume and args.json.is_file() else None
        table = measure(args.environment_only, known=known, save=save, only=args.only,
                        progress=lambda bug, case, share: print(f"{bug:30} {case:46} "
                                                                f"{'passes' if share is None else f'fails {share:.2%}'}",
                                                                file=sys.stderr, flush=True))
        save(table)
    if args.markdown:
        print("\n".join(markdown_rows(table)))
    else:
        for name in table["bugs"]:
            punctual, environment = counts(table, name)
            print(f"{name:32} punctual {punctual:>7}   environment{' only' if table['environmentOnly'] else ''} "
                  f"{environment:>7}")


if __name__ == "__main__":
    main()
