// The equirectangular environment: its uniforms, the direction → texel mapping, the radiance
// lookup and the map's importance sampling. environment.py uploads the map (RGBA32F, mipmapped)
// and its sampling tables.
//
// Mapping (scene/model.py): a world direction d is turned into the environment's frame by
// R_y(−rotation), then u = 0.5 + atan2(d.x, −d.z)/2π, v = acos(d.y)/π (v = 0 is the zenith row).

#include "math.glsl"

uniform sampler2D u_Environment_map;      // RGBA32F, mipmapped; wrap s = REPEAT, t = CLAMP
uniform vec2 u_Environment_size;          // (width, height) of level 0
uniform float u_Environment_maxLod;       // the last mip level
uniform vec2 u_Environment_rotation;      // (cos, sin) of the rotation about +Y
uniform float u_Environment_intensity;    // radiance scale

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

#if defined(USE_IBL_MIS)
// Importance sampling of the map (environment.py, sampling_tables): row j from the marginal CDF,
// column i from row j's conditional CDF, then φ and cos θ uniform inside it, so the density
// per solid angle is the texel's entry of u_Environment_density. Each CDF texel k carries
// (cdf[k], lo[k], hi[k]): the guide tables (environment.py, guide_tables) that bracket the
// inversion of a u in bin k.
uniform sampler2D u_Environment_marginal;     // (H × 1) RGB32F, CDF over rows + guide
uniform sampler2D u_Environment_conditional;  // (W × H) RGB32F, CDF over each row's columns + guide
uniform sampler2D u_Environment_density;      // (W × H) R32F, density per solid angle

// The first index k in [0, n) of row `row` of `cdf` with cdf[k] > u: a binary search over the
// bracket [lo, hi] that the guide of u's bin gives (the same k as a search of the whole row).
int searchCDF(sampler2D cdf, int row, int n, float u)
{
    vec3 guide = texelFetch(cdf, ivec2(clamp(int(u * float(n)), 0, n - 1), row), 0).rgb;
    int lo = int(guide.g), hi = int(guide.b);
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (texelFetch(cdf, ivec2(mid, row), 0).r > u) hi = mid; else lo = mid + 1;
    }
    return lo;
}

// A world direction drawn from the map's density, as vec4(direction, density per solid angle).
vec4 sampleEnvironment(vec2 u)
{
    int width = int(u_Environment_size.x), height = int(u_Environment_size.y);
    int j = searchCDF(u_Environment_marginal, 0, height, u.y);
    float below = j > 0 ? texelFetch(u_Environment_marginal, ivec2(j - 1, 0), 0).r : 0.0;
    float above = texelFetch(u_Environment_marginal, ivec2(j, 0), 0).r;
    float fv = clamp((u.y - below) / max(above - below, 1e-30), 0.0, 1.0);
    int i = searchCDF(u_Environment_conditional, j, width, u.x);
    float left = i > 0 ? texelFetch(u_Environment_conditional, ivec2(i - 1, j), 0).r : 0.0;
    float right = texelFetch(u_Environment_conditional, ivec2(i, j), 0).r;
    float fu = clamp((u.x - left) / max(right - left, 1e-30), 0.0, 1.0);
    // Inside the texel: cos θ uniform between the row's edges, φ uniform across the column.
    float cosTheta = mix(cos(PI * float(j) / float(height)), cos(PI * float(j + 1) / float(height)), fv);
    float sinTheta = sqrt(max(1.0 - cosTheta * cosTheta, 0.0));
    float phi = TWO_PI * ((float(i) + fu) / float(width) - 0.5);
    vec3 e = vec3(sinTheta * sin(phi), cosTheta, -sinTheta * cos(phi));   // inverse of equirectUV
    vec2 cs = u_Environment_rotation;
    vec3 d = vec3(cs.x * e.x + cs.y * e.z, e.y, -cs.y * e.x + cs.x * e.z);  // R_y(rotation) e
    return vec4(d, texelFetch(u_Environment_density, ivec2(i, j), 0).r);
}

// The density per solid angle with which sampleEnvironment draws world direction d.
float environmentDensity(vec3 d)
{
    vec2 uv = equirectUV(environmentDirection(d));
    ivec2 texel = clamp(ivec2(uv * u_Environment_size), ivec2(0), ivec2(u_Environment_size) - 1);
    return texelFetch(u_Environment_density, texel, 0).r;
}
#endif
