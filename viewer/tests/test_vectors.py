"""The test vectors of conformance/vectors/brdf.json evaluated by the viewer's GLSL.

A fragment pass (tests/shaders/vectors.frag, which includes the viewer's own texels.glsl,
deform.glsl and lobe.glsl) writes one case per texel of an RGBA32F target.

The float32 bound, per case and output value q:

    |q_glsl − q_stored| ≤ RTOL·|q_stored| + Σ_i |q(x + EPS e_i) − q(x − EPS e_i)| / 2

where the sum runs over every input component x_i (l, v and Δ, or h and Δ) and q(·) is the
float64 reference model. The second term is the model's own first-order change when each input
moves by EPS: float32 rounds the inputs by ~6e-8 and the stable unwarp adds up to 2e-6 near the
|Δ| clamp (DESIGN §3), so EPS = 2e-6 covers both, and the bound widens exactly where the
function is ill-conditioned (narrow lobes at e = 1e5, the cone point p' = C' of the Jacobian,
points that the unwarp puts on the rim) and nowhere else. RTOL = 3e-5 is the arithmetic of a
chain of ~30 float32 operations ending in exp() of arguments up to ~50 (measured maximum over
well-conditioned cases: 1.2e-5). Values under 1e-30 may flush to 0 (float32 has no normal
numbers below 1.2e-38). Every output must be finite, the hard cases included.
"""

from __future__ import annotations

import json
from collections import defaultdict

import numpy as np
import pytest

from burnish.conformance.model.brdf import Material, brdf
from burnish.conformance.model.texels import scratch_delta
from burnish.conformance.model.warp import d_deformed, energy_factor, unwarp
from burnish.conformance.testvectors import VECTORS_PATH
from burnish.viewer.programs import DISTRIBUTION_DEFINES, SHADER_DIR, ProgramCache
from burnish.viewer.renderer import release_framebuffer

from .conftest import TEST_SHADERS

RTOL = 3e-5
EPS = 2e-6
#: Below float32's smallest normal (1.2e-38) results flush to 0 (llvmpipe flushes denormals),
#: and an exp() that flushed is then multiplied by the normalization (up to ~1e4) or 1/z⁴:
#: values under 1e-30 may come out as 0.
FLUSH_ATOL = 1e-30
#: Texels: Δ is at most a few float32 ulps of values ≤ 1 away (the UNORM → float conversion of
#: the driver, one normalization); 6e-8 is one ulp at 1.
TEXEL_ATOL = 5e-7


@pytest.fixture(scope="module")
def vectors():
    return json.loads(VECTORS_PATH.read_text())


@pytest.fixture(scope="module")
def programs(gl):
    cache = ProgramCache(gl, (SHADER_DIR, TEST_SHADERS))
    yield cache
    cache.release()


def run_pass(ctx, programs, defines, rows, textures=(), uniforms=None, shader="vectors.frag"):
    """Draw ``shader`` (a probe fragment shader, vectors.frag by default) over an N×1 RGBA32F
    target; rows (R, N, 4) float32 are the inputs, read from ``u_Inputs``."""
    import moderngl

    n = rows.shape[1]
    program = programs.get("background.vert", shader, defines)
    inputs = ctx.texture((n, rows.shape[0]), 4, np.ascontiguousarray(rows, np.float32).tobytes(), dtype="f4")
    inputs.filter = (moderngl.NEAREST, moderngl.NEAREST)
    inputs.use(location=0)
    program["u_Inputs"] = 0
    for unit, (name, texture) in enumerate(textures, start=1):
        texture.use(location=unit)
        program[name] = unit
    for name, value in (uniforms or {}).items():
        program[name] = value
    target = ctx.texture((n, 1), 4, dtype="f4")
    fbo = ctx.framebuffer([target])
    fbo.use()
    ctx.viewport = (0, 0, n, 1)
    vao = ctx.vertex_array(program, [])
    vao.render(moderngl.TRIANGLES, vertices=3)
    result = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(n, 4).astype(np.float64)
    vao.release()
    release_framebuffer(ctx, fbo)
    inputs.release()
    return result


def sensitivity(function, inputs):
    """Σ_i |q(x + EPS e_i) − q(x − EPS e_i)| / 2 over the columns of inputs (n, k) → (n, ...)."""
    total = 0.0
    for i in range(inputs.shape[1]):
        step = np.zeros_like(inputs)
        step[:, i] = EPS
        total = total + 0.5 * np.abs(function(inputs + step) - function(inputs - step))
    return total


def check(got, want, allowed, label, rows):
    bad = ~(np.abs(got - want) <= allowed + FLUSH_ATOL)
    assert np.all(np.isfinite(got)), f"{label}: non-finite output at cases {np.flatnonzero(~np.isfinite(got))[:10]}"
    if bad.any():
        i = np.flatnonzero(bad.reshape(len(got), -1).any(axis=1))[:5]
        details = "; ".join(f"case {rows[k]}: got {got[k]} want {want[k]} allowed {allowed[k]}" for k in i)
        pytest.fail(f"{label}: {bad.sum()} values outside the float32 bound: {details}")


