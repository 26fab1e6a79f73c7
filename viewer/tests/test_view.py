"""``burnish view`` opens a real window (under Xvfb) and its screenshots are not blank.

Runs ``xvfb-run -a burnish view ...`` in a subprocess with scripted keys: S (screenshot), D
(deformation override), E (environment toggle), T (technique → normal-map), S again. scripts/dev.sh installs xvfb and xauth; without them this
test fails with the reason instead of skipping (the issue: tests must not skip in CI).
"""

from __future__ import annotations

import shutil
import subprocess
import sys

import numpy as np

from .gltf_builder import scratched_quad

WINDOW_TIMEOUT_S = 120


def test_view_window_opens_and_screenshots_are_not_blank(tmp_path):
    import OpenImageIO as oiio

    xvfb_run = shutil.which("xvfb-run")
    assert xvfb_run and shutil.which("xauth"), "xvfb-run and xauth are needed (apt-get install xvfb xauth)"
    asset = scratched_quad(tmp_path, delta=(0.3, 0.1))
    shots = tmp_path / "shots"
    shots.mkdir()
    command = [xvfb_run, "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m", "burnish", "view", str(asset),
               "--size", "320", "240", "--frames", "6", "--keys", "SDETS", "--screenshot-dir", str(shots)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=WINDOW_TIMEOUT_S)
    assert result.returncode == 0, f"burnish view failed:\n{result.stdout}\n{result.stderr}"
    # Named after the asset, the technique and the deformation override at the time of S.
    names = [f"{asset.stem}-mdf-material-0001.png", f"{asset.stem}-normal-map-none-0001.png"]
    files = [shots / name for name in names]
    assert sorted(p.name for p in shots.glob("*.png")) == sorted(names), result.stdout
    images = [oiio.ImageBuf(str(f)).get_pixels(oiio.UINT8).astype(int) for f in files]
    for image in images:
        assert image.shape == (240, 320, 3)
        body = image[40:]                           # below the status line
        assert body.max() > 200 and body.std() > 10, "the screenshot is blank"
        assert image[:24].max() > 150, "no status line"
    # T switched mdf → normal-map (and D the deformation): on this scratched quad the image changes.
    assert np.abs(images[0][40:] - images[1][40:]).mean() > 1.0


def test_screenshots_never_overwrite(tmp_path):
    """S picks the first free number for the asset, technique and deformation; other files stay."""
    from burnish.viewer.renderer import RenderSettings
    from burnish.viewer.view_cli import screenshot_path

    settings = RenderSettings(64, 64, technique="normal-map")
    (tmp_path / "lamp-normal-map-material-0001.png").write_bytes(b"earlier")
    (tmp_path / "lamp-normal-map-material-0002.png").write_bytes(b"earlier")
    assert screenshot_path(tmp_path, "assets/lamp.glb", settings).name == "lamp-normal-map-material-0003.png"
    assert (tmp_path / "lamp-normal-map-material-0001.png").read_bytes() == b"earlier"


def test_view_without_a_display_says_so_in_one_line(tmp_path):
    import os

    env = {key: value for key, value in os.environ.items() if key not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = subprocess.run([sys.executable, "-m", "burnish", "view", "samples/rotation-test.gltf"],
                            capture_output=True, text=True, env=env, timeout=WINDOW_TIMEOUT_S)
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        "burnish: error: burnish view needs a display (DISPLAY is not set): run it as xvfb-run -a burnish view "
        "samples/rotation-test.gltf ..., or render still images with burnish render samples/rotation-test.gltf "
        "-o out.png"]


def test_view_opens_a_usd_stage(tmp_path):
    """The USD twin opens in the window like its glTF original (one frame, one screenshot)."""
    xvfb_run = shutil.which("xvfb-run")
    assert xvfb_run, "xvfb-run is needed (apt-get install xvfb xauth)"
    command = [xvfb_run, "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m", "burnish", "view",
               "samples/usd/fig12-scratched-plate-point-light.usdc", "--size", "96", "96", "--frames", "2",
               "--keys", "S", "--screenshot-dir", str(tmp_path)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=WINDOW_TIMEOUT_S)
    assert result.returncode == 0, result.stderr
    assert [p.name for p in tmp_path.glob("*.png")] == ["fig12-scratched-plate-point-light-mdf-material-0001.png"]
