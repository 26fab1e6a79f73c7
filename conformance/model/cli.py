"""``burnish model``: reports of the float64 reference model (energy table, test vectors)."""

from __future__ import annotations

import argparse
import json
import math

from burnish.errors import CheckFailed

ENERGY_EPILOG = """\
The table integrates the deformed distribution D' over the hemisphere, for the
three distributions with matched highlight widths (e = (10, 100), α = sqrt(2/(e+2))),
Δ at 30° from the tangent, each deformation mode, with and without the
energy-conserving flag. "smooth-exact" is the non-normative exact inverse of eq. 4.
Ratios are to the undeformed lobe. ∫D′dω of GGX under the flagged smooth mode is
infinite (its factor grows like 1/h_z at the rim, where GGX does not vanish) and is
printed as "diverges".

examples:
  burnish model energy
  burnish model energy --json > energy.json
"""

VECTORS_EPILOG = """\
examples:
  burnish model vectors --check     exit 1 if conformance/vectors/brdf.json is stale
  burnish model vectors             rewrite it from the reference model
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "model",
        help="reference-model reports: energy table, test vectors",
        description="Reports computed by the float64 reference model (conformance/model).",
    )
    sub = parser.add_subparsers(title="model commands", metavar="WHAT", required=True)
    energy = sub.add_parser("energy", help="print the energy table ∫D'(h·n)dω and ∫D'dω",
                            description="Print the energy table of the deformed MDF.",
                            epilog=ENERGY_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    energy.add_argument("--json", action="store_true", help="print the rows as JSON instead")
    energy.set_defaults(func=_energy)
    vectors = sub.add_parser("vectors", help="write or check conformance/vectors/brdf.json",
                             description="Write the float64 test vectors (or check they are current).",
                             epilog=VECTORS_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    vectors.add_argument("--check", action="store_true", help="compare instead of writing")
    vectors.add_argument("-o", "--output", help="write here instead of the stored file")
    vectors.set_defaults(func=_vectors)


def _energy(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from burnish.conformance.model.energy import TABLE_DELTAS, energy_table

    total = 3 * 3 * 2 * len(TABLE_DELTAS)
    with tqdm(total=total, desc="integrating", unit="row", disable=args.json or None, leave=False) as bar:
        rows = energy_table(progress=bar.update)
    if args.json:
        # JSON has no infinity: a divergent ∫D′dω is null, with solid_diverges true.
        for row in rows:
            row["solid_diverges"] = not math.isfinite(row["solid"])
            if row["solid_diverges"]:
                row["solid"] = row["solid_ratio"] = None
        print(json.dumps(rows, indent=1, allow_nan=False))
        return 0
    print("Energy of the deformed MDF D' (float64 quadrature, burnish reference model)")
    header = f"{'distribution':<18} {'params':<14} {'mode':<13} {'|Δ|':>5} {'EC':>3}  " \
             f"{'∫D′(h·n)dω':>11} {'ratio':>8}  {'∫D′dω':>9} {'ratio':>8}"
    print(header)
    print("-" * len(header))
    previous = None
    for row in rows:
        key = (row["distribution"], row["mode"], row["energy_conserving"])
        if previous is not None and key != previous:
            print()
        previous = key
        params = "(" + ", ".join(f"{x:.3g}" for x in row["params"]) + ")"
        if math.isfinite(row["solid"]):
            solid = f"{row['solid']:>9.6f} {row['solid_ratio']:>8.5f}"
        else:
            solid = f"{'diverges':>9} {'(log)':>8}"
        print(f"{row['distribution']:<18} {params:<14} {row['mode']:<13} {row['delta']:>5.2f} "
              f"{'yes' if row['energy_conserving'] else 'no':>3}  {row['projected']:>11.6f} "
              f"{row['projected_ratio']:>8.5f}  {solid}")
    if any(not math.isfinite(row["solid"]) for row in rows):
        print("\n∫D′dω diverges logarithmically for the flagged smooth mode where D does not vanish at the rim "
              "(GGX): its factor grows like 1/h_z (spec §3.5); ∫D′(h·n)dω stays finite.")
    return 0


def _vectors(args: argparse.Namespace) -> int:
    from burnish.conformance import testvectors

    if args.check:
        path = args.output or testvectors.VECTORS_PATH
        try:
            with open(path, encoding="utf-8") as handle:
                stored = json.load(handle)
        except FileNotFoundError:
            raise CheckFailed(f"{path}: missing; run `burnish model vectors` to write it") from None
        problems = testvectors.compare(stored, testvectors.build_vectors())
        if problems:
            for line in problems[:20]:
                print(line)
            raise CheckFailed(f"{path}: {len(problems)} values differ from the reference model; "
                              "run `burnish model vectors` and commit the result with the reason")
        print(f"{path}: current")
        return 0
    count = testvectors.write_vectors(args.output or testvectors.VECTORS_PATH)
    print(f"wrote {count} cases to {args.output or testvectors.VECTORS_PATH}")
    return 0
