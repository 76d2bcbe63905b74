// Tree traversal and GPU feedback: usage stamps and requests (docs/architecture.md, "Data layout"
// and "The renderer and the GLSL library").
//
// Frames and invariants
//   Tree space is [0,1]^3; a node at level L has side N^-L and its brick voxels have side
//   N^-L / B. A descent reads every node on its path from the root down (gv_descend), or from
//   an ancestor an earlier descent of the same ray passed (gv_descend_from, GV_PARENT_RESTART).
//   The tile of the deepest node of each descent is stamped with the frame number; the CPU
//   cache manager closes the stamps upwards (ancestors of a used tile are used), so a tile is
//   never older than its descendants and evicting whole subtrees is safe. So are the bricks a
//   descent leaves for drawing: the deepest loaded one on its path and the one above it.
//   Requests are deduplicated per node and kind with gv_request_stamps (one atomic: exchange
//   for loads, max for subdivisions, which also keeps the levels ahead the rays want),
//   so a node asks at most once per frame however many rays meet it.
#ifndef GV_TRAVERSAL_GLSL
#define GV_TRAVERSAL_GLSL

#include "gv/pools.glsl"
#include "gv/frame.glsl"

// Public: stamps the tile holding `node` as used this frame.
void gv_touch_tile(uint node) {
#ifndef GV_NO_FEEDBACK
    if ((gv_flags & GV_FRAME_FLAG_NO_FEEDBACK) != 0u) return;
    uint tile = node / GV_NODES_PER_TILE;
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_USAGE, tile, GV_TILE_COUNT, return)
    if (gv_usage[tile] != gv_frame) gv_usage[tile] = gv_frame;
#endif
}

// Public: stamps brick slot `slot` as used this frame.
void gv_touch_brick(uint slot) {
#ifndef GV_NO_FEEDBACK
    if ((gv_flags & GV_FRAME_FLAG_NO_FEEDBACK) != 0u) return;
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_USAGE, slot, GV_BRICK_COUNT, return)
    if (gv_usage[GV_TILE_COUNT + slot] != gv_frame) gv_usage[GV_TILE_COUNT + slot] = gv_frame;
#endif
}

// Internal: gv_request with the levels the ray wants below the node's children (subdivisions;
// 0..3, GV_REQUEST_AHEAD_MASK). The subdivision stamp keeps (frame << 2) | levels ahead through
// an atomicMax, so the largest wish of the frame's rays is what the CPU reads (request_ahead.comp
// copies it into the entry), whichever ray won the entry: the same subdivisions every run.
void gv_request_ahead_(uint node, uint kind, float distance, uint levelsAhead) {
#ifndef GV_NO_FEEDBACK
    if ((gv_flags & GV_FRAME_FLAG_NO_FEEDBACK) != 0u) return;
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_REQUEST_STAMP, node, GV_NODE_COUNT_, return)
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_REQUEST_STAMP, kind, 2u, return)
    uint ahead = 0u;
    if (kind == GV_REQUEST_KIND_SUBDIVIDE) {
        ahead = min(levelsAhead, GV_REQUEST_AHEAD_MASK);
        uint stamp = ((gv_frame & GV_REQUEST_STAMP_FRAME_MASK) << 2u) | ahead;
        uint old = atomicMax(gv_request_stamps[2u * node], stamp);
        if ((old >> 2u) == (stamp >> 2u)) return;  // asked this frame already (the max now holds)
    } else if (atomicExchange(gv_request_stamps[2u * node + kind], gv_frame) == gv_frame) {
        return;
    }
    uint i = atomicAdd(gv_requests[0], 1u);
    if (i < gv_request_capacity) {  // beyond: counted as overflowed by the CPU (count - capacity)
        uint at = GV_REQUEST_HEADER_WORDS + i * GV_REQUEST_ENTRY_WORDS;
        GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_REQUEST, at + 1u, uint(gv_requests.length()), return)
        gv_requests[at] = node | (ahead << GV_REQUEST_AHEAD_SHIFT) | (kind << GV_REQUEST_KIND_SHIFT);
        gv_requests[at + 1u] = floatBitsToUint(distance);
    }
#endif
}

// Public: asks the CPU for a subdivision (GV_REQUEST_KIND_SUBDIVIDE) or a brick
// (GV_REQUEST_KIND_LOAD_BRICK) of `node`; `distance` feeds the nearest-first policy. The
// descents ask through gv_request_ahead_ with the levels their target lies below.
void gv_request(uint node, uint kind, float distance) { gv_request_ahead_(node, kind, distance, 0u); }

