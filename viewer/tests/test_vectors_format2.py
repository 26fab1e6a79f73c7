"""The format-2 sections of conformance/vectors/brdf.json evaluated by the viewer's own GLSL.

Frames (frame.glsl), GGX parameters (anisotropy.glsl), the KHR_texture_transform matrix the
renderer hands its shaders, bilinear filtering and the three wrap modes of the textures the
renderer uploads (textures.glsl sampleSlot, gpu_data.texture_payload), the scratch and anisotropy
lookups end to end, and the eq. (19) / (22) threshold probes (texels.glsl). The pass is the one of
test_vectors.py (tests/shaders/vectors.frag). Bounds, per output value q:

- float32 arithmetic: RTOL · |q| + Σ_i |q(x + EPS e_i) − q(x − EPS e_i)| / 2 over the inputs, as in
  test_vectors.py (the model's own first-order change when float32 rounds the inputs);
- filtering (spec §6.5): FILTER_WEIGHT_TOLERANCE of the footprint's range plus FILTER_ATOL: the
  precision of filtering that the contract holds an engine to.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from burnish.conformance.model.frame import shading_frame
from burnish.conformance.model.lookup import (MIRRORED_REPEAT, REPEAT, bilinear, khr_anisotropy, transform_uv,
                                               wrap_index)
from burnish.conformance.model.texels import clamp_delta, delta_from_normal, rotate_delta
from burnish.conformance.testvectors import VECTORS_PATH, image_values
from burnish.scene.model import Texture, TextureRef, TextureTransform
from burnish.viewer.programs import SHADER_DIR, ProgramCache
from burnish.viewer.gpu_data import texture_payload, uv_transform

from .conftest import TEST_SHADERS
from .test_vectors import RTOL, check, run_pass, sensitivity

#: Spec §6.5: a filtered value may differ from the exact bilinear value by 2^-8 of the range of
#: its 2 × 2 footprint (8 bits of sub-texel weight, what GPUs and llvmpipe implement) plus ...
FILTER_WEIGHT_TOLERANCE = 2.0 ** -8
#: ... 2^-16, the resolution of a 16-bit code (float32 adds ~6e-8). Rounding a filtered 8-bit
#: value to a whole code (up to ½ code = 2e-3) exceeds this by a factor of ~100 on adjacent codes.
FILTER_ATOL = 2.0 ** -16
#: Unit-scale outputs (frame axes, uv, Δ) carry a few float32 ulps of their own arithmetic.
UNIT_ATOL = 2e-6


@pytest.fixture(scope="module")
def vectors():
    return json.loads(VECTORS_PATH.read_text())


@pytest.fixture(scope="module")
def programs(gl):
    cache = ProgramCache(gl, (SHADER_DIR, TEST_SHADERS))
    yield cache
    cache.release()


def _upload(ctx, image, wrap_s, wrap_t, payload=texture_payload):
    """A stored image of the file as the renderer uploads and samples it (bilinear, base level)."""
    import moderngl

    values = np.array(image["data"]).reshape(image["height"], image["width"], image["channels"])
    stored = values.astype(np.uint16 if image["bits"] == 16 else np.uint8)
    data, dtype = payload(stored, image["bits"], False)
    texture = ctx.texture((image["width"], image["height"]), image["channels"], data, dtype=dtype)
    texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
    texture.repeat_x, texture.repeat_y = wrap_s == REPEAT, wrap_t == REPEAT
    mirror = (float(wrap_s == MIRRORED_REPEAT), float(wrap_t == MIRRORED_REPEAT))
    return texture, mirror


def _footprint_range(values, uv, wrap_s, wrap_t):
    """max − min over the 2 × 2 bilinear footprint of each uv (..., C), spec §6.5 addressing."""
    height, width = values.shape[:2]
    x = np.floor(uv[..., 0] * width - 0.5).astype(np.int64)
    y = np.floor(uv[..., 1] * height - 0.5).astype(np.int64)
    corners = [values[wrap_index(y + dy, height, wrap_t), wrap_index(x + dx, width, wrap_s)]
               for dy in (0, 1) for dx in (0, 1)]
    return np.max(corners, axis=0) - np.min(corners, axis=0)


def _matrix_rows(transforms):
    """(3, n, 4) float32 rows: the columns of gpu_data.uv_transform for each case's transform."""
    rows = np.zeros((3, len(transforms), 4), np.float32)
    for i, t in enumerate(transforms):
        ref = TextureRef(texture=Texture(image=np.zeros((1, 1, 3), np.uint8)),
                         transform=None if t is None else TextureTransform(tuple(t["offset"]), t["rotation"],
                                                                           tuple(t["scale"])))
        columns = np.frombuffer(uv_transform(ref), np.float32).reshape(3, 3)
        rows[:, i, :3] = columns
    return rows


