"""How glTF quantities map to USD and back: the conventions of ``burnish convert`` and the USD loader.

The formulas are plain numpy math, testable and citable on their own (only :func:`set_exact`
and :func:`get_exact` touch usd-core attributes); the spec's USD conversion section states the
same rules.

Texture coordinates
-------------------
glTF's origin is the top-left of the image with v down, USD's the bottom-left with t up:
``st = (u, 1 − v)`` (:func:`uv_to_st`, its own inverse). The image is used unchanged and the
tangent frame too: T = +u = +s, B = cross(N, T)·w points toward −v = +t (CONTRACT.md).

KHR_texture_transform ↔ UsdTransform2d
--------------------------------------
KHR_texture_transform samples the texture at ``uv' = T(o) · R · S(s) · uv`` with, in (u, v),
``R = [[cos r, sin r], [−sin r, cos r]]`` (:func:`khr_matrix`). That is the reading of the
extension's own example (``offset [0, 1]``, ``rotation π/2``, ``scale [0.5, 0.5]`` selects "the
lower left quadrant of the source image, rotated clockwise 90°") and of three.js
(``Matrix3.setUvTransform``) and the Khronos sample viewer; the GLSL listing in the
extension's README, read column-major, has the opposite sign and contradicts that example.

UsdTransform2d computes ``st' = R_ccw(ρ) · S(σ) · st + t`` with ρ in degrees, counter-clockwise
in (s, t). Under ``F(x) = (x₀, 1 − x₁)`` the USD side must sample the same texel:
``st' = F(M(F(st)))``. With D = diag(1, −1), e = (0, 1) and M(x) = A x + o, A = R S:

    st' = (D A D) st + D (A e + o) + e,      D R D = R_ccw(r),  D S D = S,

so **ρ = r (the same angle, in degrees), σ = s, t = (o_x + s_y sin r, 1 − o_y − s_y cos r)**
(:func:`khr_to_transform2d`; the inverse is :func:`transform2d_to_khr`). The image content
turns the same way on the surface in both files.

Cameras
-------
USD cameras carry a focal length and apertures in tenths of a scene unit (GfCamera's
``APERTURE_UNIT``). A glTF perspective camera becomes ``verticalAperture`` = 24 (the 35 mm
frame height), ``focalLength = 12 / tan(yfov / 2)`` and ``horizontalAperture = 24 · aspect``
(36, a 3:2 frame, when glTF leaves the aspect to the viewport). USD consumers must then fit
the vertical aperture to the image, as glTF's yfov is vertical. Orthographic: ``xmag`` and
``ymag`` are half extents, so ``horizontalAperture = 20 · xmag`` and
``verticalAperture = 20 · ymag``. ``clippingRange = (znear, zfar)``; an infinite glTF far
plane becomes :data:`INFINITE_FAR`.

Lights
------
KHR_lights_punctual gives directional lights in lux and point/spot lights in candela. UsdLux
(OpenUSD's light-units clarification, 24.x): emission ``L = intensity · 2^exposure`` nits, divided
by the light's surface area when ``inputs:normalize`` is on; a normalized DistantLight's
intensity is then its illuminance in lux. So:

- directional → DistantLight, ``angle = 0``, ``normalize = true``, ``intensity = E`` (lux);
- point → SphereLight, ``treatAsPoint = true``, ``normalize = true``, radius
  :data:`POINT_RADIUS`: a uniformly emitting sphere of radius ρ and luminance L has
  luminous intensity ``I = L π ρ²`` and, normalized, ``L = k / (4 π ρ²)``, so ``I = k / 4``
  whatever the radius: ``intensity = 4 I``;
- spot → the same SphereLight with ShapingAPI: ``shaping:cone:angle`` = outer cone (degrees),
  ``shaping:cone:softness = 1 − inner / outer`` (UsdLux starts its smooth falloff at
  ``(1 − softness) · angle``). The falloff curves differ (glTF: squared linear ramp in cos θ;
  UsdLux: smoothstep in θ); only the two angles are kept exactly.

Exact values
------------
USD stores the node's inputs, light intensities and camera lenses as 32-bit floats; glTF
numbers are doubles. Each attribute written from a glTF number also carries the original
double(s) in ``customData = { dictionary gltf = { double value = … } }`` (:func:`set_exact`).
Reading back (:func:`get_exact`) returns that double when it still maps to the stored float
(the attribute was not edited since), else the shortest decimal that rounds to the stored
float32 (so a hand-written ``0.3`` comes back as 0.3, not 0.30000001192092896).
"""

