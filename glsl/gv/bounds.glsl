// The bounds checking mode (GV_CHECK_BOUNDS: gv::VolumeDesc::checkBounds, or GV_CHECK_BOUNDS=1
// in the environment for every volume; docs/architecture.md, "Bounds checking").
//
// With GV_CHECK_BOUNDS defined, every pool index and brick address the library's GLSL computes
// from data it read (node words, jobs, node ops, the frame block) is compared with the pool's
// size before it is used. One out of range is not used: a read is clamped to index 0 (the root,
// the null tile, the null slot) or its node is treated as holding nothing; a write is skipped
// (a brick-pool store goes to the first word of its channel's region: the null slot's). Each violation is noted in registers and counted in the
// bounds buffer (binding GV_BINDING_BOUNDS, words GV_BOUNDS_* of gv/layout.glsl) when the
// invocation flushes (gv_bounds_flush), the first with its kind, value, limit and pass; the Volume
// reads it after every render (FrameStats::boundsViolations) and logs the first one.
//
// Without GV_CHECK_BOUNDS every macro below expands to nothing or to its index argument, with no
// `;` after the statement ones, so the code the compiler sees is the unchecked code token for
// token (the default renderer costs nothing).
//
//   GV_BOUNDS_CHECK_(kind, value, limit, action)   statement: runs `action` (return, break, an
//                                                  assignment) when value >= limit
//   GV_BOUNDS_CHECK_RETURN_(kind, value, limit)    statement: flushes and returns (a pass's main)
//   GV_BOUNDS_FLUSH_                               statement: gv_bounds_flush() (a pass's exits)
//   GV_BOUNDS_INDEX_(kind, value, limit)           expression: value, or 0 when value >= limit
//   GV_BRICK_WORD_(channel, word)                  expression: a brick-pool word inside channel
//                                                  c's region, else the region's first word
//   GV_ATLAS_TEXEL_(p)                             expression: an atlas texel, else (0, 0, 0)
//
// Needs GV_TILE_COUNT and GV_BRICK_COUNT (the pools' tiles and brick slots): gv::Volume::
// glslDefines() gives both, with GV_CHECK_BOUNDS, when the volume checks bounds. A shader may set
// GV_BOUNDS_THIS_PASS (a GV_BOUNDS_PASS_*) before its includes to say which pass it is; users'
// shaders are GV_BOUNDS_PASS_DRAW.
#ifndef GV_BOUNDS_GLSL
#define GV_BOUNDS_GLSL

#include "gv/config.glsl"

#ifdef GV_CHECK_BOUNDS
#ifndef GV_BRICK_COUNT
#error "GV_CHECK_BOUNDS needs GV_BRICK_COUNT (and GV_TILE_COUNT): compile with gv::Volume::glslDefines()"
#endif
#ifndef GV_BOUNDS_THIS_PASS
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_DRAW
#endif
#define GV_NODE_COUNT_ (GV_TILE_COUNT * GV_NODES_PER_TILE)

layout(std430, binding = GV_BINDING_BOUNDS) buffer GvBounds { uint gv_bounds[]; };

// This invocation's violations since its last flush: a check that fails costs a few registers,
// not atomics (on llvmpipe every atomic of a hot loop runs, masked, on every iteration).
uint gv_bounds_count_ = 0u;
uint gv_bounds_kinds_ = 0u;  // bit k: kind k met
uint gv_bounds_first_kind_ = 0u, gv_bounds_first_value_ = 0u, gv_bounds_first_limit_ = 0u;

// Internal: notes a violation; the invocation's first keeps its kind, value and limit.
void gv_bounds_note_(uint kind, uint value, uint limit) {
    if (gv_bounds_count_ == 0u) {
        gv_bounds_first_kind_ = kind;
        gv_bounds_first_value_ = value;
        gv_bounds_first_limit_ = limit;
    }
    gv_bounds_count_ += 1u;
    gv_bounds_kinds_ |= 1u << min(kind, 31u);
}

