// Applies the CPU's node updates (GV_OP_* of gv/layout.glsl): one invocation per op.
// See gv/layout.glsl for why one batch never writes one node word twice.
#include "gv/pools.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = GV_BINDING_JOBS) readonly buffer GvOps { uint gv_ops[]; };
uniform uint u_op_count;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_op_count) return;
    uint node = gv_ops[i * GV_OP_WORDS];
    uint op = gv_ops[i * GV_OP_WORDS + 1u];
    uint a = gv_ops[i * GV_OP_WORDS + 2u];
    uint b = gv_ops[i * GV_OP_WORDS + 3u];
    // Keep in step with applyNodeOp() in src/gv/volume.cpp (the mapped-pool path).
    if (op == GV_OP_SET_CHILD) gv_nodes[node].x = (gv_nodes[node].x & GV_NODE_FLAGS_MASK) | a;
    else if (op == GV_OP_SET_BRICK) gv_nodes[node].y = a;
    else if (op == GV_OP_SET_NODE) gv_nodes[node] = uvec2(a, b);
    else if (op == GV_OP_MAKE_CONSTANT)
        gv_nodes[node] = uvec2((gv_nodes[node].x & GV_NODE_CHILD_MASK) | GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT, a);
}