from __future__ import annotations

from burnish.scene.errors import SceneError

import math

import numpy as np

# --------------------------------------------------------------- names

TANGENTS = "primvars:tangents"            # float3[] = glTF TANGENT.xyz (CONTRACT.md "USD binding")
BITANGENT_SIGNS = "primvars:bitangentSigns"  # float[] = glTF TANGENT.w
TANGENTS_NAME, SIGNS_NAME = "tangents", "bitangentSigns"   # the same without "primvars:"
EXACT_KEY = "gltf:value"                  # customData key of the exact glTF number(s)
JSON_KEY = "gltf:json"                    # customData key of glTF JSON kept verbatim (a string)


def kept_json(text, where: str, what: str = f"customData {JSON_KEY}") -> dict:
    """The glTF JSON object kept under :data:`JSON_KEY`; :class:`KeptJsonError` names ``where`` if it is not one.

    The text comes from the stage, so it is untrusted like any asset: not a string, not JSON,
    or not an object is an error, not a traceback.
    """
    from burnish.tools.validate.values import loads   # nesting- and number-limited, as for a glTF file

    if not isinstance(text, str):
        raise KeptJsonError(f"{where}: {what} is a {type(text).__name__}, not a JSON string")
    try:
        value = loads(text)
    except (ValueError, RecursionError) as error:
        reason = getattr(error, "msg", None) or "nested too deeply"
        raise KeptJsonError(f"{where}: {what} is not valid JSON ({reason}); remove it or "
                            "rewrite it with `burnish convert`") from None
    if not isinstance(value, dict):
        raise KeptJsonError(f"{where}: {what} is not a JSON object")
    return value


class KeptJsonError(SceneError):
    """customData glTF JSON that is not a JSON object (a bad or hostile stage)."""

# ------------------------------------------------------------ texture coordinates


def st_name(texcoord: int) -> str:
    """The primvar holding glTF ``TEXCOORD_n``: ``st``, ``st1``, ``st2``, … (UsdPreviewSurface's habit)."""
    return "st" if texcoord == 0 else f"st{texcoord}"


def texcoord_of(name: str) -> int | None:
    """Inverse of :func:`st_name`; None for any other primvar name."""
    if name == "st":
        return 0
    if name.startswith("st") and name[2:].isdigit() and not name[2:].startswith("0"):
        return int(name[2:])
    return None


def uv_to_st(uv: np.ndarray) -> np.ndarray:
    """``(..., 2)`` glTF uv → USD st = (u, 1 − v) as float32 (computed in float64); its own inverse."""
    st = np.asarray(uv, np.float64).copy()
    st[..., 1] = 1.0 - st[..., 1]
    return st.astype(np.float32)


st_to_uv = uv_to_st

# ------------------------------------------------ KHR_texture_transform ↔ UsdTransform2d


def khr_matrix(offset, rotation: float, scale) -> np.ndarray:
    """3×3 float64 matrix of KHR_texture_transform acting on column vectors (u, v, 1).

    ``T(offset) · R · S(scale)`` with ``R = [[cos r, sin r], [−sin r, cos r]]`` in (u, v); see
    the module docstring for why this sign.
    """
    c, s = math.cos(rotation), math.sin(rotation)
    return (np.array([[1, 0, offset[0]], [0, 1, offset[1]], [0, 0, 1]], float)
            @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]], float)
            @ np.diag([scale[0], scale[1], 1.0]))


