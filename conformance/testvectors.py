"""Writes and checks ``conformance/vectors/brdf.json``: float64 test vectors of the model.

The GLSL viewer and the C++ consumer evaluate the same inputs and compare with these values
(spec §6.2). Every number comes from the reference model; the inputs are drawn from fixed
seeds, so regenerating gives the same file. The file format (format 2) is documented in
``conformance/vectors/README.md``; format 1's sections and fields are unchanged in it.

Sections (format 1):

- ``texels``: stored texel → Δ (spec eq. (18)–(22)).
- ``warps``: h, Δ, mode → unwarped disk point p and the energy factor (eq. (26)–(31)).
- ``brdf``: a material, Δ, l, v (tangent frame) → D' and f (eq. (12)–(17)).

Added in format 2:

- ``frames``: NORMAL, TANGENT, face, core normal-map texel → (T, B, N) (eq. (1), (2), §3.1).
- ``ggxParameters``: roughness, KHR_materials_anisotropy → α_t, α_b, direction (eq. (9), (10)).
- ``uvTransforms``: KHR_texture_transform of a uv (eq. (20)).
- ``images`` (small images stored in the file) and ``sampling``: bilinear filtering of the base
  level with the three wrap modes (§6.5).
- ``scratchLookups`` and ``anisotropyLookups``: the whole lookup of a slot: transform, wrap,
  filter, then Δ (eq. (18)–(22)) or the GGX parameters (eq. (10)).
- ``thresholds``: decoded vectors on both sides of the eq. (19) validity tests and the eq. (22)
  clamp.

Cases at the cone point p' = C' carry ``"conePoint": true`` (spec §3.5: within
``CONE_RADIUS`` of C' the energy factor is its direction average; those cases are tested).
A case a float32 consumer cannot meaningfully compare carries ``"skip"`` with the reason.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .model.brdf import Material, brdf
from .model.distributions import floor_widths
from .model.frame import shading_frame
from .model.lookup import CLAMP_TO_EDGE, MIRRORED_REPEAT, REPEAT, bilinear, khr_anisotropy, transform_uv
from .model.sampling import Sampler, sample_deformed
from .model.texels import clamp_delta, decode_texel, delta_from_normal, rotate_delta, scratch_delta
from .model.warp import d_deformed, energy_factor, unwarp

VECTORS_PATH = Path(__file__).resolve().parent / "vectors" / "brdf.json"
FORMAT_VERSION = 2
SEED = 20261213
#: Seeds of the sections added in format 2 (each its own generator, so that adding a section
#: never changes the cases of another).
SECTION_SEEDS = {"frames": SEED + 1, "ggxParameters": SEED + 2, "uvTransforms": SEED + 3,
                 "sampling": SEED + 4, "scratchLookups": SEED + 5, "anisotropyLookups": SEED + 6,
                 "thresholds": SEED + 7}

#: Float64 comparison of a stored value a with a recomputed one b:
#: |a − b| ≤ RTOL · max(|a|, |b|) + ATOL. numpy dispatches exp, log, sin, cos, arctan2 to
#: different SIMD kernels per CPU (DESIGN §9), which changes their last bits, and the inputs
#: drawn from the samplers go through those functions too; the conditioning of narrow lobes
#: (|∇ log D| up to ~1e5) magnifies such 1e-16 differences to ~1e-11 relative (measured: 1.1e-11,
#: /brdf/764/f with X86_V3/X86_V4 disabled). 1e-9 leaves a factor 100 above that and stays four
#: orders below every float32 bound (§6.3). ATOL covers values that should be 0 and come out as
#: rounding residue (p = p' − tΔ at the cone point, ~1e-17): 1e-15 is ~5 ulps of a unit-scale
#: quantity. The same numbers are written into the file (``tolerance.float64``).
CURRENT_RTOL = 1e-9
CURRENT_ATOL = 1e-15
TOLERANCE = {
    "float64": {
        "rtol": CURRENT_RTOL, "atol": CURRENT_ATOL,
        "rule": "|stored - computed| <= rtol * max(|stored|, |computed|) + atol, per number",
        "reason": ("numpy's transcendental kernels differ in the last bits between CPUs (SIMD dispatch), "
                   "and narrow lobes magnify that to ~1e-11 relative; rtol leaves a factor 100 above it, "
                   "atol absorbs rounding residue of values that are 0 in exact arithmetic"),
    },
    "float32": {
        "reason": ("a float32 implementation is held to the bounds of spec §6.3; viewer/tests/test_vectors.py "
                   "uses rtol 3e-5 plus the model's first-order change when every input moves by 2e-6"),
    },
}

#: Skip reason of the flagged smooth cases next to the rim (case 2 of their brdf groups).
SKIP_SMOOTH_RIM = ("energy-conserving smooth factor at h_z = 1e-6: its 1/h_z growth magnifies the float32 "
                   "rounding of l and v beyond any useful bound (spec §6.2); the float64 value stands")

MATERIALS = (
    ("ashikhmin-shirley", (10.0, 100.0)), ("ashikhmin-shirley", (100.0, 100.0)),
    ("ashikhmin-shirley", (0.0, 0.0)), ("ashikhmin-shirley", (1e5, 1e3)),
    ("ashikhmin-shirley", (1.0, 1e4)),
    ("ward", (0.3, 0.1)), ("ward", (0.05, 0.05)), ("ward", (1.0, 0.2)),
    ("ggx", (0.3, 0.1)), ("ggx", (0.04, 0.04)), ("ggx", (1.0, 0.5)),
)
MODES = ("none", "linear", "smooth")


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _reflect(v, h):
    return 2.0 * np.sum(v * h, axis=-1, keepdims=True) * h - v


def _uniform_hemisphere(rng, n):
    u = rng.random((n, 2))
    z = u[:, 0]
    r = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    phi = 2.0 * np.pi * u[:, 1]
    return np.stack((r * np.cos(phi), r * np.sin(phi), z), axis=-1)


def _lift(p):
    return np.concatenate((p, np.sqrt(np.clip(1.0 - np.sum(p * p, -1), 0.0, None))[..., None]), -1)


def _texel_cases(rng):
    cases = []
    stored = [((128, 128, 255), 8), ((0, 0, 0), 8), ((255, 255, 255), 8), ((255, 128, 128), 8),
              ((128, 255, 129), 8), ((32768, 32768, 65535), 16), ((65535, 0, 32768), 16),
              ((128, 128, 0), 8), ((200, 60, 140), 8)]
    for _ in range(91):
        bits = int(rng.choice((8, 16)))
        top = (1 << bits) - 1
        stored.append((tuple(int(x) for x in rng.integers(0, top + 1, 3)), bits))
    for i, (c, bits) in enumerate(stored):
        scale = float(rng.choice((1.0, 0.5, 2.0, 0.0, -1.0, 10.0))) if i >= 9 else 1.0
        rotation = float(rng.uniform(-np.pi, np.pi)) if i % 3 else 0.0
        sign = tuple(float(s) for s in rng.choice((1.0, -1.0), 2)) if i % 5 == 4 else (1.0, 1.0)
        delta = scratch_delta(np.array(c), bits, scale, rotation, sign)
        cases.append(dict(texel=list(c), bits=bits, scale=scale, rotation=rotation, scaleSign=list(sign),
                          delta=delta.tolist()))
    return cases


def _warp_cases(rng):
    cases = []
    magnitudes = (0.05, 0.2, 0.5, 0.8, 0.99)
    for mode in MODES:
        for magnitude in magnitudes:
            angle = rng.uniform(0, 2 * np.pi)
            delta = magnitude * np.array([np.cos(angle), np.sin(angle)])
            h = _uniform_hemisphere(rng, 16)
            h[0] = _lift(delta)                                   # p' = C'
            h[1] = _unit(np.array([np.cos(angle + 2.0), np.sin(angle + 2.0), 1e-7]))  # rim
            h[2] = (0.0, 0.0, 1.0)                                # the pole
            for i, hi in enumerate(h):
                p = unwarp(hi, delta, mode)
                factor = energy_factor(hi, delta, mode)
                case = dict(h=hi.tolist(), delta=delta.tolist(), mode=mode, p=p.tolist(),
                            energyFactor=float(factor))
                if i == 0:
                    case["conePoint"] = True
                cases.append(case)
    return cases


def _brdf_cases(rng):
    cases = []
    for distribution, params in MATERIALS:
        for mode in MODES:
            for ec in (False, True):
                if mode == "none" and ec:
                    continue
                rotation = float(rng.choice((0.0, 0.5, -1.2)))
                material = Material(distribution, params, rotation, mode, ec,
                                    tuple(float(x) for x in rng.uniform(0.2, 1.0, 3)),
                                    float(rng.choice((1.0, 0.0, 0.5))))
                n = 40
                magnitude = rng.choice((0.0, 0.1, 0.3, 0.6, 0.99), n)
                angle = rng.uniform(0, 2 * np.pi, n)
                delta = magnitude[:, None] * np.stack((np.cos(angle), np.sin(angle)), -1)
                v = _uniform_hemisphere(rng, n)
                v[:, 2] = np.maximum(v[:, 2], 0.05)
                v = _unit(v)
                h_lobe, _ = sample_deformed(rng.random((n, 2)), Sampler(material), delta, mode)
                h = np.where(np.isfinite(h_lobe), h_lobe, _uniform_hemisphere(rng, n))
                h[n // 2:] = _uniform_hemisphere(rng, n - n // 2)
                # hard cases: p' = C', the pole with Δ = 0, the rim, l = -v, grazing view
                h[0] = _lift(delta[0])
                delta[1] = 0.0
                h[1] = (0.0, 0.0, 1.0)
                h[2] = _unit(np.array([np.cos(angle[2]), np.sin(angle[2]), 1e-6]))
                l = _reflect(v, h)
                l[3] = -v[3]
                v[4] = _unit(np.array([np.cos(angle[4]), np.sin(angle[4]), 1e-4]))
                l[4] = _reflect(v[4], h[4])
                f = brdf(l, v, material, delta)
                hv = l + v
                norm = np.linalg.norm(hv, axis=-1, keepdims=True)
                h_eval = np.where(norm > 1e-6, hv / np.where(norm > 0, norm, 1), (0.0, 0.0, 1.0))
                d = d_deformed(h_eval, delta, material.d, mode, rotation, ec)
                for i in range(n):
                    case = dict(
                        distribution=distribution, params=list(params), rotation=rotation,
                        deformation=mode, energyConserving=ec, baseColor=list(material.base_color),
                        metallic=material.metallic, delta=delta[i].tolist(), l=l[i].tolist(),
                        v=v[i].tolist(), D=float(d[i]), f=f[i].tolist())
                    if i == 0:
                        case["conePoint"] = True
                    if i == 2 and ec and mode == "smooth":
                        case["skip"] = SKIP_SMOOTH_RIM
                    cases.append(case)
    return cases


# ------------------------------------------------------------------ format 2 sections

def _random_unit(rng, n=None):
    v = rng.normal(size=(3,) if n is None else (n, 3))
    return _unit(v)


def _frame_case(n0, t0, w, front, texel=None, bits=8, scale=1.0):
    normal_ts = None
    if texel is not None:
        normal_ts = decode_texel(np.array(texel), bits)
        normal_ts[:2] *= scale
    t, b, n = shading_frame(np.array(n0), np.array(t0), w, front, normal_ts)
    case = dict(normal=list(map(float, n0)), tangent=list(map(float, t0)), tangentW=float(w),
                frontFacing=bool(front), normalTexel=None if texel is None else [int(x) for x in texel],
                normalBits=int(bits), normalScale=float(scale), T=t.tolist(), B=b.tolist(), N=n.tolist())
    return case


def _frame_cases(rng):
    """Spec §3.1: eq. (1), back faces, TANGENT.w, eq. (2) (core normal map first), degenerate tangents."""
    cases = []
    for i in range(60):                       # interpolated (non-unit, non-orthogonal) vertex frames
        n0 = _random_unit(rng) * rng.uniform(0.5, 2.0)
        t0 = _unit(np.cross(n0, _random_unit(rng))) * rng.uniform(0.5, 2.0) + rng.normal(scale=0.1, size=3)
        w = (1.0, -1.0, 1.0, -1.0, 0.0, 0.3)[i % 6]
        cases.append(_frame_case(n0, t0, w, front=bool(i % 4 != 3)))
    for i in range(40):                       # with a core normal map (8 and 16 bits, scale ≠ 1)
        n0 = _random_unit(rng)
        t0 = _unit(np.cross(n0, _random_unit(rng)))
        bits = 8 if i % 2 == 0 else 16
        top = (1 << bits) - 1
        tilt = _unit(np.array([*rng.normal(scale=0.4, size=2), 1.0]))
        texel = np.rint((tilt + 1.0) / 2.0 * top).astype(int)
        cases.append(_frame_case(n0, t0, (1.0, -1.0)[i % 2 == 1 and i % 3 == 0], front=bool(i % 5 != 4),
                                 texel=texel, bits=bits, scale=(1.0, 0.5, 2.0, -1.0)[i % 4]))
    # degenerate tangents (T0 parallel to N, zero; MikkTSpace emits zeros for degenerate UVs)
    n_y = _unit(np.array([0.2, 1.0, -0.3]))           # |N.x| < 0.9: the x axis is the fallback
    n_x = _unit(np.array([1.0, 0.1, 0.2]))            # |N.x| ≥ 0.9: the y axis is the fallback
    tiny = _unit(np.cross(n_y, [0.0, 0.0, 1.0]))
    for n0, t0, w, front in ((n_y, 2.0 * n_y, 1.0, True), (n_y, -n_y, -1.0, True), (n_y, np.zeros(3), 1.0, True),
                             (n_x, n_x, 1.0, True), (n_x, np.zeros(3), -1.0, False), (n_y, np.zeros(3), 1.0, False),
                             (n_y, n_y + 1e-6 * tiny, 1.0, True),       # 1e-6 rad from N: degenerate
                             (n_y, n_y + 1e-2 * tiny, 1.0, True),       # 1e-2 rad: a regular tangent
                             (n_x, 0.5 * n_x + 5e-3 * tiny, -1.0, False)):
        cases.append(_frame_case(n0, t0, w, front))
    n0 = n_y
    cases.append(_frame_case(n0, np.zeros(3), 1.0, True, texel=(200, 90, 230), bits=8, scale=1.0))
    return cases


def _ggx_case(roughness, anisotropy, texel):
    strength = anisotropy["anisotropyStrength"] if anisotropy else 0.0
    rotation = anisotropy["anisotropyRotation"] if anisotropy else 0.0
    at, ab, axis = khr_anisotropy(roughness, strength, rotation, None if texel is None else np.array(texel))
    floored = floor_widths(at, ab)
    return dict(roughness=float(roughness), anisotropy=anisotropy,
                anisotropyTexel=None if texel is None else [float(x) for x in texel],
                alphaT=float(at), alphaB=float(ab), alphaFloored=[float(floored[0]), float(floored[1])],
                axis=np.asarray(axis).tolist())


def _ggx_cases(rng):
    """Spec eq. (9) and (10), and the §3.2 width floor (roughness 0 and 0.005 fall under it)."""
    cases = [_ggx_case(r, None, None) for r in (0.0, 0.005, 0.3, 1.0)]
    for i in range(36):
        roughness = float(rng.choice((0.0, 0.05, 0.3, 0.6, 1.0)))
        anisotropy = {"anisotropyStrength": float(rng.choice((0.0, 0.3, 0.8, 1.0))),
                      "anisotropyRotation": float(rng.uniform(-4.0, 4.0))}
        texel = None
        if i % 3:
            texel = [float(x) for x in rng.uniform(0.0, 1.0, 3)]
            if i % 9 == 1:
                texel[:2] = [0.5, 0.5]                  # zero direction: (1, 0)
        cases.append(_ggx_case(roughness, anisotropy, texel))
    return cases


def _transform(rng):
    return {"offset": [float(x) for x in rng.uniform(-1.0, 1.0, 2)], "rotation": float(rng.uniform(-np.pi, np.pi)),
            "scale": [float(x) for x in rng.choice((1.0, 2.0, 0.5, -1.0, -0.75, 3.0), 2)]}


def _uv_transform_cases(rng):
    """Spec eq. (20); case 0–3 are KHR_texture_transform's example (the lower-left quadrant)."""
    example = {"offset": [0.0, 1.0], "rotation": float(np.pi / 2), "scale": [0.5, 0.5]}
    cases = []
    for uv in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)):
        cases.append((np.array(uv), example))
    for _ in range(36):
        cases.append((rng.uniform(-1.0, 2.0, 2), _transform(rng)))
    return [dict(uv=uv.tolist(), transform=t,
                 uvTransformed=transform_uv(uv, t["offset"], t["rotation"], t["scale"]).tolist())
            for uv, t in cases]


