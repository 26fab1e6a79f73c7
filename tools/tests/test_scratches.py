"""The scratch-map generator (paper §2.4): seamlessness, unit normals, analytic gradients,
orientation statistics, depth and stretch response, determinism, and the command line.

Maps are small (≤ 512²) so the whole file runs in a few seconds. Normals are decoded as a
consumer does, spec eq. (18): n = 2c/(2^b − 1) − 1.
"""

from __future__ import annotations

import hashlib
import json
import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from burnish import cli
from burnish import png
from burnish.tools.scratches import files as scratch_io, generator as scratches, raster as scratch_raster

# One 16-bit code step in decoded units; |n| of a decoded texel is 1 within about √3 of them.
STEP16 = 2.0 / 65535.0
STEP8 = 2.0 / 255.0


def decode(codes: np.ndarray) -> np.ndarray:
    """Spec eq. (18): (..., 3) uint8/uint16 codes -> float64 normals."""
    top = float(np.iinfo(codes.dtype).max)
    return 2.0 * codes.astype(np.float64) / top - 1.0


def slopes(normal: np.ndarray):
    """(∂h/∂x, ∂h/∂Y) of the surface from its normals (x right, Y up), n ∝ (−∂h/∂x, −∂h/∂Y, 1)."""
    return -normal[..., 0] / normal[..., 2], -normal[..., 1] / normal[..., 2]


def structure_tensor(normal: np.ndarray):
    """The map's structure tensor J = Σ ∇h ∇hᵀ, as (pit axis in degrees [0, 180), coherence).

    Coherence (λ1 − λ2)/(λ1 + λ2) = |J_xx − J_yy + 2i J_xy| / (J_xx + J_yy); the dominant
    gradient runs across the pits, so the pits' axis is 90° from it.
    """
    gx, gy = slopes(normal)
    jxx, jyy, jxy = (gx * gx).sum(), (gy * gy).sum(), (gx * gy).sum()
    z = complex(jxx - jyy, 2.0 * jxy)
    return (math.degrees(np.angle(z) / 2.0) + 90.0) % 180.0, abs(z) / (jxx + jyy)


def half_width_from_ratio(ratio: float) -> float:
    """Solve sin(2w)/(2w) = ratio for w in degrees: for θ uniform in μ ± w the mean of
    e^{2i(θ − μ)} is sin(2w)/(2w), and the map's coherence scales by exactly that factor."""
    lo, hi = 1e-9, math.pi / 2
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if math.sin(2 * mid) / (2 * mid) > ratio else (lo, mid)
    return math.degrees(lo)


def one_pit(size=64, angle=0.0, stretch=3.0, radius=6.0, depth=0.5, x=32.0, y=32.0):
    params = scratches.ScratchParams(size=size, seed=0, layers=())
    pits = scratches.Pits(*(np.array([v], np.float64) for v in (x, y, radius, stretch, angle, depth)),
                          layer=np.zeros(1, np.int16))
    return scratches.surface(params, pits)


# --- flat maps and unit normals -------------------------------------------------------------

@pytest.mark.parametrize("params", [
    scratches.preset("random", size=32, pits=0),
    scratches.preset("random", size=32, seed=3, depth=(0.0, 0.0)),
], ids=["no-pits", "depth-0"])
@pytest.mark.parametrize("bits", [8, 16])
def test_flat_map_decodes_to_the_unperturbed_normal(params, bits):
    """A flat map is the code nearest (0, 0, 1) in every texel: (2^(b−1), 2^(b−1), 2^b − 1).

    (2^b − 1 is odd, so eq. (18) has no code for exactly 0; the two nearest decode to ±1/(2^b − 1)
    and round-half-to-even picks 2^(b−1). Its Δ (spec eq. (19)) is below 1/(2^b − 1) · √2.)
    """
    codes = scratches.generate(params, bits=bits).normal
    half, top = 2 ** (bits - 1), 2 ** bits - 1
    assert np.all(codes == np.array([half, half, top]))
    n = decode(codes)
    np.testing.assert_allclose(n, np.broadcast_to([0.0, 0.0, 1.0], n.shape), atol=1.0 / top, rtol=0)
    height, normal, _ = scratches.surface(params)
    assert np.all(height == 0.0) and not np.signbit(height).any()
    assert np.all(normal == np.array([0.0, 0.0, 1.0]))   # exactly, before quantization


