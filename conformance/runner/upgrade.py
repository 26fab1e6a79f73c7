"""Case files from the old tolerance format (measured ``interior``/``edge``/``zScore``/``flip``
bounds and a ``measured`` block) to the budget format of :mod:`.budget`, with the standard parts
and their reasons (run by hand: ``python -m burnish.conformance.runner.upgrade conformance/cases/X.json …``).

A case whose numbers should differ from the standard parts (a region judged by its mean, a
larger filtering latitude for 8-bit maps) is edited by hand afterwards, with the reason beside
the number. Files already in the budget format are left as they are.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

FLOAT32 = {"abs": 5e-4, "rel": 2e-3, "reason": (
    "spec §6.3: D within 1e-5 relative, the unwarps within 2e-6 absolute, so D(U(h)) within 1e-5 + |∇log D|·δp "
    "(≤ 5e-4 at e = 1e5, |Δ| = 0.99); a rasterizer's float32 positions, normals and tangents move h by ~1e-6 rad "
    "more, the same conditioning again: 2e-3 relative is 4× their sum; 5e-4 absolute for pixels near black, where "
    "a relative bound means nothing (1e-5 of the brightest highlights, ~60)")}
FILTERING = {"abs": 0.0, "rel": 3e-3, "reason": (
    "§6.5 bilinear filtering carried out with 8 fractional bits of the texel weights (what GL implementations "
    "provide; llvmpipe: 8): a weight is off by up to 1/512, so a filtered value by 1/512 of the step between "
    "neighbouring texels; through base colour that is ≤ 0.2 % of the pixel, through the scratch map's Δ it moves "
    "the lobe by as much again on the cases' exponents: 3e-3 relative")}
ESTIMATOR = {"abs": 0.0, "rel": 0.05, "reason": (
    "the contract leaves the estimator of the environment integral free (Monte Carlo, filtered importance "
    "sampling, prefiltering) as long as its bias stays within 5 % of the pixel: what an engine can reach with "
    "filtered importance sampling at a few hundred samples on the cases' lobes (Křivánek & Colbert 2008); a split-"
    "sum prefiltered approximation on anisotropic, deformed lobes does not")}
NOISE = {"k": 4.0, "candidateSamples": 1024, "reason": (
    "z-test on both images' Monte Carlo noise: k = 4 per channel on √(var_ref + var_cand), var_ref the variance of "
    "the reference's randomized quasi-Monte Carlo estimate (ID.variance.exr), var_cand that of a plain Monte Carlo "
    "estimate with the reference's strategies at candidateSamples = 1024 samples per pixel (ID.plain-variance.exr, "
    "scaled from the reference's samples: the noise allowed an engine with that budget, whatever the reference's own "
    "convergence; a deterministic candidate's bias is covered by environmentEstimator): a Gaussian "
    "4σ test rejects 6e-5 of the channels by chance")}

def edge_coverage(n):
    return {"abs": 1e-2, "rel": round(1.0 / (n * n), 4), "reason": (
        f"edge pixels only: one of the N² = {n * n} sub-samples on the other side of a silhouette (a rasterizer's "
        "tie rules and float32 edge functions against a float64 ray cast) moves the pixel by up to 1/N² of the "
        f"contrast across the edge: {1 / (n * n):.4g} of the reference, plus 1e-2 for a dark pixel beside a bright one")}

def fail_share(mc):
    if mc:
        return {"interior": 0.005, "edge": 0.02, "reason": (
            "isolated pixels may fail, a bug fails regions: 0.5 % of interior pixels for Monte Carlo noise heavier "
            "tailed than the 4σ test assumes (a small bright source seen through a sharp lobe), 2 % of edge pixels "
            "for sub-samples that straddle an edge and also carry noise")}
    return {"interior": 0.001, "edge": 0.01, "reason": (
        "isolated pixels may fail, a bug fails regions: 0.1 % of interior pixels for float32 ties (a sample exactly "
        "on a texel or a lobe's cut-off), 1 % of edge pixels for sub-samples that land exactly on an edge")}



def budget(case: dict) -> dict:
    """The standard budget of a case (its supersampling and whether an environment lights it)."""
    mc = case["environment"] is not None
    parts = {"float32": FLOAT32, "filtering": FILTERING}
    if mc:
        parts["environmentEstimator"] = ESTIMATOR
        parts["referenceNoise"] = NOISE
    parts["edgeCoverage"] = edge_coverage(case["supersample"])
    return {"parts": parts, "failShare": fail_share(mc)}


def upgrade(path: Path) -> bool:
    """Rewrite ``path`` in the budget format; False when it already is."""
    data = json.loads(Path(path).read_text())
    if "parts" in data.get("tolerance", {}):
        return False
    data["tolerance"] = budget(data)
    data.pop("measured", None)
    Path(path).write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
    return True


def main(argv=None):
    for name in (sys.argv[1:] if argv is None else argv):
        print(f"{name}: {'upgraded' if upgrade(Path(name)) else 'already a budget'}")


if __name__ == "__main__":
    main()
