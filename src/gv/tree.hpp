// Run-time description of a tree and its pools (docs/architecture.md, "Data layout" and "Pool
// placement").
//
// Default configuration: an octree (N = 2) with 8^3 bricks and a 1-voxel border, channels
// RGBA8 "color" (premultiplied) + RGBA8 "normal", max depth 10 (8192^3 virtual voxels),
// 8 MiB of node pool, 64 MiB of brick pool, a 2048-brick staging ring, placement chosen for the
// driver. A 512^2 view of an opaque surface needs ~25k bricks (200 MiB at 2 RGBA8 channels).
#pragma once

#include "gv/gl/defines.hpp"
#include "gv/layout.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gv {

enum class ChannelFormat : uint32_t {
    RGBA8 = layout::GV_FORMAT_RGBA8,
    R32F = layout::GV_FORMAT_R32F,
    R16F = layout::GV_FORMAT_R16F,
};

struct ChannelDesc {
    ChannelFormat format = ChannelFormat::RGBA8;
    std::string name;
};

// Where the pools the rays read live (docs/architecture.md, "Pool placement"): DeviceLocal = GPU memory, the CPU
// reaches it through mapped staging/op buffers that one compute pass per frame scatters in;
// Mapped = the pools themselves are persistently mapped and the CPU writes them directly.
enum class PoolPlacement { Auto, DeviceLocal, Mapped };

// How bricks are stored and sampled: Buffer = words in one SSBO, manual trilinear (8 loads per
// channel sample); Atlas = one 3D texture per channel, bricks side by side, hardware trilinear.
// Auto = Atlas (measured faster on the H100 and on llvmpipe: docs/performance.md).
enum class BrickStorage { Auto, Buffer, Atlas };

// Tree coordinates are floats in [0,1]: voxels finer than 2^-23 cannot be addressed, so
// brickSize * branching^maxDepth <= 2^23. The deepest maxDepth that allows (20 for the default
// octree of 8^3 bricks): the one source of that limit for the library and the tools' options.
uint32_t maxTreeDepth(uint32_t brickSize = 8, uint32_t branching = 2);

struct TreeDesc {
    uint32_t branching = 2;       // N per axis: 2 = octree, 3 = 27-tree, 4 = 64-tree
    uint32_t brickSize = 8;       // B: voxels per brick side, border excluded
    uint32_t brickBorder = 1;     // b: border voxels on each side (>= 1 for trilinear sampling)
    uint32_t maxDepth = 10;       // deepest level, 1 .. maxTreeDepth(brickSize, branching): 1..20 for
                                  // the default octree of 8^3 bricks (float tree coordinates);
                                  // virtual resolution = B * N^maxDepth
    std::vector<ChannelDesc> channels = {{ChannelFormat::RGBA8, "color"}, {ChannelFormat::RGBA8, "normal"}};
    // Pool sizes: a count wins over a byte size when both are given.
    uint32_t tileCount = 0;       // node tiles, the null tile included
    uint32_t brickCount = 0;      // brick slots, the null slot included
    size_t nodePoolBytes = size_t(8) << 20;
    size_t brickPoolBytes = size_t(64) << 20;
    uint32_t requestCapacity = 1u << 16;  // GPU request buffer entries per frame
    uint32_t stagingBricks = 2048;        // CPU producers' upload ring, in bricks (caps CPU loads per frame)
    PoolPlacement placement = PoolPlacement::Auto;
    BrickStorage brickStorage = BrickStorage::Auto;
    // Sub-block bits per brick that let the march skip fetches of zeros (TreeLayout::occupancy):
    // the same image, 8 bytes per slot, one pass over each brick produced. Buffer storage only
    // (an atlas's hardware fetches measured no slower than the test); off where channel 0 is not
    // RGBA8 (zero is no "empty" for a scalar read through a transfer function).
    bool brickOccupancy = true;
};

// Everything derived from a TreeDesc: sizes, offsets and the GLSL configuration defines.
struct TreeLayout {
    TreeDesc desc;
    uint32_t nodesPerTile = 0;     // N^3
    uint32_t brickSide = 0;        // S = B + 2b
    uint32_t voxelsPerBrick = 0;   // S^3
    uint32_t tileCount = 0, brickCount = 0, nodeCount = 0;
    uint32_t channelCount = 0;
    uint32_t wordsPerBrick[layout::GV_MAX_CHANNELS] = {};  // per channel
    uint64_t channelOffset[layout::GV_MAX_CHANNELS] = {};  // word offset of the channel region
    uint64_t brickPoolWords = 0;
    uint32_t brickWordsAllChannels = 0;                    // one brick, every channel
    BrickStorage storage = BrickStorage::Buffer;           // resolved (never Auto)
    uint32_t atlasBricks[3] = {0, 0, 0};                   // Atlas: bricks per axis
    // Each brick's 4^3 sub-blocks carry a bit: whether any voxel a sample inside it reads is not
    // 0 (GV_BRICK_OCCUPANCY, glsl/gv/occupancy.comp), so that the march fetches nothing where it
    // would read zeros. For an RGBA8 channel 0 (zero is empty there), a border >= 1 and B a
    // multiple of 4, in buffer storage (TreeDesc::brickOccupancy).
    bool occupancy = false;

    // Throws gv::Error(BadArgument) naming the field and the fix. `maxTexture3D` is the
    // driver's GL_MAX_3D_TEXTURE_SIZE (Atlas storage only).
    static TreeLayout make(const TreeDesc& desc, uint32_t maxTexture3D = 2048);
    // The most brick slots (the null slot included) a pool of `desc` can have: slot indices are
    // 29 bits; a Buffer pool's word offsets are 32 bits; an Atlas holds (maxTexture3D / S)^3
    // bricks. The one source of that limit for make() and the tools' --cache-mb checks.
    static uint64_t maxBrickCount(const TreeDesc& desc, uint32_t maxTexture3D = 2048);

    gl::Defines glslDefines() const;
    uint64_t virtualResolution() const;  // B * N^maxDepth (saturates at 2^63)
    size_t bytesPerBrick() const { return size_t(brickWordsAllChannels) * 4; }
};

uint32_t channelWordsPerBrick(ChannelFormat format, uint32_t voxels);

} // namespace gv
