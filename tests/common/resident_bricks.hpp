// The bricks a volume's cache holds, read back from its node pool (tests of invalidation: which
// bricks a change dropped and which it kept).
#pragma once

#include "gv/volume.hpp"

#include <cstdint>
#include <map>

namespace gvtest {

struct ResidentBrick {
    uint32_t slot;
    gv::NodeBox box;
};

// Every data node holding a loaded brick: node index -> its slot and box (stalls).
std::map<uint32_t, ResidentBrick> residentBricks(const gv::Volume& volume);

} // namespace gvtest