def test_vectors_thresholds(ctx, programs, vectors):
    """Eq. (19) validity (|n_s|² ≥ 0.25, n_s.z > 0) and the eq. (22) clamp, 1e-3 either side."""
    cases = vectors["thresholds"]
    rows = np.zeros((1, len(cases), 4), np.float32)
    rows[0, :, :3] = [c["n"] for c in cases]
    rows[0, :, 3] = [c["scale"] for c in cases]
    got = run_pass(ctx, programs, ("VECTORS_THRESHOLDS",), rows)[:, :2]
    want = np.array([c["delta"] for c in cases])
    check(got, want, np.full_like(want, UNIT_ATOL), "thresholds", [c["probe"] for c in cases])


def test_vectors_frames(ctx, programs, vectors):
    """(T, B, N): eq. (1), back faces, TANGENT.w, eq. (2) with 8/16-bit core maps, degenerate tangents."""
    cases = vectors["frames"]
    n = len(cases)
    rows = np.zeros((4, n, 4), np.float32)
    texel = np.zeros((n, 3))
    for i, c in enumerate(cases):
        rows[0, i] = (*c["normal"], float(c["frontFacing"]))
        rows[1, i] = (*c["tangent"], c["tangentW"])
        if c["normalTexel"] is not None:
            texel[i] = np.array(c["normalTexel"]) / float((1 << c["normalBits"]) - 1)
            rows[2, i] = (*texel[i], c["normalScale"])
            rows[3, i, 0] = 1.0
    x = np.concatenate((rows[0, :, :3], rows[1, :, :3], texel), axis=1).astype(np.float64)
    has_map = rows[3, :, 0] > 0.5
    w = rows[1, :, 3].astype(np.float64)
    front = rows[0, :, 3] > 0.5
    scale = rows[2, :, 3].astype(np.float64)

    def model(x, axis):
        nc = 2.0 * x[:, 6:9] - 1.0
        nc[:, :2] *= scale[:, None]
        framed = shading_frame(x[:, :3], x[:, 3:6], w, front, np.where(has_map[:, None], nc, (0.0, 0.0, 1.0)))
        return framed[axis]

    labels = [f"frame #{i}" for i in range(n)]
    for axis, name in enumerate(("T", "B", "N")):
        got = run_pass(ctx, programs, ("VECTORS_FRAMES",), rows, uniforms={"u_Axis": axis})[:, :3]
        want = np.array([c[name] for c in cases])
        # Without a core map, shading_frame(normal_ts = (0, 0, 1)) is the vertex frame itself.
        np.testing.assert_allclose(model(x, axis), want, atol=1e-6)
        check(got, want, UNIT_ATOL + RTOL * np.abs(want) + sensitivity(lambda x: model(x, axis), x),
              f"frames {name}", labels)


def test_vectors_ggx_parameters(ctx, programs, vectors):
    """Eq. (9) and (10): roughness and KHR_materials_anisotropy (strength, rotation, texel) → α_t, α_b, axis."""
    cases = vectors["ggxParameters"]
    n = len(cases)
    rows = np.zeros((2, n, 4), np.float32)
    for i, c in enumerate(cases):
        a = c["anisotropy"] or {"anisotropyStrength": 0.0, "anisotropyRotation": 0.0}
        rows[0, i] = (c["roughness"], a["anisotropyStrength"], a["anisotropyRotation"],
                      float(c["anisotropyTexel"] is not None))
        if c["anisotropyTexel"] is not None:
            rows[1, i, :3] = c["anisotropyTexel"]
    got = run_pass(ctx, programs, ("VECTORS_GGX",), rows)
    want = np.array([[c["alphaT"], c["alphaB"], *c["axis"]] for c in cases])
    x = np.concatenate((rows[0, :, :3], rows[1, :, :3]), axis=1).astype(np.float64)
    textured = rows[0, :, 3] > 0.5

    def model(x):
        at, ab, axis = khr_anisotropy(x[:, 0], x[:, 1], x[:, 2], x[:, 3:6])
        plain = khr_anisotropy(x[:, 0], x[:, 1], x[:, 2])
        at, ab = np.where(textured, at, plain[0]), np.where(textured, ab, plain[1])
        axis = np.where(textured[:, None], axis, plain[2])
        return np.concatenate((at[:, None], ab[:, None], axis), axis=1)

    check(got, want, UNIT_ATOL + RTOL * np.abs(want) + sensitivity(model, x), "ggx parameters",
          [f"ggx #{i}" for i in range(n)])


