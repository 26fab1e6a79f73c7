// Texture addressing shared by every slot: KHR_texture_transform and MIRRORED_REPEAT. No uniforms.

// The UV of a texture slot: TEXCOORD_set through its KHR_texture_transform matrix (spec eq. (20)).
vec2 slotUV(vec2 uv0, vec2 uv1, int set, mat3 transform)
{
    return (transform * vec3(set == 0 ? uv0 : uv1, 1.0)).xy;
}

// MIRRORED_REPEAT (GL 4.6 §8.14.2) done here, because moderngl's samplers offer only REPEAT and
// CLAMP_TO_EDGE: on an axis with mirror = 1 (whose sampler clamps) the triangle wave folds the
// coordinate into [0, 1], and a bilinear footprint then reads exactly the texels and weights of
// GL's mirrored addressing. textureGrad keeps the level of detail of the unfolded coordinate.
// Addressing only: the values are not mirrored (spec §3.4, Δ is not flipped in mirrored tiles).
// sampleSlotGrad takes the derivatives from a caller that needs them too (the far field's blend).
vec4 sampleSlotGrad(sampler2D tex, vec2 uv, vec2 mirror, vec2 dx, vec2 dy)
{
    vec2 folded = 1.0 - abs(1.0 - mod(uv, 2.0));      // 0 → 0, 1 → 1, 2 → 0, −0.25 → 0.25
    return textureGrad(tex, mix(uv, folded, mirror), dx, dy);
}

vec4 sampleSlot(sampler2D tex, vec2 uv, vec2 mirror)
{
    return sampleSlotGrad(tex, uv, mirror, dFdx(uv), dFdy(uv));
}
