// The Menger sponge as a GigaSpace (seed section 8.1, "Menger sponge"): one node tile whose 20
// solid children all link back to the tile itself, and one brick of 9^3 voxels (two more levels
// of the sponge) that every node shares. The tree is a loop, so it is as deep as rays care to
// descend; memory is one tile and one brick at every depth.
#pragma once

#include <gv/space.hpp>

#include <cstdint>

namespace gvexample {

inline constexpr uint32_t kMengerBrickSide = 9;  // two levels of the sponge per brick

// A Space for the sponge: a 27-tree, rays descend to `maxDepth` at most.
gv::SpaceDesc mengerSpaceDesc(uint32_t maxDepth);
// Pins the tile and the brick in `space`'s cache and writes their words: the root and the 20
// solid nodes of the tile link to the tile and share the brick.
void buildMenger(gv::Space& space);
// Whether the child (x, y, z) in [0, 3)^3 of a sponge cube is solid (at most one coordinate is 1).
constexpr bool mengerChildSolid(uint32_t x, uint32_t y, uint32_t z) { return (x == 1) + (y == 1) + (z == 1) <= 1; }
// A view of the sponge's corner (1, 1, 1) from outside, `depth` levels deep: every length 3^-depth
// times the depth-0 view's, so the image is the same at every depth while float coordinates
// (24 bits) stop near depth 15 and doubles near 30.
gv::SpaceCamera mengerCornerCamera(uint32_t depth);

} // namespace gvexample