def transform2d_matrix(translation, rotation_degrees: float, scale) -> np.ndarray:
    """3×3 float64 matrix of UsdTransform2d on (s, t, 1): ``T(t) · R_ccw(ρ) · S(σ)``."""
    a = math.radians(rotation_degrees)
    c, s = math.cos(a), math.sin(a)
    return (np.array([[1, 0, translation[0]], [0, 1, translation[1]], [0, 0, 1]], float)
            @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], float)
            @ np.diag([scale[0], scale[1], 1.0]))


def khr_to_transform2d(offset, rotation: float, scale):
    """KHR_texture_transform (offset, rotation rad, scale) → UsdTransform2d (translation, rotation °, scale)."""
    s_y = scale[1]
    translation = (offset[0] + s_y * math.sin(rotation), 1.0 - offset[1] - s_y * math.cos(rotation))
    return translation, math.degrees(rotation), (scale[0], scale[1])


def transform2d_to_khr(translation, rotation_degrees: float, scale):
    """Inverse of :func:`khr_to_transform2d`: (offset, rotation rad, scale)."""
    r = math.radians(rotation_degrees)
    s_y = scale[1]
    offset = (translation[0] - s_y * math.sin(r), 1.0 - translation[1] - s_y * math.cos(r))
    return offset, r, (scale[0], scale[1])


# ----------------------------------------------------------------------- cameras

VERTICAL_APERTURE = 24.0     # mm: height of the 35 mm film frame
DEFAULT_ASPECT = 1.5         # 36 × 24 mm, used when glTF leaves the aspect ratio to the viewport
APERTURE_UNIT = 0.1          # GfCamera: apertures and focal length are in tenths of a scene unit
INFINITE_FAR = 1.0e6         # clippingRange far for glTF's infinite projection (no zfar)


def perspective_to_usd(yfov: float, aspect: float | None) -> tuple[float, float, float]:
    """(focalLength, horizontalAperture, verticalAperture) of a glTF perspective camera."""
    focal = VERTICAL_APERTURE / 2 / math.tan(yfov / 2)
    return focal, VERTICAL_APERTURE * (aspect if aspect is not None else DEFAULT_ASPECT), VERTICAL_APERTURE


def perspective_from_usd(focal: float, horizontal: float, vertical: float) -> tuple[float, float]:
    """(yfov, aspect) of a USD perspective camera (inverse of :func:`perspective_to_usd`)."""
    return 2 * math.atan(vertical / 2 / focal), horizontal / vertical


def orthographic_to_usd(xmag: float, ymag: float) -> tuple[float, float]:
    """(horizontalAperture, verticalAperture): full extents in tenths of a unit."""
    return 2 * xmag / APERTURE_UNIT, 2 * ymag / APERTURE_UNIT


def orthographic_from_usd(horizontal: float, vertical: float) -> tuple[float, float]:
    return horizontal * APERTURE_UNIT / 2, vertical * APERTURE_UNIT / 2


# ------------------------------------------------------------------------ lights

POINT_RADIUS = 0.01          # m: a 1 cm bulb for renderers that ignore treatAsPoint (intensity is radius-free)
SPHERE_INTENSITY_PER_CANDELA = 4.0   # normalized SphereLight: I = k / 4 (module docstring)


def light_to_usd(kind: str, intensity: float) -> float:
    """UsdLux ``inputs:intensity`` (exposure 0, normalize on) of a KHR_lights_punctual light."""
    return intensity if kind == "directional" else SPHERE_INTENSITY_PER_CANDELA * intensity