def _images(rng):
    """Small images for §6.5: name → {width, height, channels, bits, data (row-major, top row first)}."""
    def encode(normals, bits):
        top = (1 << bits) - 1
        return np.rint((normals + 1.0) / 2.0 * top).astype(np.int64)

    ramp = np.array([[[100, 50, 7], [101, 51, 8], [102, 200, 9], [103, 201, 10]],
                     [[101, 52, 250], [100, 53, 251], [103, 54, 252], [102, 55, 253]]])
    normals8 = encode(_unit(np.concatenate((rng.normal(scale=0.5, size=(4, 4, 2)), np.ones((4, 4, 1))), -1)), 8)
    normals8[1, 2] = (0, 0, 0)                  # an invalid texel (n.z < 0) inside the image
    normals8[3, 0] = (128, 128, 255)            # the 8-bit "flat" texel
    normals16 = encode(_unit(np.concatenate((rng.normal(scale=0.5, size=(3, 5, 2)), np.ones((3, 5, 1))), -1)), 16)
    aniso = np.concatenate((encode(_unit(rng.normal(size=(3, 3, 2))), 8)[..., :2],
                            rng.integers(0, 256, (3, 3, 1))), -1)
    images = {
        "ramp8": (ramp, 8),
        "random8": (rng.integers(0, 256, (3, 5, 3)), 8),
        "random16": (rng.integers(0, 65536, (4, 3, 3)), 16),
        "normals8": (normals8, 8),
        "normals16": (normals16, 16),
        "anisotropy8": (aniso, 8),
    }
    return {name: dict(width=int(a.shape[1]), height=int(a.shape[0]), channels=int(a.shape[2]), bits=bits,
                       data=[int(x) for x in a.reshape(-1)])
            for name, (a, bits) in images.items()}


