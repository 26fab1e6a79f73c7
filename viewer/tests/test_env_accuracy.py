"""The environment path at its default setting against the CPU reference renderer on sharp,
scratched lobes under the 19-stop studio map: the bias the trade-off report found (filtered
importance sampling with an equal-weight equirect mip chain and a forward smooth-warp sampler
lost 2–17 % of the lobe energy) must stay removed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from burnish.conformance.reference import render as reference_render
from burnish.scene.environment import load_environment
from burnish.scene.model import Camera, Instance, Scene
from burnish.viewer.camera import choose_view, look_at
from burnish.viewer.renderer import Renderer, RenderSettings

from . import flat_quad as quad

ROOT = Path(__file__).resolve().parents[2]
SIZE = 24
#: Reference samples per pixel: with its MIS of lobe and map sampling, the image sum's standard
#: error (from the renderer's own variance image) is ~0.1 % at this count.
REFERENCE_SPP = 2048
#: The issue's target: lobe energy within 1 % of the converged reference at the default setting.
ENERGY_RTOL = 0.01
#: Reference standard errors allowed on top (a 4σ z-test: a false failure 1 in ~16,000 runs).
Z = 4.0


def _scene(exponents, deformation):
    material = quad.ext_material("ashikhmin-shirley", deformation, False, quad.constant_scratch())
    material.scratched.exponents = exponents
    world = np.linalg.inv(look_at(quad.EYE, quad.TARGET))
    environment = load_environment(ROOT / "samples" / "environments" / "studio.exr", math.radians(30.0), 1.0)
    return Scene(instances=[Instance(quad.quad_primitive(), np.eye(4))], materials=[material],
                 cameras=[Camera(world, yfov=quad.YFOV, aspect=1.0, znear=0.05)], environment=environment)


@pytest.mark.parametrize("exponents, deformation", [((300.0, 3000.0), "smooth"), ((3000.0, 30000.0), "smooth"),
                                                    ((3000.0, 30000.0), "linear")],
                         ids=["as-300-3000-smooth", "as-3000-30000-smooth", "as-3000-30000-linear"])
def test_default_environment_setting_keeps_sharp_lobe_energy(ctx, exponents, deformation):
    """AS lobes of e = (300, 3000) and (3000, 30000), scratched (constant Δ ≈ 0.33), on a quad
    filling a 24² frame, under studio.exr turned 30°: the viewer at RenderSettings' defaults puts
    the image's total radiance within 1 % (+ 4 reference σ) of the CPU reference's."""
    scene = _scene(exponents, deformation)
    renderer = Renderer(ctx, scene)
    try:
        image = renderer.render(choose_view(scene, 1.0, 0),
                                RenderSettings(SIZE, SIZE, conformance_sampling=True, background=False))
    finally:
        renderer.release()
    assert np.all(np.isfinite(image)) and np.all(image[..., 3] == 1.0)
    ref = reference_render(scene, size=(SIZE, SIZE), supersample=1, env_samples=REFERENCE_SPP, seed=11, workers=1)
    total = float(ref.radiance.sum())
    sigma = float(np.sqrt(ref.variance.sum()))
    got = float(image[..., :3].astype(np.float64).sum())
    allowed = ENERGY_RTOL * total + Z * sigma
    assert abs(got - total) <= allowed, (f"viewer {got:.4f} vs reference {total:.4f} (σ {sigma:.4f}): "
                                         f"{(got - total) / total:+.2%}, allowed ±{allowed / total:.2%}")
