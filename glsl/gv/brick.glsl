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

#if defined(GV_CHECK_BOUNDS) && !defined(GV_BRICK_ATLAS)
// Internal (GV_CHECK_BOUNDS): whether `word` lies in channel c's region of the brick pool; counts a
// violation (the word, the region's end) when not.
bool gv_brick_word_ok_(uint channel, uint word) {
    uint begin = gv_channel_offset_[channel], end = begin + GV_BRICK_COUNT * gv_channel_words_[channel];
    if (word >= begin && word < end) return true;
    gv_bounds_note_(GV_BOUNDS_KIND_BRICK_WORD, word, end);
    return false;
}

// Internal (GV_CHECK_BOUNDS): `word` when it lies in channel c's region, else the region's first
// word (the null slot's, which nothing reads), counted. For writes (GV_BRICK_WORD_).
uint gv_bounds_brick_word_(uint channel, uint word) {
    return gv_brick_word_ok_(channel, word) ? word : gv_channel_offset_[channel];
}

// Internal (GV_CHECK_BOUNDS): the brick-pool word holding voxel v of `channel` in brick `slot`.
uint gv_voxel_word_(uint channel, uint slot, uvec3 v) {
    uint voxel = v.x + GV_BRICK_SIDE * (v.y + GV_BRICK_SIDE * v.z);
    return gv_channel_offset_[channel] + slot * gv_channel_words_[channel] +
           (gv_channel_format_[channel] == GV_FORMAT_R16F ? voxel >> 1u : voxel);
}
#endif

#ifdef GV_BRICK_ATLAS
// Internal: texel origin of brick `slot` in the atlas.
ivec3 gv_atlas_origin_(uint slot) {
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_BRICK_SLOT, slot, GV_BRICK_COUNT, slot = GV_NULL_SLOT)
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
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_CHANNEL, channel, GV_CHANNEL_COUNT, channel = 0u)
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_VOXEL, max(v.x, max(v.y, v.z)), GV_BRICK_SIDE, v = min(v, uvec3(GV_BRICK_SIDE - 1u)))
    vec4 t = texelFetch(gv_atlas[channel], GV_ATLAS_TEXEL_(gv_atlas_origin_(slot) + ivec3(v)), 0);
    return gv_channel_format_[channel] == GV_FORMAT_RGBA8 ? t : vec4(t.r, 0.0, 0.0, 1.0);
}
#else
#ifdef GV_CHECK_BOUNDS
// Internal (GV_CHECK_BOUNDS): gv_fetch_voxel without its checks, for the taps of a sample that
// gv_sample_brick checked as a whole (GV_TAP_).
vec4 gv_fetch_voxel_unchecked_(uint channel, uint slot, uvec3 v) {
#else
// Public: one voxel of `channel` in brick `slot`; v in [0, S)^3.
vec4 gv_fetch_voxel(uint channel, uint slot, uvec3 v) {
#endif
    uint voxel = v.x + GV_BRICK_SIDE * (v.y + GV_BRICK_SIDE * v.z);
    uint format = gv_channel_format_[channel];
    uint base = gv_channel_offset_[channel] + slot * gv_channel_words_[channel];
    uint word = gv_bricks[base + (format == GV_FORMAT_R16F ? voxel >> 1u : voxel)];
    return gv_unpack_voxel(format, word, voxel & 1u);
}
#ifdef GV_CHECK_BOUNDS
// Public: one voxel of `channel` in brick `slot`; v in [0, S)^3. Checked (GV_CHECK_BOUNDS): a
// voxel outside the channel's region of the pool reads as 0.
vec4 gv_fetch_voxel(uint channel, uint slot, uvec3 v) {
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_CHANNEL, channel, GV_CHANNEL_COUNT, channel = 0u)
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_BRICK_SLOT, slot, GV_BRICK_COUNT, slot = GV_NULL_SLOT)
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_VOXEL, max(v.x, max(v.y, v.z)), GV_BRICK_SIDE, v = min(v, uvec3(GV_BRICK_SIDE - 1u)))
    if (!gv_brick_word_ok_(channel, gv_voxel_word_(channel, slot, v))) return vec4(0.0);
    return gv_fetch_voxel_unchecked_(channel, slot, v);
}
#define GV_TAP_ gv_fetch_voxel_unchecked_
#else
#define GV_TAP_ gv_fetch_voxel
#endif
#endif

// Public: brick coordinates of tree-space point p inside the node box.
vec3 gv_brick_coord(vec3 p, vec3 boxMin, float boxSize) {
    return (p - boxMin) / boxSize * float(GV_BRICK_SIZE) + (float(GV_BRICK_BORDER) - 0.5);
}

#ifdef GV_BRICK_ATLAS
// Internal: channel `channel` of the atlas at texture coordinates tc, hardware trilinear, decoded as
// gv_sample_brick returns it (R16F/R32F as (value, 0, 0, 1)). textureLod: no implicit
// derivatives, so the same code works in divergent loops of fragment shaders.
vec4 gv_atlas_sample_(uint channel, vec3 tc) {
    vec4 t = textureLod(gv_atlas[channel], tc, 0.0);
    return gv_channel_format_[channel] == GV_FORMAT_RGBA8 ? t : vec4(t.r, 0.0, 0.0, 1.0);
}
#endif

