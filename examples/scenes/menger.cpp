#include "menger.hpp"

#include <gv/layout.hpp>
#include <gv/producer.hpp>

#include <glm/glm.hpp>

#include <cmath>
#include <vector>

namespace gvexample {

gv::SpaceDesc mengerSpaceDesc(uint32_t maxDepth) {
    gv::SpaceDesc desc;
    desc.branching = 3;
    desc.maxDepth = maxDepth;
    desc.tileCount = 4;  // the null tile, the sponge's tile, room to spare: nothing is ever produced
    desc.brickCount = 4;
    desc.brickWords = kMengerBrickSide * kMengerBrickSide * kMengerBrickSide;
    desc.lodResolution = float(kMengerBrickSide);
    desc.brickTypes = {gv::voxelBrickType(kMengerBrickSide)};
    return desc;
}

void buildMenger(gv::Space& space) {
    using namespace gv::layout;
    gv::CacheManager& cache = space.cache();
    const gv::TileId tile = cache.pinTile(gv::kRootNode);
    const gv::SlotId slot = cache.pinSlot(gv::kRootNode);
    const uint32_t linked = GV_NODE_HAS_DATA_BIT | tile.index;
    const uint32_t data = gv::Space::dataWord(slot, 0);
    space.writeNode(gv::kRootNode, linked, data);
    for (uint32_t z = 0; z < 3; ++z)
        for (uint32_t y = 0; y < 3; ++y)
            for (uint32_t x = 0; x < 3; ++x) {
                const gv::NodeId node{tile.index * 27 + x + 3 * (y + 3 * z)};
                if (!mengerChildSolid(x, y, z)) {
                    space.writeNode(node, GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT, 0u);  // a hole: empty
                    continue;
                }
                cache.linkTile(node, tile);
                cache.linkSlot(node, slot);
                space.writeNode(node, linked, data);
            }
    // The brick: the sponge two levels below its node, one sandstone colour (the light shows the
    // shape; a colour by position would repeat at every level as noise).
    const uint32_t s = kMengerBrickSide;
    std::vector<uint32_t> words(s * s * s, 0u);
    for (uint32_t z = 0; z < s; ++z)
        for (uint32_t y = 0; y < s; ++y)
            for (uint32_t x = 0; x < s; ++x) {
                if (!mengerChildSolid(x / 3, y / 3, z / 3) || !mengerChildSolid(x % 3, y % 3, z % 3)) continue;
                words[x + s * (y + s * z)] = gv::packUnorm4x8(glm::vec4(0.86f, 0.66f, 0.42f, 1.0f));
            }
    space.writeBrick(slot, words);
}

gv::SpaceCamera mengerCornerCamera(uint32_t depth) {
    const double scale = std::pow(3.0, -double(depth));
    gv::SpaceCamera camera;
    const glm::dvec3 corner(1.0);
    camera.eye = corner + scale * glm::dvec3(0.55, 0.85, 1.25);
    camera.target = corner - scale * glm::dvec3(0.5, 0.45, 0.4);
    camera.up = glm::dvec3(0.0, 1.0, 0.0);
    camera.fovYDegrees = 50.0;
    return camera;
}

} // namespace gvexample
