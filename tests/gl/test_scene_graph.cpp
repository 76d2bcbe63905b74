// A scene graph in one tree (issue 23, must-have 4; examples/16-scene-graph): two meshes, each
// with its own transform and box, voxelized by one gv::MeshProducer into one cache. Moving one
// of them invalidates only the nodes its old and new boxes reach: every other node keeps its
// brick, the other mesh's included, and the image after re-production equals a fresh volume's.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/resident_bricks.hpp"

#include "harness.hpp"
#include "scene_graph.hpp"

#include "gv/gl/objects.hpp"
#include "gv/layout.hpp"
#include "gv/mesh.hpp"
#include "gv/mesh_bvh.hpp"
#include "gv/mesh_producer.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <map>
#include <memory>
#include <vector>

namespace {

constexpr int kSize = 160;
constexpr uint32_t kDepth = 6;

// A sphere on the left, a torus on the right at height `torusY`: a mesh fitted to the unit cube
// (centre 0.5) placed by scale and translation.
std::vector<gv::MeshInstance> twoObjects(float torusY) {
    static const auto sphere = std::make_shared<const gv::MeshBvh>(
        gv::makeSphereMesh(glm::vec3(0.5f), 0.45f, 32, glm::vec4(0.9f, 0.3f, 0.2f, 1.0f), glm::vec4(1.0f, 0.9f, 0.3f, 1.0f)));
    static const auto torus = std::make_shared<const gv::MeshBvh>(gv::makeTorusMesh(glm::vec3(0.5f), 0.32f, 0.12f, 48, 16));
    const auto place = [](const glm::vec3& at, float scale) {
        return glm::translate(glm::mat4(1.0f), at) * glm::scale(glm::mat4(1.0f), glm::vec3(scale)) *
               glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f));
    };
    return {{sphere, place(glm::vec3(0.27f, 0.45f, 0.5f), 0.4f)}, {torus, place(glm::vec3(0.72f, torusY, 0.5f), 0.4f)}};
}

struct Graph {
    std::shared_ptr<gv::MeshProducer> producer;
    std::unique_ptr<gv::Volume> volume;
};

Graph makeGraph(float torusY) {
    Graph g;
    g.producer = std::make_shared<gv::MeshProducer>(twoObjects(torusY));
    gv::VolumeDesc desc;
    desc.tree = g.producer->treeDesc(desc.tree);
    desc.tree.maxDepth = kDepth;
    desc.tree.brickPoolBytes = size_t(48) << 20;
    desc.tree.nodePoolBytes = size_t(4) << 20;
    desc.shading = g.producer->shadingDesc();
    g.volume = std::make_unique<gv::Volume>(desc, g.producer);
    return g;
}

gv::Camera camera() { return gvexample::orbitCamera(20.0f, 15.0f, 2.6f, 1.0f); }

gv::FrameStats converge(gv::Volume& volume, gv::RenderTarget& target) {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    gv::FrameStats s = volume.renderFrame(camera(), target, o);
    CHECK(s.converged);
    return s;
}

// Whether a node box, grown by `reachVoxels` of its own voxels and `margin` tree units, meets b.
bool reaches(const gv::NodeBox& n, const gv::MeshBounds& b, float reachVoxels, float margin) {
    const float r = reachVoxels * n.voxelSize + margin;
    return glm::all(glm::lessThanEqual(n.min - r, b.max)) && glm::all(glm::greaterThanEqual(n.min + n.size + r, b.min));
}

bool meetsBox(const gv::NodeBox& n, const gv::MeshBounds& b) { return reaches(n, b, 0.0f, 0.0f); }

} // namespace

