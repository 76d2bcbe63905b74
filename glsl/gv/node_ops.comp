// Applies the CPU's node updates (GV_OP_* of gv/layout.glsl): one invocation per op.
// See gv/layout.glsl for why one batch never writes one node word twice.
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_NODE_OPS
#include "gv/pools.glsl"
#include "gv/node_words.glsl"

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
    // The check Volume::hostOpInBounds makes on a mapped pool (gv/node_words.glsl): out of range,
    // the op is skipped.
    uint value, limit;
    uint bad = gv_node_op_bad_index(node, op, a, b, GV_NODE_COUNT_, GV_TILE_COUNT, GV_BRICK_COUNT, value, limit);
    if (bad != GV_BOUNDS_KIND_NONE) gv_bounds_note_(bad, value, limit);
    gv_bounds_flush();
    if (bad != GV_BOUNDS_KIND_NONE) return;
#endif
    // The words the op writes and no other: another op of this batch may write the node's other word.
    uint childWord = gv_nodes[node].x, dataWord = gv_nodes[node].y;
    gv_apply_node_op(op, a, b, childWord, dataWord);
    if (gv_node_op_writes_child_word(op)) gv_nodes[node].x = childWord;
    if (gv_node_op_writes_data_word(op)) gv_nodes[node].y = dataWord;
}
