"""The far-field scratch filter (spec §4.10) in the viewer: continuity with the per-texel model at
1:1, the expected dulling at strong minification, the load-time moments against the float64
model, and the GLSL far-field lobe against burnish.conformance.farfield on probe points.

Scene: a camera-facing quad (N = +Z, T at 0.4 rad, bitangent sign −1) under one directional
light near the view direction, carrying a random scratch map (i.i.d. texels, Δ of a few tenths)
tiled K times across it behind a rotated, mirrored KHR_texture_transform, so eq. (21) acts on
the statistics. Small images (64²): each render takes well under a second on llvmpipe.
"""

from __future__ import annotations

import numpy as np
import pytest

from burnish.conformance.farfield import covariance, d_far_field, far_field_lobe, mixture_moments, moment_mip_chain
from burnish.conformance.model.lookup import bilinear
from burnish.conformance.model.texels import clamp_delta, decode_texel, delta_from_normal
from burnish.scene.model import (CLAMP_TO_EDGE, REPEAT, Environment, Instance, Light, Material, Primitive,
                                 ScratchedAnisotropy, Scene, Texture, TextureRef, TextureTransform)
from burnish.viewer.camera import View, look_at, perspective
from burnish.viewer.programs import DISTRIBUTION_DEFINES, SHADER_DIR, ProgramCache
from burnish.viewer.renderer import Renderer, RenderSettings
from burnish.viewer.scratch_moments import scratch_moments

from .conftest import TEST_SHADERS
from .test_vectors import run_pass

SIZE = 64
MAP_SIZE = 16
EYE = np.array([0.0, 0.0, 3.0])
YFOV = 0.6                 # the quad [-0.8, 0.8]² fills the 64² view from z = 3
HALF = 0.8
UV_ROTATION = 0.7
UV_SCALE = (-1.0, 1.0)     # mirrors Δ.x (spec eq. (21))
SCRATCH_SCALE = 1.3
EXPONENTS = (60.0, 600.0)
EXT_ROTATION = 0.3


def random_scratch_map(seed=7, size=MAP_SIZE) -> np.ndarray:
    """(size, size, 3) uint16 texels whose Δ are correlated Gaussians, σ ≈ (0.12, 0.05), mean (0.05, 0)."""
    rng = np.random.default_rng(seed)
    x = 0.05 + 0.12 * rng.standard_normal((size, size))
    y = 0.4 * (x - 0.05) + 0.05 * rng.standard_normal((size, size))
    z = np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))
    return np.round((np.stack((x, y, z), -1) + 1.0) * 0.5 * 65535.0).astype(np.uint16)


def scene(repeats: float, texels: np.ndarray) -> Scene:
    t = np.array([np.cos(0.4), np.sin(0.4), 0.0])
    p = np.array([[-HALF, -HALF, 0], [HALF, -HALF, 0], [HALF, HALF, 0], [-HALF, HALF, 0]], np.float32)
    uv = ((p[:, :2] + HALF) / (2 * HALF) * repeats).astype(np.float32)
    quad = Primitive(positions=p, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32),
                     normals=np.tile((0.0, 0.0, 1.0), (4, 1)).astype(np.float32),
                     tangents=np.tile(np.append(t, -1.0), (4, 1)).astype(np.float32), texcoords=[uv], material=0)
    ref = TextureRef(Texture(texels, name="random scratches"), 0, SCRATCH_SCALE,
                     TextureTransform((0.0, 0.0), UV_ROTATION, UV_SCALE))
    ext = ScratchedAnisotropy(distribution="ashikhmin-shirley", exponents=EXPONENTS, rotation=EXT_ROTATION,
                              deformation="linear", scratch=ref)
    material = Material(base_color=(0.9, 0.9, 0.9, 1.0), metallic=1.0, roughness=0.5, scratched=ext)
    to_light = np.array([0.06, 0.03, 1.0]) / np.linalg.norm((0.06, 0.03, 1.0))
    x = np.cross((0.0, 1.0, 0.0), to_light)
    x /= np.linalg.norm(x)
    world = np.eye(4)
    world[:3, 0], world[:3, 1], world[:3, 2] = x, np.cross(to_light, x), to_light
    light = Light("directional", world, (1.0, 1.0, 1.0), 3.0)
    return Scene(instances=[Instance(quad, np.eye(4))], materials=[material], lights=[light])