def test_vectors_uv_transforms(ctx, programs, vectors):
    """Eq. (20) through the matrix the renderer builds: KHR_texture_transform's example included."""
    cases = vectors["uvTransforms"]
    rows = np.zeros((5, len(cases), 4), np.float32)
    rows[0, :, :2] = [c["uv"] for c in cases]
    rows[2:] = _matrix_rows([c["transform"] for c in cases])
    got = run_pass(ctx, programs, ("VECTORS_UV",), rows)[:, :2]
    want = np.array([c["uvTransformed"] for c in cases])
    size = np.abs(want) + np.abs(np.array([c["uv"] for c in cases])) * 3.0 + 1.0
    check(got, want, UNIT_ATOL * size, "uv transforms", [f"uv #{i}" for i in range(len(cases))])


def _groups(cases):
    groups = {}
    for i, c in enumerate(cases):
        groups.setdefault((c["image"], c["wrapS"], c["wrapT"]), []).append(i)
    return groups


def _sampling_errors(ctx, programs, vectors, payload=texture_payload):
    """(got, want, allowed, labels) of every sampling case through the given upload path."""
    cases = vectors["sampling"]
    got, want, allowed, labels = [], [], [], []
    for (name, wrap_s, wrap_t), indices in _groups(cases).items():
        image = vectors["images"][name]
        texture, mirror = _upload(ctx, image, wrap_s, wrap_t, payload)
        uv = np.array([cases[i]["uv"] for i in indices])
        rows = np.zeros((1, len(indices), 4), np.float32)
        rows[0, :, :2] = uv
        result = run_pass(ctx, programs, ("VECTORS_SAMPLING",), rows, (("u_Image", texture),),
                          {"u_Mirror": mirror})[:, :3]
        texture.release()
        got.append(result)
        want.append(np.array([cases[i]["value"] for i in indices]))
        spread = _footprint_range(image_values(image), uv.astype(np.float32).astype(np.float64), wrap_s, wrap_t)
        allowed.append(FILTER_WEIGHT_TOLERANCE * spread + FILTER_ATOL)
        labels += [f"{name} wrap ({wrap_s}, {wrap_t}) uv {cases[i]['uv']}" for i in indices]
    return np.concatenate(got), np.concatenate(want), np.concatenate(allowed), labels


def test_vectors_sampling(ctx, programs, vectors):
    """§6.5: bilinear filtering of the base level and REPEAT / CLAMP_TO_EDGE / MIRRORED_REPEAT, 8 and 16 bits."""
    got, want, allowed, labels = _sampling_errors(ctx, programs, vectors)
    check(got, want, allowed, "sampling", labels)


def test_unorm8_upload_fails_the_filtering_bound_on_llvmpipe(ctx, programs, vectors):
    """The 8-bit images uploaded as UNORM8 (the viewer before issue 12 item 9) fail §6.5's bound.

    llvmpipe rounds filtered UNORM8 results to whole codes (DESIGN §9); this is why
    gpu_data.texture_payload widens 8-bit linear data to 16 bits. If a driver filters UNORM8
    exactly, this test fails and the widening can be reconsidered.
    """
    def unorm8(image, bits, srgb):
        dtype = "nu2" if bits == 16 else "f1"
        return np.ascontiguousarray(image).tobytes(), dtype

    got, want, allowed, labels = _sampling_errors(ctx, programs, vectors, unorm8)
    eight_bit = np.array([vectors["images"][label.split()[0]]["bits"] == 8 for label in labels])
    bad = ~(np.abs(got - want) <= allowed)
    assert bad[eight_bit].any(axis=1).mean() > 0.2, "UNORM8 filtering met the 2^-8 bound on this driver"


def _transform_args(transform):
    """(offset, rotation, scale) of a case's transform (the identity for null)."""
    t = transform or {"offset": [0.0, 0.0], "rotation": 0.0, "scale": [1.0, 1.0]}
    return t["offset"], t["rotation"], t["scale"]


def _lookup_rows(cases):
    rows = np.zeros((5, len(cases), 4), np.float32)
    rows[2:] = _matrix_rows([c["transform"] for c in cases])
    return rows