@pytest.mark.parametrize("name", list(scratches.PRESETS))
def test_every_texel_decodes_to_a_unit_normal_with_positive_z(name):
    params = scratches.preset(name, size=256, seed=11)
    for bits, step in ((16, STEP16), (8, STEP8)):
        n = decode(scratches.generate(params, bits=bits).normal)
        assert np.all(np.abs(np.linalg.norm(n, axis=-1) - 1.0) <= math.sqrt(3) * step / 2 + 1e-12)
        # MAX_SLOPE clamps the rim: n.z ≥ 1/√(1 + 7²) before quantization.
        assert n[..., 2].min() >= 1.0 / math.sqrt(1.0 + scratch_raster.MAX_SLOPE**2) - step
        assert np.isfinite(n).all()


# --- the surface model ----------------------------------------------------------------------

@pytest.mark.parametrize("size, stretch", [(100, (1.0, 6.0)), (37, (1.0, 3.0)), (64, (6.0, 12.0))])
def test_surface_is_the_minimum_over_pits_and_their_periodic_images(size, stretch):
    """The tiled, culled, batched rasterizer equals the model evaluated by brute force: every
    pit and each of its 9 periodic images over the whole map, min with the plane. Sizes that
    are not multiples of the tile size, and pits reaching across the whole map, included."""
    params = scratches.preset("random", size=size, seed=size, pits=40, radius=(1.0, 5.0), stretch=stretch)
    pits = scratches.draw_pits(params)
    height, _, _ = scratches.surface(params, pits)
    arr = pits.arrays()
    col = np.arange(size, dtype=np.float64)[None, :] + 0.5
    row = np.arange(size, dtype=np.float64)[:, None] + 0.5
    expected = np.zeros((size, size))
    for i in range(len(arr)):
        for ky in (-1, 0, 1):
            for kx in (-1, 0, 1):
                dx = col - (arr.x[i] + kx * size)
                dY = -(row - (arr.y[i] + ky * size))
                u = dx * (arr.cos[i] / arr.a[i]) + dY * (arr.sin[i] / arr.a[i])
                v = dY * (arr.cos[i] / arr.b[i]) - dx * (arr.sin[i] / arr.b[i])
                q = u * u + v * v
                depth = arr.depth[i] * arr.b[i]
                expected = np.minimum(expected, np.where(q < 1, -depth * np.sqrt(np.maximum(1 - q, 0)), 0))
    # The winner is picked on float32 depths: within float32 rounding of the true minimum.
    np.testing.assert_allclose(height, expected, atol=1e-6, rtol=0)
    assert (height < 0).mean() > 0.2


# --- convention and analytic normals --------------------------------------------------------

def test_single_pit_walls_face_inward_with_y_up():
    """Row 0 is the top, +Y points up: above the centre the wall's normal points down."""
    height, normal, _ = one_pit(angle=0.0)
    assert height[32, 32] == pytest.approx(-3.0, abs=0.02)       # d = depth · r = 0.5 · 6
    assert normal[32, 45, 0] < -0.1 and normal[32, 19, 0] > 0.1  # right wall faces left
    assert normal[28, 32, 1] < -0.1 and normal[36, 32, 1] > 0.1  # upper wall (row 28) faces down
    # Stretch 3 at θ = 0 lies along x: the pit is 36 texels wide and 12 tall.
    assert (height[32] < 0).sum() == pytest.approx(36, abs=2)
    assert (height[:, 32] < 0).sum() == pytest.approx(12, abs=2)


def test_single_pit_orientation_is_counter_clockwise():
    """θ = 45° puts the long axis from lower-left to upper-right (toward row 0 on the right)."""
    height, _, _ = one_pit(angle=45.0, stretch=4.0, radius=3.0)
    assert height[32 - 8, 32 + 8] < 0 and height[32 + 8, 32 - 8] < 0
    assert height[32 - 8, 32 - 8] == 0 and height[32 + 8, 32 + 8] == 0


def test_analytic_normals_agree_with_finite_differences_away_from_rims():
    params = scratches.preset("random", size=192, seed=5, pits=120, radius=(6.0, 14.0),
                              stretch=(1.0, 3.0), depth=(0.3, 0.8))
    pits = scratches.draw_pits(params)
    height, normal, codes = scratches.surface(params, pits)
    gx, gy = slopes(normal)
    # Central differences on the torus; ∂/∂Y = −∂/∂row.
    fx = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) / 2.0
    fy = -(np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) / 2.0
    # Inside one pit (same winner at the 4 neighbours) and away from its rim: q < 0.6, where
    # q = 1 − (h/d)² from h = −d √(1 − q).
    same = np.ones_like(codes, bool)
    for axis in (0, 1):
        for shift in (-1, 1):
            same &= np.roll(codes, shift, axis=axis) == codes
    index = np.maximum(codes.astype(np.int64) - 1, 0) // 9
    d = pits.depth[index] * pits.radius[index]
    q = 1.0 - (height / np.where(codes > 0, d, 1.0)) ** 2
    mask = same & (codes > 0) & (q < 0.6)
    assert mask.sum() > 5000
    error = np.hypot(gx - fx, gy - fy)[mask]
    scale = np.hypot(gx, gy)[mask]
    # Central differences err by h'''/6 per texel²: a few % of the slope for these radii.
    assert np.all(error <= 0.01 + 0.08 * scale)
    assert np.median(error / np.maximum(scale, 1e-3)) < 0.01


