// Brick access: voxel fetch per channel format and manual trilinear sampling.
//
// Brick coordinates: voxel centres of a brick sit at integer coordinates 0..S-1 (S = B + 2b);
// the node box [boxMin, boxMin + boxSize] maps to [b - 0.5, B + b - 0.5], so the border voxels
// (coordinates < b and >= B + b) are read only by trilinear taps near the box faces.
#ifndef GV_BRICK_GLSL
#define GV_BRICK_GLSL

#include "gv/pools.glsl"

const uint gv_channel_format_[4] = uint[4](GV_CHANNEL0_FORMAT, GV_CHANNEL1_FORMAT, GV_CHANNEL2_FORMAT, GV_CHANNEL3_FORMAT);
const uint gv_channel_offset_[4] = uint[4](GV_CHANNEL0_OFFSET, GV_CHANNEL1_OFFSET, GV_CHANNEL2_OFFSET, GV_CHANNEL3_OFFSET);
const uint gv_channel_words_[4] = uint[4](GV_CHANNEL0_WORDS, GV_CHANNEL1_WORDS, GV_CHANNEL2_WORDS, GV_CHANNEL3_WORDS);

// Public: decodes one stored word of a channel of the given format (R16F: `half_index` selects the voxel).
vec4 gv_unpack_voxel(uint format, uint word, uint half_index) {
    if (format == GV_FORMAT_R32F) return vec4(uintBitsToFloat(word), 0.0, 0.0, 1.0);
    if (format == GV_FORMAT_R16F) return vec4(unpackHalf2x16(word)[half_index], 0.0, 0.0, 1.0);
    return unpackUnorm4x8(word);
}

#ifdef GV_BRICK_ATLAS
// Internal: texel origin of brick `slot` in the atlas.
ivec3 gv_atlas_origin_(uint slot) {
    uvec3 b = uvec3(slot % GV_ATLAS_BRICKS_X, (slot / GV_ATLAS_BRICKS_X) % GV_ATLAS_BRICKS_Y,
                    slot / (GV_ATLAS_BRICKS_X * GV_ATLAS_BRICKS_Y));
    return ivec3(b * GV_BRICK_SIDE);
}

const vec3 gv_atlas_inv_size_ = 1.0 / vec3(float(GV_ATLAS_BRICKS_X * GV_BRICK_SIDE),
                                           float(GV_ATLAS_BRICKS_Y * GV_BRICK_SIDE),
                                           float(GV_ATLAS_BRICKS_Z * GV_BRICK_SIDE));

// Public: one voxel of `channel` in brick `slot`; v in [0, S)^3. RGBA8 texels read as unorm
// like unpackUnorm4x8, R16F/R32F as (value, 0, 0, 1): the same values as buffer storage.
vec4 gv_fetch_voxel(uint channel, uint slot, uvec3 v) {
    vec4 t = texelFetch(gv_atlas[channel], gv_atlas_origin_(slot) + ivec3(v), 0);
    return gv_channel_format_[channel] == GV_FORMAT_RGBA8 ? t : vec4(t.r, 0.0, 0.0, 1.0);
}
#else
// Public: one voxel of `channel` in brick `slot`; v in [0, S)^3.
vec4 gv_fetch_voxel(uint channel, uint slot, uvec3 v) {
    uint voxel = v.x + GV_BRICK_SIDE * (v.y + GV_BRICK_SIDE * v.z);
    uint format = gv_channel_format_[channel];
    uint base = gv_channel_offset_[channel] + slot * gv_channel_words_[channel];
    uint word = gv_bricks[base + (format == GV_FORMAT_R16F ? voxel >> 1u : voxel)];
    return gv_unpack_voxel(format, word, voxel & 1u);
}
#endif

// Public: brick coordinates of tree-space point p inside the node box.
vec3 gv_brick_coord(vec3 p, vec3 boxMin, float boxSize) {
    return (p - boxMin) / boxSize * float(GV_BRICK_SIZE) + (float(GV_BRICK_BORDER) - 0.5);
}

// Public: trilinear sample of `channel` at brick coordinates u.
vec4 gv_sample_brick(uint channel, uint slot, vec3 u) {
    vec3 c = clamp(u, vec3(0.0), vec3(float(GV_BRICK_SIDE - 1u)));
#ifdef GV_BRICK_ATLAS
    // Hardware trilinear: texel centres sit at integer brick coordinates + 0.5 in texture space;
    // the clamp keeps every tap inside this brick.
    // textureLod: no implicit derivatives, so the same code works in divergent loops of
    // fragment shaders.
    vec4 t = textureLod(gv_atlas[channel], (vec3(gv_atlas_origin_(slot)) + c + 0.5) * gv_atlas_inv_size_, 0.0);
    return gv_channel_format_[channel] == GV_FORMAT_RGBA8 ? t : vec4(t.r, 0.0, 0.0, 1.0);
#else
    uvec3 i0 = uvec3(min(floor(c), vec3(float(GV_BRICK_SIDE - 2u))));
    vec3 f = c - vec3(i0);
    vec4 c000 = gv_fetch_voxel(channel, slot, i0);
    vec4 c100 = gv_fetch_voxel(channel, slot, i0 + uvec3(1, 0, 0));
    vec4 c010 = gv_fetch_voxel(channel, slot, i0 + uvec3(0, 1, 0));
    vec4 c110 = gv_fetch_voxel(channel, slot, i0 + uvec3(1, 1, 0));
    vec4 c001 = gv_fetch_voxel(channel, slot, i0 + uvec3(0, 0, 1));
    vec4 c101 = gv_fetch_voxel(channel, slot, i0 + uvec3(1, 0, 1));
    vec4 c011 = gv_fetch_voxel(channel, slot, i0 + uvec3(0, 1, 1));
    vec4 c111 = gv_fetch_voxel(channel, slot, i0 + uvec3(1, 1, 1));
    vec4 x00 = mix(c000, c100, f.x), x10 = mix(c010, c110, f.x);
    vec4 x01 = mix(c001, c101, f.x), x11 = mix(c011, c111, f.x);
    return mix(mix(x00, x10, f.y), mix(x01, x11, f.y), f.z);
#endif
}

// Public: the value a CONSTANT node stands for, decoded like a voxel of channel 0.
vec4 gv_constant_value(uint dataWord) {
    return gv_unpack_voxel(GV_CHANNEL0_FORMAT, dataWord, 0u);
}

#endif // GV_BRICK_GLSL
