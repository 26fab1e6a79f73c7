"""glTF cameras and KHR_lights_punctual lights ⇄ UsdGeom.Camera and UsdLux lights.

The mappings (apertures, light units, cone softness) are in :mod:`burnish.tools.usd.conventions`.
Both kinds of prim depend on several glTF numbers at once (a focal length on yfov, an
intensity on the light type), so the glTF object is also kept verbatim in the prim's
``customData["gltf"]["json"]``; reading returns it only while the USD attributes still equal
what it maps to, and otherwise derives the glTF object from the attributes.
"""

from __future__ import annotations

import json
import math

import numpy as np

from burnish.tools.usd.conventions import (kept_json, INFINITE_FAR, JSON_KEY, POINT_RADIUS, cone_softness, inner_cone,
                                           light_from_usd, light_to_usd, orthographic_from_usd, orthographic_to_usd,
                                           perspective_from_usd, perspective_to_usd, shortest_float32)

SPOT_DEFAULT_OUTER = math.pi / 4          # KHR_lights_punctual defaults
GLTF_MAX_CONE = math.pi / 2


def _same(values, stored) -> bool:
    """Whether glTF-derived ``values`` round to exactly the float32 ``stored`` values."""
    a = np.asarray(values, np.float64).astype(np.float32)
    b = np.asarray(stored, np.float64).astype(np.float32)
    return a.shape == b.shape and np.array_equal(a, b)


def _keep(prim, obj: dict) -> None:
    prim.SetCustomDataByKey(JSON_KEY, json.dumps(obj, sort_keys=True))


def _kept(prim):
    return kept_json(prim.GetCustomDataByKey(JSON_KEY), f"<{prim.GetPath()}>") if prim.HasCustomDataKey(JSON_KEY) else None


# -------------------------------------------------------------------- cameras


def _camera_values(camera: dict):
    """(projection, focal, horizontal, vertical, near, far) that glTF ``camera`` maps to."""
    kind = camera["type"]
    body = camera[kind]
    far = body.get("zfar", INFINITE_FAR)
    if kind == "perspective":
        focal, horizontal, vertical = perspective_to_usd(body["yfov"], body.get("aspectRatio"))
        return "perspective", focal, horizontal, vertical, body["znear"], far
    horizontal, vertical = orthographic_to_usd(body["xmag"], body["ymag"])
    return "orthographic", None, horizontal, vertical, body["znear"], far


def write_camera(stage, path, camera: dict) -> None:
    """A UsdGeom.Camera from a glTF ``cameras[i]`` object (looks down −Z, +Y up in both)."""
    from pxr import Gf, UsdGeom

    projection, focal, horizontal, vertical, near, far = _camera_values(camera)
    usd = UsdGeom.Camera.Define(stage, path)
    usd.CreateProjectionAttr(projection)
    if focal is not None:
        usd.CreateFocalLengthAttr(focal)
    usd.CreateHorizontalApertureAttr(horizontal)
    usd.CreateVerticalApertureAttr(vertical)
    usd.CreateClippingRangeAttr(Gf.Vec2f(near, far))
    _keep(usd.GetPrim(), camera)


def read_camera(prim, warn, fail) -> dict:
    """The glTF camera object of a UsdGeom.Camera prim; ``fail(message)`` for a lens that has none."""
    from pxr import UsdGeom

    usd = UsdGeom.Camera(prim)
    projection = usd.GetProjectionAttr().Get()
    focal = usd.GetFocalLengthAttr().Get()
    horizontal, vertical = usd.GetHorizontalApertureAttr().Get(), usd.GetVerticalApertureAttr().Get()
    near, far = usd.GetClippingRangeAttr().Get()
    kept = _kept(prim)
    if kept is not None:
        try:
            values = _camera_values(kept)
        except (KeyError, TypeError):
            values = None
        if values is not None and values[0] == projection and _same(
                [v for v in values[1:] if v is not None],
                [v for v, k in zip((focal, horizontal, vertical, near, far), values[1:]) if k is not None]):
            return kept
    if projection == "orthographic":
        xmag, ymag = orthographic_from_usd(horizontal, vertical)
        body = {"xmag": shortest_float32(xmag), "ymag": shortest_float32(ymag), "znear": shortest_float32(near),
                "zfar": shortest_float32(far)}
        return {"type": "orthographic", "orthographic": body}
    if usd.GetHorizontalApertureOffsetAttr().Get() or usd.GetVerticalApertureOffsetAttr().Get():
        warn(f"<{prim.GetPath()}>: aperture offsets (a shifted lens) have no glTF equivalent and are ignored")
    for name, value in (("focalLength", focal), ("horizontalAperture", horizontal), ("verticalAperture", vertical)):
        if not value > 0:   # the field of view and aspect divide by them
            fail(f"<{prim.GetPath()}>.{name}: {value:g} is not above 0 (a perspective camera needs a lens "
                 "and a film; the field of view is 2·atan(verticalAperture / (2·focalLength)))")
    yfov, aspect = perspective_from_usd(focal, horizontal, vertical)
    body = {"yfov": yfov, "aspectRatio": aspect, "znear": shortest_float32(near)}
    if far < INFINITE_FAR:
        body["zfar"] = shortest_float32(far)
    return {"type": "perspective", "perspective": body}


# --------------------------------------------------------------------- lights


