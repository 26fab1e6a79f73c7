"""The renderer leaves the context's state as it found it, so code drawing after it in the same
context (another renderer, the vector passes of test_vectors*.py) samples its own textures with
its own parameters.

Why: a GL sampler object bound to a texture unit overrides the filter and wrap parameters of
whatever texture is later bound there. The renderer binds one per material texture (units 1, 2,
…); when it left them bound, a Renderer that was not released (its draw raised: the Gouraud
program failed to compile) made the format-2 sampling, scratch-lookup and anisotropy-lookup
vectors, which use unit 1 with CLAMP_TO_EDGE textures, read the scratch map's REPEAT sampler:
460 sampling values off (issue 14's revert; seen only under `pytest -n 2`, where the two tests
can share a worker).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from burnish.conformance.testvectors import VECTORS_PATH
from burnish.scene.model import Instance, Scene
from burnish.viewer.programs import SHADER_DIR, ProgramCache, ShaderError
from burnish.viewer.renderer import Renderer, RenderSettings

from . import flat_quad as quad
from .conftest import TEST_SHADERS
from .test_vectors import check
from .test_vectors_format2 import _sampling_errors


class _FailingPrograms(ProgramCache):
    """A cache whose Gouraud programs fail to build, as gouraud.vert did before issue 14's fix."""

    def get(self, vertex, fragment, defines):
        if vertex == "gouraud.vert":
            raise ShaderError("gouraud.vert: planted failure")
        return super().get(vertex, fragment, defines)


def test_renderer_left_unreleased_after_a_failed_draw_does_not_change_texture_sampling(ctx):
    """A scratched quad drawn once (its scratch sampler: REPEAT, trilinear, unit 1), then a draw
    that raises, the renderer never released: the §6.5 sampling vectors (CLAMP_TO_EDGE, REPEAT and
    MIRRORED_REPEAT textures on unit 1) still meet their bound."""
    material = quad.ext_material("ashikhmin-shirley", "smooth", False, quad.constant_scratch())
    scene = Scene(instances=[Instance(quad.quad_primitive(), np.eye(4))], materials=[material],
                  lights=[quad.key_light()])
    renderer = Renderer(ctx, scene, programs=_FailingPrograms(ctx))
    vectors = json.loads(VECTORS_PATH.read_text())
    programs = ProgramCache(ctx, (SHADER_DIR, TEST_SHADERS))
    try:
        renderer.render(quad.camera_view(), RenderSettings(16, 16))
        with pytest.raises(ShaderError, match="planted"):
            renderer.render(quad.camera_view(), RenderSettings(16, 16, shading="gouraud"))
        got, want, allowed, labels = _sampling_errors(ctx, programs, vectors)
        check(got, want, allowed, "sampling after an unreleased renderer", labels)
    finally:
        programs.release()
        renderer.release()
