"""Environment lighting of the reference renderer: the map, its sampler, and the MIS estimator.

The estimator's tests light a flat quad with a uniform environment L = 1 and look at it with
an orthographic camera, so every pixel has the same v and the image mean estimates the
directional albedo ∫ f(l, v) NoL dω_l; the variance image must describe the spread.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from burnish.conformance.chi2 import SIGNIFICANCE
from burnish.conformance.model.brdf import Material as ModelMaterial
from burnish.conformance.model.brdf import brdf
from burnish.conformance.model.energy import integrate_disk
from burnish.conformance.model.texels import scratch_delta
from burnish.conformance.reference import render
from burnish.conformance.reference.camera import look_at
from burnish.conformance.reference.environment import EnvironmentMap
from burnish.scene.model import (Environment, Instance, Material, Primitive, Scene, ScratchedAnisotropy, Texture,
                                 TextureRef)
from burnish.viewer.tests.gltf_builder import constant_normal_map

SIZE = 16
#: z-score bound for a mean against its variance image: 3σ (a 0.3 % false alarm per check).
Z_BOUND = 3.0


def quad_scene(material, environment):
    primitive = Primitive(positions=np.array([[-2, 2, 0], [2, 2, 0], [2, -2, 0], [-2, -2, 0]], np.float32),
                          indices=np.array([0, 3, 2, 0, 2, 1], np.uint32),
                          normals=np.tile(np.array([0, 0, 1], np.float32), (4, 1)),
                          tangents=np.tile(np.array([1, 0, 0, 1], np.float32), (4, 1)),
                          texcoords=[np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)], material=0)
    return Scene(instances=[Instance(primitive, np.eye(4))], materials=[material], environment=environment)


def scratch_ref(delta):
    """A constant 16-bit scratch map whose texels decode to ``delta``."""
    return TextureRef(Texture(image=constant_normal_map(delta)))


def uniform_environment(value=1.0, size=(32, 16)):
    return Environment(image=np.full((size[1], size[0], 3), value, np.float32))


def view_camera(elevation_degrees):
    """Orthographic, looking at the quad's centre from ``elevation`` degrees above its plane, in the YZ plane."""
    a = math.radians(elevation_degrees)
    return look_at([0.0, -2.0 * math.cos(a), 2.0 * math.sin(a)], [0.0, 0.0, 0.0], up=(0.0, 0.0, 1.0)
                   if elevation_degrees < 89.0 else (0.0, 1.0, 0.0), type="orthographic", ymag=0.5)


def image_z_score(result, expected):
    """(mean − expected) / σ of the image mean, per channel; pixels are independent estimates."""
    count = result.radiance.shape[0] * result.radiance.shape[1]
    mean = result.radiance.mean(axis=(0, 1))
    sigma = np.sqrt(result.variance.sum(axis=(0, 1))) / count
    return (mean - expected) / sigma


def albedo_by_quadrature(model, v, delta, technique="mdf", radiance=None):
    """∫ f(l, v) L(l) NoL dω_l by the model's disk quadrature in half-vector space (L = 1 by default).

    l = reflect(v, h), dω_l = 4 (v·h) dω_h and dω_h = dA / h.z over the disk, so the integrand
    on the disk is f(l, v) L(l) NoL 4 (v·h) / h.z for v·h > 0. The quad's frame is the world's.
    NoL is l·ñ under the naive ``normal-map`` technique (its tilted normal, spec eq. (42)).
    """
    normal = np.array([delta[0], delta[1], math.sqrt(1.0 - delta @ delta)]) if technique == "normal-map" \
        else np.array([0.0, 0.0, 1.0])

    def g(h):
        voh = np.sum(h * v, axis=-1)
        l = 2.0 * voh[..., None] * h - v
        f = brdf(l, np.broadcast_to(v, l.shape), model, delta, technique)
        if radiance is not None:
            f = f * radiance(l / np.linalg.norm(l, axis=-1, keepdims=True))
        with np.errstate(divide="ignore", invalid="ignore"):
            weight = np.where(voh > 0.0, np.maximum(l @ normal, 0.0) * 4.0 * voh / h[..., 2], 0.0)
        return f * weight[..., None]

    centre = delta if model.deformation != "none" else (0.0, 0.0)
    return integrate_disk(g, center=centre, angles=2048)


# ---------------------------------------------------------------- the map


