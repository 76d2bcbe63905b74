// The producer checking mode (VolumeDesc::validateProducers; internal to the producer passes).
//
// The rule it checks (docs/architecture.md, "Constant and empty nodes"): an answer CONSTANT(v)
// at level L means the producer's brick of that node at level L holds v in channel 0 at every
// voxel, border included; EMPTY means that brick is empty, and so are the voxels of the
// parent's brick (level L - 1) that trilinear samples inside the node read, because the
// renderer skips empty nodes without the level blend (cone_march.glsl). Empty is alpha 0 for
// RGBA8 and a zero word for R16F / R32F, what the renderer skips. Trees whose shading hook
// decides opacity (ShadingDesc::hookShades) define GV_VALIDATE_CONSTANTS_ONLY: what is empty is
// then the hook's to say, and only constant answers are checked. Uniformly empty bricks need no
// check: produce_brick.comp keeps them as bricks where the parent's brick is not empty.
#ifndef GV_VALIDATE_GLSL
#define GV_VALIDATE_GLSL

#include "gv/empty_rule.glsl"

layout(std430, binding = GV_BINDING_VALIDATION) buffer GvValidation { uint gv_validation[]; };

// Internal: records an inconsistency; the first one found keeps its details.
void gv_validate_record_(uint node, uint level, uint answer, uint expected, uint found, bool atParent, vec3 where) {
    atomicAdd(gv_validation[GV_VALIDATION_INCONSISTENT], 1u);
    if (atomicCompSwap(gv_validation[GV_VALIDATION_CLAIMED], 0u, 1u) != 0u) return;
    gv_validation[GV_VALIDATION_NODE] = node;
    gv_validation[GV_VALIDATION_LEVEL] = level;
    gv_validation[GV_VALIDATION_ANSWER] = answer;
    gv_validation[GV_VALIDATION_EXPECTED] = expected;
    gv_validation[GV_VALIDATION_FOUND] = found;
    gv_validation[GV_VALIDATION_AT_PARENT] = atParent ? 1u : 0u;
    gv_validation[GV_VALIDATION_POSITION] = floatBitsToUint(where.x);
    gv_validation[GV_VALIDATION_POSITION + 1u] = floatBitsToUint(where.y);
    gv_validation[GV_VALIDATION_POSITION + 2u] = floatBitsToUint(where.z);
}

// Internal: the voxels of the level-`level` brick of the node at (gridMin, gridSize) whose
// centres lie within `reach` (per axis, open) of the box (boxMin, boxSize) must all be
// `expected` (or empty, when `empty`). Returns false at the first that is not, with its word
// and centre.
bool gv_validate_brick_(vec3 gridMin, float gridSize, uint level, vec3 boxMin, float boxSize, float reach,
                        uint expected, bool empty, out uint found, out vec3 where) {
    gv_brick_box_min = gridMin;
    gv_brick_box_size = gridSize;
    for (uint i = 0u; i < GV_BRICK_VOXELS; ++i)
        if (!gv_voxel_holds_(i, gridMin, gridSize, level, boxMin, boxSize, reach, expected, empty, found, where)) return false;
    found = expected;
    where = vec3(0.0);
    return true;
}

// Internal: checks an empty or constant answer for node `node` (box, level) whose parent box
// starts at parentMin.
void gv_validate_answer(uint node, uint level, uint answer, uint expected, vec3 boxMin, float boxSize, vec3 parentMin) {
    bool empty = answer == GV_ANSWER_EMPTY || gv_empty_word_(expected);
#ifdef GV_VALIDATE_CONSTANTS_ONLY
    if (empty) return;
#endif
    atomicAdd(gv_validation[GV_VALIDATION_CHECKED], 1u);
    uint found;
    vec3 where;
    if (!gv_validate_brick_(boxMin, boxSize, level, boxMin, boxSize, 1e30, expected, empty, found, where)) {
        gv_validate_record_(node, level, answer, expected, found, false, where);
        return;
    }
    if (!empty || level == 0u) return;
    float parentSize = boxSize * float(GV_BRANCHING);
    // Trilinear samples in the node read the parent's voxels up to one parent voxel away.
    if (!gv_validate_brick_(parentMin, parentSize, level - 1u, boxMin, boxSize, parentSize / float(GV_BRICK_SIZE),
                            expected, true, found, where))
        gv_validate_record_(node, level, answer, expected, found, true, where);
}

#endif // GV_VALIDATE_GLSL
