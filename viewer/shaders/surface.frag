// Fragment stage of every surface program: material inputs, shading frame, lights.
// Which parts exist is decided by the defines (programs.py, material_defines).

#include "material.glsl"
#if defined(USE_PUNCTUAL)
#include "punctual.glsl"
#endif
#if defined(USE_IBL)
#include "ibl.glsl"
#endif

in vec3 v_position;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_texcoord0;
in vec2 v_texcoord1;

// (position, 1) for a perspective camera, (direction toward the camera, 0) for an orthographic
// one: v = normalize(eye.xyz − eye.w · position) serves both.
uniform vec4 u_Camera_eye;

out vec4 o_color;

// Spec §3.1, degenerate tangents: T0 − (T0·N)N is degenerate when its squared length is at most
// 1e-8 |T0|² (T0 within 1e-4 rad of ±N, or zero); then the world axis least aligned with N
// (x where |N.x| < 0.9, else y) is made orthogonal to N instead. The model's frame.py.
const float TANGENT_DEGENERATE2 = 1e-8;

vec3 orthogonalTangent(vec3 n, vec3 t0)
{
    vec3 t = t0 - n * dot(n, t0);
    if (!(dot(t, t) > TANGENT_DEGENERATE2 * dot(t0, t0))) {
        vec3 axis = abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
        t = axis - n * dot(n, axis);
    }
    return normalize(t);
}

// World (T, B, N) after the core normal map (spec eq. (1); DESIGN §3: the scratch map never
// tilts this frame under `mdf`). Back faces of double-sided materials flip all three axes.
mat3 shadingFrame(vec2 uv0, vec2 uv1)
{
    vec3 n = normalize(v_normal);
    vec3 t = orthogonalTangent(n, v_tangent.xyz);
    float w = v_tangent.w < 0.0 ? -1.0 : 1.0;
    // cross(-n, -t) = cross(n, t), so the bitangent sign flips too: all three axes reverse and a
    // texel describes the same micro-geometry seen from behind (spec §3.1).
    if (!gl_FrontFacing) { n = -n; t = -t; w = -w; }
#if defined(HAS_NORMAL_MAP)
    vec3 b0 = cross(n, t) * w;
    n = normalize(mat3(t, b0, n) * materialNormal(uv0, uv1));
    t = orthogonalTangent(n, t);
#endif
    return mat3(t, cross(n, t) * w, n);
}

void main()
{
    MaterialInputs m = materialInputs(v_texcoord0, v_texcoord1);
#if defined(ALPHA_MODE_MASK)
    if (m.alpha < u_Material_alphaCutoff) discard;
#endif
    mat3 tbn = shadingFrame(v_texcoord0, v_texcoord1);
    vec3 v = normalize(u_Camera_eye.xyz - u_Camera_eye.w * v_position) * tbn;  // tangent frame
    vec3 color = m.emissive;
#if defined(USE_PUNCTUAL)
    color += punctualRadiance(v_position, v, m.surface, tbn);
#endif
#if defined(USE_IBL)
#if defined(TECHNIQUE_NORMAL_MAP)
    vec3 nWorld = tbn * m.surface.tilt[2];
#else
    vec3 nWorld = tbn[2];
#endif
    color += m.occlusion * (specularIBL(v, m.surface, tbn) + diffuseIBL(v, m.surface, nWorld));
#endif
    o_color = vec4(color, 1.0);
}