def image_values(image):
    """Stored image of the file → (H, W, C) float64 normalized values c / (2^b − 1)."""
    data = np.array(image["data"], dtype=np.float64).reshape(image["height"], image["width"], image["channels"])
    return data / float((1 << image["bits"]) - 1)


WRAPS = (REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT)


def _sampling_cases(rng, images):
    """§6.5: bilinear filtering of the base level, every wrap-mode pair, uvs inside and outside [0, 1]."""
    cases = []
    for name in ("ramp8", "random8", "random16", "normals8"):
        values = image_values(images[name])
        height, width = values.shape[:2]
        for wrap_s in WRAPS:
            for wrap_t in WRAPS:
                uvs = [((0.5 + 1) / width, (0.5 + 0) / height),          # a texel centre
                       (0.0, 0.0), (1.0, 1.0),                           # the edges
                       (1.37 / width, 0.61 / height),                    # between texels
                       *rng.uniform(-1.5, 2.5, (4, 2))]                  # other tiles
                for uv in uvs:
                    value = bilinear(values, np.array(uv, dtype=np.float64), wrap_s, wrap_t)
                    cases.append(dict(image=name, wrapS=wrap_s, wrapT=wrap_t, uv=[float(x) for x in uv],
                                      value=value.tolist()))
    return cases


