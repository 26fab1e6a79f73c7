"""The implementer's route through the command line alone: `conform list --json` → `conform
render` → `conform check`, as an engine author would follow conformance/README.md. Needs GL (EGL;
CI installs Mesa).

What it proves: the manifest is enough to name every image `check` wants, the reference viewer
rendering by the contract passes every case of every level (except the environment cases listed
in burnish.conformance.runner.viewer.VIEWER_ENVIRONMENT_BIAS, the viewer's known bias: issue 14), and the same
route with the naive baseline (`--technique normal-map`) fails most cases.
"""

import json

import pytest

from burnish.cli import main
from burnish.conformance.runner.manifest import LEVELS

from burnish.conformance.runner.viewer import VIEWER_ENVIRONMENT_BIAS


def _manifest(capsys, *args):
    assert main(["conform", "list", "--json", *args]) == 0
    return json.loads(capsys.readouterr().out)


def _results(report):
    return {r["case"]: r for r in json.loads((report / "results.json").read_text())["cases"]}


def test_route_list_render_check_passes_every_case(tmp_path, capsys):
    manifest = _manifest(capsys)
    ids = [c["id"] for c in manifest["cases"]]
    assert len(ids) >= 40 and any(i.endswith(".usd") for i in ids)
    renders = tmp_path / "renders"
    assert main(["conform", "render", *ids, "-o", str(renders)]) == 0
    capsys.readouterr()
    for case in manifest["cases"]:
        assert (renders / case["output"]["file"]).is_file(), case["id"]
    levels = [arg for level in LEVELS for arg in ("--level", level)]
    code = main(["conform", "check", str(renders), *levels, "--report", str(tmp_path / "report"), "--no-flip",
                 "--no-diagnose"])
    out = capsys.readouterr().out
    results = _results(tmp_path / "report")
    assert set(results) == set(ids), "check judged a different set of cases than the manifest lists"
    failed = sorted(i for i, r in results.items() if not r["passed"])
    unexpected = [i for i in failed if i.removesuffix(".usd") not in VIEWER_ENVIRONMENT_BIAS]
    assert not unexpected, out
    passing_now = [i for i in VIEWER_ENVIRONMENT_BIAS if results[i]["passed"]]
    assert not passing_now, (f"{passing_now} pass now: remove them from VIEWER_ENVIRONMENT_BIAS "
                             "(the viewer's environment bias is fixed there)")
    assert code == (1 if failed else 0)


def test_route_with_naive_normal_mapping_fails_most_cases(tmp_path, capsys):
    """The naive baseline through the same route: every punctual case with a scratch map rendered
    with --technique normal-map; most must fail (the suite tells the paper's method from it)."""
    manifest = _manifest(capsys)
    ids = [c["id"] for c in manifest["cases"] if c["levels"] == ["punctual"]]
    renders = tmp_path / "naive"
    assert main(["conform", "render", *ids, "-o", str(renders), "--technique", "normal-map"]) == 0
    capsys.readouterr()
    code = main(["conform", "check", str(renders), "--level", "punctual", "--report", str(tmp_path / "r"),
                 "--no-flip", "--no-diagnose"])
    capsys.readouterr()
    results = _results(tmp_path / "r")
    failed = [i for i, r in results.items() if not r["passed"]]
    assert code == 1 and len(failed) > 0.5 * len(results), f"only {len(failed)}/{len(results)} fail: {failed}"


def test_manifest_resolves_every_value(capsys):
    """No implicit defaults: every key of the README's manifest table is present in every entry, the
    camera is explicit (eye, target, up, matrix consistent with each other), paths exist."""
    from burnish.conformance.runner.cases import ROOT

    manifest = _manifest(capsys)
    assert manifest["format"] == "burnish-conformance-manifest" and manifest["version"] == 1
    keys = {"id", "asset", "levels", "size", "supersample", "subpixelPositions", "camera", "lights", "environment",
            "background", "textureFiltering", "technique", "output", "judgedBy", "shadows"}
    for case in manifest["cases"]:
        assert keys <= set(case), (case["id"], keys - set(case))
        assert (ROOT / case["asset"]).is_file()
        cam = case["camera"]
        matrix = cam["cameraToWorld"]
        eye = [row[3] for row in matrix[:3]]
        back = [row[2] for row in matrix[:3]]
        assert eye == pytest.approx(cam["eye"]) and [e - b for e, b in zip(eye, back)] == pytest.approx(cam["target"])
        assert [row[1] for row in matrix[:3]] == pytest.approx(cam["up"])
        assert cam["aspect"] == pytest.approx(case["size"][0] / case["size"][1])
        lighting = [level for level in case["levels"] if level not in ("usd", "distance")]
        if case["environment"] is None:
            assert case["background"] == [0.0, 0.0, 0.0] and lighting == ["punctual"]
        else:
            assert case["background"] == "environment" and case["environment"]["convention"] == "burnish-latlong"
            assert lighting == ["environment"] and (ROOT / case["environment"]["file"]).is_file()
        assert case["output"]["encoding"] == "linear-radiance"
        if "distance" in case["levels"]:   # spec §6.7: the engine's own filtering, judged by box means
            assert case["textureFiltering"] == "own-minification" and case["supersample"] == 1
            footprint = case["footprint"]
            assert footprint["referenceSupersample"] >= 16 and footprint["judgedBy"] == "box means"
            cover = [[0] * case["size"][0] for _ in range(case["size"][1])]
            for x0, y0, x1, y1 in footprint["boxes"]:
                for y in range(y0, y1):
                    for x in range(x0, x1):
                        cover[y][x] += 1
            assert all(v == 1 for row in cover for v in row), case["id"]
        else:
            assert case["textureFiltering"] == "bilinear-base-level" and "footprint" not in case


def test_manifest_camera_is_the_reference_renderers_camera(capsys):
    """The explicit camera of the manifest, turned into rays by the README's formula, gives the
    CPU reference renderer's rays for the same case (a glTF camera and its resolved data agree)."""
    import numpy as np

    from burnish.conformance.reference.camera import generate_rays
    from burnish.conformance.runner.cases import load_cases

    for case in load_cases("fig15-close-up-cam2*", twins=False) + load_cases("hard-grazing-camera-punctual"):
        entry = _manifest(capsys, "--cases", case.id)["cases"][0]
        cam, (w, h) = entry["camera"], entry["size"]
        px, py = np.array([0.5, w - 0.5, 0.3 * w]), np.array([0.5, h - 0.5, 0.7 * h])
        m = np.array(cam["cameraToWorld"])
        t = np.tan(cam["yfov"] / 2)
        local = np.stack(((2 * px / w - 1) * t * cam["aspect"], (1 - 2 * py / h) * t, -np.ones(3)), -1)
        expected = local @ m[:3, :3].T
        scene = case.scene()
        _, direction, near, _ = generate_rays(scene.cameras[case.data["camera"]], (w, h), px, py)
        assert np.allclose(direction, expected, atol=1e-9) and np.allclose(near, cam["znear"])
