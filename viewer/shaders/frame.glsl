// The shading frame of spec §3.1: vertex frame, back faces, core normal map (eq. (1), (2)) and the
// degenerate-tangent guard. No uniforms; the model's conformance/model/frame.py.

// Spec §3.1, degenerate tangents: T0 − (T0·N)N is degenerate when its squared length is at most
// 1e-8 |T0|² (T0 within 1e-4 rad of ±N, or zero, as MikkTSpace emits for degenerate UVs); then the
// axis least aligned with N (x where |N.x| < 0.9, else y) is made orthogonal to N instead.
const float TANGENT_DEGENERATE2 = 1e-8;
const float FALLBACK_AXIS_SWITCH = 0.9;

vec3 orthogonalTangent(vec3 n, vec3 t0)
{
    vec3 t = t0 - n * dot(n, t0);
    if (!(dot(t, t) > TANGENT_DEGENERATE2 * dot(t0, t0))) {
        vec3 axis = abs(n.x) < FALLBACK_AXIS_SWITCH ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
        t = axis - n * dot(n, axis);
    }
    return normalize(t);
}

// The vertex frame (T, B, N) as matrix columns from the interpolated NORMAL and TANGENT (any
// length), reflected through the origin on a back face: cross(−n, −t) = cross(n, t), so the sign
// w flips too and all three axes reverse (a texel describes the same micro-geometry seen from
// behind). w = −1 where TANGENT.w < 0, else +1.
mat3 vertexFrame(vec3 normal, vec4 tangent, bool front)
{
    vec3 n = normalize(normal);
    vec3 t = orthogonalTangent(n, tangent.xyz);
    float w = tangent.w < 0.0 ? -1.0 : 1.0;
    if (!front) { n = -n; t = -t; w = -w; }
    return mat3(t, cross(n, t) * w, n);
}

// The core normal map applied first, spec eq. (2): N = normalize(n_c in the vertex frame), T made
// orthogonal to it, B rebuilt with the same sign. nc: decoded texel with the core scale on x, y.
mat3 normalMappedFrame(mat3 frame, vec3 nc)
{
    float w = dot(cross(frame[2], frame[0]), frame[1]) < 0.0 ? -1.0 : 1.0;
    vec3 n = normalize(frame * nc);
    vec3 t = orthogonalTangent(n, frame[0]);
    return mat3(t, cross(n, t) * w, n);
}

// The core normalTexture texel (glTF 2.0 §3.9.3): n = 2c − 1 with the scale on x and y.
vec3 decodeCoreNormal(vec3 unorm, float scale)
{
    vec3 n = 2.0 * unorm - 1.0;
    return vec3(n.xy * scale, n.z);
}