def _scratch_lookup_cases(rng, images):
    """The scratch map's lookup: transform, wrap, filter, then eq. (18)–(22) on the filtered vector.

    MIRRORED_REPEAT only addresses texels: Δ is not mirrored in mirrored tiles (spec §3.4), while a
    negative KHR_texture_transform scale flips it (eq. (21)).
    """
    cases = []
    for i in range(80):
        name = ("normals8", "normals16")[i % 2]
        image = images[name]
        wrap_s, wrap_t = (int(x) for x in rng.choice(WRAPS, 2))
        uv = rng.uniform(-1.0, 2.0, 2)
        transform = _transform(rng) if i % 4 else None
        scale = float(rng.choice((1.0, 0.5, 2.0, -1.0)))
        looked_up = uv if transform is None else transform_uv(uv, transform["offset"], transform["rotation"],
                                                              transform["scale"])
        n = 2.0 * bilinear(image_values(image), looked_up, wrap_s, wrap_t) - 1.0     # eq. (18)
        rotation = transform["rotation"] if transform else 0.0
        signs = tuple(transform["scale"]) if transform else (1.0, 1.0)
        delta = clamp_delta(rotate_delta(delta_from_normal(n, scale), rotation, signs))
        cases.append(dict(image=name, wrapS=wrap_s, wrapT=wrap_t, uv=uv.tolist(), transform=transform,
                          scale=scale, delta=delta.tolist()))
    return cases