# --- seamlessness ---------------------------------------------------------------------------

def _seam_zscores(field):
    """Per axis: mean |Δ| between neighbouring columns (rows), and the z-score of the wrap
    pair (last, first) among the interior pairs."""
    scores = []
    for axis in (1, 0):
        diff = np.abs(np.roll(field, -1, axis=axis) - field)
        diff = diff.reshape(diff.shape[:2] + (-1,)).sum(axis=-1).mean(axis=1 - axis)
        interior, seam = diff[:-1], diff[-1]
        scores.append(abs(seam - interior.mean()) / interior.std())
    return scores


@pytest.mark.parametrize("name", ["pits", "random", "directional", "brushed", "mixed"])
def test_wrap_seam_is_statistically_an_interior_neighbour(name):
    scratch = scratches.generate(scratches.preset(name, size=256, seed=2), height=True)
    height = scratch.height.astype(np.float64)
    assert max(_seam_zscores(height)) < 3.0
    assert max(_seam_zscores(decode(scratch.normal))) < 3.0
    # The statistic discriminates: a crop (not periodic) cuts pits at its wrap seam.
    assert max(_seam_zscores(height[:200, :200])) > 4.5


def test_torus_translation_rolls_the_map():
    """Moving every pit by whole texels (mod N) rolls the map: pits wrap exactly."""
    params = scratches.preset("random", size=128, seed=4, pits=300)
    pits = scratches.draw_pits(params)
    shifted = replace(pits, x=(pits.x + 50.0) % 128, y=(pits.y + 77.0) % 128)
    h0, n0, _ = scratches.surface(params, pits)
    h1, n1, _ = scratches.surface(params, shifted)
    np.testing.assert_allclose(h1, np.roll(h0, (77, 50), axis=(0, 1)), atol=1e-9)
    assert np.mean(np.abs(n1 - np.roll(n0, (77, 50), axis=(0, 1))) < 1e-7) > 0.9999


def test_pits_longer_than_half_the_map_wrap_onto_themselves():
    height, normal, _ = one_pit(size=32, radius=2.0, stretch=15.0, x=3.0, y=16.0)   # 60 long
    assert (height[16] < 0).all()                  # the groove runs across the seam, all round
    assert np.isfinite(normal).all() and normal[..., 2].min() > 0


# --- orientation statistics, depth and stretch ----------------------------------------------

DIRECTIONAL = dict(orientation="directional", radius=(2.0, 4.0), stretch=(4.0, 8.0), depth=(0.3, 0.6))


@pytest.mark.parametrize("angle, spread", [(30.0, 15.0), (120.0, 15.0), (-20.0, 40.0)])
def test_directional_orientation_matches_the_request(angle, spread):
    """Mean within 3°; spread within 20 %, from the coherence ratio to a spread-0 twin (the
    same seed draws the same pits, only their angles differ, so the pits' own anisotropy
    cancels)."""
    def measure(spread):
        params = scratches.preset("directional", size=512, seed=1, pits=3000, angle=angle, spread=spread,
                                  **DIRECTIONAL)
        return structure_tensor(decode(scratches.generate(params).normal))

    axis, coherence = measure(spread)
    _, coherence0 = measure(0.0)
    assert abs((axis - angle + 90.0) % 180.0 - 90.0) <= 3.0
    assert half_width_from_ratio(coherence / coherence0) == pytest.approx(spread, rel=0.2)


def test_random_orientation_has_no_preferred_direction():
    def coherence(orientation):
        params = scratches.preset("random", size=512, seed=1, pits=3000,
                                  **(DIRECTIONAL | {"orientation": orientation}))
        return structure_tensor(decode(scratches.generate(params).normal))[1]

    # Same pits all aligned give ~0.93; uniform over 180° leaves sampling noise (~0.05).
    assert coherence("random") < 0.12 * coherence("directional")


