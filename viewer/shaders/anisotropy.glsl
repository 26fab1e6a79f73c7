// KHR_materials_anisotropy for GGX: widths and direction, spec eq. (9) and (10). No uniforms;
// the model's conformance/model/lookup.py khr_anisotropy.

#include "math.glsl"

// (direction, strength multiplier) from an anisotropyTexture value: RG = 2c − 1 normalized (a
// zero direction gives (1, 0)), B multiplies the strength. The direction is as stored: a
// KHR_texture_transform moves the lookup but does not turn it (spec §3.8).
vec3 anisotropyTexel(vec3 texel)
{
    vec2 d = 2.0 * texel.rg - 1.0;
    return vec3(dot(d, d) > 0.0 ? normalize(d) : vec2(1.0, 0.0), texel.b);
}

// (α_t, α_b, axis.x, axis.y) of eq. (9) and (10) before the width floor of §3.2, from α = r²,
// anisotropyStrength, (cos, sin) of anisotropyRotation and anisotropyTexel() (or (1, 0, 1)).
vec4 anisotropyParameters(float alpha, float strength, vec2 rotation, vec3 directionStrength)
{
    float s = strength * directionStrength.z;
    return vec4(mix(alpha, 1.0, s * s), alpha, rotate2(directionStrength.xy, rotation));
}
