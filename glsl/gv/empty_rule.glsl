// The rule for constant and empty answers, as the producer passes check it (internal to
// produce_nodes.comp's checking mode, gv/validate.glsl, and produce_brick.comp; the C++ twin is
// Volume::cpuBrickHolds). docs/architecture.md, "Constant and empty nodes".
// Needs the producer's gv_produce_voxel and the globals gv_brick_box_min / gv_brick_box_size.
#ifndef GV_EMPTY_RULE_GLSL
#define GV_EMPTY_RULE_GLSL

// Internal: channel 0 of a voxel packed as the brick stores it (R16F: the voxel's half word).
uint gv_channel0_word_(vec4 c) {
    if (GV_CHANNEL0_FORMAT == GV_FORMAT_R32F) return floatBitsToUint(c.x);
    if (GV_CHANNEL0_FORMAT == GV_FORMAT_R16F) return packHalf2x16(vec2(c.x, 0.0)) & 0xFFFFu;
    return packUnorm4x8(c);
}

// Internal: whether a packed channel-0 word is what the renderer skips as empty: alpha 0 for
// RGBA8, a zero word for R16F / R32F.
bool gv_empty_word_(uint word) {
    return GV_CHANNEL0_FORMAT == GV_FORMAT_RGBA8 ? (word >> 24u) == 0u : word == 0u;
}

// Internal: voxel i (border included) of the level-`level` brick of the node at (gridMin,
// gridSize), checked against `expected` (or against empty, when `empty`) if its centre lies within
// `reach` (per axis, open) of the box (boxMin, boxSize): the voxels that trilinear samples inside
// that box read. False when it breaks the rule, with its word and centre. The caller sets
// gv_brick_box_min / gv_brick_box_size to the grid's node (parent-reading producers look above it).
bool gv_voxel_holds_(uint i, vec3 gridMin, float gridSize, uint level, vec3 boxMin, float boxSize, float reach,
                     uint expected, bool empty, out uint word, out vec3 p) {
    float voxel = gridSize / float(GV_BRICK_SIZE);
    uvec3 v = uvec3(i % GV_BRICK_SIDE, (i / GV_BRICK_SIDE) % GV_BRICK_SIDE, i / (GV_BRICK_SIDE * GV_BRICK_SIDE));
    p = gridMin + (vec3(v) - float(GV_BRICK_BORDER) + 0.5) * voxel;
    word = expected;
    vec3 outside = max(max(boxMin - p, p - (boxMin + boxSize)), vec3(0.0));
    if (any(greaterThanEqual(outside, vec3(reach)))) return true;
    vec4 channels[4];
    gv_produce_voxel(p, voxel, level, channels);
    word = gv_channel0_word_(channels[0]);
    return empty ? gv_empty_word_(word) : word == expected;
}

#endif // GV_EMPTY_RULE_GLSL
