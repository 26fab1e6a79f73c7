"""Environment lighting: the importance-sampled specular and diffuse terms (furnace), orientation."""

from __future__ import annotations

import numpy as np
import pytest

from burnish.conformance.model.brdf import F0_DIELECTRIC, brdf, brdf_core
from burnish.scene.model import Environment, Instance, Material, Scene
from burnish.viewer.camera import View, look_at, perspective
from burnish.viewer.environment import equirect_directions, sampling_tables
from burnish.viewer.renderer import Renderer, RenderSettings

from . import flat_quad as quad

IBL_SIZE = 24
IBL_SAMPLES = 1024
#: CPU integral: stratified uniform hemisphere, STRATA² samples (seeded): ~0.5 % noise on these
#: lobes; the GPU's 1024 Hammersley samples add ~1 %; 3 % is a few times both.
STRATA = 320
FURNACE_RTOL = 0.03


#: The diffuse furnace: a white dielectric plate (metallic 0, roughness 1) seen 75° from its normal,
#: where Schlick's weight at NoV, 1 − F(0.26) = 0.75, and the mean of 1 − F(VoH) over the directions
#: f_d integrates (0.95 here) differ most. A narrow view keeps NoV nearly constant over the
#: DIFFUSE_SIZE² pixels, whose mean is compared.
DIFFUSE_VIEW_ANGLE = np.radians(75.0)
DIFFUSE_SIZE = 8
DIFFUSE_SAMPLES = 256
#: Against the CPU integral's ~0.5 % and the viewer's 64 cosine-weighted (and 64 map) samples,
#: averaged over 64 pixels: 1.5 %, a fourteenth of the 21 % that Fresnel at NoV moves the plate.
DIFFUSE_RTOL = 0.015


def _stratified_hemisphere(seed):
    """STRATA² directions uniform over the upper hemisphere (jittered strata of z and φ), and their z."""
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(STRATA), np.arange(STRATA), indexing="ij")
    u = (np.stack((i, j), -1).reshape(-1, 2) + rng.random((STRATA * STRATA, 2))) / STRATA
    z = u[:, 0]
    r = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    phi = 2.0 * np.pi * u[:, 1]
    return np.stack((r * np.cos(phi), r * np.sin(phi), z), -1), z


def _core_furnace_cpu(v, base_color, metallic, roughness):
    """∫ f(l, v) l.z dl of the core BRDF (f_d included) over the upper hemisphere, stratified."""
    l, z = _stratified_hemisphere(5)
    f = brdf_core(l, np.broadcast_to(v, l.shape), base_color, metallic, roughness)
    return (f * z[:, None]).mean(axis=0) * 2.0 * np.pi


@pytest.mark.parametrize("ibl_sampling", ["mis", "filtered"])
def test_ibl_diffuse_furnace_weights_each_direction_by_its_own_fresnel(ctx, ibl_sampling):
    """Under a white environment a white dielectric at grazing view reflects ∫ (f_d + f_s) cos, with
    f_d's Fresnel weight 1 − F(VoH) at each incident direction (spec eq. (16)), as the model's brdf.
    The irradiance times 1 − F(NoV) of most real-time IBL (the viewer's SH9 term before) is 21 %
    darker here, which the check rejects; so is an estimator that misses the map's share."""
    base_color = (1.0, 1.0, 1.0, 1.0)
    material = Material(base_color=base_color, metallic=0.0, roughness=1.0)
    scene = Scene(instances=[Instance(quad.quad_primitive(), np.eye(4))], materials=[material],
                  environment=Environment(np.ones((32, 64, 3), np.float32)))
    v = np.array([np.sin(DIFFUSE_VIEW_ANGLE), 0.0, np.cos(DIFFUSE_VIEW_ANGLE)])
    eye = 4.0 * v
    view = View(look_at(eye, (0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0)), perspective(0.02, 1.0, 0.05, 100.0),
                np.append(eye, 1.0))
    renderer = Renderer(ctx, scene)
    image = renderer.render(view, RenderSettings(DIFFUSE_SIZE, DIFFUSE_SIZE, samples=DIFFUSE_SAMPLES,
                                                 ibl_sampling=ibl_sampling, background=False))
    renderer.release()
    got = image[..., :3].reshape(-1, 3).mean(axis=0)
    # v in the tangent frame: the BRDF is isotropic, so only NoV matters.
    v_t = np.array([np.sin(DIFFUSE_VIEW_ANGLE), 0.0, np.cos(DIFFUSE_VIEW_ANGLE)])
    want = _core_furnace_cpu(v_t, base_color[:3], 0.0, 1.0)
    np.testing.assert_allclose(got, want, rtol=DIFFUSE_RTOL)
    # The check can fail: the same with f_d's Fresnel taken at NoV (white sky: irradiance π).
    specular = _core_furnace_cpu(v_t, (0.0, 0.0, 0.0), 0.0, 1.0)   # f_s alone: a black base colour
    fresnel_nov = F0_DIELECTRIC + (1.0 - F0_DIELECTRIC) * (1.0 - v_t[2]) ** 5
    at_nov = specular + (1.0 - fresnel_nov) * np.asarray(base_color[:3])
    assert np.all(np.abs(at_nov / want - 1.0) > 5 * DIFFUSE_RTOL), (at_nov, want)


