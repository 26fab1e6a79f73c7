"""A case's tolerance as a budget: a sum of named parts, each with its number and its reason.

In a case file (``tolerance.parts``)::

    "float32":              {"abs": A, "rel": R, "reason": "..."}   every pixel: spec §6.3 latitude
    "filtering":            {"abs": A, "rel": R, "reason": "..."}   every pixel: texture filtering precision
    "environmentEstimator": {"abs": A, "rel": R, "reason": "..."}   Monte Carlo cases: an estimator's bias
    "referenceNoise":       {"k": K, "candidateSamples": N, "reason": "..."}   Monte Carlo: the z-test
    "edgeCoverage":         {"abs": A, "rel": R, "reason": "..."}   edge pixels only: coverage at silhouettes

A pixel channel with reference r passes when

    |c − r| ≤ Σ_parts (abs + rel·|r|) + k·sqrt(var_ref + var_cand)

where the sum runs over every part that applies to the pixel's coverage class (``edgeCoverage``
only on edge pixels) and the last term is ``referenceNoise``: var_ref is the variance of the
reference's own estimate (randomized QMC, from independent replicates), var_cand the variance a
plain Monte Carlo estimator with the reference's strategies has at ``candidateSamples`` samples
per pixel (the reference's ``plain-variance`` image, scaled from its own samples): the noise
allowed an engine with that budget, whatever the reference's own convergence. Without a plain variance (constructed tests), var_cand is taken equal to var_ref.
No part is an implementation's measured error: each states a latitude of the contract
(conformance/README.md, "Tolerances").

``tolerance.failShare`` then bounds the share of failing pixels per class, and optional
``tolerance.regions`` replace the per-pixel test inside a box by a test of the box's mean (for
regions whose pixels float32 rounding alone makes chaotic, e.g. a texture minified 1000 ×).
"""

from __future__ import annotations

import numpy as np

#: Parts that apply to every pixel; ``edgeCoverage`` is added on edge pixels only.
EVERY_PIXEL = ("float32", "filtering", "environmentEstimator")
EDGE_ONLY = ("edgeCoverage",)
NOISE = "referenceNoise"
REQUIRED = ("float32", "filtering", "edgeCoverage")
REQUIRED_MONTE_CARLO = ("environmentEstimator", NOISE)


def missing_parts(tolerance: dict, monte_carlo: bool) -> list[str]:
    """The required parts a tolerance lacks (empty when complete)."""
    parts = tolerance.get("parts", {})
    need = REQUIRED + (REQUIRED_MONTE_CARLO if monte_carlo else ())
    return [name for name in need if name not in parts]


def linear_terms(tolerance: dict, edge: bool) -> tuple[float, float]:
    """(abs, rel) summed over the parts that apply to an interior (edge=False) or edge pixel."""
    parts = tolerance["parts"]
    names = EVERY_PIXEL + (EDGE_ONLY if edge else ())
    absolute = sum(parts[n].get("abs", 0.0) for n in names if n in parts)
    relative = sum(parts[n].get("rel", 0.0) for n in names if n in parts)
    return absolute, relative


def allowance(reference, variance, tolerance: dict, is_edge, candidate_variance=None) -> np.ndarray:
    """The per-channel bound (H, W, 3) of the module docstring.

    reference : (H, W, 3); variance : (H, W, 3) or None (var_ref); is_edge : (H, W) bool;
    candidate_variance : (H, W, 3) or None (var_cand; None: equal to var_ref).
    """
    a_in, r_in = linear_terms(tolerance, edge=False)
    a_edge, r_edge = linear_terms(tolerance, edge=True)
    edge = np.asarray(is_edge)[..., None]
    bound = np.where(edge, a_edge, a_in) + np.where(edge, r_edge, r_in) * np.abs(reference)
    if variance is not None:
        k = tolerance["parts"][NOISE]["k"]
        cand = variance if candidate_variance is None else candidate_variance
        bound = bound + k * np.sqrt(np.maximum(variance, 0.0) + np.maximum(cand, 0.0))
    return bound


def noise_share(reference, variance, tolerance: dict, is_edge) -> np.ndarray:
    """σ_ref per channel over the budget without the noise part (H, W, 3): how far the reference's own
    noise eats into the latitude the case grants (the README asks for ≤ ¼ where it matters)."""
    bound = allowance(reference, None, tolerance, is_edge)
    return np.sqrt(np.maximum(variance, 0.0)) / np.maximum(bound, 1e-30)


def describe(tolerance: dict, monte_carlo: bool) -> str:
    """One line: the interior bound as the sum of its parts (for listings and the README)."""
    parts = tolerance["parts"]
    terms = [f"{n} {parts[n].get('abs', 0):g} + {parts[n].get('rel', 0):g}|r|" for n in EVERY_PIXEL if n in parts]
    if monte_carlo:
        terms.append(f"{parts[NOISE]['k']:g}·√(2 var)")
    return " + ".join(terms)
