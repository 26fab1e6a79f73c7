"""The (w, β) sweep of the far field's line and halo (viewer/tradeoff/halo_sweep.py; spec §4.10 eq.
(F14)): its shader copies change the two constants and nothing else, and its command renders, judges
and refuses what it cannot sweep. GL tests need EGL (CI installs Mesa)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from burnish.conformance.farfield import HALO_WEIGHT, LINE_NARROWING
from burnish.viewer.tradeoff import halo_sweep as hs


def test_shader_copy_replaces_the_two_constants_and_nothing_else(tmp_path):
    """The copy at (0.25, 0.5) differs from the viewer's farfield.glsl in the two constant lines only,
    and the viewer's own shader states the model's HALO_WEIGHT and LINE_NARROWING (the text the
    sweep replaces: a change of either side breaks this first)."""
    from burnish.viewer.programs import SHADER_DIR

    folder = hs.shader_copy(tmp_path, 0.25, 0.5)
    ours = (SHADER_DIR / "farfield.glsl").read_text()
    copy = (folder / "farfield.glsl").read_text()
    assert hs.CONSTANTS.format(w=HALO_WEIGHT, b=LINE_NARROWING) in ours
    changed = [(a, b) for a, b in zip(ours.splitlines(), copy.splitlines()) if a != b]
    assert changed == [(f"const float HALO_WEIGHT = {HALO_WEIGHT};", "const float HALO_WEIGHT = 0.25;"),
                       (f"const float LINE_NARROWING = {LINE_NARROWING};", "const float LINE_NARROWING = 0.5;")]


def test_quick_sweep_at_beta_zero_is_one_rest_lobe_whatever_the_weight(tmp_path):
    """At β = 0 the line and the halo are both Σ, so w only splits one lobe's mass in two: the shares at
    w = 0.1 and 0.3 agree to float32 rounding. The model's own (w, β) differs from them (the halo is
    there), and every share is finite and positive."""
    rows = hs.sweep_ladder([(0.1, 0.0), (0.3, 0.0), (HALO_WEIGHT, LINE_NARROWING)], tmp_path, quick=True,
                           scenes=("punctual",), levels=(3,), progress=False)
    assert len(rows) == 1 and rows[0]["texels_per_pixel"] == 8
    cells = rows[0]["halos"]
    a, b, model = cells["w 0.1 β 0"], cells["w 0.3 β 0"], cells[f"w {HALO_WEIGHT:g} β {LINE_NARROWING:g}"]
    for method in ("farfield", "farfield2"):
        for key in ("flip_share", "rel_l1_share"):
            assert np.isfinite(a[method][key]) and a[method][key] > 0.0
            assert abs(a[method][key] - b[method][key]) <= 1e-4 * a[method][key]
        assert abs(model[method]["rel_l1_share"] - a[method]["rel_l1_share"]) > 1e-3


def test_command_judges_the_distance_cases_and_refuses_bad_arguments(tmp_path, capsys):
    """--quick on the punctual scene with the model's (w, β): the report names both cases at a distance,
    both pass (test_conform_distance holds the same through the route), and the JSON holds the
    rows; bad --halo and --scenes exit with status 2."""
    argv = ["--quick", "--scenes", "punctual", "--halo", f"{HALO_WEIGHT}:{LINE_NARROWING}", "--out", str(tmp_path)]
    assert hs.main(argv) == 0
    out = capsys.readouterr().out
    assert "minification-16to1-punctual" in out and "minification-8to1-studio-env-only" in out
    report = json.loads((tmp_path / "halo-sweep.json").read_text())
    assert report["quick"] and len(report["ladder"]) == 1 and len(report["cases"]) == 2
    assert all(c["passed"] and c["boxes_outside"] == 0 for row in report["cases"] for c in row["halos"].values())
    for bad in (["--halo", "0:0.5"], ["--halo", "0.1:1.5"], ["--halo", "x"], ["--scenes", "kitchen"]):
        with pytest.raises(SystemExit) as exit_:
            hs.main(bad + ["--out", str(tmp_path)])
        assert exit_.value.code == 2
