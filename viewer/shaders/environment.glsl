// The equirectangular environment: its uniforms, the direction → texel mapping, the radiance
// lookup and the SH9 irradiance. environment.py uploads the map (RGBA32F, mipmapped) and computes
// the coefficients.
//
// Mapping (scene/model.py): a world direction d is turned into the environment's frame by
// R_y(−rotation), then u = 0.5 + atan2(d.x, −d.z)/2π, v = acos(d.y)/π (v = 0 is the zenith row).

#include "math.glsl"

uniform sampler2D u_Environment_map;      // RGBA32F, mipmapped; wrap s = REPEAT, t = CLAMP
uniform vec2 u_Environment_size;          // (width, height) of level 0
uniform float u_Environment_maxLod;       // the last mip level
uniform vec2 u_Environment_rotation;      // (cos, sin) of the rotation about +Y
uniform float u_Environment_intensity;    // radiance scale
uniform vec3 u_Environment_sh[9];         // irradiance E(n) = Σ c_i b_i(n), basis b below

// World direction → the environment's frame: R_y(−rotation) d.
vec3 environmentDirection(vec3 d)
{
    vec2 cs = u_Environment_rotation;
    return vec3(cs.x * d.x - cs.y * d.z, d.y, cs.y * d.x + cs.x * d.z);
}

// Equirect texture coordinates of a direction e of the environment's frame (scene/model.py).
vec2 equirectUV(vec3 e)
{
    return vec2(0.5 + atan(e.x, -e.z) * INV_TWO_PI, acos(clamp(e.y, -1.0, 1.0)) * INV_PI);
}

// Radiance arriving from world direction d, prefiltered at mip level lod.
vec3 environmentRadiance(vec3 d, float lod)
{
    return u_Environment_intensity * textureLod(u_Environment_map, equirectUV(environmentDirection(d)), lod).rgb;
}

// Irradiance E(n) at a world normal n from the SH9 coefficients; b = (1, y, z, x, xy, yz,
// 3z² − 1, xz, x² − y²) in the environment's frame (constants folded into the coefficients).
vec3 irradianceSH(vec3 n)
{
    vec3 e = environmentDirection(n);
    vec3 sum = u_Environment_sh[0]
             + u_Environment_sh[1] * e.y + u_Environment_sh[2] * e.z + u_Environment_sh[3] * e.x
             + u_Environment_sh[4] * (e.x * e.y) + u_Environment_sh[5] * (e.y * e.z)
             + u_Environment_sh[6] * (3.0 * e.z * e.z - 1.0) + u_Environment_sh[7] * (e.x * e.z)
             + u_Environment_sh[8] * (e.x * e.x - e.y * e.y);
    return u_Environment_intensity * max(sum, vec3(0.0));
}
