// C++ mirror of the GvFrame uniform block (glsl/gv/frame.glsl, std140): both expand the member
// list of gv/frame_fields.glsl, which says what each member holds.
#pragma once

#include "gv/layout.hpp"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>

namespace gv {

struct FrameUniforms {
    // The list's GLSL type names, for C++ (no data: the layout is the members' alone).
    using mat4 = glm::mat4;
    using vec4 = glm::vec4;
    using uvec4 = glm::uvec4;
    using uint = uint32_t;
    static constexpr uint32_t GV_MAX_CLIP_PLANES = layout::GV_MAX_CLIP_PLANES;

#define GV_FRAME_FIELD(type, glslName, cppName) type cppName;
#define GV_FRAME_ARRAY(type, glslName, cppName, count) type cppName[count];
#include "gv/frame_fields.glsl"
#undef GV_FRAME_FIELD
#undef GV_FRAME_ARRAY
};

// What the std140 rules give for the list as ordered there: a member added in the wrong place
// (or a vec3) breaks this first, before the GL test compares every offset.
static_assert(sizeof(FrameUniforms) == 592, "GvFrame is 592 bytes in std140");
static_assert(offsetof(FrameUniforms, flags) == 172, "std140 offset of gv_flags (Volume::closeFrameBlock writes it alone)");

} // namespace gv