// Internal: no node (the descents' bookkeeping).
#define GV_INVALID_NODE_ 0xFFFFFFFFu

// Internal: the brick one level below the deepest one loaded on a descent's path, asked for beside
// the brick of the node the descent ends at when levels made ahead (gv::RenderOptions::levelsAhead)
// lie between them: bricks still arrive a level at a time from the coarse end, which is what a
// cache that cannot hold them all keeps (coarse-first service), and what the march's opacity (the
// ask-ahead rule) was drawn from. Without levels made ahead the two are the same node.
void gv_request_bridge_(uint node, float distance) { gv_request(node, GV_REQUEST_KIND_LOAD_BRICK, distance); }

// Result of a descent: the deepest node reached that contains the point, plus the deepest
// loaded brick on the path (what rays draw when the node's own data is missing: the nearest
// ancestor) and the loaded brick above it (the coarser level for blending).
struct GvDescent {
    uint node;
    uint level;
    vec3 boxMin;
    float boxSize;
    uvec2 words;        // node words of `node`
    uint slot;          // deepest loaded brick on the path, 0 = none
    uint slotLevel;
    vec3 slotMin;
    float slotSize;
    bool incomplete;    // something was missing here (a request was due, whether asked or not)
    uint parentSlot;    // loaded brick one level above `slot` (0 = none or not adjacent)
    vec3 parentMin;
    float parentSize;
    uint bridge;        // the first data node without a brick below `slot` on the path (0xFFFFFFFF: none)
};

// Internal: the usage stamps of a descent that ended at d. Only the deepest tile: the CPU cache
// manager closes "used" upwards (a used tile makes its ancestors used), so stamping every tile
// of every descent was redundant memory traffic (each ray repeats the upper levels on every
// descent). Only the bricks a ray draws from here: the deepest loaded one on the path and its
// blend partner one level above. The coarser bricks of the path are not drawn, and left
// unstamped they age in the LRU like any brick no ray reads; stamping every brick on the path
// (a load per level per descent) cost 5 % of a converged 1080p sphere frame on an H100 and 7 % of
// a fuzzy one (docs/performance.md, "Measured on the GPU machine").
void gv_touch_descent_(GvDescent d) {
    gv_touch_tile(d.node);
    if (d.slot != 0u) gv_touch_brick(d.slot);
    if (d.parentSlot != 0u) gv_touch_brick(d.parentSlot);
}

// Public: child index and box of the child of (boxMin, boxSize) containing p.
uint gv_child_of(vec3 p, inout vec3 boxMin, inout float boxSize) {
    boxSize /= float(GV_BRANCHING);
    uvec3 c = uvec3(clamp(ivec3(floor((p - boxMin) / boxSize)), ivec3(0), ivec3(int(GV_BRANCHING) - 1)));
    boxMin += vec3(c) * boxSize;
    return c.x + GV_BRANCHING * (c.y + GV_BRANCHING * c.z);
}

// Public: the state of a descent on entering the root, where gv_descend starts.
GvDescent gv_descent_at_root() {
    GvDescent d;
    d.node = GV_ROOT_NODE;
    d.level = 0u;
    d.boxMin = vec3(0.0);
    d.boxSize = 1.0;
    d.words = uvec2(0u);
    d.slot = 0u;
    d.slotLevel = 0u;
    d.slotMin = vec3(0.0);
    d.slotSize = 1.0;
    d.incomplete = false;
    d.parentSlot = 0u;
    d.parentMin = vec3(0.0);
    d.parentSize = 1.0;
    d.bridge = GV_INVALID_NODE_;
    return d;
}

