#include "gv/error.hpp"
#include "gv/producer.hpp"
#include "gv/tree.hpp"

#include <doctest/doctest.h>

using gv::TreeDesc;
using gv::TreeLayout;

TEST_CASE("tree: default layout sizes and channel regions") {
    const TreeLayout l = TreeLayout::make(TreeDesc{});
    CHECK(l.nodesPerTile == 8);
    CHECK(l.brickSide == 10);
    CHECK(l.voxelsPerBrick == 1000);
    CHECK(l.channelCount == 2);
    CHECK(l.wordsPerBrick[0] == 1000);
    CHECK(l.channelOffset[1] == uint64_t(1000) * l.brickCount);
    CHECK(l.brickPoolWords == uint64_t(2000) * l.brickCount);
    CHECK(l.tileCount == (8u << 20) / 64u);          // 8 MiB / (8 nodes * 8 bytes)
    CHECK(l.brickCount == (64u << 20) / 8000u);       // 64 MiB / (2 channels * 1000 words * 4 bytes)
    CHECK(l.virtualResolution() == 8192);
}

TEST_CASE("tree: R16F channels pack two voxels a word, counts win over byte sizes") {
    TreeDesc d;
    d.brickSize = 3;  // 5^3 = 125 voxels: an odd count
    d.channels = {{gv::ChannelFormat::R16F, "density"}, {gv::ChannelFormat::R32F, "value"}};
    d.tileCount = 10;
    d.brickCount = 7;
    const TreeLayout l = TreeLayout::make(d);
    CHECK(l.wordsPerBrick[0] == 63);
    CHECK(l.wordsPerBrick[1] == 125);
    CHECK(l.tileCount == 10);
    CHECK(l.brickCount == 7);
    CHECK(l.channelOffset[1] == 63u * 7u);
}

TEST_CASE("tree: branching 3 and 4 layouts") {
    TreeDesc d;
    d.branching = 3;
    d.maxDepth = 10;  // 8 * 3^10 = 472392 voxels per axis
    CHECK(TreeLayout::make(d).nodesPerTile == 27);
    d.branching = 4;
    d.maxDepth = 8;
    CHECK(TreeLayout::make(d).nodesPerTile == 64);
}

TEST_CASE("tree: invalid descriptions name the field and the fix") {
    auto message = [](const TreeDesc& d) {
        try {
            TreeLayout::make(d);
        } catch (const gv::Error& e) {
            CHECK(e.code() == gv::ErrorCode::BadArgument);
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    TreeDesc d;
    d.branching = 1;
    CHECK(message(d).find("TreeDesc::branching") != std::string::npos);
    d = TreeDesc{};
    d.brickBorder = 0;
    CHECK(message(d).find("TreeDesc::brickBorder") != std::string::npos);
    d = TreeDesc{};
    d.channels.clear();
    CHECK(message(d).find("TreeDesc::channels") != std::string::npos);
    d = TreeDesc{};
    d.maxDepth = 40;
    CHECK(message(d).find("TreeDesc::maxDepth") != std::string::npos);
    d = TreeDesc{};
    d.brickPoolBytes = 100;
    CHECK(message(d).find("brickPoolBytes") != std::string::npos);
    d = TreeDesc{};
    d.tileCount = 1u << 28;
    CHECK(message(d).find("29 bits") != std::string::npos);
    d = TreeDesc{};
    d.maxDepth = 21;  // 8 * 2^21 = 2^24 voxels per axis: finer than float tree coordinates resolve
    CHECK(message(d).find("float precision") != std::string::npos);
    d.maxDepth = 20;
    CHECK(message(d) == "accepted");
    d = TreeDesc{};
    d.requestCapacity = 1u << 31;  // would overflow the request buffer's byte size
    CHECK(message(d).find("TreeDesc::requestCapacity") != std::string::npos);
}

TEST_CASE("tree: CPU packing matches the GLSL packing rules") {
    CHECK(gv::packUnorm4x8(glm::vec4(0.0f, 1.0f, 0.5f, 2.0f)) == (0u | (255u << 8) | (128u << 16) | (255u << 24)));
    CHECK(gv::unpackUnorm4x8(0xFF804000u).y == doctest::Approx(64.0 / 255.0));
    CHECK(gv::packVoxel(gv::ChannelFormat::R16F, glm::vec4(1.0f)) == 0x3C00u);
    CHECK(gv::packVoxel(gv::ChannelFormat::R32F, glm::vec4(1.0f)) == 0x3F800000u);
}