def _light_values(light: dict):
    """(USD intensity, colour, cone angle °, softness) that a KHR light maps to (cone None: no spot)."""
    kind = light["type"]
    color = light.get("color", [1.0, 1.0, 1.0])
    intensity = light_to_usd(kind, light.get("intensity", 1.0))
    if kind != "spot":
        return intensity, color, None, None
    spot = light.get("spot") or {}
    inner, outer = spot.get("innerConeAngle", 0.0), spot.get("outerConeAngle", SPOT_DEFAULT_OUTER)
    return intensity, color, math.degrees(outer), cone_softness(inner, outer)


def write_light(stage, path, light: dict, warn) -> None:
    """A DistantLight (directional) or SphereLight (point; spot with ShapingAPI) from a KHR light."""
    from pxr import Gf, UsdLux

    kind = light["type"]
    intensity, color, cone, softness = _light_values(light)
    if kind == "directional":
        usd = UsdLux.DistantLight.Define(stage, path)
        usd.CreateAngleAttr(0.0)
    else:
        usd = UsdLux.SphereLight.Define(stage, path)
        usd.CreateTreatAsPointAttr(True)
        usd.CreateRadiusAttr(POINT_RADIUS)
        if cone is not None:
            shaping = UsdLux.ShapingAPI.Apply(usd.GetPrim())
            shaping.CreateShapingConeAngleAttr(cone)
            shaping.CreateShapingConeSoftnessAttr(softness)
            warn("spot falloff: UsdLux's smoothstep in angle differs from glTF's ramp in cos θ between the "
                 "cone angles; the angles are kept")
    usd.CreateIntensityAttr(intensity)
    usd.CreateExposureAttr(0.0)
    usd.CreateNormalizeAttr(True)
    usd.CreateColorAttr(Gf.Vec3f(*color))
    if "range" in light:
        warn(f"range {light['range']} has no UsdLux equivalent: kept in customData for the glTF round trip")
    _keep(usd.GetPrim(), light)


LIGHT_TYPES = {"DistantLight": "directional", "SphereLight": "point"}


def read_light(prim, warn) -> dict | None:
    """The KHR_lights_punctual object of a UsdLux light prim; None (with a warning) if it has no equivalent."""
    from pxr import UsdLux

    type_name = prim.GetTypeName()
    if type_name not in LIGHT_TYPES:
        warn(f"<{prim.GetPath()}>: {type_name} has no KHR_lights_punctual equivalent and is ignored "
             "(supported: DistantLight, SphereLight with or without ShapingAPI)")
        return None
    light = UsdLux.LightAPI(prim)
    k = light.GetIntensityAttr().Get() * 2.0 ** light.GetExposureAttr().Get()
    normalize = bool(light.GetNormalizeAttr().Get())
    color = tuple(light.GetColorAttr().Get())
    if light.GetEnableColorTemperatureAttr().Get():
        temperature = UsdLux.BlackbodyTemperatureAsRgb(light.GetColorTemperatureAttr().Get())
        color = tuple(c * t for c, t in zip(color, temperature))
    kind, cone, softness = LIGHT_TYPES[type_name], None, None
    if prim.HasAPI(UsdLux.ShapingAPI):
        shaping = UsdLux.ShapingAPI(prim)
        angle = shaping.GetShapingConeAngleAttr().Get()
        if angle is not None and angle < 180:
            kind, cone, softness = "spot", angle, shaping.GetShapingConeSoftnessAttr().Get() or 0.0
        if shaping.GetShapingFocusAttr().Get() or shaping.GetShapingIesFileAttr().Get():
            warn(f"<{prim.GetPath()}>: shaping focus and IES profiles have no glTF equivalent and are ignored")
    kept = _kept(prim)
    if kept is not None and kept.get("type") == kind:
        intensity, kept_color, kept_cone, kept_softness = _light_values(kept)
        stored = [k, *color] + ([cone, softness] if cone is not None else [])
        mapped = [intensity, *kept_color] + ([kept_cone, kept_softness] if kept_cone is not None else [])
        if normalize and _same(mapped, stored):
            return kept
    if type_name == "DistantLight":
        intensity = light_from_usd(kind, k, normalize=normalize, angle=UsdLux.DistantLight(prim).GetAngleAttr().Get())
    else:
        sphere = UsdLux.SphereLight(prim)
        radius = 0.0 if sphere.GetTreatAsPointAttr().Get() and not normalize else sphere.GetRadiusAttr().Get()
        intensity = light_from_usd(kind, k, normalize=normalize, radius=radius)
    result = {"type": kind, "intensity": shortest_float32(intensity)}
    if any(c > 1 for c in color):   # glTF colours stop at 1: move the excess into the intensity
        peak = max(color)
        color, result["intensity"] = tuple(c / peak for c in color), shortest_float32(intensity * peak)
    if color != (1.0, 1.0, 1.0):
        result["color"] = [shortest_float32(c) for c in color]
    if cone is not None:
        outer = math.radians(cone)
        if outer > GLTF_MAX_CONE:
            warn(f"<{prim.GetPath()}>: cone angle {cone}° is wider than glTF's 90°; 90° is used")
            outer = GLTF_MAX_CONE
        outer, inner = shortest_float32(outer), shortest_float32(inner_cone(outer, softness))
        if inner >= outer:   # softness 0, a hard edge: glTF needs inner < outer, so the float32 just below
            inner = float(np.nextafter(np.float32(outer), np.float32(0)))
        result["spot"] = {"innerConeAngle": inner, "outerConeAngle": outer}
    return result
