"""The samples themselves, one module per group: paper figures, feature matrices, input coverage, hard cases, invalid assets.

May import the samples room's kit (catalog's types, geometry, materials, scene_kit, textures, gltf_writer).
"""

from __future__ import annotations

from burnish.tools.samples.catalog import InvalidSample, Sample


def all_samples() -> list[Sample]:
    """Every valid sample, in the order of the README: paper figures, feature matrices, input coverage, hard cases."""
    from . import coverage, features, hard, minification, paper

    return [*paper.SAMPLES, *features.SAMPLES, *coverage.SAMPLES, *hard.SAMPLES, *minification.SAMPLES]


def all_invalid() -> list[InvalidSample]:
    """Every asset that must be rejected (samples/invalid/)."""
    from . import invalid

    return list(invalid.SAMPLES)
