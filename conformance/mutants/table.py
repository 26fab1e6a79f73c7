"""The table planted bug × cases failed (run by hand: ``python -m burnish.conformance.mutants.table``).

For every mutant: how many punctual cases and how many environment cases (of them, lit by the
environment only) it fails, among the cases the unmodified viewer passes. Renders every mutant on
every case: minutes. ``--environment-only`` limits the environment column to ``lights: false``.
"""

from __future__ import annotations

import argparse


def main(argv=None):
    from burnish.conformance.runner.cases import load_cases
    from burnish.conformance.runner.compare import compare
    from burnish.conformance.runner.references import load_reference
    from burnish.conformance.runner.viewer import VIEWER_ENVIRONMENT_BIAS

    from . import ALL_MUTANTS, candidate_function

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--environment-only", action="store_true")
    args = parser.parse_args(argv)
    cases = [c for c in load_cases(twins=False) if c.id not in VIEWER_ENVIRONMENT_BIAS]
    punctual = [c for c in cases if not c.monte_carlo]
    environment = [c for c in cases if c.monte_carlo and (not args.environment_only or not c.data["lights"])]
    refs = {c.id: load_reference(c) for c in cases}
    print(f"{'planted bug':30} {'punctual failed':>16} {'environment failed':>19} {'env-only failed':>16}")
    for mutant in ALL_MUTANTS:
        render = candidate_function(mutant)
        failed = {}
        for group, members in (("punctual", punctual if mutant.punctual else []), ("environment", environment)):
            failed[group] = [c for c in members if not compare(c.id, refs[c.id].radiance, render(c), refs[c.id].coverage,
                                                               c.tolerance, refs[c.id].variance, with_flip=False).passed]
        only = [c for c in failed["environment"] if not c.data["lights"]]
        n_only = sum(1 for c in environment if not c.data["lights"])
        print(f"{mutant.name:30} {len(failed['punctual']):>7}/{len(punctual) if mutant.punctual else 0:<8} "
              f"{len(failed['environment']):>9}/{len(environment):<9} {len(only):>7}/{n_only:<8}", flush=True)


if __name__ == "__main__":
    main()
