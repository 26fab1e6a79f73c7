"""KHR_lights_punctual: irradiance at surface points from directional, point and spot lights.

Units as the extension defines them: a directional light's intensity is illuminance (lux), a
point or spot light's luminous intensity (candela); ``color`` multiplies either. What a light
gives a surface point is the irradiance E on a plane facing the light, and the shading is
L_o = f · E · NoL (spec eq. (17)).

- Point and spot lights fall off with the inverse square of the distance, times the window the
  extension recommends when ``range`` is given:
  ``max(min(1 − (d / range)⁴, 1), 0) / d²`` (KHR_lights_punctual, "Range Property").
- Spot lights scale that by the extension's cone attenuation (no smoothstep):
  ``scale = 1 / max(0.001, cos inner − cos outer)``, ``offset = −cos outer · scale``,
  ``a = clamp(cd · scale + offset, 0, 1)²`` with cd the cosine between the spot direction and
  the direction from the light to the point (KHR_lights_punctual, "Inner and Outer Cone Angles").
- No shadows: nothing between a light and a point blocks it (the GL viewer has none either).
"""

from __future__ import annotations

import numpy as np

#: Smallest cos(inner) − cos(outer) in the spot formula, from KHR_lights_punctual's sample code:
#: keeps the scale finite when the two cone angles (nearly) coincide.
MIN_CONE_COSINE_GAP = 0.001


def range_window(distance, light_range):
    """KHR_lights_punctual's recommended range window max(min(1 − (d/range)⁴, 1), 0); 1 without a range.

    distance : (...) float64 ≥ 0; light_range : float > 0 or None.
    """
    distance = np.asarray(distance, dtype=np.float64)
    if light_range is None:
        return np.ones_like(distance)
    ratio2 = (distance / light_range) ** 2
    return np.clip(1.0 - ratio2 * ratio2, 0.0, 1.0)


def spot_attenuation(cos_angle, inner_cone, outer_cone):
    """The extension's cone attenuation clamp(cd · scale + offset, 0, 1)² (see the module docstring).

    cos_angle : (...) float64, cosine between the spot direction and light → point.
    inner_cone, outer_cone : radians, 0 ≤ inner < outer ≤ π/2.
    """
    cos_outer = np.cos(outer_cone)
    scale = 1.0 / max(MIN_CONE_COSINE_GAP, float(np.cos(inner_cone) - cos_outer))
    offset = -cos_outer * scale
    a = np.clip(np.asarray(cos_angle, dtype=np.float64) * scale + offset, 0.0, 1.0)
    return a * a


def light_irradiance(light, positions):
    """Irradiance from one light at world points, and the unit direction toward the light.

    Parameters
    ----------
    light : burnish.scene.model.Light
    positions : (n, 3) float64 world positions

    Returns
    -------
    irradiance : (n, 3) float64, E per RGB channel (lux, or candela / m²) on a plane facing the light
    to_light : (n, 3) float64 unit world direction from the point toward the light
    """
    positions = np.asarray(positions, dtype=np.float64)
    colour = np.asarray(light.color, dtype=np.float64) * float(light.intensity)
    if light.type == "directional":
        to_light = np.broadcast_to(-light.direction, positions.shape).copy()
        return np.broadcast_to(colour, positions.shape).copy(), to_light
    if light.type not in ("point", "spot"):
        raise ValueError(f"light type {light.type!r} is not directional, point or spot")
    offset = light.position - positions
    distance2 = np.sum(offset * offset, axis=-1)
    distance = np.sqrt(distance2)
    with np.errstate(divide="ignore", invalid="ignore"):
        to_light = offset / distance[:, None]
        attenuation = range_window(distance, light.range) / distance2
    if light.type == "spot":
        cos_angle = -np.sum(to_light * light.direction, axis=-1)
        attenuation = attenuation * spot_attenuation(cos_angle, light.inner_cone, light.outer_cone)
    at_light = ~(distance > 0.0)  # a point on the light itself receives nothing defined
    attenuation = np.where(at_light, 0.0, attenuation)
    to_light = np.where(at_light[:, None], 0.0, to_light)
    return attenuation[:, None] * colour, to_light
