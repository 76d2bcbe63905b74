// Applies the CPU's node updates (GV_OP_* of gv/layout.glsl): one invocation per op.
// See gv/layout.glsl for why one batch never writes one node word twice.
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_NODE_OPS
#include "gv/pools.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = GV_BINDING_JOBS) readonly buffer GvOps { uint gv_ops[]; };
uniform uint u_op_count;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_op_count) return;
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_JOB, i * GV_OP_WORDS + 3u, uint(gv_ops.length()))
    uint node = gv_ops[i * GV_OP_WORDS];
    uint op = gv_ops[i * GV_OP_WORDS + 1u];
    uint a = gv_ops[i * GV_OP_WORDS + 2u];
    uint b = gv_ops[i * GV_OP_WORDS + 3u];
#ifdef GV_CHECK_BOUNDS
    // Keep in step with Volume::hostOpInBounds (src/gv/volume.cpp): an op out of range is skipped.
    bool inBounds = gv_in_bounds_(GV_BOUNDS_KIND_NODE, node, GV_NODE_COUNT_);
    if (inBounds && op == GV_OP_SET_CHILD) inBounds = gv_in_bounds_(GV_BOUNDS_KIND_CHILD_TILE, a, GV_TILE_COUNT);
    if (inBounds && op == GV_OP_SET_BRICK) inBounds = gv_in_bounds_(GV_BOUNDS_KIND_BRICK_SLOT, a, GV_BRICK_COUNT);
    if (inBounds && op == GV_OP_SET_NODE) inBounds = gv_in_bounds_(GV_BOUNDS_KIND_CHILD_TILE, a & GV_NODE_CHILD_MASK, GV_TILE_COUNT);
    if (inBounds && op == GV_OP_SET_NODE && (a & GV_NODE_HAS_DATA_BIT) != 0u)
        inBounds = gv_in_bounds_(GV_BOUNDS_KIND_BRICK_SLOT, b, GV_BRICK_COUNT);
    gv_bounds_flush();
    if (!inBounds) return;
#endif
    // Keep in step with applyNodeOp() in src/gv/volume.cpp (the mapped-pool path).
    if (op == GV_OP_SET_CHILD) gv_nodes[node].x = (gv_nodes[node].x & GV_NODE_FLAGS_MASK) | a;
    else if (op == GV_OP_SET_BRICK) gv_nodes[node].y = a;
    else if (op == GV_OP_SET_NODE) gv_nodes[node] = uvec2(a, b);
    else if (op == GV_OP_MAKE_CONSTANT)
        gv_nodes[node] = uvec2((gv_nodes[node].x & GV_NODE_CHILD_MASK) | GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT, a);
}
