"""The footprint-model study (viewer/tradeoff/footprint_models.py; spec §4.10): its records rebuild
the reference renderer's image, the models it scores are the far field's own functions at the
footprint's exact statistics, and its command refuses what it cannot study. No GL."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from burnish.viewer.tradeoff import footprint_models as fm
from burnish.viewer.tradeoff import minification as mn


@pytest.fixture(scope="module")
def scene():
    return mn.load_scene("punctual")


def test_one_ray_a_pixel_the_mean_delta_model_is_the_reference_itself(scene):
    """With one ray per pixel the footprint is one point: the lobe at its mean Δ is the ray's own
    D'(h; Δ), so the model image must equal the reference's image, which checks the whole chain
    (the ray's pixel, h, Δ and the factor F·V·E·NoL). The far field there keeps a point's mass in
    its core or its rest (c ∈ {0, 1}, Σ = 0) and moves a flat point to Δ = 0, so it differs only
    where the point is flat."""
    records = fm.record(scene, mn.level_camera(scene, 3, 8), 8, 1)
    assert np.bincount(records["pixel"], minlength=64).tolist() == [1] * 64
    mean = fm.model_image(records, "mean-delta")
    np.testing.assert_allclose(mean, records["truth"], rtol=1e-12, atol=1e-12 * records["truth"].max())
    core, _, sigma, _ = fm.footprint_statistics(records)
    assert set(np.unique(core)) <= {0.0, 1.0} and np.all(sigma == 0.0)
    far = fm.model_image(records, "far-field")
    scratched = (core == 0.0).reshape(8, 8)
    np.testing.assert_allclose(far[scratched], records["truth"][scratched], rtol=1e-12)


def test_at_eight_to_one_the_far_field_beats_the_mean_delta_on_the_same_rays(scene):
    """Level 3 (8 texels a pixel) at 12² with 8² rays: every pixel holds its 64 rays, the records
    rebuild the reference image (record() checks it to 1e-9 of the peak), and the far field with the
    footprint's exact statistics has well under the mean Δ's error (measured with the line and halo:
    FLIP 0.107 against 0.381, share 0.28; relative L1 0.065 against 0.590, 0.11; the earlier two lines:
    0.107 and 0.067). Bounds: FLIP share below 0.6, the far
    field's L1 below a third of the mean Δ's; and eq. (F15) darkens the image."""
    records = fm.record(scene, mn.level_camera(scene, 3, 12), 12, 8)
    assert np.all(np.bincount(records["pixel"], minlength=144) == 64)
    truth = records["truth"]
    mean = mn.image_errors(truth, fm.model_image(records, "mean-delta"))
    far = mn.image_errors(truth, fm.model_image(records, "far-field"))
    assert far["flip"] < 0.6 * mean["flip"] and far["rel_l1"] < mean["rel_l1"] / 3.0, (far, mean)
    without = fm.model_image(records, "far-field", mass_ratio=False)
    assert np.mean(without) > np.mean(fm.model_image(records, "far-field"))   # eq. (F15) only removes mass


def test_records_refuse_a_material_that_is_not_a_pure_specular_metal(scene):
    """A dielectric's diffuse term does not scale with D': the study refuses it rather than score
    models against a wrong factor."""
    changed = dataclasses.replace(scene, materials=[dataclasses.replace(scene.materials[0], metallic=0.5)])
    with pytest.raises(ValueError, match="metal"):
        fm.record(changed, mn.level_camera(changed, 3, 4), 4, 1)


def test_command_writes_its_report_and_refuses_bad_arguments(tmp_path, capsys):
    """The command at a tiny size (level 3, 6², 2² rays) prints its table and writes the JSON with
    every model's errors and shares; a second run reads the cached records. Bad β, levels and
    sizes are refused with exit status 2."""
    argv = ["--levels", "3", "--size", "6", "--rays", "2", "--halo", "0.1:0,0.1:0.7", "--line-share", "0.3",
            "--out", str(tmp_path)]
    assert fm.main(argv) == 0
    report = json.loads((tmp_path / "footprint-models.json").read_text())
    row = report["levels"][0]
    assert row["texels_per_pixel"] == 8
    assert set(row["errors"]) == {"mean Δ", "far field w 0.1 β 0", "far field w 0.1 β 0.7", "two lines β 0.3"}
    assert row["shares"]["mean Δ"] == {"flip": 1.0, "rel_l1": 1.0}
    assert all(np.isfinite(e["flip"]) and np.isfinite(e["rel_l1"]) for e in row["errors"].values())
    assert len(list(tmp_path.glob("records-level3-*.npz"))) == 1
    capsys.readouterr()
    assert fm.main(argv) == 0
    assert "recording" not in capsys.readouterr().err
    for bad in (["--line-share", "2"], ["--halo", "0:0.5"], ["--halo", "0.1:2"], ["--halo", "0.1"], ["--levels", "9"],
                ["--size", "2"], ["--levels", "none"]):
        with pytest.raises(SystemExit) as exit_:
            fm.main(bad + ["--out", str(tmp_path)])
        assert exit_.value.code == 2


@pytest.fixture(scope="module")
def level3_records(scene):
    """Level 3 (8 texels a pixel) at 12² with 8² rays a pixel."""
    return fm.record(scene, mn.level_camera(scene, 3, 12), 12, 8)


def test_one_rest_part_is_the_far_field_with_one_rest_lobe(level3_records):
    """partition_image with one sector and one band is eq. (F13) with β = 0 on the same statistics
    (the core of the flat rays, the rest's exact moments, eq. (F15)): equal to rounding."""
    one = fm.partition_image(level3_records, 1, 1)
    far = fm.model_image(level3_records, "far-field", (0.1, 0.0))
    np.testing.assert_allclose(one, far, rtol=1e-9, atol=1e-12 * far.max())


def test_finer_partitions_of_the_rest_tend_to_the_truth(level3_records):
    """Splitting the rest into Gaussian parts by Δ's direction and |Δ| keeps every part's exact moments,
    so finer mixtures come closer to the exact expectation (measured relative L1 at 12², level 3: 1 × 1
    0.069, 2 × 2 0.030, 8 × 3 0.009). Bounds: each finer one below 0.8 × the coarser one's."""
    truth = level3_records["truth"]
    errors = [mn.image_errors(truth, fm.partition_image(level3_records, s, b))["rel_l1"]
              for s, b in ((1, 1), (2, 2), (8, 3))]
    assert errors[1] < 0.8 * errors[0] and errors[2] < 0.8 * errors[1], errors
    with pytest.raises(ValueError, match="sector"):
        fm.partition_image(level3_records, 0, 1)


def test_decomposition_images_are_the_truth_where_a_footprint_is_one_point(scene):
    """With one ray a pixel a scratched footprint is one point Δ (μ = Δ, Σ = 0): the far field's warp on
    the footprint's own Δ and the model's draws through the exact warp are then both the ray's own
    D'(h; Δ), and so is the truth with Δ shuffled within the pixel; flat pixels become the core at Δ = 0
    in the first two."""
    records = fm.record(scene, mn.level_camera(scene, 3, 8), 8, 1)
    core, _, _, _ = fm.footprint_statistics(records)
    scratched = (core == 0.0).reshape(8, 8)
    assert scratched.sum() >= 8
    truth = records["truth"]
    for image in (fm.shift_image(records), fm.sampled_model_image(records), fm.shuffled_image(records)):
        np.testing.assert_allclose(image[scratched], truth[scratched], rtol=1e-9, atol=1e-12 * truth.max())


def test_decomposition_judges_boxes_and_partitions_only_the_failing_ones(level3_records):
    """decomposition() on a 2 × 2 tiling of the 12² image with a tight budget: every model row judges all
    four boxes, the partition rows only the ones the far field fails (all four here: −6 %, −5 %, −2 %,
    −4 %), and the rows that keep the footprint's own Δ (shuffled in its pixel; through the far field's
    warp: −1.2 % … +0.4 %) are within 3 %."""
    regions = [{"box": [x, y, x + 6, y + 6], "mean": {"abs": 0.0, "rel": 0.01}} for y in (0, 6) for x in (0, 6)]
    result = fm.decomposition(level3_records, regions, (0.1, 0.7), [(2, 2)])["models"]
    far = result["far field w 0.1 β 0.7"]
    assert len(result) == 5 and sum(b["outside"] for b in far) >= 2
    assert max(abs(b["error"]) for b in result["own Δ, shuffled in its pixel"]) < 0.03
    assert all(b["error"] is not None for b in result["own Δ, far field's warp"])
    assert max(abs(b["error"]) for b in result["own Δ, far field's warp"]) < 0.03
    parts = result["4 parts (2 × 2), its failing boxes"]
    assert [b["error"] is not None for b in parts] == [b["outside"] for b in far]


def test_decompose_argument(tmp_path):
    """--decompose takes SECTORSxBANDS lists or 'none'; bad ones exit with status 2."""
    assert fm._partitions("2x3, 8X1") == [(2, 3), (8, 1)] and fm._partitions("none") == []
    for bad in ("2", "0x1", "2x9", "axb"):
        with pytest.raises(SystemExit) as exit_:
            fm.main(["--levels", "none", "--decompose", bad, "--out", str(tmp_path)])
        assert exit_.value.code == 2


def test_environment_lights_sum_to_the_map_and_refuse_a_count_that_is_not_square():
    """Under a uniform map of radiance 2 each of the N lights carries L/(N·pdf) = 2·4π/N (the map's own
    importance sampling, pdf = 1/4π there), so they sum to the map's ∫L dω = 8π; their directions
    are unit and cover both hemispheres."""
    from burnish.scene.model import Environment

    lights = fm.environment_lights(Environment(np.full((16, 32, 3), 2.0, np.float32)), 64)
    assert len(lights) == 64
    total = np.sum([light.color for light in lights], axis=0)
    np.testing.assert_allclose(total, 8.0 * np.pi, rtol=1e-5)
    directions = np.array([-light.direction for light in lights])
    np.testing.assert_allclose(np.linalg.norm(directions, axis=-1), 1.0, rtol=1e-12)
    assert (directions[:, 1] > 0).any() and (directions[:, 1] < 0).any()
    with pytest.raises(ValueError, match="square"):
        fm.environment_lights(Environment(np.ones((4, 8, 3), np.float32)), 10)


def test_studio_stand_in_records_every_ray_once_per_light_and_rebuild_the_image():
    """Under 16 lights standing in for the studio, at one ray a pixel: every ray has 16 entries (so a
    pixel's statistics are its rays'), the records rebuild the renderer's image (record() checks it),
    and the lobe at the footprint's mean Δ, a single point's own Δ, is that image again."""
    scene = fm.studio_stand_in(16)
    assert len(scene.lights) == 16 and scene.environment is None
    records = fm.record(scene, mn.level_camera(scene, 3, 6), 6, 1)
    assert np.bincount(records["pixel"], minlength=36).tolist() == [16] * 36
    mean = fm.model_image(records, "mean-delta")
    np.testing.assert_allclose(mean, records["truth"], rtol=1e-9, atol=1e-12 * records["truth"].max())


def test_studio_lights_arguments(tmp_path):
    """--studio-lights takes a perfect square and is refused beside the punctual distance case, and a
    level whose records would not fit is refused before it renders."""
    for bad in (["--studio-lights", "1000"], ["--studio-lights", "16", "--distance"],
                ["--studio-lights", "16", "--decompose"], ["--studio-lights", "4096", "--size", "64"]):
        with pytest.raises(SystemExit) as exit_:
            fm.main(bad + ["--out", str(tmp_path)])
        assert exit_.value.code == 2
    assert not list(tmp_path.glob("records-*"))


def test_the_earlier_two_lines_keep_sigma_and_at_beta_zero_are_the_one_rest_lobe(level3_records):
    """two_lines, an earlier eq. (F14) the study keeps to compare: ½ (Σ₊ + Σ₋) = Σ and both PSD (its
    thin lines: eigenvalues (1 − β) λ_min across); at β = 0 both are Σ, so its image is the far field
    with one rest lobe (the line and halo at β = 0) to rounding."""
    rng = np.random.default_rng(21)
    a = rng.normal(0.0, 0.2, (50, 2, 2))
    m = a @ np.swapaxes(a, 1, 2)
    sigma = np.stack((m[:, 0, 0], m[:, 1, 1], m[:, 0, 1]), -1)
    plus, minus = fm.two_lines(sigma, 0.3)
    np.testing.assert_allclose(0.5 * (plus + minus), sigma, atol=1e-15)
    for line in (plus, minus):
        got = np.linalg.eigvalsh(np.stack((np.stack((line[:, 0], line[:, 2]), -1),
                                           np.stack((line[:, 2], line[:, 1]), -1)), -2))
        np.testing.assert_allclose(got[:, 0], 0.7 * np.linalg.eigvalsh(m)[:, 0], rtol=1e-9, atol=1e-15)
    one = fm.model_image(level3_records, "far-field", (0.1, 0.0))
    lines = fm.model_image(level3_records, "two-lines", 0.0)
    np.testing.assert_allclose(lines, one, rtol=1e-9, atol=1e-12 * one.max())
    with pytest.raises(ValueError, match="two-lines"):
        fm.model_image(level3_records, "three-lines")
