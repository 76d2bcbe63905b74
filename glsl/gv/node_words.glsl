// How node words change, written once for both sides: the GPU (produce_nodes.comp,
// produce_brick.comp, node_ops.comp) and the CPU (gv::Volume on a mapped pool, where it writes
// node words itself, and the root's first words) compute them with these same functions, so
// that they agree by construction. GLSL includes this file; C++ includes it through
// src/gv/node_words.hpp, inside namespace gv::layout. Only the subset of GLSL that is also C++
// is used (no vector types; out parameters through GV_OUT).
#ifndef GV_NODE_WORDS_GLSL
#define GV_NODE_WORDS_GLSL

#include "gv/layout.glsl"

#ifdef __cplusplus
#define GV_FUNC inline
#define GV_OUT(type) type&
#else
#define GV_FUNC
#define GV_OUT(type) inout type  // inout, not out: some callers keep a word the op leaves alone
#endif

// The words of a fresh node from its oracle answer (GV_ANSWER_EMPTY / CONSTANT / DATA, DATA
// possibly with GV_ANSWER_TERMINAL_FLAG) at `level`: data nodes wait for their brick (null slot)
// and are terminal at the tree's depth; empty and constant nodes are terminal leaves, the
// constant's value in the data word. An answer outside the encoding (kind 3) counts as DATA,
// the answer that never hides anything.
GV_FUNC uint gv_answer_kind(uint answer) { return answer % 4u < GV_ANSWER_DATA ? answer % 4u : GV_ANSWER_DATA; }
GV_FUNC void gv_node_words_for_answer(uint answer, uint constantValue, uint level, uint maxDepth,
                                      GV_OUT(uint) childWord, GV_OUT(uint) dataWord) {
    uint kind = gv_answer_kind(answer);
    if (kind == GV_ANSWER_DATA) {
        bool terminal = (answer & GV_ANSWER_TERMINAL_FLAG) != 0u || level >= maxDepth;
        childWord = GV_NODE_HAS_DATA_BIT | (terminal ? GV_NODE_TERMINAL_BIT : 0u);
        dataWord = GV_NULL_SLOT;
    } else {
        childWord = GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT;
        dataWord = kind == GV_ANSWER_CONSTANT ? constantValue : 0u;
    }
}

// A node op (GV_OP_*, operands a and b) applied to a node's words. Each op writes only the
// words below say (a batch may hold a SET_CHILD and a SET_BRICK of one node, run concurrently
// on the GPU): store back only those.
// An op outside the encoding (a corrupt op buffer) writes nothing.
GV_FUNC bool gv_node_op_writes_child_word(uint op) {
    return op == GV_OP_SET_CHILD || op == GV_OP_SET_NODE || op == GV_OP_MAKE_CONSTANT;
}
GV_FUNC bool gv_node_op_writes_data_word(uint op) {
    return op == GV_OP_SET_BRICK || op == GV_OP_SET_NODE || op == GV_OP_MAKE_CONSTANT;
}
GV_FUNC void gv_apply_node_op(uint op, uint a, uint b, GV_OUT(uint) childWord, GV_OUT(uint) dataWord) {
    if (op == GV_OP_SET_CHILD) {
        childWord = (childWord & GV_NODE_FLAGS_MASK) | a;
    } else if (op == GV_OP_SET_BRICK) {
        dataWord = a;
    } else if (op == GV_OP_SET_NODE) {
        childWord = a;
        dataWord = b;
    } else if (op == GV_OP_MAKE_CONSTANT) {  // the brick was uniform: a leaf of value a, children kept
        childWord = (childWord & GV_NODE_CHILD_MASK) | GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT;
        dataWord = a;
    }
}

// The first index a node op names outside its pool (GV_CHECK_BOUNDS and the CPU's checking
// mode): its GV_BOUNDS_KIND_* with the value and the limit it broke (valid values are < limit);
// GV_BOUNDS_KIND_NONE when the node, child tile and brick slot it writes are all in range. An op
// out of range is skipped.
GV_FUNC uint gv_node_op_bad_index(uint node, uint op, uint a, uint b, uint nodeCount, uint tileCount,
                                  uint brickCount, GV_OUT(uint) value, GV_OUT(uint) limit) {
    value = 0u;
    limit = 0u;
    if (node >= nodeCount) {
        value = node;
        limit = nodeCount;
        return GV_BOUNDS_KIND_NODE;
    }
    // SET_CHILD's operand is the child bits alone; SET_NODE's is a whole child word.
    uint tile = op == GV_OP_SET_CHILD ? a : (a & GV_NODE_CHILD_MASK);
    if ((op == GV_OP_SET_CHILD || op == GV_OP_SET_NODE) && tile >= tileCount) {
        value = tile;
        limit = tileCount;
        return GV_BOUNDS_KIND_CHILD_TILE;
    }
    uint slot = op == GV_OP_SET_BRICK ? a : b;
    bool namesSlot = op == GV_OP_SET_BRICK || (op == GV_OP_SET_NODE && (a & GV_NODE_HAS_DATA_BIT) != 0u);
    if (namesSlot && slot >= brickCount) {
        value = slot;
        limit = brickCount;
        return GV_BOUNDS_KIND_BRICK_SLOT;
    }
    return GV_BOUNDS_KIND_NONE;
}

#undef GV_FUNC
#undef GV_OUT

#endif // GV_NODE_WORDS_GLSL
