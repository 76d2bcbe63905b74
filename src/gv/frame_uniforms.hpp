// C++ mirror of the GvFrame uniform block in glsl/gv/frame.glsl (std140 layout).
#pragma once

#include "gv/layout.hpp"

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>

namespace gv {

struct FrameUniforms {
    glm::mat4 treeFromNdc;       // 64 bytes, offset 0
    glm::mat4 clipFromTree;      // 64 bytes, offset 64
    glm::vec4 viewport;          // 16 bytes, offset 128
    glm::vec4 lightDir;          // 16 bytes, offset 144 (w = ambient)
    uint32_t frame;              // 4 bytes, offset 160
    uint32_t maxDepth;           // 4 bytes, offset 164
    uint32_t requestCapacity;    // 4 bytes, offset 168
    uint32_t flags;              // 4 bytes, offset 172
    float opacityThreshold;      // 4 bytes, offset 176
    float lodBias;               // 4 bytes, offset 180
    float stepFactor;            // 4 bytes, offset 184
    float apertureScale;         // 4 bytes, offset 188
    glm::vec4 shading;           // 16 bytes, offset 192 (specular, exponent, -, -)
    glm::vec4 transfer;          // 16 bytes, offset 208 (domain min, 1/range, opacity length, -)
    glm::uvec4 clipInfo;         // 16 bytes, offset 224 (x: planes in use)
    glm::vec4 clipPlanes[layout::GV_MAX_CLIP_PLANES];  // 96 bytes, offset 240 (world space, cut where > 0)
    glm::mat4 worldFromTree;     // 64 bytes, offset 336 (the camera's model)
    glm::mat4 normalFromTree;    // 64 bytes, offset 400 (inverse transpose of its 3x3)
    glm::uvec4 definesCheck;     // 16 bytes, offset 464 (x: GV_DEFINES_HASH of the volume)
};

static_assert(sizeof(FrameUniforms) == 480, "GvFrame is 480 bytes in std140");
static_assert(offsetof(FrameUniforms, definesCheck) == 464, "std140 offset of gv_defines_check");
static_assert(offsetof(FrameUniforms, worldFromTree) == 336, "std140 offset of gv_world_from_tree");
static_assert(offsetof(FrameUniforms, clipInfo) == 224, "std140 offset of gv_clip_info");
static_assert(offsetof(FrameUniforms, clipPlanes) == 240, "std140 offset of gv_clip_planes");
static_assert(offsetof(FrameUniforms, viewport) == 128, "std140 offset of gv_viewport");
static_assert(offsetof(FrameUniforms, frame) == 160, "std140 offset of gv_frame");
static_assert(offsetof(FrameUniforms, apertureScale) == 188, "std140 offset of gv_aperture_scale");
static_assert(offsetof(FrameUniforms, transfer) == 208, "std140 offset of gv_transfer");

} // namespace gv
