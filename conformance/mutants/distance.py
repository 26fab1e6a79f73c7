"""The planted bug of the cases at a distance (issue 15 item 4; conformance/runner/distance.py).

``farfield-without-covariance``: the far field's footprint covariance of Δ forced to Σ = 0
(viewer/shaders/farfield.glsl ``scratchCovariance``, spec eq. (F3), (F12)), so the scratches'
lobe is only shifted by their mean Δ and never widened: at a distance the footprint renders as
two narrow lobes (the flat core's and the scratches' mean), nearly mipmapped Δ's one.
It changes nothing where the footprint holds one texel, so no case of conformance/cases/
can see it; it is kept out of :data:`burnish.conformance.mutants.MUTANTS` (whose every member
must fail one of those) and proven against the distance cases instead
(conformance/tests/test_conform_distance.py).
"""

from __future__ import annotations

from . import Mutant

FARFIELD_WITHOUT_COVARIANCE = Mutant(
    "farfield-without-covariance", "the far-field lobe without the footprint's covariance (Σ = 0, spec eq. (F3))",
    patches=(("farfield.glsl", "    return finite ? sigma : vec3(0.0);", "    return vec3(0.0);"),))

DISTANCE_MUTANTS = (FARFIELD_WITHOUT_COVARIANCE,)
