// Scratch-map texel decoding to the perturbation Δ; spec §3.4, eq. (18)–(22). No uniforms.

#include "math.glsl"

// Texels whose scaled, decoded vector is shorter than 0.5 carry no usable direction (a zero or
// corrupted texel); spec eq. (19) maps them to Δ = 0.
const float SCRATCH_MIN_LENGTH2 = 0.25;
// |Δ| clamp of spec eq. (22): the inverse warps are ill-conditioned as |Δ| → 1 (DESIGN §3).
const float DELTA_MAX = 0.99;

// n = 2c/(2^b − 1) − 1; spec eq. (18). `unorm` is c/(2^b − 1), what a UNORM texture fetch returns
// (8 or 16 bits, linear: the scratch map is never an sRGB texture).
vec3 decodeTexel(vec3 unorm)
{
    return 2.0 * unorm - 1.0;
}

// Δ_texel = n_s.xy/|n_s|, n_s = (scale n.x, scale n.y, n.z); spec eq. (18)–(19). Invalid texels
// (|n_s|² < 0.25, n_s.z ≤ 0, non-finite) give 0.
vec2 deltaFromNormal(vec3 n, float scale)
{
    vec3 ns = vec3(scale * n.xy, n.z);
    float length2 = dot(ns, ns);
    if (!(length2 >= SCRATCH_MIN_LENGTH2) || !(ns.z > 0.0) || isinf(length2)) return vec2(0.0);
    return ns.xy * inversesqrt(length2);
}

// Δ = diag(sgn s_x, sgn s_y) R(−r) Δ_texel; spec eq. (21): the perturbation turns with the image
// content, which KHR_texture_transform's lookup uv' = R(−r) S uv turns by −r in (T, B); the
// mirror acts last. rotation = (cos r, sin r); scaleSign = ±1 per axis.
vec2 rotateDelta(vec2 delta, vec2 rotation, vec2 scaleSign)
{
    return unrotate2(delta, rotation) * scaleSign;
}

// Δ · min(1, 0.99/|Δ|); spec eq. (22).
vec2 clampDelta(vec2 delta)
{
    float len = length(delta);
    return len > DELTA_MAX ? delta * (DELTA_MAX / len) : delta;
}