def _anisotropy_lookup_cases(rng, images):
    """anisotropyTexture with KHR_texture_transform: the lookup moves, the direction does not turn (§3.8)."""
    cases = []
    values = image_values(images["anisotropy8"])
    for i in range(40):
        wrap_s, wrap_t = (int(x) for x in rng.choice(WRAPS, 2))
        uv = rng.uniform(-1.0, 2.0, 2)
        transform = _transform(rng) if i % 4 else None
        looked_up = uv if transform is None else transform_uv(uv, transform["offset"], transform["rotation"],
                                                              transform["scale"])
        texel = bilinear(values, looked_up, wrap_s, wrap_t)
        case = _ggx_case(float(rng.choice((0.0, 0.2, 0.5))),
                         {"anisotropyStrength": float(rng.choice((0.4, 1.0))),
                          "anisotropyRotation": float(rng.uniform(-np.pi, np.pi))}, texel)
        del case["anisotropyTexel"]
        cases.append(dict(image="anisotropy8", wrapS=wrap_s, wrapT=wrap_t, uv=uv.tolist(), transform=transform,
                          **case))
    return cases


def _threshold_cases(rng):
    """Decoded vectors on both sides of eq. (19)'s tests (|n_s|² ≥ 0.25, n_s.z > 0) and eq. (22)'s clamp.

    Each probe sits 1e-3 (relative) from its threshold: far outside float32 rounding (6e-8), so
    every implementation decides the same side.
    """
    cases = []
    def add(n, scale, kind):
        n = np.asarray(n, dtype=np.float64)
        delta = clamp_delta(delta_from_normal(n, scale))
        cases.append(dict(n=n.tolist(), scale=float(scale), probe=kind, delta=delta.tolist()))

    for side in (1.0 + 1e-3, 1.0 - 1e-3):
        for scale in (1.0, 2.0, -0.5):
            direction = _unit(np.array([*rng.normal(size=2), rng.uniform(0.2, 1.0)]))
            ns = 0.5 * np.sqrt(side) * direction            # |n_s|² = 0.25 · side
            add([ns[0] / scale, ns[1] / scale, ns[2]], scale, "length2 " + ("above" if side > 1 else "below"))
    for z in (1e-3, -1e-3, 0.0):
        for scale in (1.0, 3.0):
            angle = rng.uniform(0.0, 2.0 * np.pi)
            add([0.8 * np.cos(angle), 0.8 * np.sin(angle), z], scale,
                "z " + ("above" if z > 0 else "at" if z == 0 else "below"))
    for side in (1.0 + 1e-3, 1.0 - 1e-3):
        for _ in range(3):
            angle = rng.uniform(0.0, 2.0 * np.pi)
            r = 0.99 * side                                # |Δ_texel| = 0.99 · side
            add([r * np.cos(angle), r * np.sin(angle), np.sqrt(1.0 - r * r)], 1.0,
                "clamp " + ("above" if side > 1 else "below"))
    return cases


