#include "gv/tree.hpp"

#include "gv/error.hpp"

#include <algorithm>

namespace gv {

uint32_t maxTreeDepth(uint32_t brickSize, uint32_t branching) {
    if (brickSize == 0 || branching < 2) return 0;
    uint32_t depth = 0;
    for (double finest = double(brickSize) * branching; finest <= double(1u << 23); finest *= branching) ++depth;
    return depth;
}

namespace {

[[noreturn]] void bad(const std::string& field, const std::string& problem, const std::string& fix) {
    throw Error(ErrorCode::BadArgument, "TreeDesc::" + field + " " + problem + "; " + fix);
}

} // namespace

uint32_t channelWordsPerBrick(ChannelFormat format, uint32_t voxels) {
    return format == ChannelFormat::R16F ? (voxels + 1) / 2 : voxels;
}

TreeLayout TreeLayout::make(const TreeDesc& d, uint32_t maxTexture3D) {
    using namespace layout;
    if (d.branching < 2 || d.branching > 8)
        bad("branching", "= " + std::to_string(d.branching) + " is out of range", "use 2 (octree), 3 or 4 (up to 8)");
    if (d.brickSize < 1 || d.brickSize > 32)
        bad("brickSize", "= " + std::to_string(d.brickSize) + " is out of range", "use 4..16 (8 is the default)");
    if (d.brickBorder < 1 || d.brickBorder > 2)
        bad("brickBorder", "= " + std::to_string(d.brickBorder) + " is unsupported",
            "use 1 or 2 (trilinear sampling needs one border voxel)");
    if (d.maxDepth < 1) bad("maxDepth", "is 0", "use at least 1");
    if (d.channels.empty() || d.channels.size() > GV_MAX_CHANNELS)
        bad("channels", "has " + std::to_string(d.channels.size()) + " entries",
            "give 1 to " + std::to_string(GV_MAX_CHANNELS) + " channels");
    if (d.requestCapacity < 16 || d.requestCapacity > (1u << 26))
        bad("requestCapacity", "= " + std::to_string(d.requestCapacity) + " is out of range", "use 1024 to 2^26 entries");
    if (d.stagingBricks < 1) bad("stagingBricks", "is 0", "use at least 16");

    // Tree coordinates are floats in [0,1]: voxels finer than ~2^-23 cannot be addressed.
    if (d.maxDepth > maxTreeDepth(d.brickSize, d.branching))
        bad("maxDepth", "= " + std::to_string(d.maxDepth) + " is too deep for float precision",
            "use at most " + std::to_string(maxTreeDepth(d.brickSize, d.branching)) + " with brickSize " +
                std::to_string(d.brickSize) + " and branching " + std::to_string(d.branching) +
                " (brickSize * branching^maxDepth <= 2^23)");

    TreeLayout l;
    l.desc = d;
    l.nodesPerTile = d.branching * d.branching * d.branching;
    l.brickSide = d.brickSize + 2 * d.brickBorder;
    l.voxelsPerBrick = l.brickSide * l.brickSide * l.brickSide;
    l.channelCount = uint32_t(d.channels.size());
    for (uint32_t c = 0; c < l.channelCount; ++c) {
        l.wordsPerBrick[c] = channelWordsPerBrick(d.channels[c].format, l.voxelsPerBrick);
        l.brickWordsAllChannels += l.wordsPerBrick[c];
    }

    const uint64_t tileBytes = uint64_t(l.nodesPerTile) * GV_NODE_WORDS * 4;
    uint64_t tiles = d.tileCount ? d.tileCount : d.nodePoolBytes / tileBytes;
    uint64_t bricks = d.brickCount ? d.brickCount : d.brickPoolBytes / (uint64_t(l.brickWordsAllChannels) * 4);
    const uint64_t maxTiles = (uint64_t(1) << 29) / l.nodesPerTile;
    if (tiles < 2) bad("tileCount / nodePoolBytes", "gives fewer than 2 tiles", "raise the node pool size");
    if (tiles > maxTiles)
        bad("tileCount / nodePoolBytes", "gives " + std::to_string(tiles) + " tiles",
            "use at most " + std::to_string(maxTiles) + " (node indices are 29 bits)");
    if (bricks < 2) bad("brickCount / brickPoolBytes", "gives fewer than 2 brick slots", "raise the brick pool size");
    if (const uint64_t most = maxBrickCount(d, maxTexture3D); bricks > most) {
        const uint64_t mib = most * l.brickWordsAllChannels * 4 / (1u << 20);
        const bool atlas = d.brickStorage != BrickStorage::Buffer;
        bad(std::string(d.brickCount ? "brickCount" : "brickPoolBytes"),
            "gives " + std::to_string(bricks) + " bricks, more than " +
                (atlas && most < GV_NODE_CHILD_MASK ? "a " + std::to_string(maxTexture3D) + "^3 atlas holds"
                                                   : std::string("the pool can index")),
            "use at most " + std::to_string(most) + " bricks (" + std::to_string(mib) + " MiB of " +
                std::to_string(l.brickWordsAllChannels * 4) + "-byte bricks)" +
                (atlas ? std::string(", or BrickStorage::Buffer") : std::string()));
    }
    l.tileCount = uint32_t(tiles);
    l.brickCount = uint32_t(bricks);
    l.nodeCount = l.tileCount * l.nodesPerTile;

    uint64_t offset = 0;
    for (uint32_t c = 0; c < l.channelCount; ++c) {
        l.channelOffset[c] = offset;
        offset += uint64_t(l.wordsPerBrick[c]) * l.brickCount;
    }
    l.brickPoolWords = offset;
    l.storage = d.brickStorage == BrickStorage::Buffer ? BrickStorage::Buffer : BrickStorage::Atlas;
    if (l.storage == BrickStorage::Atlas) {
        // Bricks side by side in a box of bricks as close to a cube as the texture limit allows.
        const uint32_t perAxis = std::max(1u, maxTexture3D / l.brickSide);
        const uint64_t n = l.brickCount;
        auto ceilDiv = [](uint64_t a, uint64_t b) { return (a + b - 1) / b; };
        uint64_t x = 1;
        while (x * x * x < n) ++x;
        x = std::min<uint64_t>(x, perAxis);
        uint64_t y = 1;
        while (y * y < ceilDiv(n, x)) ++y;
        y = std::min<uint64_t>(y, perAxis);
        const uint64_t z = ceilDiv(n, x * y);
        if (z > perAxis)
            bad("brickCount / brickPoolBytes", "gives " + std::to_string(n) + " bricks, more than a " +
                    std::to_string(maxTexture3D) + "^3 atlas holds",
                "lower the brick pool or use BrickStorage::Buffer");
        l.atlasBricks[0] = uint32_t(x);
        l.atlasBricks[1] = uint32_t(y);
        l.atlasBricks[2] = uint32_t(z);
    }
    // Buffer storage only: in an atlas the bits measured no faster (0.95-0.96x on llvmpipe, where
    // a buffer pool's fuzzy frames gain 10 %; docs/performance.md, "Brick occupancy bits").
    l.occupancy = d.brickOccupancy && l.storage == BrickStorage::Buffer && !d.channels.empty() && d.channels[0].format == ChannelFormat::RGBA8 && d.brickBorder >= 1 &&
                  d.brickSize % GV_OCCUPANCY_CELLS == 0;
    return l;
}

uint64_t TreeLayout::maxBrickCount(const TreeDesc& d, uint32_t maxTexture3D) {
    const uint64_t side = d.brickSize + 2ull * d.brickBorder;
    const uint64_t voxels = side * side * side;
    uint64_t words = 0;
    for (const ChannelDesc& c : d.channels) words += channelWordsPerBrick(c.format, uint32_t(voxels));
    uint64_t most = layout::GV_NODE_CHILD_MASK;
    if (d.brickStorage == BrickStorage::Buffer) {
        // GLSL indexes the brick pool with 32-bit word offsets.
        if (words) most = std::min(most, ((uint64_t(1) << 32) - 1) / words);
    } else {
        const uint64_t perAxis = std::max<uint64_t>(1, maxTexture3D / side);
        most = std::min(most, perAxis * perAxis * perAxis);
    }
    return most;
}

uint64_t TreeLayout::virtualResolution() const {
    uint64_t r = desc.brickSize;
    for (uint32_t i = 0; i < desc.maxDepth; ++i) {
        if (r > (uint64_t(1) << 62) / desc.branching) return uint64_t(1) << 63;
        r *= desc.branching;
    }
    return r;
}

gl::Defines TreeLayout::glslDefines() const {
    gl::Defines d = {
        {"GV_BRANCHING", std::to_string(desc.branching) + "u"},
        {"GV_BRICK_SIZE", std::to_string(desc.brickSize) + "u"},
        {"GV_BRICK_BORDER", std::to_string(desc.brickBorder) + "u"},
        {"GV_CHANNEL_COUNT", std::to_string(channelCount) + "u"},
        {"GV_TILE_COUNT", std::to_string(tileCount) + "u"},
    };
    if (occupancy) d.emplace_back("GV_BRICK_OCCUPANCY", "1");
    if (storage == BrickStorage::Atlas) {
        d.emplace_back("GV_BRICK_ATLAS", "1");
        d.emplace_back("GV_ATLAS_BRICKS_X", std::to_string(atlasBricks[0]) + "u");
        d.emplace_back("GV_ATLAS_BRICKS_Y", std::to_string(atlasBricks[1]) + "u");
        d.emplace_back("GV_ATLAS_BRICKS_Z", std::to_string(atlasBricks[2]) + "u");
    }
    for (uint32_t c = 0; c < channelCount; ++c) {
        const std::string p = "GV_CHANNEL" + std::to_string(c);
        const ChannelFormat f = desc.channels[c].format;
        d.emplace_back(p + "_IMAGE_FORMAT", f == ChannelFormat::RGBA8 ? "rgba8" : f == ChannelFormat::R16F ? "r16f" : "r32f");
        d.emplace_back(p + "_FORMAT", std::to_string(uint32_t(desc.channels[c].format)) + "u");
        d.emplace_back(p + "_OFFSET", std::to_string(channelOffset[c]) + "u");
        d.emplace_back(p + "_WORDS", std::to_string(wordsPerBrick[c]) + "u");
    }
    return d;
}

} // namespace gv
