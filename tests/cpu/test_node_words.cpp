// gv/node_words.glsl, the node-word rules that the kernels and the CPU share: each op writes what
// gv/layout.glsl says, and the bounds check names the first index out of range.
#include "gv/node_words.hpp"

#include <doctest/doctest.h>

using namespace gv::layout;

TEST_CASE("node words: each node op writes its own word and keeps the rest") {
    const uint32_t child = 7u | GV_NODE_HAS_DATA_BIT, data = 42u;
    uint32_t x = child, y = data;
    gv_apply_node_op(GV_OP_SET_CHILD, 9u, 0u, x, y);
    CHECK(x == (9u | GV_NODE_HAS_DATA_BIT));  // flags kept
    CHECK(y == data);
    CHECK_FALSE(gv_node_op_writes_data_word(GV_OP_SET_CHILD));

    x = child, y = data;
    gv_apply_node_op(GV_OP_SET_BRICK, 5u, 0u, x, y);
    CHECK(x == child);
    CHECK(y == 5u);
    CHECK_FALSE(gv_node_op_writes_child_word(GV_OP_SET_BRICK));

    gv_apply_node_op(GV_OP_SET_NODE, 3u | GV_NODE_TERMINAL_BIT, 11u, x, y);
    CHECK(x == (3u | GV_NODE_TERMINAL_BIT));
    CHECK(y == 11u);

    x = 12u | GV_NODE_HAS_DATA_BIT, y = 6u;
    gv_apply_node_op(GV_OP_MAKE_CONSTANT, 0xAABBCCDDu, 0u, x, y);
    CHECK(x == (12u | GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT));  // children kept, HAS_DATA gone
    CHECK(y == 0xAABBCCDDu);
    CHECK(gv_node_op_writes_child_word(GV_OP_MAKE_CONSTANT));
    CHECK(gv_node_op_writes_data_word(GV_OP_MAKE_CONSTANT));

    // An op outside the encoding (a corrupt op buffer) changes and writes nothing: the GPU stores
    // back only the words an op writes, and a concurrent op of the batch may own the other.
    x = child, y = data;
    gv_apply_node_op(GV_OP_MAKE_CONSTANT + 1u, 1u, 2u, x, y);
    CHECK(x == child);
    CHECK(y == data);
    CHECK_FALSE(gv_node_op_writes_child_word(GV_OP_MAKE_CONSTANT + 1u));
    CHECK_FALSE(gv_node_op_writes_data_word(GV_OP_MAKE_CONSTANT + 1u));
}

TEST_CASE("node words: oracle answers become the words of a fresh node") {
    uint32_t x = 1u, y = 1u;
    gv_node_words_for_answer(GV_ANSWER_DATA, 0u, 3u, 8u, x, y);
    CHECK(x == GV_NODE_HAS_DATA_BIT);
    CHECK(y == GV_NULL_SLOT);
    gv_node_words_for_answer(GV_ANSWER_DATA, 0u, 8u, 8u, x, y);  // at the tree's depth
    CHECK(x == (GV_NODE_HAS_DATA_BIT | GV_NODE_TERMINAL_BIT));
    gv_node_words_for_answer(GV_ANSWER_DATA | GV_ANSWER_TERMINAL_FLAG, 0u, 2u, 8u, x, y);
    CHECK(x == (GV_NODE_HAS_DATA_BIT | GV_NODE_TERMINAL_BIT));
    gv_node_words_for_answer(GV_ANSWER_CONSTANT, 77u, 2u, 8u, x, y);
    CHECK(x == (GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT));
    CHECK(y == 77u);
    gv_node_words_for_answer(GV_ANSWER_EMPTY, 77u, 2u, 8u, x, y);
    CHECK(y == 0u);  // empty: a constant of nothing, whatever value came with it
    CHECK(gv_answer_kind(3u) == GV_ANSWER_DATA);  // outside the encoding: never hides anything
}

TEST_CASE("node words: the bounds check names the first index a node op puts out of range") {
    const uint32_t nodes = 64, tiles = 8, bricks = 10;
    uint32_t value = 0, limit = 0;
    CHECK(gv_node_op_bad_index(63u, GV_OP_SET_CHILD, 7u, 0u, nodes, tiles, bricks, value, limit) == GV_BOUNDS_KIND_NONE);
    CHECK(gv_node_op_bad_index(64u, GV_OP_SET_BRICK, 1u, 0u, nodes, tiles, bricks, value, limit) == GV_BOUNDS_KIND_NODE);
    CHECK(value == 64u);
    CHECK(limit == nodes);
    CHECK(gv_node_op_bad_index(1u, GV_OP_SET_CHILD, 8u, 0u, nodes, tiles, bricks, value, limit) == GV_BOUNDS_KIND_CHILD_TILE);
    CHECK(value == 8u);
    CHECK(gv_node_op_bad_index(1u, GV_OP_SET_BRICK, 10u, 0u, nodes, tiles, bricks, value, limit) == GV_BOUNDS_KIND_BRICK_SLOT);
    CHECK(limit == bricks);
    // SET_NODE: the child bits of a whole word, and the slot only where the word says HAS_DATA.
    CHECK(gv_node_op_bad_index(1u, GV_OP_SET_NODE, 7u | GV_NODE_TERMINAL_BIT, 99u, nodes, tiles, bricks, value, limit) ==
          GV_BOUNDS_KIND_NONE);
    CHECK(gv_node_op_bad_index(1u, GV_OP_SET_NODE, GV_NODE_HAS_DATA_BIT, 99u, nodes, tiles, bricks, value, limit) ==
          GV_BOUNDS_KIND_BRICK_SLOT);
    CHECK(value == 99u);
    CHECK(gv_node_op_bad_index(1u, GV_OP_MAKE_CONSTANT, 0xFFFFFFFFu, 0u, nodes, tiles, bricks, value, limit) ==
          GV_BOUNDS_KIND_NONE);  // a packed value, no index
}