// Public: descends towards `targetLevel` at tree-space point p from `start`, the state on
// entering some node on p's path (gv_descent_at_root(), or the `resume` of an earlier descent).
// With `ask`, it emits requests for what is missing (subdivision of the deepest node when it is
// too coarse, its brick, and the brick one level above it for blending). `resume` receives the
// state on entering the returned node's parent (level 0xFFFFFFFF when the descent did not leave
// `start`): a later descent whose point lies in that parent's box and whose target level is
// deeper may start there (gv_can_resume), and reads the same nodes below it, without the levels
// above (a short stack of depth one).
GvDescent gv_descend_from(GvDescent start, vec3 p, uint targetLevel, float distance, bool ask, out GvDescent resume) {
    GvDescent d = start;
    GvDescent entered = start;  // the state on entering d.node (its bridge too: a resumed descent
                                // asks for the bridge the levels above it found)
    resume = start;
    resume.level = 0xFFFFFFFFu;
    for (;;) {
        uvec2 w = gv_nodes[GV_BOUNDS_INDEX_(GV_BOUNDS_KIND_NODE, d.node, GV_NODE_COUNT_)];
        bool hasData = (w.x & GV_NODE_HAS_DATA_BIT) != 0u;
#ifdef GV_CHECK_BOUNDS
        // A brick slot out of range is no brick: neither sampled, stamped nor asked for.
        if (hasData && w.y != GV_NULL_SLOT && !gv_in_bounds_(GV_BOUNDS_KIND_BRICK_SLOT, w.y, GV_BRICK_COUNT)) hasData = false;
#endif
        if (hasData && w.y != GV_NULL_SLOT) {
            bool adjacent = d.slot != 0u && d.slotLevel + 1u == d.level;
            d.parentSlot = adjacent ? d.slot : 0u;
            d.parentMin = d.slotMin;
            d.parentSize = d.slotSize;
            d.slot = w.y;
            d.slotLevel = d.level;
            d.slotMin = d.boxMin;
            d.slotSize = d.boxSize;
            d.bridge = GV_INVALID_NODE_;
        } else if (hasData && d.level + 1u == targetLevel) {
            d.incomplete = true;
            if (ask) gv_request(d.node, GV_REQUEST_KIND_LOAD_BRICK, distance);  // the blend partner
        } else if (hasData && d.bridge == GV_INVALID_NODE_) {
            d.bridge = d.node;
        }
        if ((w.x & GV_NODE_CONSTANT_BIT) != 0u) {
            // Returning here rather than breaking to the shared tail: the two are equivalent,
            // yet with `break` llvmpipe's converged sphere took 17.3 samples/ray instead of
            // 12.1 (measured with --stats; cause not found, likely code generation).
            gv_touch_descent_(d);
            d.words = w;
            return d;
        }
        if (d.level >= targetLevel || (w.x & GV_NODE_TERMINAL_BIT) != 0u) break;
        uint child = w.x & GV_NODE_CHILD_MASK;
        GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_CHILD_TILE, child, GV_TILE_COUNT, break)  // out of range: a leaf here
        if (child == GV_NULL_TILE) {
            d.incomplete = true;
            if (ask) gv_request_ahead_(d.node, GV_REQUEST_KIND_SUBDIVIDE, distance, targetLevel - d.level - 1u);
            break;
        }
        resume = entered;
        d.node = child * GV_NODES_PER_TILE + gv_child_of(p, d.boxMin, d.boxSize);
        d.level += 1u;
        entered = d;
    }
    gv_touch_descent_(d);
    // Read again, not kept from the loop: kept in `d` through the loop, llvmpipe (Mesa 22.3)
    // returned d.words as (0, 0) after a `break` for some descents while feedback was on
    // (14 079 of them while a 96^2 sphere converged; none in a frozen frame, none for constant
    // nodes), so the brick request below was lost and the marcher took a data node for an
    // empty one: 914 bricks instead of 920. The node's line is in the cache already.
    d.words = gv_nodes[GV_BOUNDS_INDEX_(GV_BOUNDS_KIND_NODE, d.node, GV_NODE_COUNT_)];
    if ((d.words.x & GV_NODE_HAS_DATA_BIT) != 0u && d.words.y == GV_NULL_SLOT) {
        d.incomplete = true;
        if (ask) gv_request(d.node, GV_REQUEST_KIND_LOAD_BRICK, distance);
        if (ask && d.bridge != GV_INVALID_NODE_ && d.bridge != d.node) gv_request_bridge_(d.bridge, distance);
    }
    return d;
}

// Internal: N^level as a float, exactly (a node of `level` has side 1 / gv_level_scale_(level)):
// a power of two for octrees and 64-trees, a product of small integers otherwise (3^14 < 2^24).
float gv_level_scale_(uint level) {
    if ((GV_BRANCHING & (GV_BRANCHING - 1u)) == 0u) return ldexp(1.0, int(level) * findMSB(GV_BRANCHING));
    float scale = 1.0;
    for (uint l = 0u; l < level; ++l) scale *= float(GV_BRANCHING);
    return scale;
}

// Internal: 1 / gv_level_scale_(level), the side of a node of `level`: exact for powers of two
// (ldexp, no division whose rounding a software rasterizer may leave to a reciprocal estimate).
float gv_level_size_(uint level) {
    if ((GV_BRANCHING & (GV_BRANCHING - 1u)) == 0u) return ldexp(1.0, -int(level) * findMSB(GV_BRANCHING));
    return 1.0 / gv_level_scale_(level);
}

