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

// World (T, B, N) after the core normal map (spec §3.1, eq. (1), (2); frame.glsl). The scratch
// map never tilts this frame under `mdf`.
mat3 shadingFrame(vec2 uv0, vec2 uv1)
{
    mat3 frame = vertexFrame(v_normal, v_tangent, gl_FrontFacing);
#if defined(HAS_NORMAL_MAP)
    frame = normalMappedFrame(frame, materialNormal(uv0, uv1));
#endif
    return frame;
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
#if defined(USE_IBL_MIS)
    vec3 environment = environmentIBLMIS(v, m.surface, tbn);
#else
    vec3 environment = specularIBL(v, m.surface, tbn);
#if defined(MATERIAL_DIFFUSE)
    environment += diffuseIBL(v, m.surface, tbn);
#endif
#endif
    color += m.occlusion * environment;
#endif
    o_color = vec4(color, 1.0);
}
