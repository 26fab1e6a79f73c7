// Test pass: the far-field lobe of viewer/shaders/farfield.glsl on probe points, one per fragment
// (fragment x = probe index; inputs in u_Inputs, one RGBA32F texel per row), for comparison with
// burnish.conformance.farfield (test_farfield.py). Rows: (h, -), (μ, Σxx, Σyy), (Σxy, params, θ).
// Output: (D_FarField, widened params, scale) with the compiled DISTRIBUTION_* and DEFORMATION_*.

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
    vec4 r0 = inputRow(0), r1 = inputRow(1), r2 = inputRow(2);
    SurfaceParams s;
    s.baseColor = vec3(1.0);
    s.metallic = 1.0;
    s.alpha = r2.yz;
    s.anisotropy = vec2(cos(r2.w), sin(r2.w));
    s.delta = r1.xy;
    s.farFieldScale = 1.0;
    s.coreShare = 0.0;
    vec3 sigma = vec3(r1.zw, r2.x);
    float d = D_FarField(r0.xyz, s, sigma);
    farFieldLobe(s, sigma);
    o_result = vec4(d, s.alpha, s.farFieldScale);
}