def light_from_usd(kind: str, k: float, *, normalize: bool, radius: float = 0.0, angle: float = 0.0) -> float:
    """KHR_lights_punctual intensity (lux or candela) of a UsdLux emission ``k = intensity · 2^exposure``.

    ``kind`` "directional" for a DistantLight (``angle`` its angular diameter in degrees),
    "point"/"spot" for a SphereLight of ``radius``. Un-normalized lights follow UsdLux's
    definitions: a distant light of angular radius θ gives E = L π sin²θ (θ = 0: E = L, the
    limit UsdLux uses), a sphere I = L π ρ².
    """
    if kind == "directional":
        half = min(max(math.radians(angle) / 2, 0.0), math.pi)
        if normalize or half == 0:
            return k
        size = math.pi * math.sin(half) ** 2 if half <= math.pi / 2 else math.pi * (2 - math.sin(half) ** 2)
        return k * size
    if normalize:
        return k / SPHERE_INTENSITY_PER_CANDELA
    return k * math.pi * radius * radius


def cone_softness(inner: float, outer: float) -> float:
    """UsdLux ``shaping:cone:softness`` that starts the falloff at glTF's inner cone angle."""
    return 1.0 - inner / outer


def inner_cone(outer: float, softness: float) -> float:
    return outer * (1.0 - min(max(softness, 0.0), 1.0))


# ------------------------------------------------------------- material fallback


def fallback_roughness(distribution: str, exponents, ward_roughness, core_roughness: float) -> float:
    """UsdPreviewSurface roughness of the node's fallback: the glTF fallback of spec eq. (40)."""
    from burnish.conformance.model.brdf import fallback_roughness as eq29

    return eq29(distribution, exponents, ward_roughness, core_roughness)


# ---------------------------------------------------------------- exact values


def shortest_float32(value: float) -> float:
    """The shortest decimal that rounds to ``float32(value)``, as a Python float (0.3f → 0.3)."""
    return float(np.format_float_positional(np.float32(value), unique=True, trim="-")) \
        if math.isfinite(value) else float(value)


def as_float32(value) -> np.ndarray:
    return np.atleast_1d(np.asarray(value, np.float64)).astype(np.float32)


def _attribute(attribute):
    """The Usd.Attribute behind a UsdShade.Input (or the attribute itself)."""
    return attribute.GetAttr() if hasattr(attribute, "GetAttr") else attribute


def set_exact(attribute, stored, exact) -> None:
    """Set ``attribute`` to ``stored`` and keep the glTF number(s) ``exact`` in its customData."""
    from pxr import Gf

    attribute = _attribute(attribute)
    attribute.Set(stored)
    values = [float(v) for v in np.atleast_1d(np.asarray(exact, np.float64))]
    vectors = {2: Gf.Vec2d, 3: Gf.Vec3d, 4: Gf.Vec4d}
    attribute.SetCustomDataByKey(EXACT_KEY, values[0] if np.ndim(exact) == 0 else vectors[len(values)](*values))


def get_exact(attribute, forward=None):
    """The exact glTF value(s) behind ``attribute``, or its float32 value(s) as shortest decimals.

    Parameters
    ----------
    attribute : pxr.Usd.Attribute
    forward : callable or None
        Maps the kept glTF value(s) to what the attribute stores (identity when None); the kept
        value is used only if ``float32(forward(kept))`` equals the stored value exactly.

    Returns
    -------
    float, tuple of float, or None (attribute without a value)
    """
    attribute = _attribute(attribute)
    stored = attribute.Get()
    if stored is None:
        return None
    kept = attribute.GetCustomDataByKey(EXACT_KEY) if attribute.HasCustomDataKey(EXACT_KEY) else None
    scalar = np.ndim(np.asarray(stored, np.float64)) == 0
    if kept is not None:
        exact = float(kept) if np.ndim(np.asarray(kept, np.float64)) == 0 else tuple(float(v) for v in kept)
        mapped = forward(exact) if forward else exact
        if np.array_equal(as_float32(mapped), as_float32(stored)):
            return exact
    values = [shortest_float32(v) for v in np.atleast_1d(np.asarray(stored, np.float64))]
    return values[0] if scalar else tuple(values)
