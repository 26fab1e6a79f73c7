"""The C++ consumer (tools/cpp) on the implementer's route, through the CLI alone.

What an engine vendor does with the suite (conformance/README.md), with the C++ renderer as the
engine: ``burnish conform list --json`` → ``burnish-cpp-render MANIFEST DIR`` →
``burnish conform check DIR --level ...``.

- Punctual level: every punctual-only glTF case must pass. A planted bug in the images (radiance
  scaled by 1.1, which no part of the budget allows over whole regions) must make the same check
  fail, so the route test cannot pass vacuously.
- Environment level, a subset (the whole level takes ~6 CPU minutes at the renderer's default
  samples, too much for CI; tools/cpp/README.md gives the full run): the white furnace, the
  outdoor map turned by 60° behind a Δ near its clamp, the studio map with the three
  distributions under lights, and a black dielectric at grazing view under the outdoor map. A planted bug in the renderer's input (the manifest's environment
  rotation negated, a misread of spec §6.4 item 5) must fail the outdoor case.

``scripts/dev.sh test`` builds the C++ code before pytest runs; when the binary is missing (pytest
run on its own) the test builds it with CMake, which the setup installs.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build" / "cpp"
RENDER = BUILD / "burnish-cpp-render"


def _ensure_renderer() -> Path:
    if not RENDER.exists():
        subprocess.run(["cmake", "-S", str(ROOT / "tools" / "cpp"), "-B", str(BUILD),
                        "-DCMAKE_BUILD_TYPE=Release"], check=True, capture_output=True, timeout=600)
        subprocess.run(["cmake", "--build", str(BUILD), "-j", "2", "--target", "burnish-cpp-render"],
                       check=True, capture_output=True, timeout=1200)
    return RENDER


def _burnish(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "burnish", *argv], cwd=ROOT, capture_output=True, text=True,
                          timeout=1200)


#: Environment cases the test renders (cheap ones that together use the three maps, rotation,
#: lights on and off, the three distributions, and a dark dielectric whose diffuse term, through
#: the cosine strategy, carries most of the pixel); ~40 CPU seconds at the default samples.
ENVIRONMENT_SUBSET = ("energy-furnace-white", "hard-delta-near-clamp-outdoor-env-only", "distributions-matched-studio",
                      "black-dielectric-grazing-outdoor-env-only")
#: The subset's case whose environment is turned (rotationDegrees 60): negating the rotation must fail it.
ROTATED = "hard-delta-near-clamp-outdoor-env-only"


def _render(renderer, manifest, images, *args):
    rendered = subprocess.run([str(renderer), str(manifest), str(images), "--threads", "2", *args],
                              capture_output=True, text=True, timeout=1800)
    assert rendered.returncode == 0, rendered.stdout + rendered.stderr
    return rendered


def test_cpp_renderer_passes_environment_cases_by_the_written_contract(tmp_path, capsys):
    renderer = _ensure_renderer()
    listed = _burnish("conform", "list", "--json")
    assert listed.returncode == 0, listed.stderr
    document = json.loads(listed.stdout)
    cases = {case["id"]: case for case in document["cases"]}
    assert set(ENVIRONMENT_SUBSET) <= set(cases), sorted(cases)
    assert all(cases[i]["levels"] == ["environment"] for i in ENVIRONMENT_SUBSET)
    assert cases[ROTATED]["environment"]["rotationDegrees"] != 0.0
    document["cases"] = [cases[i] for i in ENVIRONMENT_SUBSET]
    manifest = tmp_path / "manifest.json"
    manifest.write_text(json.dumps(document))

    images = tmp_path / "cpp"
    _render(renderer, manifest, images)
    # `burnish conform check` through its entry point in this process (the same CLI, without a
    # Python start per case)
    from burnish.cli import main

    for case_id in ENVIRONMENT_SUBSET:
        code = main(["conform", "check", str(images), "--level", "environment", "--no-diagnose", "--no-flip",
                     "--cases", case_id])
        out = capsys.readouterr()
        assert code == 0, out.out + out.err

    # The environment turned the wrong way (R_y(ρ) read as R_y(−ρ)): the same check must fail.
    wrong_case = dict(cases[ROTATED])
    wrong_case["environment"] = dict(wrong_case["environment"], rotationDegrees=-wrong_case["environment"]["rotationDegrees"])
    wrong_manifest = tmp_path / "wrong.json"
    wrong_manifest.write_text(json.dumps(dict(document, cases=[wrong_case])))
    wrong = tmp_path / "cpp-wrong"
    _render(renderer, wrong_manifest, wrong)
    code = main(["conform", "check", str(wrong), "--level", "environment", "--no-diagnose", "--no-flip",
                 "--cases", ROTATED])
    out = capsys.readouterr()
    assert code == 1, out.out + out.err


def test_cpp_renderer_passes_the_punctual_level_by_the_written_contract(tmp_path):
    renderer = _ensure_renderer()
    listed = _burnish("conform", "list", "--json")
    assert listed.returncode == 0, listed.stderr
    manifest = tmp_path / "manifest.json"
    manifest.write_text(listed.stdout)
    punctual = [case["id"] for case in json.loads(listed.stdout)["cases"] if case["levels"] == ["punctual"]]
    assert len(punctual) >= 20, punctual      # the suite's punctual level, not an empty claim

    images = tmp_path / "cpp"
    rendered = subprocess.run([str(renderer), str(manifest), str(images), "--level", "punctual", "--threads", "2"],
                              capture_output=True, text=True, timeout=1800)
    assert rendered.returncode == 0, rendered.stdout + rendered.stderr
    assert sorted(path.stem for path in images.glob("*.exr")) == sorted(punctual)

    checked = _burnish("conform", "check", str(images), "--level", "punctual", "--no-diagnose")
    assert checked.returncode == 0, checked.stdout + checked.stderr

    # The same route with a planted bug: 10 % too bright everywhere. A check that cannot fail
    # would pass this too.
    import OpenImageIO as oiio

    from burnish.exr import write_exr

    wrong = tmp_path / "cpp-wrong"
    wrong.mkdir()
    case_id = punctual[0]
    source = oiio.ImageBuf(str(images / f"{case_id}.exr"))
    pixels = np.asarray(source.get_pixels(oiio.FLOAT), dtype=np.float32) * np.float32(1.1)
    write_exr(wrong / f"{case_id}.exr", pixels)
    failed = _burnish("conform", "check", str(wrong), "--level", "punctual", "--no-diagnose", "--cases", case_id)
    assert failed.returncode == 1, failed.stdout + failed.stderr
    shutil.rmtree(wrong)
