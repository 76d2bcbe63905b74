// Meshes are voxelized lazily (issue 23, acceptance "Lazy"): what a view costs does not grow
// with the tree's depth once the view's footprint is reached, and what the front of an opaque
// mesh hides is never produced at the finest level.
#include "common/gl_fixture.hpp"

#include "harness.hpp"

#include "gv/data/mesh_file.hpp"
#include "gv/layout.hpp"
#include "gv/mesh.hpp"
#include "gv/mesh_bvh.hpp"
#include "gv/mesh_producer.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace {

struct Converged {
    std::unique_ptr<gv::Volume> volume;
    gv::FrameStats stats;
    gv::ProducerTotals totals;
    uint64_t filled() const { return totals.bricksData + totals.bricksUniform; }
};

Converged converge(std::shared_ptr<const gv::MeshBvh> bvh, uint32_t depth, const gv::Camera& camera, int size) {
    auto producer = std::make_shared<gv::MeshProducer>(std::vector<gv::MeshInstance>{{std::move(bvh), glm::mat4(1.0f)}});
    gv::VolumeDesc desc;
    desc.tree = producer->treeDesc(desc.tree);
    desc.tree.maxDepth = depth;
    desc.tree.brickPoolBytes = size_t(64) << 20;
    desc.tree.nodePoolBytes = size_t(4) << 20;
    desc.shading = producer->shadingDesc();
    Converged c;
    c.volume = std::make_unique<gv::Volume>(desc, producer);
    gv::RenderTarget target(size, size);
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    c.stats = c.volume->renderFrame(camera, target, o);
    c.totals = c.volume->producerTotals();
    return c;
}

} // namespace

TEST_CASE("mesh lazy: a far view of the bunny costs the same bricks at tree depth 12 as at 9") {
    GV_REQUIRE_CONTEXT();
    auto bunny = std::make_shared<const gv::MeshBvh>(gv::loadMesh(gv::bundledMeshPath("bunny.ply")).mesh);
    // 128^2 from 4.5 world units: the bunny is about 50 pixels across, its finest voxels needed
    // are about level 6, well above either depth.
    const gv::Camera far = gvexample::orbitCamera(30.0f, 20.0f, 4.5f, 1.0f);
    const Converged shallow = converge(bunny, 9, far, 128);
    const Converged deep = converge(bunny, 12, far, 128);
    MESSAGE("bunny far view: " << shallow.filled() << " bricks filled at depth 9, " << deep.filled() << " at depth 12 ("
            << double(deep.filled()) / double(shallow.filled()) << "x)");
    CHECK(shallow.stats.converged);
    CHECK(deep.stats.converged);
    CHECK(shallow.filled() > 100);
    CHECK(double(deep.filled()) <= 1.5 * double(shallow.filled()));
    // No brick filled for a node the oracle could have answered empty (its exact empty rule).
    CHECK(shallow.totals.bricksFoundEmpty == 0);
    CHECK(deep.totals.bricksFoundEmpty == 0);
}

TEST_CASE("mesh lazy: the hidden back half of an opaque mesh produces no brick at the finest level") {
    GV_REQUIRE_CONTEXT();
    // A sphere mesh (convex: what lies in its shadow from the eye is hidden), seen
    // closely enough that rays read the tree's finest level (a pixel of 192^2 at 2 world units is
    // about 1/256 tree units wide, the voxel of level 5).
    const glm::vec3 centre(0.5f);
    auto sphere = std::make_shared<const gv::MeshBvh>(gv::makeSphereMesh(centre, 0.35f, 48));
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 2.0f, 1.0f);
    const uint32_t depth = 5;
    const Converged c = converge(sphere, depth, camera, 192);
    REQUIRE(c.stats.converged);
    // The proxy for "hidden": nodes at the finest level whose box lies wholly in the sphere's
    // shadow as the eye sees it: inside the cone from the eye tangent to the sphere (narrowed by
    // 2 %, for the tessellation) and beyond the plane of the tangent circle. Every segment from the
    // eye to such a point crosses that circle's disk, inside the sphere. (Nodes just outside the
    // cone are not hidden: rays that miss the silhouette by a voxel pass them, transparent, and
    // need their bricks to know so.)
    const float radius = 0.35f;
    const glm::vec3 eye = glm::vec3(glm::inverse(camera.model) * glm::inverse(camera.view) * glm::vec4(0, 0, 0, 1));
    const glm::vec3 axis = glm::normalize(centre - eye);
    const float eyeDistance = glm::length(centre - eye);
    const float coneCos = std::cos(0.98f * std::asin(radius / eyeDistance));
    const float tangentPlane = eyeDistance - radius * radius / eyeDistance;  // along the axis from the eye
    auto hidden = [&](const glm::vec3& p) {
        const glm::vec3 v = p - eye;
        return glm::dot(v, axis) > tangentPlane && glm::dot(glm::normalize(v), axis) > coneCos;
    };
    const std::vector<uint32_t> words = c.volume->readNodes();
    const gv::CacheManager& cache = c.volume->cache();
    uint32_t finest = 0, finestBehind = 0;
    for (uint32_t tile = 1; tile < cache.tileEnd(); ++tile) {
        if (!cache.isAllocated(gv::TileId{tile})) continue;
        for (uint32_t k = 0; k < cache.nodesPerTile(); ++k) {
            const uint32_t node = tile * cache.nodesPerTile() + k;
            if ((words[2 * node] & gv::layout::GV_NODE_CONSTANT_BIT) != 0u || words[2 * node + 1] == gv::layout::GV_NULL_SLOT) continue;
            const gv::NodeBox box = c.volume->nodeBox(gv::NodeId{node});
            if (box.level != depth) continue;
            ++finest;
            bool wholly = true;
            for (int corner = 0; corner < 8 && wholly; ++corner)
                wholly = hidden(box.min + box.size * glm::vec3(float(corner & 1), float((corner >> 1) & 1), float(corner >> 2)));
            finestBehind += wholly ? 1 : 0;
        }
    }
    // What a view from behind would need there: finest-level nodes in the shadow that the
    // surface crosses (it comes within a voxel of their box).
    const float side = 1.0f / float(1u << depth), voxel = side / 8.0f;
    uint32_t shadowSurface = 0;
    for (uint32_t i = 0; i < (1u << (3 * depth)); ++i) {
        const glm::vec3 min = side * glm::vec3(float(i & ((1u << depth) - 1u)), float((i >> depth) & ((1u << depth) - 1u)), float(i >> (2 * depth)));
        const glm::vec3 nearest = glm::clamp(centre, min, min + side);
        float farthest = 0.0f;
        bool wholly = true;
        for (int corner = 0; corner < 8; ++corner) {
            const glm::vec3 p = min + side * glm::vec3(float(corner & 1), float((corner >> 1) & 1), float(corner >> 2));
            farthest = std::max(farthest, glm::length(p - centre));
            wholly = wholly && hidden(p);
        }
        shadowSurface += wholly && glm::length(nearest - centre) <= radius + voxel && farthest >= radius - voxel ? 1 : 0;
    }
    MESSAGE("sphere mesh at depth " << depth << ": " << finest << " finest-level bricks, " << finestBehind
            << " of them wholly in the sphere's shadow from the eye, where the surface crosses " << shadowSurface
            << " nodes of that level");
    CHECK(shadowSurface > 100);
    CHECK(finest > 100);
    CHECK(finestBehind == 0);
}