def test_equirect_mapping_follows_the_scene_model():
    image = np.zeros((8, 16, 3), np.float32)
    env = EnvironmentMap(Environment(image=image))
    uv = env.uv(np.array([[0, 0, -1.0], [0, 1.0, 0], [1.0, 0, 0], [-1.0, 0, 0], [0, -1.0, 0]]))
    np.testing.assert_allclose(uv[:, 1], [0.5, 0.0, 0.5, 0.5, 1.0], atol=1e-15)
    np.testing.assert_allclose(uv[[0, 2, 3], 0], [0.5, 0.75, 0.25], atol=1e-15)
    turned = EnvironmentMap(Environment(image=image, rotation=math.pi / 2))
    # The map turned +90° about +Y: what was at −Z now arrives from −X.
    np.testing.assert_allclose(turned.uv(np.array([[-1.0, 0, 0]]))[0], [0.5, 0.5], atol=1e-15)


def test_radiance_lookup_is_bilinear_with_intensity():
    image = np.zeros((4, 8, 3), np.float32)
    image[1, 3] = (8.0, 4.0, 2.0)                     # texel centre u = 3.5/8, v = 1.5/4
    env = EnvironmentMap(Environment(image=image, intensity=0.5))
    theta, phi = math.pi * 1.5 / 4, 2 * math.pi * (3.5 / 8 - 0.5)
    d = np.array([[math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi)]])
    np.testing.assert_allclose(env.radiance(d)[0], [4.0, 2.0, 1.0], rtol=1e-12)


def test_sampler_pdf_is_consistent_and_normalized(rng):
    image = rng.gamma(0.5, 1.0, (16, 32, 3)).astype(np.float32)
    image[3:5, 10:14] *= 200.0                        # a sun
    image[12:, :5] = 0.0                              # a dark corner (still reachable through the dilation)
    env = EnvironmentMap(Environment(image=image, rotation=0.8))
    d, pdf = env.sample(rng.random((20000, 2)))
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(env.pdf(d), pdf, rtol=1e-12)
    # ∫ pdf dω = 1: average pdf·4π over uniform directions.
    uniform = rng.normal(size=(400000, 3))
    uniform /= np.linalg.norm(uniform, axis=1, keepdims=True)
    assert np.mean(env.pdf(uniform)) * 4 * math.pi == pytest.approx(1.0, abs=0.02)


def test_sampler_texel_frequencies_match_their_probabilities(rng):
    from scipy.stats import chisquare

    image = rng.gamma(1.0, 1.0, (8, 16, 3)).astype(np.float32)
    env = EnvironmentMap(Environment(image=image))
    d, _ = env.sample(rng.random((200000, 2)))
    uv = env.uv(d)
    cells = np.floor(uv[:, 1] * 8).astype(int) * 16 + np.mod(np.floor(uv[:, 0] * 16).astype(int), 16)
    observed = np.bincount(cells, minlength=128)
    expected = env._probability * len(d)
    assert chisquare(observed, expected).pvalue > SIGNIFICANCE


def test_uniform_environment_gives_the_uniform_sphere_density():
    env = EnvironmentMap(uniform_environment(2.0))
    _, pdf = env.sample(np.random.default_rng(1).random((1000, 2)))
    np.testing.assert_allclose(pdf, 1.0 / (4.0 * math.pi), rtol=1e-12)


# ---------------------------------------------------------------- estimator


def test_white_furnace_ashikhmin_shirley_analytic():
    # Isotropic AS, white metal (F = 1), no deformation, v = N: with V_AS = 1/(4 VoH max(NoL, NoV)) the
    # albedo is ∫ D (2z² − 1) dω_h over z > 1/√2, which is
    # (e+1)[2(1 − s^(e+3))/(e+3) − (1 − s^(e+1))/(e+1)] with s = 1/√2.
    e = 20.0
    s = 2.0 ** -0.5
    albedo = (e + 1) * (2 * (1 - s ** (e + 3)) / (e + 3) - (1 - s ** (e + 1)) / (e + 1))
    material = Material(scratched=ScratchedAnisotropy(exponents=(e, e), deformation="none"))
    result = render(quad_scene(material, uniform_environment()), camera=view_camera(90.0), size=(SIZE, SIZE),
                    supersample=2, env_samples=32, workers=1)
    assert np.all(np.abs(image_z_score(result, albedo)) < Z_BOUND)
    assert result.metadata["monte_carlo"] and result.metadata["env_samples_per_pixel"] == 32


@pytest.mark.parametrize("mode, metallic, technique", [("smooth", 0.0, "mdf"), ("linear", 0.5, "mdf"),
                                                       ("smooth", 0.5, "normal-map")])