def test_vectors_texels(ctx, programs, vectors):
    """Stored texel (through a real RGB8 / RGB16 UNORM texture) → Δ; spec eq. (18)–(22)."""
    import moderngl

    cases = vectors["texels"]
    n = len(cases)
    rows = np.zeros((2, n, 4), np.float32)
    texels8, texels16 = np.zeros((n, 3), np.uint8), np.zeros((n, 3), np.uint16)
    for i, case in enumerate(cases):
        rows[0, i] = (case["bits"], case["scale"], np.cos(case["rotation"]), np.sin(case["rotation"]))
        rows[1, i, :2] = case["scaleSign"]
        (texels8 if case["bits"] == 8 else texels16)[i] = case["texel"]
    t8 = ctx.texture((n, 1), 3, texels8.tobytes(), dtype="f1")
    t16 = ctx.texture((n, 1), 3, texels16.tobytes(), dtype="nu2")
    for t in (t8, t16):
        t.filter = (moderngl.NEAREST, moderngl.NEAREST)
    got = run_pass(ctx, programs, ("VECTORS_TEXELS",), rows, (("u_Texels8", t8), ("u_Texels16", t16)))[:, :2]
    t8.release()
    t16.release()
    want = np.array([case["delta"] for case in cases])
    # The stored values are the model's: check that first, then the GLSL.
    model = np.array([scratch_delta(np.array(c["texel"]), c["bits"], c["scale"], c["rotation"], c["scaleSign"])
                      for c in cases])
    np.testing.assert_allclose(model, want, rtol=0, atol=1e-15)
    check(got, want, np.full_like(want, TEXEL_ATOL), "texels", list(range(n)))


@pytest.mark.parametrize("mode", ["none", "linear", "smooth"])
def test_vectors_warps(ctx, programs, vectors, mode):
    """Unwarped point U(p') and energy factor; spec eq. (26)–(31)."""
    cases = [c for c in vectors["warps"] if c["mode"] == mode]
    n = len(cases)
    rows = np.zeros((2, n, 4), np.float32)
    h = np.array([c["h"] for c in cases])
    delta = np.array([c["delta"] for c in cases])
    rows[0, :, :3], rows[1, :, :2] = h, delta
    defines = ("VECTORS_WARPS", f"DEFORMATION_{mode.upper()}") + (("ENERGY_CONSERVING",) if mode != "none" else ())
    got = run_pass(ctx, programs, defines, rows)
    x = np.concatenate((h, delta), axis=1)
    p_model = lambda x: unwarp(x[:, :3], x[:, 3:], mode)  # noqa: E731
    f_model = lambda x: energy_factor(x[:, :3], x[:, 3:], mode)  # noqa: E731
    want_p = np.array([c["p"] for c in cases])
    want_f = np.array([c["energyFactor"] for c in cases])
    labels = [f"{mode} #{i}" for i in range(n)]
    check(got[:, :2], want_p, RTOL * np.abs(want_p) + sensitivity(p_model, x), f"warps {mode} p", labels)
    check(got[:, 2], want_f, RTOL * np.abs(want_f) + sensitivity(f_model, x), f"warps {mode} factor", labels)


def _brdf_groups(cases):
    """Cases grouped by material (the model's Material is one object per group)."""
    groups = defaultdict(list)
    for index, c in enumerate(cases):
        key = (c["distribution"], tuple(c["params"]), c["rotation"], c["deformation"], c["energyConserving"],
               tuple(c["baseColor"]), c["metallic"])
        groups[key].append(index)
    return groups


def _half(l, v):
    """The vectors' half vector for D: normalize(l + v), or the pole where |l + v| ≤ 1e-6."""
    s = l + v
    norm = np.linalg.norm(s, axis=-1, keepdims=True)
    return np.where(norm > 1e-6, s / np.where(norm > 0, norm, 1.0), (0.0, 0.0, 1.0))


@pytest.mark.parametrize("distribution", ["ashikhmin-shirley", "ward", "ggx"])
def test_vectors_brdf(ctx, programs, vectors, distribution):
    """D' and f for every material × deformation × energy flag of the vectors; spec eq. (12)–(17), (29)–(31)."""
    cases = vectors["brdf"]
    for key, indices in _brdf_groups(cases).items():
        if key[0] != distribution:
            continue
        dist, params, rotation, mode, ec, base_color, metallic = key
        sel = [cases[i] for i in indices]
        n = len(sel)
        l = np.array([c["l"] for c in sel])
        v = np.array([c["v"] for c in sel])
        delta = np.array([c["delta"] for c in sel])
        rows = np.zeros((4, n, 4), np.float32)
        rows[0, :, :3], rows[0, :, 3] = l, metallic
        rows[1, :, :3], rows[1, :, 3] = v, rotation
        rows[2, :, :2], rows[2, :, 2:] = delta, params
        rows[3, :, :3] = base_color
        defines = ("VECTORS_BRDF", DISTRIBUTION_DEFINES[dist], "MATERIAL_SCRATCHED_ANISOTROPY",
                   f"DEFORMATION_{mode.upper()}") + (("ENERGY_CONSERVING",) if ec else ())
        got = run_pass(ctx, programs, defines, rows)
        material = Material(dist, params, rotation, mode, ec, base_color, metallic)
        x = np.concatenate((l, v, delta), axis=1)
        d_model = lambda x: d_deformed(_half(x[:, :3], x[:, 3:6]), x[:, 6:], material.d, mode, rotation, ec)  # noqa: E731
        f_model = lambda x: brdf(x[:, :3], x[:, 3:6], material, x[:, 6:])  # noqa: E731
        want_d = np.array([c["D"] for c in sel])
        want_f = np.array([c["f"] for c in sel])
        label = f"brdf {dist} {params} {mode} ec={ec}"
        rows_id = [f"brdf #{i}" for i in indices]
        check(got[:, 0], want_d, RTOL * np.abs(want_d) + sensitivity(d_model, x), label + " D", rows_id)
        check(got[:, 1:], want_f, RTOL * np.abs(want_f) + sensitivity(f_model, x), label + " f", rows_id)
