"""The minification study of ``burnish bench tradeoff --minification`` (issue 15 item 3): its
cameras give the minification they claim, its temporal metric measures what it says, and the
study runs end to end at a tiny size and writes its table, JSON, plot and picture. Needs GL."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest

from burnish.viewer.tradeoff import minification as mn

#: A run small enough for the suite: 8 × 8 pixels, one level (4:1), 2 frames, 8 × 8 rays.
TINY = mn.Config(size=8, min_rays=2, env_spp=8, frames=2, window=4, time_size=16, rounds=1, levels=(2,),
                 viewer_samples=4)


@pytest.mark.parametrize("level", mn.LEVELS)
@pytest.mark.parametrize("size", (8, mn.FULL_SIZE))
def test_level_camera_shows_two_to_the_n_texels_per_pixel(level, size):
    """Camera N of samples/minification-ladder.gltf, cropped to any window, keeps the 64-pixel
    image's pixel angle, so a pixel at the centre spans 2^N texels (within float rounding)."""
    from burnish.tools.samples.scenes.minification import texels_per_metre

    scene = mn.load_scene("punctual")
    camera = mn.level_camera(scene, level, size)
    distance = float(np.asarray(camera.world)[2, 3])
    pixel = 2.0 * math.tan(0.5 * camera.yfov) / size
    assert distance * pixel * texels_per_metre() == pytest.approx(2.0 ** level, rel=1e-9)
    later = mn.level_camera(scene, level, size, creep=4)
    assert float(np.asarray(later.world)[2, 3]) == pytest.approx(distance * (1.0 + mn.CREEP) ** 4, rel=1e-12)


def test_temporal_change_is_mean_absolute_frame_difference_over_mean():
    """Frames 1, 1, 3 (uniform): differences 0 and 2, mean |Δ| 1 over the mean radiance 5/3."""
    frames = [np.full((2, 2, 3), v) for v in (1.0, 1.0, 3.0)]
    assert mn.temporal_change(frames) == pytest.approx(1.0 / (5.0 / 3.0))
    assert mn.temporal_change(frames[:2]) == 0.0


def test_bench_tradeoff_minification_only_runs_the_study_and_writes_its_table(tmp_path, ctx, monkeypatch):
    """`bench tradeoff --minification only --quick` (with a tiny config: both scenes at 4:1 on
    8 × 8 pixels) runs the study alone: every method has finite errors (FLIP in [0, 1]) and a
    frame time, the reference's convergence and the temporal changes are finite, and the text
    table, JSON, plot, picture and the report.html section are written."""
    from burnish.viewer.tradeoff import cli as tradeoff

    monkeypatch.setattr(mn, "QUICK", TINY)
    args = argparse.Namespace(out=tmp_path, quick=True, scenes=None, rounds=1, threads=2, workers=1, no_fig11=False,
                              no_anchor=False, minification="only")
    assert tradeoff.run(args) == 0
    payload = json.loads((tmp_path / "minification.json").read_text())
    for name in ("minification.txt", "minification.png", "minification-ladder.png"):
        assert (tmp_path / name).is_file(), name
    assert [(r["scene"], r["texels_per_pixel"]) for r in payload["rows"]] == [("punctual", 4), ("studio", 4)]
    for row in payload["rows"]:
        assert row["rays"] == 8
        for method in payload["methods"]:
            assert 0.0 <= row["errors"][method]["flip"] <= 1.0
            assert math.isfinite(row["errors"][method]["rel_l1"]) and row["time_ms"][method] > 0.0
        assert all(math.isfinite(v) for v in row["temporal"].values())
        assert math.isfinite(row["convergence"]["flip"])
    table = (tmp_path / "minification.txt").read_text()
    assert "punctual   4:1" in table and "studio     4:1" in table
    report = (tmp_path / "report.html").read_text()
    assert "Scratches at a distance" in report and "minification.png" in report