SECTIONS = ("texels", "warps", "brdf", "frames", "ggxParameters", "uvTransforms", "sampling",
            "scratchLookups", "anisotropyLookups", "thresholds")


def build_vectors():
    """The vectors document as a dict (deterministic)."""
    rng = np.random.default_rng(SEED)
    document = {
        "format": FORMAT_VERSION,
        "about": ("Float64 test vectors of EXT_materials_scratched_anisotropy, written by "
                  "`burnish model vectors` from the reference model (conformance/model). "
                  "Vectors are in the tangent frame (T, B, N) unless a section says otherwise; "
                  "the format is described in conformance/vectors/README.md and spec §6.2."),
        "tolerance": TOLERANCE,
        "texels": _texel_cases(rng),
        "warps": _warp_cases(rng),
        "brdf": _brdf_cases(rng),
    }
    seeded = {name: np.random.default_rng(seed) for name, seed in SECTION_SEEDS.items()}
    document["frames"] = _frame_cases(seeded["frames"])
    document["ggxParameters"] = _ggx_cases(seeded["ggxParameters"])
    document["uvTransforms"] = _uv_transform_cases(seeded["uvTransforms"])
    images = _images(seeded["sampling"])
    document["images"] = images
    document["sampling"] = _sampling_cases(seeded["sampling"], images)
    document["scratchLookups"] = _scratch_lookup_cases(seeded["scratchLookups"], images)
    document["anisotropyLookups"] = _anisotropy_lookup_cases(seeded["anisotropyLookups"], images)
    document["thresholds"] = _threshold_cases(seeded["thresholds"])
    return document


