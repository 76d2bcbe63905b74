// Reading the parent's brick from a GPU brick producer ("inheritance": each level
// refines what the coarser level stored instead of recomputing it).
//
// In gv_produce_voxel, the node being produced is gv_brick_box_min / gv_brick_box_size:
//   GvParentBrick parent = gv_find_parent_brick(gv_brick_box_min, gv_brick_box_size, level);
//   float inherited = parent.slot != 0u ? gv_sample_parent(parent, 0u, p).r : afresh(p);
// Include it from a GpuProducer's GLSL and return true from GpuProducer::readsParentBrick():
// the library then produces the bricks of one round level by level, with a memory barrier
// between levels, so a parent produced in the same round is complete before its children read
// it. A parent that is not resident (never loaded, evicted, or found uniform and freed) is
// reported as missing: the producer must then compute the value afresh, and its result should
// agree with the inherited one up to the parent's interpolation error.
#ifndef GV_PARENT_GLSL
#define GV_PARENT_GLSL

#include "gv/brick.glsl"

struct GvParentBrick {
    uint slot;      // 0 = not resident
    vec3 boxMin;    // tree-space box of the parent node
    float boxSize;
};

// Public: the brick of the parent of the level-`level` node whose box starts at `boxMin`.
// Walks the node pool from the root without stamping usage or asking for anything.
GvParentBrick gv_find_parent_brick(vec3 boxMin, float boxSize, uint level) {
    GvParentBrick r;
    r.slot = 0u;
    r.boxMin = vec3(0.0);
    r.boxSize = 1.0;
    if (level == 0u) return r;
    vec3 centre = boxMin + 0.5 * boxSize;
    uint node = GV_ROOT_NODE;
    for (uint l = 0u; l + 1u < level; ++l) {
        uint tile = gv_nodes[node].x & GV_NODE_CHILD_MASK;
        GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_CHILD_TILE, tile, GV_TILE_COUNT, return r)  // out of range: no parent brick
        if (tile == GV_NULL_TILE) return r;
        float childSize = r.boxSize / float(GV_BRANCHING);
        uvec3 c = uvec3(clamp(floor((centre - r.boxMin) / childSize), vec3(0.0), vec3(float(GV_BRANCHING - 1u))));
        node = tile * GV_NODES_PER_TILE + c.x + GV_BRANCHING * (c.y + GV_BRANCHING * c.z);
        r.boxMin += vec3(c) * childSize;
        r.boxSize = childSize;
    }
    uvec2 words = gv_nodes[node];
    if ((words.x & GV_NODE_HAS_DATA_BIT) != 0u && (words.x & GV_NODE_CONSTANT_BIT) == 0u) r.slot = words.y;
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_BRICK_SLOT, r.slot, GV_BRICK_COUNT, r.slot = GV_NULL_SLOT)  // missing: computed afresh
    return r;
}

// Public: trilinear sample of the parent brick's `channel` at tree-space point p (p inside the
// child's brick, border included, lies inside the parent's box or its border).
vec4 gv_sample_parent(GvParentBrick parent, uint channel, vec3 p) {
    return gv_sample_brick(channel, parent.slot, gv_brick_coord(p, parent.boxMin, parent.boxSize));
}

#endif // GV_PARENT_GLSL
