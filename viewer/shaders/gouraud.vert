// Gouraud shading (Gouraud 1971): the undeformed lobe lit by the punctual lights once per vertex,
// interpolated across the triangle. The unit of cost of the paper's Fig. 11 (`burnish bench
// fig11`), not a conformant mode: no textures, no scratch map, no environment, no back faces.
// Defines: programs.py, gouraud_defines. A vertex stage has no derivatives, so it includes the
// factors (material_factors.glsl) and never material.glsl's texture fetches (sampleSlot).

#include "material_factors.glsl"
#include "frame.glsl"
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
    vec4 tangent = vec4(mat3(u_Model_matrix) * a_tangent.xyz, a_tangent.w * u_Model_handedness);
    mat3 tbn = vertexFrame(u_Model_normalMatrix * a_normal, tangent, true);
    vec3 v = normalize(u_Camera_eye.xyz - u_Camera_eye.w * world.xyz) * tbn;
    MaterialInputs m = materialFactors();
    v_color = m.emissive + punctualRadiance(world.xyz, v, m.surface, tbn);
    gl_Position = u_Camera_viewProjection * world;
}