def counts(document):
    """Cases per section, {section: n}."""
    return {name: len(document[name]) for name in SECTIONS if name in document}


def dumps(document):
    return json.dumps(document, indent=1, allow_nan=False) + "\n"


def write_vectors(path=VECTORS_PATH):
    """Write the vectors atomically; returns the number of cases."""
    document = build_vectors()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(dumps(document))
    tmp.replace(path)
    return sum(counts(document).values())


def compare(stored, fresh, rtol=CURRENT_RTOL, atol=CURRENT_ATOL, where=""):
    """List of differences between two vector documents.

    Numbers match when |stored − fresh| ≤ rtol · max(|stored|, |fresh|) + atol (the file's
    ``tolerance.float64``); everything else (strings, booleans, integers such as texel codes,
    keys, lengths) must be equal.
    """
    problems = []
    if isinstance(fresh, dict):
        if not isinstance(stored, dict) or set(stored) != set(fresh):
            return [f"{where or '/'}: keys differ"]
        for key in fresh:
            problems += compare(stored[key], fresh[key], rtol, atol, f"{where}/{key}")
    elif isinstance(fresh, list):
        if not isinstance(stored, list) or len(stored) != len(fresh):
            return [f"{where}: length differs"]
        for i, (a, b) in enumerate(zip(stored, fresh)):
            problems += compare(a, b, rtol, atol, f"{where}/{i}")
    elif isinstance(fresh, float) and isinstance(stored, (int, float)) and not isinstance(stored, bool):
        if not abs(stored - fresh) <= rtol * max(abs(fresh), abs(stored)) + atol:
            problems.append(f"{where}: stored {stored!r}, model gives {fresh!r}")
    elif stored != fresh:
        problems.append(f"{where}: stored {stored!r}, model gives {fresh!r}")
    return problems
