"""How much of each environment case's budget its reference's own noise takes (run by hand:
``python -m burnish.conformance.runner.noise``).

Per environment case: the nominal samples per pixel of the stored reference, the mean over its
pixels once the adaptive pass has refined some (``refined`` in its metadata: pixels per sample
scale), the share of pixels refined, and over its interior pixels the ratio σ_ref / (the budget
without the ``referenceNoise`` part): its median, 90th and 99th percentiles, and the share of
pixels where it is at most ¼ (the aim of conformance/README.md).
"""

from __future__ import annotations

import argparse

import numpy as np


def sample_counts(metadata: dict, pixels: int) -> tuple[float, float]:
    """(mean samples per pixel, share of pixels refined) from a reference's metadata."""
    spp = int(metadata.get("spp", 0))
    refined = metadata.get("refined") or {}
    extra = sum((int(scale) - 1) * count for scale, count in refined.items())
    return spp * (1.0 + extra / pixels), sum(refined.values()) / pixels


def noise_table(pattern=None):
    """[(case id, spp, mean spp, share refined, p50, p90, p99, share ≤ ¼)] for the environment
    cases matching ``pattern`` (not those at a distance, judged by box means)."""
    from .budget import noise_share
    from .cases import load_cases
    from .compare import EDGE, INTERIOR
    from .references import load_reference

    rows = []
    for case in load_cases(pattern, twins=False):
        # A case at a distance is judged by the means of 16 × 16-pixel boxes, not pixel by pixel: its
        # reference noise there is about a sixteenth of a pixel's, and a pixel's σ_ref / budget says
        # nothing of it (conformance/tests/test_conform_distance.py judges those cases).
        if not case.monte_carlo or case.at_distance:
            continue
        ref = load_reference(case)
        q = noise_share(ref.radiance, ref.variance, case.tolerance, ref.coverage == EDGE).max(axis=-1)
        q = q[ref.coverage == INTERIOR]
        mean_spp, refined = sample_counts(ref.metadata, ref.coverage.size)
        rows.append((case.id, int(ref.metadata.get("spp", 0)), mean_spp, refined,
                     *np.percentile(q, [50, 90, 99]).tolist(), float(np.mean(q <= 0.25))))
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m burnish.conformance.runner.noise",
        description="How much of each environment case's budget its stored reference's own Monte Carlo "
                    "noise takes (conformance/README.md aims at ≤ ¼).",
        epilog="example:\n  python -m burnish.conformance.runner.noise 'fig15*'   the fig15 environment cases",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", nargs="?", metavar="GLOB", help="case ids to report (default: every case)")
    rows = noise_table(parser.parse_args(argv).cases)
    print(f"{'case':44} {'spp':>5} {'mean':>6} {'refined':>8} {'p50':>6} {'p90':>6} {'p99':>6} {'≤ ¼':>6}"
          "   (σ_ref / budget without noise)")
    for cid, spp, mean_spp, refined, p50, p90, p99, share in rows:
        print(f"{cid:44} {spp:5d} {mean_spp:6.0f} {refined:8.1%} {p50:6.3f} {p90:6.3f} {p99:6.3f} {share:6.1%}")


if __name__ == "__main__":
    main()
