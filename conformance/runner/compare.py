"""Judging a candidate image against a stored reference.

Per pixel channel, with r the reference, c the candidate and the case's budget
(:mod:`.budget`, ``tolerance.parts``):

    |c − r| ≤ Σ_parts (abs + rel·|r|) + k·sqrt(var_ref + var_cand)

The last term exists in Monte Carlo cases only (a per-pixel z-test against the reference's stored
variance, Mitsuba style). The candidate's own variance is not known for an image another engine
rendered; it is allowed what a plain Monte Carlo estimator with the reference's strategies has at
``referenceNoise.candidateSamples`` samples per pixel (the stored ``plain-variance``, scaled from
the reference's own samples: an engine rendering the case with that budget), while var_ref is the
variance of the reference's own randomized quasi-Monte Carlo estimate, which is lower.

A pixel fails when any of its channels fails. Edge pixels (coverage mask: silhouettes, creases,
two primitives in one pixel) add the ``edgeCoverage`` part, since rasterization and ray casting
cover a partial pixel differently. Pixels inside a ``tolerance.regions`` box are judged by the
box's mean instead. The case passes when the failing share of each class stays within
``failShare``, every region's mean within its bound, and the candidate is finite everywhere (NaN
or Inf fails the case outright). On failure, :func:`diagnose` names the likely causes from the
error pattern (clipping, mipmapped or blurred textures, a systematic shift).

Statistics (reported, not judged): OpenImageIO ``ImageBufAlgo.compare`` (mean, RMS, max error
with its pixel, counts over :data:`OIIO_WARN` and :data:`OIIO_FAIL`) and NVIDIA FLIP in HDR mode
with :data:`FLIP_PARAMETERS` pinned (mean and the 99th percentile). FLIP is a perceptual figure
for the report; no budget part can be stated in its units, so it decides nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Coverage classes of the reference renderer's mask (conformance/reference/render.py).
BACKGROUND, EDGE, INTERIOR = 0, 1, 2

#: FLIP in HDR mode with every free parameter pinned, so that results do not depend on the image:
#: 67 pixels per degree (FLIP's default: a 0.7 m viewing distance from a 4K 31.6" monitor); an
#: exposure bracket of 2^-6 … 2^2 in 9 steps covering the cases' radiance (punctual highlights
#: reach ~60, the darkest lit regions ~0.01); the ACES filmic tone mapper (FLIP's default).
FLIP_PARAMETERS = {"ppd": 67.0, "startExposure": -6.0, "stopExposure": 2.0, "numExposures": 9,
                   "tonemapper": "ACES"}
#: Percentile of the FLIP map reported next to the mean (the mean hides small local errors).
FLIP_PERCENTILE = 99.0
#: Absolute thresholds of OpenImageIO's warn/fail counts (reported only).
OIIO_WARN, OIIO_FAIL = 1e-3, 1e-2


@dataclass
class Comparison:
    """The outcome of one case: ``passed``, the figures of :meth:`summary`, and the maps."""

    case: str
    passed: bool
    reasons: list = field(default_factory=list)
    stats: dict = field(default_factory=dict)
    flip_map: np.ndarray | None = None     # (H, W) float32 in [0, 1]
    fail_mask: np.ndarray | None = None    # (H, W) bool
    error: np.ndarray | None = None        # (H, W) float32: max over channels of |c − r| / allowance

    def summary(self) -> dict:
        return {"case": self.case, "passed": self.passed, "reasons": list(self.reasons), **self.stats}


def _check_image(name, image, shape=None):
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] < 3:
        raise ValueError(f"{name}: expected an (H, W, 3) image, got shape {image.shape}")
    image = image[..., :3]
    if shape is not None and image.shape != shape:
        raise ValueError(f"{name}: size {image.shape[1]}×{image.shape[0]} differs from the reference's "
                         f"{shape[1]}×{shape[0]}")
    return image


def oiio_stats(reference: np.ndarray, candidate: np.ndarray) -> dict:
    """OpenImageIO ``ImageBufAlgo.compare`` of two finite (H, W, 3) images."""
    import OpenImageIO as oiio

    a = oiio.ImageBuf(np.ascontiguousarray(candidate, np.float32))
    b = oiio.ImageBuf(np.ascontiguousarray(reference, np.float32))
    result = oiio.ImageBufAlgo.compare(a, b, OIIO_FAIL, OIIO_WARN)
    return {"oiio_mean": float(result.meanerror), "oiio_rms": float(result.rms_error),
            "oiio_max": float(result.maxerror), "oiio_max_pixel": [int(result.maxx), int(result.maxy)],
            "oiio_max_channel": int(result.maxc),
            f"oiio_count_over_{OIIO_WARN:g}": int(result.nwarn) + int(result.nfail),
            f"oiio_count_over_{OIIO_FAIL:g}": int(result.nfail)}


def flip_map(reference: np.ndarray, candidate: np.ndarray) -> tuple[np.ndarray, float]:
    """FLIP HDR error map (H, W) and its mean, with :data:`FLIP_PARAMETERS`.

    FLIP exits the process on bad input, so everything it would reject is checked here first:
    finite, non-negative, same shape, float32, at least 1 × 1 pixel, contiguous HWC.
    """
    try:
        import flip_evaluator
    except ImportError as error:   # optional dependency: one clear message
        from burnish.errors import UsageError

        raise UsageError("FLIP is not installed: pip install flip-evaluator (see scripts/constraints.txt)") from error
    ref = np.ascontiguousarray(reference[..., :3], np.float32)
    test = np.ascontiguousarray(candidate[..., :3], np.float32)
    if ref.shape != test.shape or ref.ndim != 3 or ref.shape[0] < 1 or ref.shape[1] < 1:
        raise ValueError(f"FLIP: shapes {ref.shape} and {test.shape} differ or are empty")
    if not (np.all(np.isfinite(ref)) and np.all(np.isfinite(test))):
        raise ValueError("FLIP: non-finite input")
    ref, test = np.maximum(ref, 0.0), np.maximum(test, 0.0)   # HDR FLIP needs non-negative values
    p = FLIP_PARAMETERS
    if not (p["startExposure"] <= p["stopExposure"] and p["numExposures"] >= 1 and p["ppd"] > 0):
        raise ValueError(f"FLIP: bad pinned parameters {p}")
    error_map, mean, _ = flip_evaluator.evaluate(ref, test, "HDR", inputsRGB=False, applyMagma=False,
                                                 computeMeanError=True, parameters=dict(p))
    error_map = np.asarray(error_map, np.float32)
    if error_map.ndim == 3:
        error_map = error_map[..., 0]
    return error_map, float(mean)


def allowance(reference, variance, tolerance, coverage, candidate_variance=None) -> np.ndarray:
    """The per-channel bound (H, W, 3) of the module docstring."""
    from .budget import allowance as budget_allowance

    return budget_allowance(reference, variance, tolerance, coverage == EDGE, candidate_variance)


def region_masks(tolerance: dict, shape) -> list:
    """[(region, (H, W) bool mask)] of the case's ``tolerance.regions`` (box = [x0, y0, x1, y1), pixels)."""
    out = []
    for region in tolerance.get("regions", []):
        x0, y0, x1, y1 = region["box"]
        mask = np.zeros(shape[:2], bool)
        mask[y0:y1, x0:x1] = True
        out.append((region, mask))
    return out