def render(ctx, repeats: float, texels: np.ndarray, scratch_filter: str, supersample: int = 1,
           farfield_taps: int = 1) -> np.ndarray:
    view = View(look_at(EYE, np.zeros(3)), perspective(YFOV, 1.0, 0.05, 100.0), np.append(EYE, 1.0))
    renderer = Renderer(ctx, scene(repeats, texels))
    try:
        image = renderer.render(view, RenderSettings(SIZE, SIZE, supersample=supersample, use_environment=False,
                                                     scratch_filter=scratch_filter, farfield_taps=farfield_taps))
    finally:
        renderer.release()
    assert np.all(np.isfinite(image)), f"NaN or Inf in the {scratch_filter} render"
    return image[..., :3].astype(np.float64)


@pytest.mark.parametrize("taps", [1, 2])
def test_farfield_equals_per_texel_at_magnification(ctx, taps):
    """Quad at 2 pixels per texel (LOD ≈ −1 everywhere): the footprint blend is 0, Σ = 0, so the
    far-field render, with one or 2 × 2 moment lookups, is today's per-texel render (scratch_filter
    "mip") up to float32 arithmetic reassociation; 1e-5 of the peak is ~100 float32 ulps of the
    brightest pixel."""
    texels = random_scratch_map()
    farfield = render(ctx, 2.0, texels, "farfield", farfield_taps=taps)   # 32 texels across 64 pixels
    per_texel = render(ctx, 2.0, texels, "mip")
    peak = per_texel.max()
    assert peak > 0.1, "the highlight must be in view"
    assert np.max(np.abs(farfield - per_texel)) <= 1e-5 * peak


def test_farfield_at_minification_is_duller_and_closer_to_the_footprint_average(ctx):
    """Quad at 8 texels per pixel (LOD ≈ 3): mipmapped Δ averages towards the mean Δ and keeps the
    narrow per-texel lobe, the far field widens it by the footprint's Σ. Against the footprint
    average (base level, 8 × 8 rays per pixel = one ray per texel: the reference renderer's
    ground truth), the far field must be duller at its peak than mip, and at most half of mip's
    mean absolute error (measured: see the assertion message)."""
    texels = random_scratch_map()
    repeats = 32.0                                      # 512 texels across 64 pixels
    farfield = render(ctx, repeats, texels, "farfield")
    mip = render(ctx, repeats, texels, "mip")
    truth = render(ctx, repeats, texels, "base", supersample=8)
    err_far = np.mean(np.abs(farfield - truth))
    err_mip = np.mean(np.abs(mip - truth))
    message = (f"peaks: farfield {farfield.max():.4f}, mip {mip.max():.4f}, truth {truth.max():.4f}; "
               f"mean |error|: farfield {err_far:.5f}, mip {err_mip:.5f}")
    assert farfield.max() < 0.9 * mip.max(), message
    assert err_far <= 0.5 * err_mip, message


def _model_deltas(texels, scale, points, wrap=REPEAT):
    """Float64 Δ at points² points of each texel's cell of the bilinear reconstruction
    (conformance.model.lookup.bilinear and texels): (H, points, W, points, 2)."""
    h, w = texels.shape[:2]
    offsets = (np.arange(points) + 0.5) / points
    u = (np.arange(w)[:, None] + offsets[None, :]).reshape(-1) / w
    v = (np.arange(h)[:, None] + offsets[None, :]).reshape(-1) / h
    uv = np.stack(np.meshgrid(u, v), -1)
    field = bilinear(texels.astype(np.float64), uv, wrap, wrap)
    delta = clamp_delta(delta_from_normal(decode_texel(field, 16), scale))
    return delta.reshape(h, points, w, points, 2)


def _flat_scratch_map(seed=3, size=24):
    """random_scratch_map with half of its texels flat (Δ = 0): the ladder's maps are half flat."""
    texels = random_scratch_map(seed=seed, size=size)
    rng = np.random.default_rng(seed + 1)
    flat = rng.random((size, size)) < 0.5
    texels[flat] = (32768, 32768, 65535)
    return texels