def test_furnace_deformed_anisotropic_matches_quadrature(mode, metallic, technique):
    delta_texel = (0.35, -0.2)
    colour = (0.8, 0.5, 0.2)
    material = Material(base_color=colour + (1.0,), metallic=metallic,
                        scratched=ScratchedAnisotropy(exponents=(300.0, 40.0), rotation=0.6, deformation=mode,
                                                      scratch=scratch_ref(delta_texel)))
    result = render(quad_scene(material, uniform_environment()), camera=view_camera(50.0), size=(SIZE, SIZE),
                    supersample=1, env_samples=64, workers=1, technique=technique)
    v = np.array([0.0, -math.cos(math.radians(50.0)), math.sin(math.radians(50.0))])
    delta = scratch_delta(constant_normal_map(delta_texel)[0, 0], 16)
    model = ModelMaterial("ashikhmin-shirley", (300.0, 40.0), 0.6, mode, False, colour, metallic)
    expected = albedo_by_quadrature(model, v, delta, technique)
    assert np.all(np.abs(image_z_score(result, expected)) < Z_BOUND), (result.radiance.mean(axis=(0, 1)), expected)


def test_environment_sampling_with_mis_matches_quadrature():
    # A smooth, bright-on-one-side sky (density peak ≈ 3 × uniform), so the env strategy joins the mix.
    height, width = 64, 128
    theta = np.pi * (np.arange(height) + 0.5) / height
    phi = 2 * np.pi * ((np.arange(width) + 0.5) / width - 0.5)
    e = np.stack(np.broadcast_arrays(np.sin(theta)[:, None] * np.sin(phi), np.cos(theta)[:, None],
                                     -np.sin(theta)[:, None] * np.cos(phi)), axis=-1)
    bright = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    sky = 0.1 + 3.0 * (1.0 + e @ bright) ** 2
    environment = Environment(image=np.repeat(sky[..., None], 3, axis=2).astype(np.float32), rotation=0.4)
    delta_texel = (-0.25, 0.3)
    material = Material(metallic=0.0, base_color=(0.6, 0.6, 0.6, 1.0),
                        scratched=ScratchedAnisotropy(exponents=(40.0, 120.0), deformation="smooth",
                                                      scratch=scratch_ref(delta_texel)))
    result = render(quad_scene(material, environment), camera=view_camera(65.0), size=(SIZE, SIZE), supersample=1,
                    env_samples=64, workers=1)
    assert result.metadata["strategies"] == ["lobe", "env", "cosine"]
    v = np.array([0.0, -math.cos(math.radians(65.0)), math.sin(math.radians(65.0))])
    delta = scratch_delta(constant_normal_map(delta_texel)[0, 0], 16)
    model = ModelMaterial("ashikhmin-shirley", (40.0, 120.0), 0.0, "smooth", False, (0.6, 0.6, 0.6), 0.0)
    expected = albedo_by_quadrature(model, v, delta, radiance=EnvironmentMap(environment).radiance)
    assert np.all(np.abs(image_z_score(result, expected)) < Z_BOUND), (result.radiance.mean(axis=(0, 1)), expected)


def test_lost_samples_and_grazing_rims_stay_finite():
    # A broad lobe under a large smooth Δ loses samples past the rim and meets pdf_deformed's rim case.
    material = Material(metallic=0.0, scratched=ScratchedAnisotropy(
        exponents=(10.0, 10.0), scratch=scratch_ref((0.6, -0.5))))
    result = render(quad_scene(material, uniform_environment()), camera=view_camera(20.0), size=(8, 8),
                    supersample=1, env_samples=256, workers=1)
    assert np.isfinite(result.radiance).all() and np.isfinite(result.variance).all()


def test_tiles_shrink_only_for_huge_sample_counts():
    from burnish.conformance.reference.render import TILE, _tile_side

    assert _tile_side(16, 4) == TILE and _tile_side(1, 0) == TILE
    assert _tile_side(16, 4096) == 4 and _tile_side(64, 1 << 20) == 1