// Public (GV_CHECK_BOUNDS): adds this invocation's violations to the bounds buffer. The library's
// passes, gv_cone_trace (gv_cone_march) and gv_sample_lod / gv_sample_region call it; a shader
// that calls lower-level functions (gv_descend, gv_sample_brick, ...) itself calls it once at its
// end. Without GV_CHECK_BOUNDS it is an empty macro.
void gv_bounds_flush() {
    if (gv_bounds_count_ == 0u) return;
    for (uint m = gv_bounds_kinds_; m != 0u; m &= m - 1u)
        atomicAdd(gv_bounds[GV_BOUNDS_PER_KIND + min(uint(findLSB(m)), GV_BOUNDS_KINDS - 1u)], 1u);
    if (atomicAdd(gv_bounds[GV_BOUNDS_VIOLATIONS], gv_bounds_count_) == 0u) {  // 0 for exactly one invocation
        gv_bounds[GV_BOUNDS_FIRST_KIND] = gv_bounds_first_kind_;
        gv_bounds[GV_BOUNDS_FIRST_VALUE] = gv_bounds_first_value_;
        gv_bounds[GV_BOUNDS_FIRST_LIMIT] = gv_bounds_first_limit_;
        gv_bounds[GV_BOUNDS_FIRST_PASS] = GV_BOUNDS_THIS_PASS;
        gv_bounds[GV_BOUNDS_CLAIMED] = 1u;
    }
    gv_bounds_count_ = 0u;
    gv_bounds_kinds_ = 0u;
}

// Internal: whether value < limit; notes a violation when not.
bool gv_in_bounds_(uint kind, uint value, uint limit) {
    if (value < limit) return true;
    gv_bounds_note_(kind, value, limit);
    return false;
}

// Internal: value when it is < limit, else 0 (counted).
uint gv_bounds_index_(uint kind, uint value, uint limit) { return gv_in_bounds_(kind, value, limit) ? value : 0u; }

#ifdef GV_BRICK_ATLAS
// Internal: whether texel p lies inside the atlas; counts a violation (the first axis out) when not.
bool gv_atlas_texel_ok_(ivec3 p) {
    const uvec3 size = uvec3(GV_ATLAS_BRICKS_X, GV_ATLAS_BRICKS_Y, GV_ATLAS_BRICKS_Z) * GV_BRICK_SIDE;
    uvec3 q = uvec3(p);  // negative: huge
    bvec3 inside = lessThan(q, size);
    if (all(inside)) return true;
    int a = !inside.x ? 0 : !inside.y ? 1 : 2;
    gv_bounds_note_(GV_BOUNDS_KIND_ATLAS_TEXEL, q[a], size[a]);
    return false;
}
ivec3 gv_bounds_atlas_texel_(ivec3 p) { return gv_atlas_texel_ok_(p) ? p : ivec3(0); }
#endif

#define GV_BOUNDS_CHECK_(kind, value, limit, action) if (!gv_in_bounds_(kind, value, limit)) { action; }
#define GV_BOUNDS_CHECK_RETURN_(kind, value, limit) if (!gv_in_bounds_(kind, value, limit)) { gv_bounds_flush(); return; }
#define GV_BOUNDS_FLUSH_ gv_bounds_flush();
#define GV_BOUNDS_INDEX_(kind, value, limit) gv_bounds_index_(kind, value, limit)
#define GV_BRICK_WORD_(channel, word) gv_bounds_brick_word_(channel, word)
#define GV_ATLAS_TEXEL_(p) gv_bounds_atlas_texel_(p)
#else
#define gv_bounds_flush()
#define GV_BOUNDS_CHECK_(kind, value, limit, action)
#define GV_BOUNDS_CHECK_RETURN_(kind, value, limit)
#define GV_BOUNDS_FLUSH_
#define GV_BOUNDS_INDEX_(kind, value, limit) value
#define GV_BRICK_WORD_(channel, word) word
#define GV_ATLAS_TEXEL_(p) p
#endif

#endif // GV_BOUNDS_GLSL