// Internal: integer node coordinates one level up (a node's parent holds its coordinates / N).
uvec3 gv_parent_coord_(uvec3 c) { return c / GV_BRANCHING; }

#ifndef GV_STACK_LEVELS
#define GV_STACK_LEVELS 24u  // > the deepest tree level (maxTreeDepth: 23 for 1-voxel octree bricks)
#endif
// The march's ancestor stack (GV_ANCESTOR_STACK): the node the last descent entered at each level.
// Private to one invocation, as a march is; valid within one march (nodes do not change during a
// frame), written only by gv_descend_int_ with `record`.
uint gv_stack_nodes_[GV_STACK_LEVELS];

// Internal: the descent of gv_descend in integer node coordinates, from `node` at `level` whose
// integer coordinates (tree-space box min times N^level) are `coord`: a child's coordinates are
// the parent's times N plus the digit of p, so a level costs a multiply, a floor and a clamp
// (no division, no box carried along), and the boxes are made once at the end. The same nodes as
// gv_descend_from for octrees and 64-trees (every box exact in binary); the child is clamped into
// the parent as gv_child_of clamps it. With `record`, the node entered at each level is kept in
// gv_stack_nodes_ (levels below `level` are left as they are: still the ancestors of p).
// The slot bookkeeping is gv_descend_from's (deepest loaded brick on the path read, the loaded
// one above it), read from the levels this descent reads only.
GvDescent gv_descend_int_(uint node, uint level, uvec3 coord, vec3 p, uint targetLevel, float distance, bool ask,
                          bool record) {
    GvDescent d;
    d.incomplete = false;
    d.slot = 0u;
    d.slotLevel = 0u;
    d.parentSlot = 0u;
    uint bridge = GV_INVALID_NODE_;  // the first brickless data node below the deepest loaded brick
    float scale = gv_level_scale_(level);
    for (;;) {
        if (record) gv_stack_nodes_[min(level, GV_STACK_LEVELS - 1u)] = node;
        uvec2 w = gv_nodes[GV_BOUNDS_INDEX_(GV_BOUNDS_KIND_NODE, node, GV_NODE_COUNT_)];
        bool hasData = (w.x & GV_NODE_HAS_DATA_BIT) != 0u;
#ifdef GV_CHECK_BOUNDS
        if (hasData && w.y != GV_NULL_SLOT && !gv_in_bounds_(GV_BOUNDS_KIND_BRICK_SLOT, w.y, GV_BRICK_COUNT)) hasData = false;
#endif
        if (hasData && w.y != GV_NULL_SLOT) {
            d.parentSlot = d.slot != 0u && d.slotLevel + 1u == level ? d.slot : 0u;
            d.slot = w.y;
            d.slotLevel = level;
            bridge = GV_INVALID_NODE_;
        } else if (hasData && level + 1u == targetLevel) {
            d.incomplete = true;
            if (ask) gv_request(node, GV_REQUEST_KIND_LOAD_BRICK, distance);  // the blend partner
        } else if (hasData && bridge == GV_INVALID_NODE_) {
            bridge = node;
        }
        if ((w.x & GV_NODE_CONSTANT_BIT) != 0u) break;
        if (level >= targetLevel || (w.x & GV_NODE_TERMINAL_BIT) != 0u) break;
        uint child = w.x & GV_NODE_CHILD_MASK;
        GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_CHILD_TILE, child, GV_TILE_COUNT, break)  // out of range: a leaf here
        if (child == GV_NULL_TILE) {
            d.incomplete = true;
            if (ask) gv_request_ahead_(node, GV_REQUEST_KIND_SUBDIVIDE, distance, targetLevel - level - 1u);
            break;
        }
        scale *= float(GV_BRANCHING);
        ivec3 first = ivec3(coord * GV_BRANCHING);
        ivec3 q = clamp(ivec3(floor(p * scale)), first, first + ivec3(int(GV_BRANCHING) - 1));
        uvec3 digit = uvec3(q - first);
        coord = uvec3(q);
        node = child * GV_NODES_PER_TILE + digit.x + GV_BRANCHING * (digit.y + GV_BRANCHING * digit.z);
        level += 1u;
    }
    d.node = node;
    d.level = level;
    d.boxSize = gv_level_size_(level);
    d.boxMin = vec3(coord) * d.boxSize;
    // The bricks' boxes, from the node's coordinates (usually the node itself and its parent).
    uvec3 slotCoord = coord;
    for (uint l = level; l > d.slotLevel; --l) slotCoord = gv_parent_coord_(slotCoord);
    d.slotSize = gv_level_size_(d.slotLevel);
    d.slotMin = vec3(slotCoord) * d.slotSize;
    d.parentSize = d.slotSize * float(GV_BRANCHING);
    d.parentMin = vec3(gv_parent_coord_(slotCoord)) * d.parentSize;
    gv_touch_descent_(d);
    // Read again, not kept from the loop: a word kept past the loop's `break` came out as (0, 0)
    // for some descents on llvmpipe (Mesa 22.3; see gv_descend_from), constant nodes included
    // (then marched as data: 1.4 % more descents at 96^2). The node's line is in the cache.
    d.words = gv_nodes[GV_BOUNDS_INDEX_(GV_BOUNDS_KIND_NODE, d.node, GV_NODE_COUNT_)];
    if ((d.words.x & GV_NODE_CONSTANT_BIT) == 0u && (d.words.x & GV_NODE_HAS_DATA_BIT) != 0u &&
        d.words.y == GV_NULL_SLOT) {
        d.incomplete = true;
        if (ask) gv_request(d.node, GV_REQUEST_KIND_LOAD_BRICK, distance);
        // Only below a brick found in the levels read: a descent started part-way down whose path
        // held none is made again from the root (GV_ANCESTOR_STACK), which finds the bridge above.
        if (ask && d.slot != 0u && bridge != GV_INVALID_NODE_ && bridge != d.node) gv_request_bridge_(bridge, distance);
    }
    d.bridge = bridge;
    return d;
}

