#include "common/resident_bricks.hpp"

#include "gv/layout.hpp"

#include <vector>

namespace gvtest {

std::map<uint32_t, ResidentBrick> residentBricks(const gv::Volume& volume) {
    const std::vector<uint32_t> words = volume.readNodes();
    const gv::CacheManager& cache = volume.cache();
    std::map<uint32_t, ResidentBrick> out;
    for (uint32_t tile = 0; tile < cache.tileEnd(); ++tile) {
        if (tile != 0 && !cache.isAllocated(gv::TileId{tile})) continue;
        for (uint32_t c = 0; c < (tile == 0 ? 1u : cache.nodesPerTile()); ++c) {  // tile 0 holds the root alone
            const uint32_t node = tile * cache.nodesPerTile() + c;
            const uint32_t child = words[2 * node], data = words[2 * node + 1];
            if ((child & gv::layout::GV_NODE_CONSTANT_BIT) != 0u || (child & gv::layout::GV_NODE_HAS_DATA_BIT) == 0u ||
                data == gv::layout::GV_NULL_SLOT)
                continue;
            out[node] = {data, volume.nodeBox(gv::NodeId{node})};
        }
    }
    return out;
}

} // namespace gvtest
