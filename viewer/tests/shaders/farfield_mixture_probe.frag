// Test pass: the two-part far field of viewer/shaders/farfield.glsl on probe points, one per
// fragment (fragment x = probe index; inputs in u_Inputs, one RGBA32F texel per row), for
// comparison with burnish.conformance.farfield (test_farfield.py). Rows: (h, blend), moments a,
// (moments b, Δ_texel), (params, θ, r), (signs of the texture transform's scale, -, -).
// Output: (D_FarFieldMixture, c, μ.x, Σxx) with the compiled DISTRIBUTION_* and DEFORMATION_*.

#include "lobe.glsl"
#include "farfield.glsl"

uniform sampler2D u_Inputs;
out vec4 o_result;

vec4 inputRow(int row)
{
    return texelFetch(u_Inputs, ivec2(int(gl_FragCoord.x), row), 0);
}

void main()
{
    vec4 r0 = inputRow(0), r1 = inputRow(1), r2 = inputRow(2), r3 = inputRow(3), r4 = inputRow(4);
    SurfaceParams s;
    s.baseColor = vec3(1.0);
    s.metallic = 1.0;
    s.alpha = r3.xy;
    s.anisotropy = vec2(cos(r3.z), sin(r3.z));
    s.farFieldScale = 1.0;
    s.coreShare = 0.0;
    FootprintStatistics f = footprintStatistics(r1, r2.xy, r2.zw, r0.w, vec2(cos(r3.w), sin(r3.w)), r4.xy);
    o_result = vec4(D_FarFieldMixture(r0.xyz, s, f), f.coreShare, f.mu.x, f.sigma.x);
}
