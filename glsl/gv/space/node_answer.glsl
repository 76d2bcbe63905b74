// A gv::Space producer's node answer turned into node words, written once for both sides: the
// GPU producer pass (gv/space/produce.comp) and CPU producers (gv::Space, src/gv/space.cpp)
// compute them with this same function. C++ includes it inside namespace gv::layout after
// gv/node_words.glsl. Answers: GV_ANSWER_EMPTY, or GV_ANSWER_DATA (with GV_ANSWER_TERMINAL_FLAG
// for a leaf) and either GV_SPACE_ANSWER_NO_BRICK (an interior node without a brick) or the
// brick type `type << GV_SPACE_ANSWER_TYPE_SHIFT`.
#ifndef GV_SPACE_NODE_ANSWER_GLSL
#define GV_SPACE_NODE_ANSWER_GLSL

#include "gv/node_words.glsl"

#ifdef __cplusplus
#define GV_FUNC inline
#define GV_OUT(type) type&
#else
#define GV_FUNC
#define GV_OUT(type) inout type
#endif

GV_FUNC void gv_space_node_words_for_answer(uint answer, uint level, uint maxDepth, GV_OUT(uint) childWord,
                                            GV_OUT(uint) dataWord) {
    gv_node_words_for_answer(answer & 7u, 0u, level, maxDepth, childWord, dataWord);
    if ((childWord & GV_NODE_HAS_DATA_BIT) == 0u) return;
    if ((answer & GV_SPACE_ANSWER_NO_BRICK) != 0u) {
        // An interior node without a brick; at the deepest level it could never show anything,
        // so it is empty there.
        if ((childWord & GV_NODE_TERMINAL_BIT) != 0u) {
            childWord = GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT;
            dataWord = 0u;
        } else {
            childWord &= ~GV_NODE_HAS_DATA_BIT;
        }
    } else {
        dataWord = ((answer >> GV_SPACE_ANSWER_TYPE_SHIFT) & 7u) << GV_SPACE_TYPE_SHIFT;
    }
}

#undef GV_FUNC
#undef GV_OUT

#endif // GV_SPACE_NODE_ANSWER_GLSL