def test_vectors_scratch_lookups(ctx, programs, vectors):
    """The scratch map's whole lookup: transform, wrap (MIRRORED_REPEAT does not flip Δ), filter, eq. (18)–(22)."""
    cases = vectors["scratchLookups"]
    for (name, wrap_s, wrap_t), indices in _groups(cases).items():
        image = vectors["images"][name]
        sel = [cases[i] for i in indices]
        texture, mirror = _upload(ctx, image, wrap_s, wrap_t)
        rows = _lookup_rows(sel)
        for i, c in enumerate(sel):
            t = c["transform"]
            r = t["rotation"] if t else 0.0
            signs = [-1.0 if s < 0 else 1.0 for s in t["scale"]] if t else [1.0, 1.0]
            rows[0, i, :3] = (*c["uv"], c["scale"])
            rows[1, i] = (np.cos(r), np.sin(r), *signs)
        got = run_pass(ctx, programs, ("VECTORS_SCRATCH_LOOKUP",), rows, (("u_Image", texture),),
                       {"u_Mirror": mirror})[:, :2]
        texture.release()
        values = image_values(image)
        want = np.array([c["delta"] for c in sel])

        def model(x):
            out = []
            for k, c in enumerate(sel):
                offset, rotation, scale = _transform_args(c["transform"])
                n = 2.0 * bilinear(values, transform_uv(x[k], offset, rotation, scale), wrap_s, wrap_t) - 1.0
                out.append(clamp_delta(rotate_delta(delta_from_normal(n, c["scale"]), rotation, scale)))
            return np.array(out)

        uv = np.array([c["uv"] for c in sel], np.float32).astype(np.float64)
        looked_up = np.array([transform_uv(uv[k], *_transform_args(c["transform"])) for k, c in enumerate(sel)])
        # Filtering latitude of §6.5 on the decoded vector (2 × the value's), carried through the
        # normalization of eq. (19), whose gain is at most 1/|n_s| ≤ 2.
        spread = 2.0 * _footprint_range(values, looked_up, wrap_s, wrap_t)[:, :3].max(axis=1)
        filtering = 2.0 * np.abs(np.array([c["scale"] for c in sel])) * (FILTER_WEIGHT_TOLERANCE * spread
                                                                          + 2 * FILTER_ATOL)
        allowed = UNIT_ATOL + RTOL * np.abs(want) + sensitivity(model, uv) + filtering[:, None]
        check(got, want, allowed, f"scratch lookups {name} ({wrap_s}, {wrap_t})", [f"#{i}" for i in indices])


def test_vectors_anisotropy_lookups(ctx, programs, vectors):
    """anisotropyTexture through KHR_texture_transform: the lookup moves, the direction does not turn (§3.8)."""
    cases = vectors["anisotropyLookups"]
    for (name, wrap_s, wrap_t), indices in _groups(cases).items():
        image = vectors["images"][name]
        sel = [cases[i] for i in indices]
        texture, mirror = _upload(ctx, image, wrap_s, wrap_t)
        rows = _lookup_rows(sel)
        for i, c in enumerate(sel):
            rows[0, i] = (*c["uv"], c["roughness"], c["anisotropy"]["anisotropyStrength"])
            rows[1, i, 0] = c["anisotropy"]["anisotropyRotation"]
        got = run_pass(ctx, programs, ("VECTORS_ANISOTROPY_LOOKUP",), rows, (("u_Image", texture),),
                       {"u_Mirror": mirror})
        texture.release()
        values = image_values(image)
        want = np.array([[c["alphaT"], c["alphaB"], *c["axis"]] for c in sel])

        def model(x):
            out = []
            for k, c in enumerate(sel):
                texel = bilinear(values, transform_uv(x[k], *_transform_args(c["transform"])), wrap_s, wrap_t)
                a = c["anisotropy"]
                at, ab, axis = khr_anisotropy(c["roughness"], a["anisotropyStrength"], a["anisotropyRotation"],
                                              texel[:3])
                out.append([float(at), float(ab), *np.asarray(axis)])
            return np.array(out)

        uv = np.array([c["uv"] for c in sel], np.float32).astype(np.float64)
        # Filtering latitude of §6.5 on the texel (2^-8 of the footprint's range + 2^-16), through
        # 2c − 1 (gain 2) and the normalization of the direction (gain 1/|2c − 1|) or the strength.
        looked_up = np.array([transform_uv(uv[k], *_transform_args(c["transform"])) for k, c in enumerate(sel)])
        texel = bilinear(values, looked_up, wrap_s, wrap_t)
        gain = 2.0 / np.maximum(np.hypot(2.0 * texel[:, 0] - 1.0, 2.0 * texel[:, 1] - 1.0), 1e-3)
        spread = _footprint_range(values, looked_up, wrap_s, wrap_t)[:, :3].max(axis=1)
        filtering = np.maximum(gain, 2.0) * (FILTER_WEIGHT_TOLERANCE * spread + FILTER_ATOL)
        allowed = UNIT_ATOL + RTOL * np.abs(want) + sensitivity(model, uv) + filtering[:, None]
        check(got, want, allowed, f"anisotropy lookups ({wrap_s}, {wrap_t})", [f"#{i}" for i in indices])