// Public: trilinear sample of `channel` at brick coordinates u.
vec4 gv_sample_brick(uint channel, uint slot, vec3 u) {
#ifdef GV_CHECK_BOUNDS
    // A NaN coordinate survives the clamp below (or not: min/max of NaN is the driver's choice)
    // and becomes an arbitrary voxel index.
    bvec3 finite = notEqual(floatBitsToUint(u) & 0x7F800000u, uvec3(0x7F800000u));
    if (!all(finite)) {
        gv_bounds_note_(GV_BOUNDS_KIND_SAMPLE_COORD, floatBitsToUint(finite.x ? (finite.y ? u.z : u.y) : u.x), 0u);
        u = vec3(0.0);
    }
#endif
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_CHANNEL, channel, GV_CHANNEL_COUNT, channel = 0u)
    vec3 c = clamp(u, vec3(0.0), vec3(float(GV_BRICK_SIDE - 1u)));
#ifdef GV_BRICK_ATLAS
    // Hardware trilinear: texel centres sit at integer brick coordinates + 0.5 in texture space;
    // the clamp keeps every tap inside this brick.
    return gv_atlas_sample_(channel, (vec3(gv_atlas_origin_(slot)) + c + 0.5) * gv_atlas_inv_size_);
#else
    uvec3 i0 = uvec3(min(floor(c), vec3(float(GV_BRICK_SIDE - 2u))));
#ifdef GV_CHECK_BOUNDS
    // The eight taps lie between voxels i0 and i0 + 1, whose words bound theirs: checked once here,
    // the taps read unchecked (GV_TAP_). A sample outside the channel's region reads as 0.
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_BRICK_SLOT, slot, GV_BRICK_COUNT, slot = GV_NULL_SLOT)
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_VOXEL, max(i0.x, max(i0.y, i0.z)), GV_BRICK_SIDE - 1u, i0 = min(i0, uvec3(GV_BRICK_SIDE - 2u)))
    if (!gv_brick_word_ok_(channel, gv_voxel_word_(channel, slot, i0)) ||
        !gv_brick_word_ok_(channel, gv_voxel_word_(channel, slot, i0 + 1u)))
        return vec4(0.0);
#endif
    vec3 f = c - vec3(i0);
    vec4 c000 = GV_TAP_(channel, slot, i0);
    vec4 c100 = GV_TAP_(channel, slot, i0 + uvec3(1, 0, 0));
    vec4 c010 = GV_TAP_(channel, slot, i0 + uvec3(0, 1, 0));
    vec4 c110 = GV_TAP_(channel, slot, i0 + uvec3(1, 1, 0));
    vec4 c001 = GV_TAP_(channel, slot, i0 + uvec3(0, 0, 1));
    vec4 c101 = GV_TAP_(channel, slot, i0 + uvec3(1, 0, 1));
    vec4 c011 = GV_TAP_(channel, slot, i0 + uvec3(0, 1, 1));
    vec4 c111 = GV_TAP_(channel, slot, i0 + uvec3(1, 1, 1));
    vec4 x00 = mix(c000, c100, f.x), x10 = mix(c010, c110, f.x);
    vec4 x01 = mix(c001, c101, f.x), x11 = mix(c011, c111, f.x);
    return mix(mix(x00, x10, f.y), mix(x01, x11, f.y), f.z);
#endif
}

// A ray's line through one brick (gv_brick_line): brick coordinates and atlas texture
// coordinates as affine functions of the ray parameter, made once per brick segment, so a
// sample's fetch costs a multiply-add, a clamp and a multiply-add instead of a division and the
// slot's atlas position per fetch. The brick coordinates are those of gv_brick_coord up to
// rounding (the camera's offset folded in: within 1e-4 voxel while the level follows the
// pixel footprint). Atlas storage without GV_CHECK_BOUNDS only: elsewhere the line keeps slot,
// box and ray and gv_brick_line_sample falls back to gv_sample_brick.
struct GvBrickLine {
    vec3 uBase;         // brick coordinates at t = 0
    vec3 uDir;          // their change per unit t
    vec3 atlasOffset;   // texture coordinates of brick coordinate 0 (the slot's atlas corner + 0.5 texel)
    uint slot;
};

// Public: the line of the ray (origin o, unit direction dir) through brick `slot` of node box
// (boxMin, boxSize).
GvBrickLine gv_brick_line(vec3 o, vec3 dir, uint slot, vec3 boxMin, float boxSize) {
    GvBrickLine l;
    // gv_brick_coord's map, as a multiply by one reciprocal (the form measured on the GPU machine).
    float k = float(GV_BRICK_SIZE) / boxSize;
    l.uBase = (o - boxMin) * k + (float(GV_BRICK_BORDER) - 0.5);
    l.uDir = dir * k;
    l.slot = slot;
#if defined(GV_BRICK_ATLAS) && !defined(GV_CHECK_BOUNDS)
    l.atlasOffset = (vec3(gv_atlas_origin_(slot)) + 0.5) * gv_atlas_inv_size_;
#else
    l.atlasOffset = vec3(0.0);
#endif
    return l;
}

// Public: brick coordinates of the line at t.
vec3 gv_brick_line_coord(GvBrickLine l, float t) { return l.uBase + t * l.uDir; }

// Public: channel `channel` of the line's brick at brick coordinates u (gv_brick_line_coord),
// as gv_sample_brick(channel, l.slot, u) reads it.
vec4 gv_brick_line_sample(uint channel, GvBrickLine l, vec3 u) {
#if defined(GV_BRICK_ATLAS) && !defined(GV_CHECK_BOUNDS)
    return gv_atlas_sample_(channel, clamp(u, vec3(0.0), vec3(float(GV_BRICK_SIDE - 1u))) * gv_atlas_inv_size_ + l.atlasOffset);
#else
    return gv_sample_brick(channel, l.slot, u);
#endif
}

// Public: the value a CONSTANT node stands for, decoded like a voxel of channel 0.
vec4 gv_constant_value(uint dataWord) {
    return gv_unpack_voxel(GV_CHANNEL0_FORMAT, dataWord, 0u);
}

#endif // GV_BRICK_GLSL