// Public: descends from the root towards `targetLevel` at tree-space point p (see
// gv_descend_from; every node on the path is read, in integer coordinates: gv_descend_int_).
GvDescent gv_descend(vec3 p, uint targetLevel, float distance, bool ask) {
    return gv_descend_int_(GV_ROOT_NODE, 0u, uvec3(0u), p, targetLevel, distance, ask, false);
}

// Public: whether a later descent at p towards `targetLevel` may start from `resume` (see
// gv_descend_from): p inside its box and the target deeper than it. A resumed descent owes
// nothing to the levels above: they were read, stamped and asked for by the descent that left
// it, and only the level just above the target asks for a brick (the blend partner), which is
// at or below `resume` here; so its `incomplete` starts false.
bool gv_can_resume(GvDescent resume, vec3 p, uint targetLevel) {
    return resume.level < targetLevel && all(greaterThanEqual(p, resume.boxMin)) &&
           all(lessThan(p, resume.boxMin + vec3(resume.boxSize)));
}

// Internal: how far past a node's exit face a march steps (the exit at parameter tExit, point
// exitPoint). Deep nodes are smaller than the float spacing of tree coordinates times a safety
// factor (level 11 and below for coordinates near 1): the nudge must then follow the magnitude
// of the coordinates, or origin + t*dir rounds back into the box it left and the ray never
// advances. Two ulps of the largest of |p| and t at the exit (|origin| <= |p| + t): not
// 4 * 2^-23 * max(1, ...), which is 4.8e-7 for any camera in the cube, 4 voxels of level 20, and
// skipped the coverage ramp into constant interior nodes (dark specks of deep zooms,
// tests/gl/test_deep_zoom.cpp).
float gv_exit_nudge_(vec3 exitPoint, float tExit, float boxSize) {
    vec3 a = abs(exitPoint);
    float magnitude = max(max(a.x, a.y), max(a.z, abs(tExit)));
    float binade = uintBitsToFloat(floatBitsToUint(magnitude) & 0x7F800000u);  // 2^floor(log2): one AND
    return max(boxSize * 1e-4, 2.0 * 1.1920929e-7 * binade);
}

// Public: ray parameter where the ray leaves the box (ray origin o, inverse direction invDir).
float gv_box_exit(vec3 o, vec3 invDir, vec3 boxMin, float boxSize) {
    vec3 t1 = (boxMin - o) * invDir;
    vec3 t2 = (boxMin + vec3(boxSize) - o) * invDir;
    vec3 tFar = max(t1, t2);
    return min(tFar.x, min(tFar.y, tFar.z));
}

// Public: entry and exit parameters of the ray with the unit cube; exit < entry when missed.
vec2 gv_unit_cube_span(vec3 o, vec3 invDir) {
    vec3 t1 = (vec3(0.0) - o) * invDir;
    vec3 t2 = (vec3(1.0) - o) * invDir;
    vec3 tn = min(t1, t2), tf = max(t1, t2);
    return vec2(max(max(tn.x, tn.y), tn.z), min(min(tf.x, tf.y), tf.z));
}

#endif // GV_TRAVERSAL_GLSL
