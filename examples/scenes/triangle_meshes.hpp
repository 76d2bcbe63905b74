// Triangles in bricks (18-simple-triangles): procedural meshes for a gv::TriangleBvh, so the
// example and its tests need no data files. A (p, q) torus knot tube over a rolling terrain:
// the knot hides part of the terrain and the terrain's far side is out of view, so the BVH
// leaves rays never reach are never loaded.
#pragma once

#include <gv/space_triangles.hpp>

#include <cstdint>

namespace gvexample {

struct TriangleScene {
    uint32_t knotSegments = 1024;  // along the knot
    uint32_t knotSides = 48;       // around its tube
    uint32_t terrainCells = 256;   // per side of the terrain grid (2 triangles a cell)
    uint64_t triangleCount() const { return 2ull * knotSegments * knotSides + 2ull * terrainCells * terrainCells; }
};

// The scene's mesh, fitted into the unit cube; per-triangle colours (knot: a hue along its
// length; terrain: by height). Triangle ids are indices into the mesh.
gv::TriangleMesh triangleSceneMesh(const TriangleScene& scene);

// The default view: the knot from above and in front, the terrain behind it; `distance` scales
// the eye's distance from the target (at 8 the scene is a few dozen pixels across).
gv::SpaceCamera triangleSceneCamera(double distance = 1.0);

} // namespace gvexample
