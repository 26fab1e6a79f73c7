"""Cases at a distance (issue 15; spec §6.7): the proposed feature level ``distance``.

A case at a distance carries ``footprint`` (case.schema.json): its reference is the
pixel-footprint average of the deformed lobe, rendered with ``footprint.referenceSupersample``²
rays per pixel, and the candidate renders its own ``supersample``² samples (1) with its own
filtering of the minified scratch map. Every pixel is judged through the mean of a box that
tiles the image (``tolerance.regions``): a far field reproduces the footprint average in
expectation, not the pixel pattern of the texels under each footprint.

They are cases of ``conformance/cases/`` like the others and count toward the level ``distance``
besides their lighting's (conformance/runner/manifest.py): ``burnish conform check --level
distance`` judges them, the default claim does not. Mipmapped Δ fails both; the reference viewer's
far field (spec §4.10, the line and halo of eq. (F14)) passes both
(conformance/tests/test_conform_distance.py). Their references are stored with the others in
conformance/references.

Regenerate their references (minutes of the CPU reference renderer each)::

    python -m burnish.conformance.runner.distance
"""

from __future__ import annotations

import sys

from .cases import load_cases


def load_distance_cases(pattern: str | None = None):
    """The cases at a distance (sorted by id)."""
    return [c for c in load_cases(pattern, twins=False) if c.at_distance]


def main(argv=None) -> int:
    from .references import regenerate_case

    for case in load_distance_cases(*(argv if argv is not None else sys.argv[1:])[:1]):
        meta = regenerate_case(case, workers=2, progress=True)
        print(f"{case.id}: {meta['rays_per_pixel']} rays per pixel, {meta['wall_time_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
