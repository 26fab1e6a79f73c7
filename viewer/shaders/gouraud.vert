// Gouraud shading (Gouraud 1971): the undeformed lobe lit by the punctual lights once per vertex,
// interpolated across the triangle. The unit of cost of the paper's Fig. 11 (`burnish bench
// fig11`), not a conformant mode: no textures, no scratch map, no environment, no back faces.
// Defines: programs.py, gouraud_defines.

#include "material.glsl"
#include "punctual.glsl"

in vec3 a_position;
in vec3 a_normal;
in vec4 a_tangent;     // xyz, w = bitangent sign (spec eq. (1))
in vec2 a_texcoord0;
in vec2 a_texcoord1;

uniform mat4 u_Model_matrix;
uniform mat3 u_Model_normalMatrix;
uniform float u_Model_handedness;
uniform mat4 u_Camera_viewProjection;
uniform vec4 u_Camera_eye;

out vec3 v_color;

void main()
{
    vec4 world = u_Model_matrix * vec4(a_position, 1.0);
    vec3 n = normalize(u_Model_normalMatrix * a_normal);
    vec3 t = mat3(u_Model_matrix) * a_tangent.xyz;
    t = t - n * dot(n, t);
    // A missing or degenerate tangent: any perpendicular keeps the frame orthonormal.
    if (!(dot(t, t) > 1e-12)) t = abs(n.x) < 0.9 ? cross(n, vec3(1.0, 0.0, 0.0)) : cross(n, vec3(0.0, 1.0, 0.0));
    t = normalize(t);
    float w = a_tangent.w * u_Model_handedness < 0.0 ? -1.0 : 1.0;
    mat3 tbn = mat3(t, cross(n, t) * w, n);
    vec3 v = normalize(u_Camera_eye.xyz - u_Camera_eye.w * world.xyz) * tbn;
    MaterialInputs m = materialInputs(a_texcoord0, a_texcoord1);
    v_color = m.emissive + punctualRadiance(world.xyz, v, m.surface, tbn);
    gl_Position = u_Camera_viewProjection * world;
}