def compare(case_id: str, reference, candidate, coverage, tolerance: dict, variance=None,
            with_flip: bool = True, candidate_variance=None) -> Comparison:
    """Judge ``candidate`` against ``reference`` with a case's ``tolerance``.

    reference, candidate : (H, W, 3) linear radiance (extra channels are ignored)
    coverage : (H, W) uint8 (0 background, 1 edge, 2 interior)
    variance : (H, W, 3) of the reference's pixel estimate, or None (deterministic case)
    candidate_variance : (H, W, 3), the noise allowed the candidate (the reference's plain
        variance, runner/budget.py), or None for var_cand = variance
    """
    from .budget import missing_parts
    from .diagnose import diagnose

    reference = _check_image("reference", reference).astype(np.float64)
    try:
        candidate = _check_image("candidate", candidate, reference.shape).astype(np.float64)
    except ValueError as error:
        return Comparison(case_id, False, [str(error)])
    result = Comparison(case_id, True)
    finite = np.all(np.isfinite(candidate), axis=-1)
    if not finite.all():
        y, x = np.argwhere(~finite)[0]
        result.passed = False
        result.reasons.append(f"{int((~finite).sum())} non-finite pixel(s) (NaN or Inf), first at ({x}, {y})")
        result.fail_mask = ~finite
        result.stats = {"nonfinite_pixels": int((~finite).sum())}
        return result
    missing = missing_parts(tolerance, variance is not None)
    if missing:
        raise ValueError(f"{case_id}: tolerance.parts lacks {', '.join(missing)}")
    bound = allowance(reference, variance, tolerance, coverage, candidate_variance)
    diff = np.abs(candidate - reference)
    ratio = diff / np.maximum(bound, 1e-30)
    fail = np.any(diff > bound, axis=-1)
    judged = np.ones(fail.shape, bool)
    for region, mask in region_masks(tolerance, reference.shape):
        judged &= ~mask
        ref_mean, cand_mean = reference[mask].mean(axis=0), candidate[mask].mean(axis=0)
        limit = region["mean"]["abs"] + region["mean"]["rel"] * np.abs(ref_mean)
        if np.any(np.abs(cand_mean - ref_mean) > limit):
            result.passed = False
            result.reasons.append(f"region {region['box']}: mean {np.round(cand_mean, 4).tolist()} vs reference "
                                  f"{np.round(ref_mean, 4).tolist()} (bound {np.round(limit, 4).tolist()})")
    fail &= judged
    is_edge = coverage == EDGE
    counts = {"interior": int((~is_edge & judged).sum()), "edge": int((is_edge & judged).sum())}
    shares = {"interior": float(fail[~is_edge & judged].mean()) if counts["interior"] else 0.0,
              "edge": float(fail[is_edge & judged].mean()) if counts["edge"] else 0.0}
    limit = tolerance["failShare"]
    for cls in ("interior", "edge"):
        if shares[cls] > limit[cls]:
            result.passed = False
            result.reasons.append(f"{cls} fail share {shares[cls]:.4%} > {limit[cls]:.4%}")
    index = np.unravel_index(int(np.argmax(diff)), diff.shape)
    stats = {"fail_share": float(fail.mean()), "fail_share_interior": shares["interior"],
             "fail_share_edge": shares["edge"], "fail_pixels": int(fail.sum()),
             "max_abs_error": float(diff[index]), "max_abs_error_pixel": [int(index[1]), int(index[0])],
             "max_ratio": float(ratio.max()),
             "p99_abs_error_interior": float(np.percentile(diff[~is_edge], 99)) if (~is_edge).any() else 0.0}
    stats.update(oiio_stats(reference, candidate))
    if with_flip:
        fmap, mean = flip_map(reference, candidate)
        stats["flip_mean"] = mean
        stats[f"flip_p{FLIP_PERCENTILE:g}"] = float(np.percentile(fmap, FLIP_PERCENTILE))
        stats["flip_max"] = float(fmap.max())
        result.flip_map = fmap
    if not result.passed:
        causes = diagnose(reference, candidate, fail, coverage)
        if causes:
            result.reasons.append("likely cause: " + " | ".join(causes))
            stats["likely_causes"] = causes
    result.stats = stats
    result.fail_mask = fail
    result.error = np.max(ratio, axis=-1).astype(np.float32)
    return result
