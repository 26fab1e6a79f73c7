"""The USD twins under samples/usd/: listed, valid, the same scene as their glTF original, rendered alike.

That the committed twins are current (and deterministic) is test_samples.py's staleness check:
``burnish samples build`` writes them. Here each twin must pass ``burnish validate`` with no
error, load through ``burnish.scene.usd`` as the scene ``burnish.scene.gltf`` gives for its
original (the comparison of test_usd_loader.py: materials exactly, geometry within 1e-6), and
render with the viewer like the original, view by view.

usd-core and an EGL context (Mesa's llvmpipe in CI) are required: these tests fail, not skip,
without them.
"""

from __future__ import annotations

import functools
import json
import re

import numpy as np
import pytest

from burnish.scene import gltf, usd
from burnish.tools.samples import build
from burnish.tools.samples.catalog import USD_TWINS
from burnish.tools.samples.scenes import all_samples
from burnish.tools.tests.test_usd_loader import scene_differences

SAMPLES = build.SAMPLES_DIR
TWINS = [s for s in all_samples() if s.usd]
# Small renders: the comparison is of the scene and the shading path, not of detail.
RENDER_SIZE = (96, 64)
# The twin's scene equals the original's but for float32 roundings of its geometry (uv goes
# through st = 1 − v and back, ≤ 6e-8; test_usd_loader bounds every attribute by 1e-6). A uv
# shift of 1e-6 moves a bilinear lookup of a 1024-texel map by 1e-3 texel, so the radiance by
# at most ~1e-3 of the local texel-to-texel contrast; the bound below is that, relative to the
# image's maximum radiance. An identical scene renders bit for bit alike (same program, same
# inputs); measured on llvmpipe the largest difference is 1e-6 of the maximum (the kettles).
RENDER_TOLERANCE = 1e-3
# Environment samples per pixel: the two scenes are rendered by one program with one sample
# pattern per pixel, so the count does not enter the comparison (an identical scene matches at
# any count); at the viewer's default (512) an environment view costs seconds on llvmpipe.
RENDER_SAMPLES = 32


def test_twins_cover_the_paper_figures_and_five_more():
    paper = [s.name for s in all_samples() if s.group == "paper"]
    assert paper and all(s.usd for s in all_samples() if s.group == "paper")
    assert len(USD_TWINS) >= 5
    assert set(USD_TWINS) <= {s.name for s in all_samples()}, "USD_TWINS names a sample that does not exist"


def test_index_and_readme_list_every_twin():
    index = json.loads((SAMPLES / "index.json").read_text())
    listed = {record["name"]: record["usd"] for record in index["samples"]}
    assert listed == {s.name: s.usd for s in all_samples()}
    readme = (SAMPLES / "README.md").read_text()
    for sample in TWINS:
        assert (SAMPLES / sample.usd).is_file(), sample.usd
        assert f"[`{sample.usd}`]({sample.usd})" in readme
    assert sorted(p.relative_to(SAMPLES).as_posix() for p in (SAMPLES / "usd").iterdir()) == \
        sorted(s.usd for s in TWINS), "samples/usd/ holds only the twins (no copied images)"


@pytest.mark.parametrize("sample", TWINS, ids=lambda s: s.name)
def test_twin_references_the_shared_textures_by_relative_path(sample):
    from pxr import Sdf

    text = Sdf.Layer.OpenAsAnonymous(str(SAMPLES / sample.usd)).ExportToString()   # usdc as text
    assets = set(re.findall(r"@([^@]*)@", text))
    assert assets == {f"../textures/{name}.png" for name in sample.textures}
    assert str(build.REPO) not in text, "no absolute path: the bytes must not depend on the checkout"

    data = Sdf.Layer.OpenAsAnonymous(str(SAMPLES / sample.usd)).customLayerData
    assert sorted(data) == ["generator", "gltf:json", "source"] and data["source"] == sample.file


@pytest.mark.parametrize("sample", TWINS, ids=lambda s: s.name)
def test_twin_passes_burnish_validate(sample):
    from burnish.tools.usd.validate import validate_stage   # what `burnish validate NAME.usda` runs

    diagnostics = validate_stage(SAMPLES / sample.usd, file=f"samples/{sample.usd}")
    assert [d.format() for d in diagnostics if d.severity == "error"] == []


@pytest.mark.parametrize("sample", TWINS, ids=lambda s: s.name)
def test_twin_loads_as_the_gltf_scene(sample):
    original = gltf.load(SAMPLES / sample.file)
    twin = usd.load(SAMPLES / sample.usd)
    assert scene_differences(original, twin) == []


@functools.lru_cache(maxsize=None)
def _environment(name: str):
    from burnish.scene.environment import load_environment

    return load_environment(SAMPLES / "environments" / f"{name}.exr", 0.0, 1.0)


def _render(scene, view_spec) -> np.ndarray:
    """One view of ``scene`` as ``burnish render`` draws it (its camera, environment, headlight rule)."""
    from burnish.viewer.camera import choose_view, headlight
    from burnish.viewer.renderer import Renderer, RenderSettings, headless_context

    width, height = RENDER_SIZE
    environment = _environment(view_spec.environment) if view_spec.environment else None
    if not view_spec.lights:
        scene.lights.clear()
    view = choose_view(scene, width / height, view_spec.camera)
    if not scene.lights and environment is None:
        scene.lights.append(headlight(view))
    renderer = Renderer(headless_context(), scene, environment)
    try:
        return renderer.render(view, RenderSettings(width, height, samples=RENDER_SAMPLES))
    finally:
        renderer.release()


@pytest.mark.parametrize("sample", TWINS, ids=lambda s: s.name)
def test_twin_renders_like_its_gltf_original(sample):
    for number, view_spec in enumerate(sample.views):
        original = _render(gltf.load(SAMPLES / sample.file), view_spec)
        twin = _render(usd.load(SAMPLES / sample.usd), view_spec)
        peak = float(original[..., :3].max())   # radiance; channel 3 is coverage
        assert peak > 0.0, f"{sample.name} view {number} renders nothing"
        error = float(np.abs(original - twin).max())
        assert error <= RENDER_TOLERANCE * peak, f"{sample.name} view {number}: {error:g} of max {peak:g}"