def _furnace_cpu(v, model, delta):
    """∫ f(l, v) l.z dl over the upper hemisphere, by stratified uniform sampling."""
    l, z = _stratified_hemisphere(11)
    f = brdf(l, np.broadcast_to(v, l.shape), model, delta)
    return (f * z[:, None]).mean(axis=0) * 2.0 * np.pi


CASES = [(d, m) for d in ("ashikhmin-shirley", "ward", "ggx") for m in ("none", "linear", "smooth")]


@pytest.mark.parametrize("distribution, deformation", CASES, ids=[f"{d}-{m}" for d, m in CASES])
def test_ibl_furnace_matches_hemisphere_integral(ctx, monkeypatch, distribution, deformation):
    """Under a white environment the specular IBL is ∫ f cos: the sampler's pdf (spec eq. (37)
    for the deformed modes) must weight the samples right, or the estimate is biased."""
    monkeypatch.setattr(quad, "EXPONENTS", (20.0, 80.0))          # lobes the CPU integral resolves
    monkeypatch.setattr(quad, "WARD_ROUGHNESS", (0.2, 0.35))
    material = quad.ext_material(distribution, deformation, False, quad.constant_scratch())
    scene = Scene(instances=[Instance(quad.quad_primitive(), np.eye(4))], materials=[material],
                  environment=Environment(np.ones((32, 64, 3), np.float32)))
    renderer = Renderer(ctx, scene)
    image = renderer.render(quad.camera_view(), RenderSettings(IBL_SIZE, IBL_SIZE, samples=IBL_SAMPLES, background=False))
    renderer.release()
    assert np.all(np.isfinite(image))
    _, v, _ = quad.pixel_geometry(IBL_SIZE)
    model = quad.model_material(distribution, deformation, False)
    for i, j in ((3, 3), (12, 12), (20, 6), (6, 20)):
        want = _furnace_cpu(v[i, j], model, quad.expected_delta())
        np.testing.assert_allclose(image[i, j, :3], want, rtol=FURNACE_RTOL, err_msg=f"pixel {(i, j)}")


