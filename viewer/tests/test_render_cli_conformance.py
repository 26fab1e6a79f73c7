"""``burnish render`` has what a conformance case needs (issue 12): ``--no-lights`` leaves the
asset's lights off without adding a headlight, and ``--conformance-sampling`` with the case's
size, camera and supersampling gives exactly the image ``burnish conform render`` writes."""

from __future__ import annotations

import numpy as np

from burnish.cli import main
from burnish.conformance.runner.cases import ROOT, load_cases
from burnish.viewer.output import read_exr

CASE = load_cases("fig12-scratched-plate-punctual", twins=False)[0]


def _render(tmp_path, name, *extra):
    w, h = CASE.size
    out = tmp_path / name
    assert main(["render", str(ROOT / CASE.data["asset"]), "-o", str(out), "--size", str(w), str(h),
                 "--camera", str(CASE.data["camera"]), "--supersample", str(CASE.data["supersample"]), *extra]) == 0
    return read_exr(out)[..., :3]


def test_render_by_the_contract_equals_conform_render(tmp_path, capsys):
    assert main(["conform", "render", CASE.id, "-o", str(tmp_path / "case")]) == 0
    expected = read_exr(tmp_path / "case" / f"{CASE.id}.exr")[..., :3]
    by_hand = _render(tmp_path, "hand.exr", "--conformance-sampling")
    assert np.array_equal(by_hand, expected)
    # Without the flag the asset's samplers apply (trilinear mipmaps on this plate): a different image.
    assert not np.allclose(_render(tmp_path, "asset-samplers.exr"), expected, rtol=1e-2, atol=1e-3)


def test_no_lights_without_environment_renders_black(tmp_path, capsys):
    image = _render(tmp_path, "dark.exr", "--no-lights")
    assert image.max() == 0.0, "--no-lights must not add the default headlight"
    assert "headlight" not in capsys.readouterr().err