@pytest.mark.parametrize("wrap", [REPEAT, CLAMP_TO_EDGE])
def test_moment_textures_match_the_model(wrap):
    """viewer.scratch_moments (float32, chunked, 4 × 4 reconstruction points per texel) against
    the float64 model's mixture_moments (spec eq. (F11)) of the same points, for both edge rules,
    on a map with half its texels flat; float32 rounding of values ≤ 1 (2e-6). The flat core's
    share lies well below the flat texels' half (measured 0.135: a flat texel beside a scratched
    one lends most of its cell to the reconstruction's ramp), and the rest's variance is below
    its texels' (independent texels)."""
    texels = _flat_scratch_map()
    a, b = scratch_moments(texels, 16, SCRATCH_SCALE, wrap == REPEAT, wrap == REPEAT)
    assert a.shape[-1] == 4 and b.shape[-1] == 2
    want = mixture_moments(_model_deltas(texels, SCRATCH_SCALE, 4, wrap)).mean(axis=(1, 3))
    np.testing.assert_allclose(np.concatenate((a, b), -1), want, atol=2e-6)
    share = want[..., 5].mean()
    assert 0.05 < share < 0.3, share
    top = moment_mip_chain(want)[-1][0, 0]
    mass = 1.0 - top[5]
    texel_delta = clamp_delta(delta_from_normal(decode_texel(texels, 16), SCRATCH_SCALE))
    rest = texel_delta[np.any(texels[..., :2] != 32768, axis=-1)]
    assert covariance(top[:2] / mass, top[2:5] / mass)[0] < 0.8 * np.var(rest[:, 0])


def test_far_field_falls_back_to_mip_above_the_memory_bound():
    """A scratch map wider than MOMENT_MAX_SIZE gets no USE_SCRATCH_FARFIELD (its two float32
    chains would exceed 171 MiB) and scratch_moments refuses it; one within the bound gets it."""
    from burnish.viewer.programs import ShadingOptions, material_defines
    from burnish.viewer.scratch_moments import MOMENT_MAX_SIZE

    small = scene(1.0, random_scratch_map(size=4)).materials[0]
    large = scene(1.0, np.zeros((1, MOMENT_MAX_SIZE + 1, 3), np.uint16)).materials[0]
    assert "USE_SCRATCH_FARFIELD" in material_defines(small, ShadingOptions())
    assert "USE_SCRATCH_FARFIELD" not in material_defines(large, ShadingOptions())
    assert "USE_SCRATCH_FARFIELD" not in material_defines(small, ShadingOptions(scratch_filter="mip"))
    with pytest.raises(ValueError, match="exceeds"):
        scratch_moments(np.zeros((1, MOMENT_MAX_SIZE + 1, 3), np.uint16), 16, 1.0)


def run_probes(ctx, programs, defines, rows):
    """farfield_probe.frag over an N×1 target, drawn as test_vectors draws vectors.frag."""
    return run_pass(ctx, programs, defines, rows, shader="farfield_probe.frag")


@pytest.fixture(scope="module")
def programs(gl):
    cache = ProgramCache(gl, (SHADER_DIR, TEST_SHADERS))
    yield cache
    cache.release()


def _probes(distribution, rng, n=64):
    """Probe half vectors around the shifted lobe, μ, PSD Σ, the material's widths."""
    mu = np.column_stack((rng.uniform(-0.4, 0.4, n), rng.uniform(-0.4, 0.4, n)))
    mu[0] = 0.0
    a = rng.normal(0.0, 0.08, (n, 2, 2))
    big = a @ np.swapaxes(a, 1, 2)
    sigma = np.stack((big[:, 0, 0], big[:, 1, 1], big[:, 0, 1]), -1)
    sigma[:4] = 0.0                                           # Σ = 0: the per-texel model
    p = np.clip(mu + rng.normal(0.0, 0.15, (n, 2)), -0.9, 0.9)
    p *= np.minimum(1.0, 0.97 / np.linalg.norm(p, axis=1))[:, None]
    h = np.column_stack((p, np.sqrt(1.0 - np.sum(p * p, 1))))
    if distribution == "ashikhmin-shirley":
        params = np.column_stack((rng.uniform(0.0, 2000.0, n), rng.uniform(0.0, 200.0, n)))
        params[1] = 0.0                                       # e = 0: the uniform lobe stays finite
    else:
        params = np.column_stack((rng.uniform(0.02, 0.6, n), rng.uniform(0.02, 0.6, n)))
    rotation = rng.uniform(-np.pi, np.pi, n)
    return h, mu, sigma, params, rotation