def _spot_environment(direction_env, width=256, radius=0.08, radiance=50.0):
    d, _ = equirect_directions(width // 2, width)
    spot = (d @ np.asarray(direction_env, float)) > np.cos(radius)
    return np.repeat(np.where(spot[..., None], radiance, 0.02), 3, axis=-1).astype(np.float32)


def test_environment_orientation_background_and_reflection(ctx):
    """A bright spot at map direction e appears in world direction R_y(rotation) e (environment.py):
    in the background seen straight on, and in a mirror-like core material's reflection."""
    e = np.array([0.0, 0.0, -1.0])                 # the map's centre (u = 0.5, v = 0.5)
    rotation = np.radians(90.0)
    world = np.array([-1.0, 0.0, 0.0])             # R_y(90°) (0, 0, −1)
    env = Environment(_spot_environment(e), rotation=rotation)
    size = 33
    # Background: a camera at the origin looking along `world` sees the spot in its centre.
    view = View(look_at((0, 0, 0), world), perspective(0.5, 1.0, 0.1, 10.0), np.array([0, 0, 0, 1.0]))
    renderer = Renderer(ctx, Scene(environment=env))
    image = renderer.render(view, RenderSettings(size, size, use_environment=True))
    renderer.release()
    assert image[size // 2, size // 2, 0] > 10.0 and image[0, 0, 0] < 1.0
    assert np.all(image[..., 3] == 0.0), "the background is not coverage"
    # Reflection: a mirror-like quad facing +Z, seen straight on from +Z, reflects world +Z at
    # the image centre. The spot is at map direction (−1, 0, 0), which R_y(90°) turns to +Z.
    mirror = Material(base_color=(1, 1, 1, 1), metallic=1.0, roughness=0.05)
    eye = np.array([0.0, 0.0, 3.0])
    view = View(look_at(eye, (0, 0, 0)), perspective(0.6, 1.0, 0.1, 20.0), np.append(eye, 1.0))
    centre = {}
    for degrees in (90.0, 0.0):
        env = Environment(_spot_environment((-1.0, 0.0, 0.0)), rotation=np.radians(degrees))
        scene = Scene(instances=[Instance(quad.quad_primitive(half=4.0), np.eye(4))], materials=[mirror], environment=env)
        renderer = Renderer(ctx, scene)
        image = renderer.render(view, RenderSettings(size, size, samples=64, background=False))
        renderer.release()
        centre[degrees] = image[size // 2, size // 2, 0]
        if degrees == 90.0:
            # The reflected spot is a plateau (a disk of constant radiance): its centroid, not the
            # argmax, which the estimator's last digits move across the plateau (MIS, the default).
            bright = image[..., 0] > 0.5 * image[..., 0].max()
            rows, cols = np.nonzero(bright)
            assert abs(rows.mean() - size // 2) <= 1 and abs(cols.mean() - size // 2) <= 1, \
                "the reflection must be centred"
            assert image[0, 0, 0] < 0.1 * centre[degrees]
    assert centre[90.0] > 5.0 and centre[0.0] < 0.5, centre


@pytest.mark.parametrize("column", [5, 0], ids=["inside", "on-the-u-seam"])
def test_map_sampling_density_covers_the_bilinear_footprint_of_a_bright_texel(column):
    """One texel 10⁶ × brighter than a 16 × 8 map: bilinear lookups spread it half a texel into each
    neighbour, so the map sampler's density (per solid angle) in all 3 × 3 cells around it must be
    the bright texel's (u wraps: at column 0 the neighbours are columns 15 and 1), and 10⁶ × lower
    elsewhere. With each texel's own luminance the neighbours got the dim density, and only the
    lobe's samples found the bright radiance there."""
    image = np.full((8, 16, 3), 1e-3)
    image[3, column] = 1e3
    _, _, density = sampling_tables(image)
    rows, cols = np.arange(2, 5)[:, None], np.array([column - 1, column, column + 1])[None, :] % 16
    bright = density[rows, cols]
    assert np.allclose(bright, density[3, column], rtol=1e-6)
    rest = np.ones(density.shape, bool)
    rest[rows, cols] = False
    assert np.allclose(density[rest] * 1e6, density[3, column], rtol=1e-5)


def test_guide_tables_bracket_the_same_index_as_a_full_cdf_search():
    """guide_tables on the sampling CDFs of a map with a 10⁶ × hot texel and black rows (long
    flat runs and one huge step): for 20 000 float32 u (random, and exactly on and beside every
    bin edge) the binary search over [lo, hi] of u's float32 bin, as environment.glsl runs it,
    finds the first k with cdf[k] > u that a search of the whole row finds. A bracket that starts
    one index late (where it can) misses some: the check can fail."""
    from burnish.viewer.environment import guide_tables

    image = np.full((16, 32, 3), 1e-3)
    image[5, 7] = 1e3
    image[9:12] = 0.0
    marginal, conditional, _ = sampling_tables(image)
    rng = np.random.default_rng(3)
    for cdf in (marginal, conditional[5], conditional[0]):
        lo, hi = guide_tables(cdf)
        n = cdf.size
        edges = (np.arange(n + 1) / n).astype(np.float32)
        u = np.concatenate((rng.random(20000).astype(np.float32), edges[:-1],
                            np.nextafter(edges[1:], np.float32(0)), np.nextafter(edges[:-1], np.float32(1))))
        u = u[u < 1.0]
        want = np.minimum(np.searchsorted(cdf, u, side="right"), n - 1)
        bins = np.clip((u * np.float32(n)).astype(np.int64), 0, n - 1)

        def search(lo_, hi_):
            got = []
            for x, a, b in zip(u, lo_[bins].astype(int), hi_[bins].astype(int)):
                while a < b:
                    mid = (a + b) // 2
                    if cdf[mid] > x:
                        b = mid
                    else:
                        a = mid + 1
                got.append(a)
            return np.array(got)

        assert np.array_equal(search(lo, hi), want)
        assert np.all(lo <= hi)
        assert not np.array_equal(search(np.minimum(lo + 1, hi), hi), want)
