"""``burnish bench tradeoff`` (quick mode), its Pareto front, the Gouraud and exact-inverse
variants it times, and the pyrender anchor on every sample's core fallback."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest

from burnish.conformance.model.warp import unwarp_smooth_exact
from burnish.viewer.tradeoff import cli as tradeoff
from burnish.viewer.tradeoff import measure
from burnish.viewer.programs import ProgramCache, ShadingOptions, SHADER_DIR, material_defines

from .conftest import TEST_SHADERS
from .test_vectors import run_pass

ROOT = Path(__file__).resolve().parents[2]


def test_pareto_front_keeps_exactly_the_undominated_points():
    points = [(1.0, 0.5), (2.0, 0.2), (3.0, 0.3), (4.0, 0.1), (2.5, 0.2), (0.5, 0.9)]
    front = measure.pareto_front(points)
    assert front == [5, 0, 1, 3]
    for i, (t, e) in enumerate(points):
        dominated = any(t2 <= t and e2 <= e and (t2, e2) != (t, e) for t2, e2 in points)
        assert (i in front) == (not dominated), i


def test_noise_corrected_error_removes_the_reference_noise_and_knows_its_floor():
    """A candidate 2 % off an image μ, judged against R = (A + B)/2 of two seeds with 10 % noise
    each: the plain RMSE against R is dominated by R's noise (about 7 %), the corrected one
    recovers 2 % within its floor; a candidate equal to μ is reported as below the floor, not as
    an error; with one seed (A = B, a punctual reference) nothing is removed and all resolves."""
    rng = np.random.default_rng(7)
    mu = rng.uniform(0.5, 2.0, (96, 96, 3))
    mask = np.ones(mu.shape[:2], bool)
    a, b = (mu * (1.0 + 0.1 * rng.standard_normal(mu.shape)) for _ in range(2))
    r = 0.5 * (a + b)
    off = measure.noise_corrected(a, b, 1.02 * mu, mask)
    plain = math.sqrt(((1.02 * mu - r) ** 2).sum() / (r ** 2).sum())
    assert plain > 0.06
    assert off["resolved"] and abs(off["rel_rmse"] - 0.02) < 0.005, off
    exact = measure.noise_corrected(a, b, mu, mask)
    assert not exact["resolved"] and exact["rel_rmse"] < exact["rel_rmse_floor"] < 0.02, exact
    single = measure.noise_corrected(a, a, 1.02 * a, mask)
    assert single["resolved"] and single["rel_rmse_floor"] == 0.0 and abs(single["rel_rmse"] - 0.02) < 1e-9


def test_tradeoff_quick_writes_report_with_finite_numbers_and_a_front(tmp_path):
    """The quick run on one punctual and one environment scene: every setting has a finite frame
    time and finite errors, the front is non-empty and undominated, the default is marked, the
    reference-noise figures exist, and the HTML names the plots it embeds."""
    args = argparse.Namespace(out=tmp_path, quick=True, scenes="plate-punctual,extreme-studio", rounds=1,
                              threads=2, workers=1, no_fig11=True, no_anchor=True)
    assert tradeoff.run(args) == 0
    payload = json.loads((tmp_path / "results.json").read_text())
    assert [s["name"] for s in payload["scenes"]] == ["plate-punctual", "extreme-studio"]
    for scene in payload["scenes"]:
        rows = scene["rows"]
        assert len(rows) >= 5 and sum(r["default"] for r in rows) == 1, scene["name"]
        for r in rows:
            for key in ("time_ms", "time_p25", "time_p75", "flip", "rel_l1", "energy", "rel_rmse", "flip_floor"):
                assert math.isfinite(r[key]), (scene["name"], r["label"], key)
            # A FLIP within 4 × the reference's own noise is flagged, never passed off as an error.
            assert r["flip_resolved"] == (r["flip"] >= r["flip_floor"]), (scene["name"], r["label"])
            assert r["time_ms"] > 0.0 and 0.0 <= r["flip"] <= 1.0
        keys = {r["key"]: r for r in rows}
        assert scene["front"] and set(scene["front"]) <= set(keys)
        front = [keys[k] for k in scene["front"]]
        assert all(a["time_ms"] <= b["time_ms"] and a["flip"] > b["flip"] for a, b in zip(front, front[1:]))
        assert all(math.isfinite(v) for k, v in scene["reference_noise"].items() if k != "smallest_error")
    # The environment scene sweeps samples, filtering and MIS; the punctual one re-materials.
    axes = {s["name"]: {r["axis"] for r in s["rows"]} for s in payload["scenes"]}
    assert {"filtered", "unfiltered", "mis", "lod-bias", "technique"} <= axes["extreme-studio"]
    assert {"distribution", "shading", "unwarp", "energy"} <= axes["plate-punctual"]
    page = (tmp_path / "report.html").read_text()
    assert "tradeoff.png" in page and "scene-extreme-studio.png" in page
    env = payload["scenes"][1]
    assert set(env["below_floor"]["flip"]) == {r["key"] for r in env["rows"] if not r["flip_resolved"]}
    assert ("(floor)" in page) == bool(env["below_floor"]["flip"] or env["below_floor"]["rel_rmse"])
    for name in ("tradeoff.png", "tradeoff.svg", "scene-plate-punctual.png", "scene-extreme-studio.svg"):
        assert (tmp_path / name).stat().st_size > 1000, name


def test_gouraud_matches_per_pixel_shading_of_a_broad_lobe(ctx):
    """Gouraud (gouraud.vert) on the benchmark sphere with a broad AS lobe (e = 8) and no scratch
    map: per-vertex lighting on a 64 × 128 sphere interpolates a lighting that changes little per
    triangle, so it stays within 3 % (relative L1 over the lit pixels) of the per-pixel `none`
    program; the same coverage shows it draws the same geometry."""
    from burnish.viewer import demo
    from burnish.viewer.camera import scene_view
    from burnish.viewer.renderer import Renderer, RenderSettings

    scene = demo.scratched_sphere_scene()
    for material in scene.materials:
        material.scratched.exponents = (8.0, 8.0)
        material.scratched.scratch = None
    renderer = Renderer(ctx, scene)
    view = scene_view(scene.cameras[0], 1.0)
    try:
        pixel = renderer.render(view, RenderSettings(96, 96, technique="none", use_environment=False, background=False))
        gouraud = renderer.render(view, RenderSettings(96, 96, technique="none", use_environment=False,
                                                       background=False, shading="gouraud"))
    finally:
        renderer.release()
    assert np.array_equal(pixel[..., 3] > 0, gouraud[..., 3] > 0)
    lit = pixel[..., :3].sum(axis=-1) > 1e-3 * pixel[..., :3].max()
    rel_l1 = np.abs(gouraud[..., :3] - pixel[..., :3])[lit].sum() / pixel[..., :3][lit].sum()
    assert rel_l1 < 0.03, rel_l1


def test_exact_smooth_inverse_variant_matches_model_newton(ctx):
    """UNWARP_SMOOTH_NEWTON_STEPS=12 (the tradeoff's non-normative variant) against the model's
    unwarp_smooth_exact (12 steps, float64) at forward-warped points: float32 Newton lands within
    2e-5 of the float64 root (the root's conditioning near the rim, ~1/J_T, times float32's 6e-8
    over a few operations); the normative unwarp eq. (28) misses the exact one by up to ~0.3|Δ|²
    (DESIGN §4), so this also proves the define switched the inverse."""
    rng = np.random.default_rng(7)
    n = 512
    r = np.sqrt(rng.uniform(0.0, 0.9, n))
    angle = rng.uniform(0.0, 2.0 * np.pi, n)
    p = np.stack((r * np.cos(angle), r * np.sin(angle)), axis=1)
    delta = rng.uniform(-0.45, 0.45, (n, 2))
    pw = p + np.sqrt(1.0 - np.linalg.norm(p, axis=1))[:, None] * delta
    keep = np.sum(pw * pw, axis=1) < 0.98
    pw, delta = pw[keep], delta[keep]
    h = np.concatenate((pw, np.sqrt(1.0 - np.sum(pw * pw, axis=1))[:, None]), axis=1)
    rows = np.zeros((2, len(h), 4), np.float32)
    rows[0, :, :3], rows[1, :, :2] = h, delta
    cache = ProgramCache(ctx, (SHADER_DIR, TEST_SHADERS))
    try:
        exact = run_pass(ctx, cache, ("VECTORS_WARPS", "DEFORMATION_SMOOTH", "UNWARP_SMOOTH_NEWTON_STEPS=12"), rows)
        normative = run_pass(ctx, cache, ("VECTORS_WARPS", "DEFORMATION_SMOOTH"), rows)
    finally:
        cache.release()
    want = unwarp_smooth_exact(h, delta, steps=12)
    assert np.max(np.abs(exact[:, :2] - want)) < 2e-5
    assert np.max(np.abs(normative[:, :2] - want)) > 1e-3


def test_newton_and_unfiltered_defines_reach_the_program():
    from burnish.scene.model import Material, ScratchedAnisotropy, Texture, TextureRef

    texture = TextureRef(Texture(image=np.zeros((2, 2, 3), np.uint8), name="s"))
    material = Material(scratched=ScratchedAnisotropy(deformation="smooth", scratch=texture))
    defines = material_defines(material, ShadingOptions(use_ibl=True, ibl_sampling="unfiltered", newton_steps=3))
    assert "UNWARP_SMOOTH_NEWTON_STEPS=3" in defines and "USE_IBL_UNFILTERED" in defines
    with pytest.raises(ValueError, match="newton_steps"):
        ShadingOptions(newton_steps=99)


def _sample_assets():
    return sorted(p for p in (ROOT / "samples").iterdir() if p.suffix in (".gltf", ".glb"))


def test_pyrender_renders_every_sample_fallback():
    """pyrender-maintained (EGL, in a child process) draws every sample's core fallback at 32 × 24
    without error: finite 8-bit colour of the right shape, and some geometry in view (depth > 0)."""
    from burnish.viewer.tradeoff import pyrender_anchor

    jobs = [{"name": p.stem, "asset": str(p), "camera": 0, "size": [32, 24]} for p in _sample_assets()]
    assert len(jobs) >= 20
    timings, images = pyrender_anchor.run_pyrender(jobs, frames=1)
    assert [r["name"] for r in timings["results"]] == [j["name"] for j in jobs]
    for job in jobs:
        color, depth = images[job["name"]], images[job["name"] + ".depth"]
        assert color.shape[:2] == (24, 32) and color.dtype == np.uint8, job["name"]
        assert (depth > 0).any(), f"{job['name']}: pyrender drew nothing in view"
