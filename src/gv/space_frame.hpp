// C++ mirror of the GigaSpace frame block GvSpaceFrame (std140): the member list of
// glsl/gv/space/frame_fields.glsl, expanded here and in gv/space/space.glsl. Internal (gv::Space
// and the layout test), not installed.
#pragma once

#include "gv/layout.hpp"

#include <glm/glm.hpp>

#include <cstdint>

namespace gv {

struct SpaceFrameUniforms {
    using dvec4 = glm::dvec4;
    using vec4 = glm::vec4;
    using uvec4 = glm::uvec4;
    using uint = uint32_t;
    static constexpr uint32_t GV_SPACE_CHAIN_LEVELS = layout::GV_SPACE_CHAIN_LEVELS;
#define GV_FRAME_FIELD(type, glslName, cppName) type cppName;
#define GV_FRAME_ARRAY(type, glslName, cppName, count) type cppName[count];
#include "gv/space/frame_fields.glsl"
#undef GV_FRAME_FIELD
#undef GV_FRAME_ARRAY
};
static_assert(sizeof(SpaceFrameUniforms) == 1728, "GvSpaceFrame is 1728 bytes in std140");
static_assert(sizeof(SpaceFrameUniforms) % 32 == 0, "a multiple of the dvec4 alignment");

} // namespace gv
