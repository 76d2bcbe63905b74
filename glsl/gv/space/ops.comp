// Applies the cache's node updates to a gv::Space's node pool: one invocation per op
// (GV_OP_WORDS words: node, op, a, b). SET_CHILD is the voxel trees' (gv/node_words.glsl);
// SET_BRICK sets the slot and keeps the brick type bits (GV_SPACE_TYPE_SHIFT), which the
// producer's node answer wrote and the brick's next load needs.
#include "gv/space/space.glsl"
#include "gv/node_words.glsl"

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
    if (node >= GV_SPACE_TILE_COUNT * GV_SPACE_NODES_PER_TILE) return;
    uint childWord = gv_nodes[node].x, dataWord = gv_nodes[node].y;
    if (op == GV_OP_SET_BRICK) {
        gv_nodes[node].y = (dataWord & ~GV_SPACE_SLOT_MASK) | (a & GV_SPACE_SLOT_MASK);
        return;
    }
    gv_apply_node_op(op, a, b, childWord, dataWord);
    if (gv_node_op_writes_child_word(op)) gv_nodes[node].x = childWord;
    if (gv_node_op_writes_data_word(op)) gv_nodes[node].y = dataWord;
}