def test_depth_scales_slope_monotonically():
    means = []
    for depth in (0.05, 0.1, 0.2, 0.4, 0.8, 1.6):
        params = scratches.preset("random", size=128, seed=8, pits=200, depth=(depth, depth))
        gx, gy = slopes(decode(scratches.generate(params).normal))
        means.append(np.hypot(gx, gy).mean())
    assert all(b > a for a, b in zip(means, means[1:]))
    assert means[1] / means[0] == pytest.approx(2.0, rel=0.05)   # linear while below the clamp


def test_stretch_increases_measured_anisotropy():
    coherences = []
    for stretch in (1.0, 2.0, 4.0, 8.0):
        params = scratches.preset("directional", size=256, seed=6, pits=400, angle=0.0, spread=0.0,
                                  radius=(3.0, 5.0), stretch=(stretch, stretch))
        coherences.append(structure_tensor(decode(scratches.generate(params).normal))[1])
    assert coherences[0] < 0.1
    assert all(b > a for a, b in zip(coherences, coherences[1:]))


# --- determinism ----------------------------------------------------------------------------

def test_sincos_deg_matches_libm_and_is_exact_on_axes():
    reduced = np.linspace(-45.0, 45.0, 20001)           # the polynomial's own interval
    sin, cos = scratches.sincos_deg(reduced)
    np.testing.assert_allclose(sin, np.sin(np.radians(reduced)), atol=2.5e-16, rtol=0)
    np.testing.assert_allclose(cos, np.cos(np.radians(reduced)), atol=2.5e-16, rtol=0)
    # Other quadrants: libm's sin(radians(x)) itself errs by ~|x|·1e-16 here (rounded π/180).
    degrees = np.linspace(-720.0, 720.0, 20001)
    sin, cos = scratches.sincos_deg(degrees)
    np.testing.assert_allclose(sin, np.sin(np.radians(degrees)), atol=2e-15, rtol=0)
    np.testing.assert_allclose(cos, np.cos(np.radians(degrees)), atol=2e-15, rtol=0)
    s, c = scratches.sincos_deg(np.array([90.0, 180.0, 720.0]))
    assert s[0] == 1.0 and c[1] == -1.0 and c[0] == 0.0 and s[2] == 0.0


def test_pixels_are_pinned():
    """The same parameters give the same pixels on every machine (IEEE basic arithmetic only).
    If this changes on purpose, bump scratches.GENERATOR_VERSION and update the hash."""
    codes = scratches.generate(scratches.preset("directional", size=64, seed=7)).normal
    assert scratch_io.pixels_sha256(codes) == PINNED_DIRECTIONAL_64_SEED_7


PINNED_DIRECTIONAL_64_SEED_7 = "224e771ac90ad12d144a63c4374910313633461b64285d6ea7e3ab13ab2e8bf6"


def test_cli_output_is_byte_identical_across_runs(tmp_path):
    outputs = []
    for run in ("a", "b"):
        folder = tmp_path / run
        folder.mkdir()
        argv = ["scratches", "--preset", "mixed", "--size", "160", "--seed", "7", "-q",
                "--height", str(folder / "h.png"), "-o", str(folder / "s.png")]
        if run == "a":
            assert cli.main(argv) == 0
        else:   # a separate interpreter
            subprocess.run([sys.executable, "-m", "burnish", *argv], check=True)
        outputs.append({p.name: p.read_bytes() for p in folder.iterdir()})
    assert sorted(outputs[0]) == ["h.png", "s.json", "s.png"]
    assert outputs[0] == outputs[1]


def test_sidecar_regenerates_the_map(tmp_path):
    first = tmp_path / "first.png"
    assert cli.main(["scratches", "--preset", "brushed", "--size", "128", "--seed", "3", "--angle", "60",
                     "--bits", "8", "-q", "-o", str(first)]) == 0
    record = json.loads((tmp_path / "first.json").read_text())
    assert record["generator_version"] == scratches.GENERATOR_VERSION
    assert record["params"]["layers"][0]["angle"] == 60.0
    assert "/" not in record["normal_map"]["file"]           # no machine paths
    again = tmp_path / "again.png"
    assert cli.main(["scratches", "--from", str(tmp_path / "first.json"), "-q",   # bits from the sidecar
                     "-o", str(again)]) == 0
    assert png.read_png(again).dtype == np.uint8
    assert png.read_png(again).tobytes() == png.read_png(first).tobytes()
    assert hashlib.sha256(png.read_png(again).astype(">u1").tobytes()).hexdigest() == \
        record["normal_map"]["pixels_sha256"]
    params = scratches.preset("mixed", size=200, seed=9)
    assert scratches.ScratchParams.from_json(json.loads(json.dumps(params.to_json()))) == params