TEST_CASE("scene graph: moving one mesh re-produces only what its old and new boxes reach") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(kSize, kSize);
    Graph graph = makeGraph(0.40f);
    converge(*graph.volume, target);
    const std::map<uint32_t, gvtest::ResidentBrick> before = gvtest::residentBricks(*graph.volume);
    const gv::MeshBounds sphereBox = graph.producer->instanceBox(0);
    size_t sphereBricks = 0;
    for (const auto& [node, r] : before) sphereBricks += meetsBox(r.box, sphereBox) ? 1 : 0;
    REQUIRE(sphereBricks > 50);

    // Move the torus up; invalidate its two boxes as the example does.
    const glm::mat4 moved = twoObjects(0.60f)[1].transform;
    const std::array<gv::MeshBounds, 2> boxes = graph.producer->setInstanceTransform(1, moved);
    for (const gv::MeshBounds& b : boxes) graph.producer->invalidate(*graph.volume, b);
    const gv::FrameStats after = converge(*graph.volume, target);
    const gv::Image image = gv::readTexture(target.color);
    const std::map<uint32_t, gvtest::ResidentBrick> now = gvtest::residentBricks(*graph.volume);

    // Nodes out of the boxes' reach keep their bricks: none of the sphere's is produced again.
    const float reach = graph.producer->invalidationReachVoxels(), margin = graph.producer->invalidationMargin();
    size_t untouched = 0, kept = 0, sphereKept = 0, sphereUntouched = 0;
    for (const auto& [node, r] : before) {
        if (reaches(r.box, boxes[0], reach, margin) || reaches(r.box, boxes[1], reach, margin)) continue;
        ++untouched;
        const auto found = now.find(node);
        const bool same = found != now.end() && found->second.slot == r.slot;
        kept += same ? 1 : 0;
        if (meetsBox(r.box, sphereBox)) {
            ++sphereUntouched;
            sphereKept += same ? 1 : 0;
        }
    }
    MESSAGE("scene graph: " << before.size() << " bricks before the move, " << untouched << " out of the boxes' reach, "
            << kept << " of them kept (the sphere's: " << sphereKept << " of " << sphereUntouched << "); "
            << after.bricksProduced << " bricks produced after the move");
    CHECK(untouched > 0);
    CHECK(kept == untouched);
    CHECK(sphereUntouched > sphereBricks / 2);  // the torus's reach covers little of the sphere
    CHECK(sphereKept == sphereUntouched);

    // What a fresh volume of the moved scene produces, and draws.
    Graph fresh = makeGraph(0.60f);
    const gv::FrameStats scratch = converge(*fresh.volume, target);
    const gv::Image expected = gv::readTexture(target.color);
    // Bricks made after the move (resident now, and not resident before in the same slot)
    // against those a fresh cache of the moved scene holds within reach of the new box: the
    // region that had to be produced again (the old region's bricks are gone or re-made empty).
    size_t made = 0, freshRegion = 0;
    for (const auto& [node, r] : now) {
        const auto found = before.find(node);
        made += found == before.end() || found->second.slot != r.slot ? 1 : 0;
    }
    for (const auto& [node, r] : gvtest::residentBricks(*fresh.volume)) freshRegion += reaches(r.box, boxes[1], reach, margin) ? 1 : 0;
    MESSAGE("scene graph: " << made << " bricks made after the move (" << after.bricksProduced << " filled) against "
            << freshRegion << " a fresh cache holds within reach of the new box (" << scratch.bricksProduced
            << " filled for the whole fresh cache)");
    CHECK(made > 0);
    CHECK(double(made) <= 1.2 * double(freshRegion));
    CHECK(after.bricksProduced < scratch.bricksProduced);
    const gv::ImageDiff d = gvtest::checkImage(image, expected, "scene_graph_moved", {24, 1.0, 0.0});
    CHECK(d.meanAbs <= 1.0);
    const gv::OutlierReport o = gv::countOutliers(image, expected);
    MESSAGE("scene graph: after the move against a fresh volume: mean " << d.meanAbs << "/255, " << o.outliers
            << " outliers of " << o.counted);
    CHECK(o.outliers <= 4);
}

TEST_CASE("scene graph: bricks are made only within the oracle's reach of some instance's box") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(64, 64);
    Graph graph = makeGraph(0.40f);
    converge(*graph.volume, target);
    // Every resident brick's node lies within reach of some instance's box.
    const float reach = graph.producer->invalidationReachVoxels(), margin = graph.producer->invalidationMargin();
    const std::map<uint32_t, gvtest::ResidentBrick> bricks = gvtest::residentBricks(*graph.volume);
    size_t outside = 0;
    for (const auto& [node, r] : bricks)
        outside += (r.box.level > 0 && !reaches(r.box, graph.producer->instanceBox(0), reach, margin) &&
                    !reaches(r.box, graph.producer->instanceBox(1), reach, margin))
                       ? 1
                       : 0;
    CHECK(bricks.size() > 10);
    CHECK(outside == 0);
    const std::vector<gv::MeshOracleCounts> levels = graph.producer->oracleCountsByLevel();
    uint64_t empty = 0;
    for (const gv::MeshOracleCounts& c : levels) empty += c.empty;
    CHECK(empty > 0);
}
