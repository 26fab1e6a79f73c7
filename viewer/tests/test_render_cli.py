"""``burnish render``: PNG and EXR round trip, determinism, and bad arguments (exit 2, one line)."""

from __future__ import annotations

import numpy as np
import pytest

from burnish.cli import main
from burnish.scene import gltf
from burnish.viewer.camera import choose_view
from burnish.viewer.output import display_rgb, read_exr
from burnish.viewer.renderer import Renderer, RenderSettings

from .gltf_builder import scratched_quad


@pytest.fixture(scope="module")
def asset(tmp_path_factory):
    # Δ = (0.3, 0.1) on exponents (400, 50): a narrow vertical highlight left of the centre.
    return scratched_quad(tmp_path_factory.mktemp("asset"), delta=(0.3, 0.1))


def test_render_exr_round_trip_matches_renderer(ctx, asset, tmp_path):
    out = tmp_path / "quad.exr"
    assert main(["render", str(asset), "-o", str(out), "--size", "48", "40"]) == 0
    image = read_exr(out)
    assert image.shape == (40, 48, 4) and np.all(np.isfinite(image))
    assert image[..., 3].max() == 1.0 and image[..., :3].max() > 0.5
    # The same scene drawn through the Python API gives the same pixels: the CLI adds nothing.
    scene = gltf.load(str(asset))
    renderer = Renderer(ctx, scene)
    direct = renderer.render(choose_view(scene, 48 / 40), RenderSettings(48, 40))
    renderer.release()
    np.testing.assert_array_equal(image, direct)
    # Deterministic: a second run writes identical pixels.
    again = tmp_path / "again.exr"
    assert main(["render", str(asset), "-o", str(again), "--size", "48", "40"]) == 0
    np.testing.assert_array_equal(read_exr(again), image)


def test_render_png_with_options(asset, tmp_path):
    import OpenImageIO as oiio

    out = tmp_path / "quad.png"
    argv = ["render", str(asset), "-o", str(out), "--size", "32", "24", "--technique", "normal-map",
            "--orbit", "15", "10", "3", "--exposure", "-1", "--tonemap", "clamp", "--supersample", "2"]
    assert main(argv) == 0
    buf = oiio.ImageBuf(str(out))
    pixels = buf.get_pixels(oiio.UINT8)
    assert pixels.shape == (24, 32, 3) and pixels.max() > 0 and pixels.std() > 1.0
    exr = tmp_path / "quad.exr"
    assert main(argv[:3] + [str(exr)] + argv[4:]) == 0
    np.testing.assert_array_equal(pixels, display_rgb(read_exr(exr), -1.0, "clamp"))


@pytest.mark.parametrize("argv, message", [
    (["--size", "0", "10"], "--size 0 10"),
    (["--supersample", "9"], "--supersample must be from 1 to 8"),
    (["--samples", "0"], "--samples must be from 1"),
    (["--camera", "3"], "--camera 3: "),
    (["--env", "missing.hdr"], "missing.hdr: environment file not found"),
    (["--orbit", "0", "0", "-1"], "--orbit YAW PITCH DIST"),
    (["--env-intensity", "-2"], "--env-intensity must be ≥ 0"),
])
def test_render_bad_arguments_exit_2(asset, tmp_path, capsys, argv, message):
    code = main(["render", str(asset), "-o", str(tmp_path / "x.png")] + argv)
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "x.png").exists()


def test_render_bad_paths_exit_2(asset, tmp_path, capsys):
    for argv, message in ((["render", str(asset), "-o", str(tmp_path / "x.jpg")], "must end in .png or .exr"),
                          (["render", str(tmp_path / "none.gltf"), "-o", str(tmp_path / "x.png")], "file not found"),
                          (["render", str(asset), "-o", str(asset / "x.png")], "is a file, not a folder")):
        assert main(argv) == 2
        assert message in capsys.readouterr().err


def test_render_argparse_errors_and_help(asset, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["render", str(asset), "-o", str(tmp_path / "x.png"), "--technique", "bump"])
    assert exit_info.value.code == 2 and "invalid choice: 'bump'" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["render", "--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert "examples:" in text and "--technique" in text and "normal-map" in text


def test_bench_viewer_runs_and_reports_ratios(capsys):
    """The benchmark's code path on a small frame (the real figures: LP_NUM_THREADS=2 burnish bench viewer)."""
    import argparse

    from burnish.viewer import bench

    parser = argparse.ArgumentParser()
    bench.add(parser.add_subparsers())
    args = parser.parse_args(["viewer", "--size", "64", "--frames", "10"])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "ratio mdf/normal-map" in out and all(t in out for t in ("none", "normal-map", "mdf"))
    with pytest.raises(Exception, match="at least 10"):
        args.func(parser.parse_args(["viewer", "--frames", "3"]))