def test_variance_halves_when_samples_double():
    """The plain Monte Carlo variance (what a candidate is allowed) follows 1/N; the estimate's own
    (randomized QMC, from replicates) falls at least as fast: 3.8× from 32 to 64 samples here."""
    material = Material(metallic=0.0, scratched=ScratchedAnisotropy(exponents=(100.0, 20.0),
                                                                    scratch=scratch_ref((0.2, 0.1))))
    scene = quad_scene(material, uniform_environment())
    results = [render(scene, camera=view_camera(60.0), size=(SIZE, SIZE), supersample=1, env_samples=n,
                      workers=1) for n in (32, 64)]
    plain = [r.plain_variance.mean() for r in results]
    own = [r.variance.mean() for r in results]
    assert plain[0] / plain[1] == pytest.approx(2.0, rel=0.2)
    assert own[0] / own[1] > 2.0 * 0.8          # 0.8: the same latitude as the 1/N check above


def test_replicate_variance_is_calibrated_and_below_the_plain_one():
    """Over the image, the squared error against a 32× larger render matches the variance the
    replicates report (σ neither over- nor understated; the mean of err²/σ̂² per pixel would not
    be 1 but ν/(ν − 2) with ν = 7 degrees of freedom), and the stratified points beat independent ones: on this
    smooth integrand (a gamma-noise sky through a scratched lobe, 64 samples in 8 replicates of 8)
    the replicates' variance is under ¾ of the plain Monte Carlo variance at the same samples
    (measured 0.57; the gain grows with the points per replicate)."""
    material = Material(metallic=0.3, scratched=ScratchedAnisotropy(exponents=(60.0, 15.0),
                                                                    scratch=scratch_ref((0.25, -0.1))))
    rng = np.random.default_rng(11)
    env = Environment(image=(0.2 + rng.gamma(2.0, 0.5, (16, 32, 3))).astype(np.float32))
    scene = quad_scene(material, env)
    options = dict(camera=view_camera(50.0), size=(24, 24), supersample=1, workers=1)
    estimate = render(scene, env_samples=64, seed=1, **options)
    truth = render(scene, env_samples=2048, seed=2, **options)
    ratio = np.mean((estimate.radiance - truth.radiance) ** 2) / np.mean(estimate.variance + truth.variance)
    # 24² pixels, each channel's squared error an independent draw (channels of a pixel are
    # correlated: ~600 independent values): their mean is within ±0.2 of the variance at > 3σ.
    assert 0.8 < ratio < 1.25, ratio
    assert estimate.variance.mean() < 0.75 * estimate.plain_variance.mean()


def test_same_seed_same_bytes_and_workers_do_not_matter():
    rng = np.random.default_rng(5)
    env = Environment(image=rng.gamma(0.7, 1.0, (16, 32, 3)).astype(np.float32), rotation=0.3, intensity=1.5)
    material = Material(metallic=0.2, scratched=ScratchedAnisotropy(exponents=(50.0, 200.0),
                                                                    scratch=scratch_ref((0.1, 0.3))))
    scene = quad_scene(material, env)
    camera = look_at([0.5, -1.5, 2.0], [0.0, 0.0, 0.0], yfov=1.2)
    options = dict(camera=camera, size=(40, 24), supersample=2, env_samples=8, seed=7)
    one = render(scene, workers=1, **options)
    again = render(scene, workers=1, **options)
    two = render(scene, workers=2, **options)
    for other in (again, two):
        assert one.radiance.tobytes() == other.radiance.tobytes()
        assert one.variance.tobytes() == other.variance.tobytes()
        assert one.coverage.tobytes() == other.coverage.tobytes()
    assert np.isfinite(one.radiance).all() and (one.radiance > 0).all()     # the background shows the map
    reseeded = render(scene, workers=1, **(options | {"seed": 8}))
    assert reseeded.radiance.tobytes() != one.radiance.tobytes()


def test_background_shows_the_environment_exactly():
    env = Environment(image=np.random.default_rng(2).random((8, 16, 3)).astype(np.float32), intensity=2.0)
    scene = Scene(environment=env)
    camera = look_at([0.0, 0.0, 0.0], [0.3, 0.2, -1.0], yfov=1.0)
    result = render(scene, camera=camera, size=(12, 10), supersample=1, workers=1)
    from burnish.conformance.reference.camera import generate_rays

    j, i = np.meshgrid(np.arange(10) + 0.5, np.arange(12) + 0.5, indexing="ij")
    _, d, _, _ = generate_rays(camera, (12, 10), i.ravel(), j.ravel())
    expected = EnvironmentMap(env).radiance(d / np.linalg.norm(d, axis=1, keepdims=True)).reshape(10, 12, 3)
    np.testing.assert_allclose(result.radiance, expected, rtol=1e-14)
    np.testing.assert_array_equal(result.variance, 0.0)