@pytest.mark.parametrize("distribution", ["ashikhmin-shirley", "ward", "ggx"])
@pytest.mark.parametrize("mode, ec", [("linear", False), ("smooth", False), ("linear", True), ("smooth", True)],
                         ids=["linear", "smooth", "linear-ec", "smooth-ec"])
def test_farfield_glsl_matches_model_on_probes(ctx, programs, distribution, mode, ec):
    """D_FarField (per mode, with and without the energy factor at μ), the widened widths and the
    mass scale of farfield.glsl against the float64 model.

    Bound: 1e-4 relative (the 2×2 inverse and Jacobi rotation of ~40 float32 operations on
    precisions up to 2e3, measured ≤ 2e-5) plus the model's own change when every input moves by
    float32's rounding (2e-6 absolute on h and μ, 1e-6 relative on Σ and the widths), as
    test_vectors bounds the per-texel D."""
    rng = np.random.default_rng(11)
    h, mu, sigma, params, rotation = _probes(distribution, rng)
    n = len(h)
    rows = np.zeros((3, n, 4), np.float32)
    rows[0, :, :3] = h
    rows[1, :, :2], rows[1, :, 2:] = mu, sigma[:, :2]
    rows[2, :, 0], rows[2, :, 1:3], rows[2, :, 3] = sigma[:, 2], params, rotation
    defines = (DISTRIBUTION_DEFINES[distribution], "MATERIAL_SCRATCHED_ANISOTROPY", f"DEFORMATION_{mode.upper()}",
               "USE_SCRATCH_FARFIELD") + (("ENERGY_CONSERVING",) if ec else ())
    got = run_probes(ctx, programs, defines, rows)
    assert np.all(np.isfinite(got)), "non-finite far-field output"

    def model(h, mu, sigma, params):
        return d_far_field(h, mu, sigma, distribution, params, rotation, mode, ec)

    want = model(h, mu, sigma, params)
    slack = 0.0
    for name, scale in (("h", 2e-6), ("mu", 2e-6), ("sigma", -1e-6), ("params", -1e-6)):
        inputs = {"h": h, "mu": mu, "sigma": sigma, "params": params}
        base = inputs[name]
        for i in range(base.shape[1]):
            step = np.zeros_like(base)
            step[:, i] = scale if scale > 0 else -scale * np.abs(base[:, i])
            up, down = dict(inputs), dict(inputs)
            up[name], down[name] = base + step, base - step
            slack = slack + 0.5 * np.abs(model(**up) - model(**down))
    allowed = 1e-4 * np.abs(want) + slack + 1e-30
    bad = np.abs(got[:, 0] - want) > allowed
    assert not bad.any(), (f"{bad.sum()} probes off: first {np.flatnonzero(bad)[:3]}, got {got[bad, 0][:3]}, "
                           f"want {want[bad][:3]}")
    new_params, _, scale = far_field_lobe(distribution, params, rotation, sigma)
    np.testing.assert_allclose(got[:, 1:3], new_params, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(got[:, 3], scale, rtol=1e-5)


@pytest.mark.parametrize("distribution", ["ashikhmin-shirley", "ggx"])
@pytest.mark.parametrize("mode, ec", [("linear", False), ("smooth", False), ("smooth", True)],
                         ids=["linear", "smooth", "smooth-ec"])
def test_farfield_mixture_glsl_matches_model_on_probes(ctx, programs, distribution, mode, ec):
    """footprintStatistics and D_FarFieldMixture of farfield.glsl (spec eq. (F12)–(F15): the core, the
    rest's line and halo and, under the smooth unwarp without the energy factor, its mass ratio)
    against the float64 model (transform_mixture_moments, footprint_statistics, d_far_field_mixture at
    HALO_WEIGHT, LINE_NARROWING): the footprint's moments of random half-flat Δ sets, random blends
    (0 and 1 among them), texture rotations and mirrors. Bound: 2e-3 relative on D plus 1e-5 of the
    probes' peak (float32 moments: Σ = m₂/m − μ² loses ~1e-7 absolute, on precisions up to 2e3), 1e-5
    on c, μ, Σ."""
    from burnish.conformance.farfield import d_far_field_mixture, footprint_statistics, transform_mixture_moments

    rng = np.random.default_rng(12)
    n = 48
    moments = np.empty((n, 6))
    for i in range(n):
        flat = rng.uniform(-0.004, 0.004, (rng.integers(0, 40), 2))
        rest = rng.normal(rng.uniform(-0.2, 0.2, 2), rng.uniform(0.02, 0.2, 2), (rng.integers(1, 40), 2))
        moments[i] = mixture_moments(np.concatenate((flat, rest))).mean(0)
    blend = rng.uniform(0.0, 1.0, n)
    blend[:4], blend[4:8] = 0.0, 1.0
    texel = rng.uniform(-0.4, 0.4, (n, 2))
    uv_rotation = rng.uniform(-np.pi, np.pi, n)
    signs = np.where(rng.random((n, 2)) < 0.5, -1.0, 1.0)
    theta = rng.uniform(-np.pi, np.pi, n)
    params = (np.column_stack((rng.uniform(10.0, 2000.0, n), rng.uniform(10.0, 200.0, n)))
              if distribution == "ashikhmin-shirley" else rng.uniform(0.03, 0.5, (n, 2)))
    p = rng.normal(0.0, 0.2, (n, 2))
    p *= np.minimum(1.0, 0.9 / np.linalg.norm(p, axis=1))[:, None]
    h = np.column_stack((p, np.sqrt(1.0 - np.sum(p * p, 1))))
    turned = np.stack([transform_mixture_moments(moments[i], uv_rotation[i], signs[i]) for i in range(n)])
    core, mu, sigma = footprint_statistics(turned, texel, blend)
    want = d_far_field_mixture(h, core, mu, sigma, distribution, params, theta, mode, ec)
    rows = np.zeros((5, n, 4), np.float32)
    rows[0, :, :3], rows[0, :, 3] = h, blend
    rows[1] = moments[:, :4]
    rows[2, :, :2], rows[2, :, 2:] = moments[:, 4:], texel
    rows[3, :, :2], rows[3, :, 2], rows[3, :, 3] = params, theta, uv_rotation
    rows[4, :, :2] = signs
    defines = (DISTRIBUTION_DEFINES[distribution], "MATERIAL_SCRATCHED_ANISOTROPY", f"DEFORMATION_{mode.upper()}",
               "USE_SCRATCH_FARFIELD") + (("ENERGY_CONSERVING",) if ec else ())
    got = run_pass(ctx, programs, defines, rows, shader="farfield_mixture_probe.frag")
    assert np.all(np.isfinite(got)), "non-finite far-field output"
    np.testing.assert_allclose(got[:, 1], core, atol=1e-5)
    np.testing.assert_allclose(got[:, 2], mu[:, 0], atol=1e-5)
    np.testing.assert_allclose(got[:, 3], sigma[:, 0], atol=1e-5)
    np.testing.assert_allclose(got[:, 0], want, rtol=2e-3, atol=1e-5 * want.max())


def test_farfield_covariance_guard_in_model_and_shader_agree():
    """The PSD clamp of spec eq. (F3) on an indefinite second moment (rounding): the model's
    covariance keeps |Σxy| ≤ √(ΣxxΣyy) and Σ ≥ 0 — the shader's scratchCovariance has the same
    three lines; here the model side, with NaN mapped to 0."""
    first = np.array([[0.3, 0.1], [0.0, 0.0], [np.nan, 0.0]])
    second = np.array([[0.08, 0.02, 0.5], [-1e-9, 0.01, 0.0], [0.1, 0.1, 0.0]])
    sigma = covariance(first, second)
    np.testing.assert_allclose(sigma[0], (0.0, 0.01, 0.0), atol=1e-15)  # Σxx = 0.08 − 0.09 < 0 → 0, Σxy → 0
    np.testing.assert_allclose(sigma[1], (0.0, 0.01, 0.0), atol=1e-15)
    np.testing.assert_array_equal(sigma[2], 0.0)


def test_scratch_filter_option_names_and_conformance_default(ctx):
    """The interface H15T measures with: scratch_filter in {farfield, mip, base} (the CLI's copy of
    the names equals programs.SCRATCH_FILTERS), None = farfield, or base under
    conformance_sampling (spec §6.5: the stored references sample the base level), where an
    explicit farfield still compiles the far field; anything else is refused."""
    from burnish.viewer import programs, render_cli

    assert render_cli.SCRATCH_FILTERS == programs.SCRATCH_FILTERS == ("farfield", "mip", "base")
    renderer = Renderer(ctx, scene(1.0, random_scratch_map(size=4)))
    material = renderer.scene.materials[0]

    def defines(**settings):
        return programs.material_defines(material, renderer.shading_options(RenderSettings(8, 8, **settings)))

    assert "USE_SCRATCH_FARFIELD" in defines()
    assert "USE_SCRATCH_FARFIELD" not in defines(conformance_sampling=True)
    assert "USE_SCRATCH_FARFIELD" in defines(conformance_sampling=True, scratch_filter="farfield")
    assert "USE_SCRATCH_FARFIELD" not in defines(scratch_filter="mip")
    assert "USE_SCRATCH_FARFIELD" not in defines(scratch_filter="base")
    renderer.release()
    with pytest.raises(ValueError, match="scratch_filter"):
        RenderSettings(8, 8, scratch_filter="trilinear")


def test_farfield_taps_option_compiles_only_where_asked(ctx):
    """farfield_taps N: unset, it is 1 under punctual lights alone (no define: the one-lookup
    program) and 2 where an environment lights the frame (programs.default_farfield_taps); N > 1
    adds FARFIELD_TAPS=N to far-field programs only; 0, 5 and non-integers are refused. The CLI's
    and the bench's copies of the defaults and bound equal programs'."""
    from dataclasses import replace

    from burnish.viewer import farfield_bench, programs, render_cli

    assert (render_cli.DEFAULT_FARFIELD_TAPS, render_cli.ENVIRONMENT_FARFIELD_TAPS, render_cli.MAX_FARFIELD_TAPS) == \
        (programs.DEFAULT_FARFIELD_TAPS, programs.ENVIRONMENT_FARFIELD_TAPS, programs.MAX_FARFIELD_TAPS) == (1, 2, 4)
    assert farfield_bench.DEFAULT_FARFIELD_TAPS == programs.DEFAULT_FARFIELD_TAPS
    lit = scene(1.0, random_scratch_map(size=4))
    for environment, default in ((None, None), (Environment(np.ones((8, 16, 3), np.float32)), "FARFIELD_TAPS=2")):
        renderer = Renderer(ctx, replace(lit, environment=environment))
        material = renderer.scene.materials[0]

        def defines(**settings):
            return programs.material_defines(material, renderer.shading_options(RenderSettings(8, 8, **settings)))

        taps = [d for d in defines() if d.startswith("FARFIELD_TAPS")]
        assert taps == ([default] if default else []), (environment, taps)
        assert not any(d.startswith("FARFIELD_TAPS") for d in defines(use_environment=False))
        assert not any(d.startswith("FARFIELD_TAPS") for d in defines(farfield_taps=1))
        assert "FARFIELD_TAPS=2" in defines(farfield_taps=2)
        assert "FARFIELD_TAPS=3" in defines(farfield_taps=3)
        assert not any(d.startswith("FARFIELD_TAPS") for d in defines(farfield_taps=2, scratch_filter="mip"))
        renderer.release()
    for bad in (0, 5, 2.0):
        with pytest.raises(ValueError, match="farfield_taps"):
            RenderSettings(8, 8, farfield_taps=bad)
