#include "gv/producer.hpp"

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace gv {

uint32_t packUnorm4x8(const glm::vec4& v) {
    // Same rounding as GLSL packUnorm4x8: round(clamp(c, 0, 1) * 255).
    uint32_t w = 0;
    for (int i = 0; i < 4; ++i) {
        const float c = std::clamp(v[i], 0.0f, 1.0f);
        w |= uint32_t(std::lround(c * 255.0f)) << (8 * i);
    }
    return w;
}

glm::vec4 unpackUnorm4x8(uint32_t w) {
    return glm::vec4(float(w & 255u), float((w >> 8) & 255u), float((w >> 16) & 255u), float(w >> 24)) / 255.0f;
}

uint32_t packVoxel(ChannelFormat format, const glm::vec4& v) {
    switch (format) {
    case ChannelFormat::RGBA8: return gv::packUnorm4x8(v);
    case ChannelFormat::R32F: {
        uint32_t w;
        std::memcpy(&w, &v.x, 4);
        return w;
    }
    case ChannelFormat::R16F: return glm::packHalf1x16(v.x);
    }
    return 0;
}

BrickVoxels::BrickVoxels(const TreeLayout& layout, const NodeBox& box, uint32_t* const channelWords[])
    : layout_(layout), box_(box), side_(layout.brickSide), border_(layout.desc.brickBorder),
      voxelSize_(box.size / float(layout.desc.brickSize)) {
    for (uint32_t c = 0; c < layout::GV_MAX_CHANNELS; ++c) words_[c] = c < layout.channelCount ? channelWords[c] : nullptr;
}

void BrickVoxels::set(uint32_t c, uint32_t x, uint32_t y, uint32_t z, const glm::vec4& v) {
    const uint32_t voxel = x + side_ * (y + side_ * z);
    const ChannelFormat format = layout_.desc.channels[c].format;
    if (format == ChannelFormat::R16F) {
        uint32_t& w = words_[c][voxel >> 1];
        const uint32_t half = glm::packHalf1x16(v.x);
        w = (voxel & 1u) ? (w & 0x0000FFFFu) | (half << 16) : (w & 0xFFFF0000u) | half;
    } else {
        words_[c][voxel] = packVoxel(format, v);
    }
}

uint32_t BrickVoxels::word(uint32_t c, uint32_t voxel) const {
    if (layout_.desc.channels[c].format == ChannelFormat::R16F) {
        const uint32_t w = words_[c][voxel >> 1];
        return (voxel & 1u) ? w >> 16 : w & 0xFFFFu;
    }
    return words_[c][voxel];
}

} // namespace gv