def test_adding_pits_keeps_the_earlier_ones():
    few = scratches.draw_pits(scratches.preset("random", size=64, pits=10))
    many = scratches.draw_pits(scratches.preset("random", size=64, pits=30))
    np.testing.assert_array_equal(many.x[:10], few.x)
    np.testing.assert_array_equal(many.angle[:10], few.angle)


# --- outputs --------------------------------------------------------------------------------

def test_height_png_decodes_to_the_height_field(tmp_path):
    params = scratches.preset("pits", size=96, seed=1)
    scratch = scratches.generate(params, height=True)
    scratch_io.save(scratch, params, tmp_path / "n.png", height_path=tmp_path / "h.png")
    record = json.loads((tmp_path / "n.json").read_text())["height_map"]
    codes = png.read_png(tmp_path / "h.png")
    assert codes.dtype == np.uint16 and codes.shape == (96, 96)
    decoded = (codes / 65535.0 - 1.0) * record["max_depth"]
    np.testing.assert_allclose(decoded, scratch.height, atol=record["max_depth"] / 65535.0)
    assert codes.max() == 65535 and scratch.height.min() < -1.0


def test_exr_height_needs_openimageio_or_round_trips(tmp_path):
    params = scratches.preset("pits", size=32, seed=1)
    scratch = scratches.generate(params, height=True)
    try:
        import OpenImageIO as oiio
    except ImportError:
        with pytest.raises(scratches.UsageError, match="OpenImageIO"):
            scratch_io.save(scratch, params, tmp_path / "n.png", height_path=tmp_path / "h.exr")
        return
    scratch_io.save(scratch, params, tmp_path / "n.png", height_path=tmp_path / "h.exr")
    pixels = oiio.ImageBuf(str(tmp_path / "h.exr")).get_pixels(oiio.FLOAT)
    np.testing.assert_array_equal(pixels[..., 0], scratch.height)


def test_progress_bar_path_gives_the_same_map():
    params = scratches.preset("random", size=64, seed=2)
    assert np.array_equal(scratches.generate(params, progress=True).normal,
                          scratches.generate(params).normal)


# --- command line ---------------------------------------------------------------------------

@pytest.mark.parametrize("flags, message", [
    (["--radius", "-1"], "radius: -1 is out of range; it must be > 0"),
    (["--radius", "0", "2"], "radius: 0 is out of range"),
    (["--stretch", "0.5"], "stretch: 0.5 is out of range; it must be ≥ 1"),
    (["--depth", "-0.1"], "depth: -0.1 is out of range; it must be ≥ 0"),
    (["--size", "0"], "size must be an integer from 1 to 8192"),
    (["--size", "8193"], "size must be an integer from 1 to 8192"),
    (["--spread", "91"], "spread: 91 is out of range"),
    (["--pits", "-4"], "pit count must be an integer ≥ 0"),
    (["--seed", "-1"], "seed must be an integer ≥ 0"),
    (["--radius", "3", "1"], "the minimum 3 is above the maximum 1"),
    (["--preset", "brushed", "--size", "64"], "radius × stretch reaches 112 texels"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, flags, message):
    out = tmp_path / "s.png"
    assert cli.main(["scratches", *flags, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("target, message", [
    ("file/s.png", "does not exist"),
    ("s.jpg", "must end in .png"),
    (".", "must end in .png"),
])
def test_unwritable_output_exits_2_before_any_work(tmp_path, capsys, target, message):
    (tmp_path / "file").write_text("not a folder")
    assert cli.main(["scratches", "--size", "32", "-o", str(tmp_path / target)]) == 2
    assert message in capsys.readouterr().err


def test_write_failure_exits_2_and_leaves_no_partial_file(tmp_path, capsys, png_disk_full):
    assert cli.main(["scratches", "--size", "32", "-o", str(tmp_path / "s.png")]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_help_shows_an_example_for_each_preset(capsys):
    with pytest.raises(SystemExit):
        cli.main(["scratches", "--help"])
    text = capsys.readouterr().out
    for name in scratches.PRESETS:
        assert f"--preset {name} " in text


def test_bench_scratches_prints_size_pits_seconds_rate(capsys):
    assert cli.main(["bench", "scratches", "--size", "128", "--pits", "300", "--no-png"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    for word in ("size 128", "pits 300", "seconds", "pits/s"):
        assert word in line
