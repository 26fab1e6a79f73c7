// KHR_lights_punctual: directional, point and spot lights with the extension's recommended
// range falloff and spot cone attenuation. Light data are uniforms (one array entry per light).

#include "lobe.glsl"

const int MAX_LIGHTS = 8;
const int LIGHT_DIRECTIONAL = 0;
const int LIGHT_POINT = 1;
const int LIGHT_SPOT = 2;

uniform int u_Light_count;
uniform int u_Light_type[MAX_LIGHTS];
uniform vec3 u_Light_position[MAX_LIGHTS];    // world
uniform vec3 u_Light_direction[MAX_LIGHTS];   // unit direction the light travels (node −Z)
uniform vec3 u_Light_color[MAX_LIGHTS];       // color × intensity (lux, or candela)
uniform float u_Light_range[MAX_LIGHTS];      // 0 = unlimited
uniform vec2 u_Light_cone[MAX_LIGHTS];        // spot (scale, offset): see lightIrradiance

// KHR_lights_punctual's recommended range window, as its text gives it:
// max(min(1 − (d/range)⁴, 1), 0) (the 1/d² is applied separately). Not squared: the squared
// window of some engines is a different falloff, and the CPU reference follows the text.
float rangeAttenuation(float distance, float range)
{
    if (range <= 0.0) return 1.0;
    float ratio = distance / range;
    float ratio2 = ratio * ratio;
    return clamp(1.0 - ratio2 * ratio2, 0.0, 1.0);
}

// Irradiance at normal incidence from light i at a world position, and the unit world
// direction l toward it. Spot cone: (cd · scale + offset)² clamped, with
// scale = 1/max(cos inner − cos outer, 0.001) and offset = −cos outer · scale (KHR_lights_punctual).
vec3 lightIrradiance(int i, vec3 position, out vec3 l)
{
    if (u_Light_type[i] == LIGHT_DIRECTIONAL) {
        l = -u_Light_direction[i];
        return u_Light_color[i];
    }
    vec3 toLight = u_Light_position[i] - position;
    float distance2 = dot(toLight, toLight);
    float distance = sqrt(distance2);
    l = toLight / distance;
    float attenuation = rangeAttenuation(distance, u_Light_range[i]) / distance2;
    if (u_Light_type[i] == LIGHT_SPOT) {
        float cd = dot(u_Light_direction[i], -l);
        float angular = clamp(cd * u_Light_cone[i].x + u_Light_cone[i].y, 0.0, 1.0);
        attenuation *= angular * angular;
    }
    return u_Light_color[i] * attenuation;
}

// Σ over lights of f(l, v) E NoL; spec eq. (17). v in the tangent frame, tbn: tangent → world.
vec3 punctualRadiance(vec3 position, vec3 v, SurfaceParams s, mat3 tbn)
{
    vec3 sum = vec3(0.0);
    for (int i = 0; i < u_Light_count && i < MAX_LIGHTS; ++i) {
        vec3 lWorld;
        vec3 irradiance = lightIrradiance(i, position, lWorld);
        vec3 l = lWorld * tbn;  // world → tangent frame
        sum += BRDF(l, v, s) * irradiance * incidentCosine(l, s);
    }
    return sum;
}
