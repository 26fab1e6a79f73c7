"""Stored references (``conformance/references/``): reading them and making them.

Each case ``ID`` has ``ID.exr`` (linear radiance, RGB float32, ZIP), ``ID.variance.exr`` and
``ID.plain-variance.exr`` (Monte Carlo cases: the variance of the reference's estimate, and the
noise a plain Monte Carlo candidate at the case's samples has, runner/budget.py),
``ID.coverage.png`` and ``ID.json`` (the reference renderer's metadata plus the
case's parameter digest). Only the CPU reference renderer writes them (:func:`regenerate_case`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .cases import REFERENCES_DIR


@dataclass
class StoredReference:
    radiance: np.ndarray
    variance: np.ndarray | None
    coverage: np.ndarray
    metadata: dict
    plain_variance: np.ndarray | None = None     # a plain Monte Carlo estimate's, at the reference's samples

    def candidate_variance(self, tolerance: dict) -> np.ndarray | None:
        """var_cand of runner/budget.py: the plain variance at ``referenceNoise.candidateSamples``
        samples per pixel instead of the reference's own (None for a deterministic case)."""
        if self.plain_variance is None:
            return None
        spp = int(self.metadata.get("env_samples_per_pixel") or self.metadata.get("spp") or 0)
        wanted = int(tolerance["parts"]["referenceNoise"]["candidateSamples"])
        if spp < 1:
            raise ValueError("a Monte Carlo reference without env_samples_per_pixel in its metadata")
        return self.plain_variance * (spp / wanted)


def reference_paths(case_id, folder=REFERENCES_DIR):
    return {"radiance": folder / f"{case_id}.exr", "variance": folder / f"{case_id}.variance.exr",
            "plain_variance": folder / f"{case_id}.plain-variance.exr",
            "coverage": folder / f"{case_id}.coverage.png", "metadata": folder / f"{case_id}.json"}


def load_reference(case, folder=REFERENCES_DIR) -> StoredReference:
    from burnish.conformance.reference.output import read_coverage, read_exr
    from burnish.errors import UsageError

    case = case.reference_case
    paths = reference_paths(case.id, folder)
    for key in ("radiance", "coverage", "metadata"):
        if not paths[key].is_file():
            raise UsageError(f"{case.id}: no stored reference {paths[key].name}; run burnish conform regenerate "
                             f"--cases {case.id}")
    metadata = json.loads(paths["metadata"].read_text())
    variances = {}
    for key in ("variance", "plain_variance") if case.monte_carlo else ():
        if not paths[key].is_file():
            raise UsageError(f"{case.id}: Monte Carlo case without {paths[key].name}; run burnish conform "
                             f"regenerate --cases {case.id}")
        variances[key] = read_exr(paths[key])[..., :3]
    return StoredReference(read_exr(paths["radiance"])[..., :3], variances.get("variance"),
                           read_coverage(paths["coverage"]), metadata, variances.get("plain_variance"))


#: The adaptive pass of the environment references (conformance/README.md, "Environment
#: references"): the aim is σ_ref ≤ ¼ of the budget without its noise part. The first pass's
#: variance comes from 8 replicates per ray (±50 % at one σ), so the rule aims lower, at
#: ADAPTIVE_NOISE_SHARE. Pixels are refined in order of need, until ADAPTIVE_INTERIOR_SHARE of the
#: interior meets it: the rest, which would each cost more than the 92nd percentile pixel, keep the
#: nominal samples (the aim is stated at the 90th percentile). No pixel takes more than
#: render.MAX_REFINE_SCALE × the nominal samples.
ADAPTIVE_NOISE_SHARE = 0.22
ADAPTIVE_INTERIOR_SHARE = 0.92


def adaptive_parameters() -> dict:
    """The adaptive pass's rule as the metadata records it (a change marks references stale)."""
    from burnish.conformance.reference.render import MAX_REFINE_SCALE

    return {"noise_share": ADAPTIVE_NOISE_SHARE, "interior_share": ADAPTIVE_INTERIOR_SHARE,
            "max_scale": MAX_REFINE_SCALE}


def refine_rule(case):
    """The ``refine`` function of the reference renderer for ``case`` (see ADAPTIVE_NOISE_SHARE):
    the first pass's image → (H, W) sample scales, powers of two."""
    from burnish.conformance.reference.render import MAX_REFINE_SCALE

    from .budget import noise_share
    from .compare import BACKGROUND, EDGE, INTERIOR

    def scales(first):
        q = noise_share(first.radiance, first.variance, case.tolerance, first.coverage == EDGE).max(axis=-1)
        need = (q / ADAPTIVE_NOISE_SHARE) ** 2              # σ falls as 1/√samples
        interior = first.coverage == INTERIOR
        limit = float(np.quantile(need[interior], ADAPTIVE_INTERIOR_SHARE)) if interior.any() else 0.0
        chosen = (need > 1.0) & (need <= max(limit, 1.0)) & (first.coverage != BACKGROUND)
        scale = np.ones(need.shape, np.int64)
        steps = np.ceil(np.log2(need[chosen])).astype(np.int64)
        scale[chosen] = np.minimum(np.left_shift(1, steps), MAX_REFINE_SCALE)
        return scale

    return scales


def is_current(case, folder=REFERENCES_DIR) -> bool:
    """True when the stored reference was made by the current model code for these case parameters
    (and, for a Monte Carlo case, by the current adaptive rule)."""
    from burnish.conformance.reference.render import code_hash

    case = case.reference_case
    path = reference_paths(case.id, folder)["metadata"]
    if not path.is_file():
        return False
    meta = json.loads(path.read_text())
    if meta.get("monte_carlo") and meta.get("adaptive") != adaptive_parameters():
        return False
    return meta.get("code_sha256") == code_hash() and meta.get("case_digest") == case.parameters_digest()


def regenerate_case(case, folder=REFERENCES_DIR, workers=2, progress=True) -> dict:
    """Render ``case`` with the CPU reference renderer and write it atomically; returns its metadata."""
    from burnish.conformance.reference import render, write

    scene = case.scene()
    ref = case.data["reference"]
    # A case at a distance (spec §6.7) is judged against the footprint average: more rays than the candidate's.
    supersample = case.data.get("footprint", {}).get("referenceSupersample", case.data["supersample"])
    result = render(scene, camera=scene.cameras[case.data["camera"]], size=case.size,
                    supersample=supersample, env_samples=ref["envSamples"], seed=ref["seed"],
                    technique=case.data["technique"], workers=workers, progress=progress,
                    refine=refine_rule(case))
    # The asset as the case names it (repository-relative), not the loader's absolute path:
    # stored metadata must not depend on where the repository is checked out.
    result.metadata.update({"source": case.data["asset"], "case": case.id, "case_digest": case.parameters_digest(),
                            "spp": result.metadata.get("env_samples_per_pixel", 0)})
    if result.metadata.get("monte_carlo"):
        result.metadata["adaptive"] = adaptive_parameters()
    folder.mkdir(parents=True, exist_ok=True)
    write(result, folder, case.id)
    return result.metadata
