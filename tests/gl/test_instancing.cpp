// Instancing and several objects in one cache (issue "GLSL embedding and OpenGL interop",
// item 4), on the scene of examples/09-instancing (examples/scenes/forest.hpp): instances are
// one instanced draw of proxy boxes (gvexample::ProxyVolumeProgram::drawInstances) reading
// and feeding one volume.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "forest.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"
#include "mandelbulb.hpp"  // deepestBrickLevel

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <memory>
#include <vector>

namespace {

gv::VolumeDesc forestDesc() {
    gv::VolumeDesc d;
    d.tree.maxDepth = 8;
    d.tree.brickPoolBytes = size_t(24) << 20;
    d.tree.nodePoolBytes = size_t(2) << 20;
    d.workerThreads = 2;
    return gvexample::forestTree(d);
}

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.lightDirection = gvexample::SceneLight().direction;  // world space (forest_shade.glsl)
    return o;
}

// One volume, its instanced proxy program (with the example's per-instance shading) and a
// framebuffer.
struct Forest {
    explicit Forest(int width, int height)
        : desc(forestDesc()), volume(desc, std::make_shared<gvexample::ForestProducer>()),
          proxy(volume, gvexample::ProxyProgramDesc{true, gvexample::forestShadeHook(), nullptr}),
          framebuffer(width, height) {}

    gv::FrameStats draw(const gv::Camera& camera, const std::vector<gvexample::ProxyInstance>& instances,
                        const gv::RenderOptions& options = quality()) {
        return gvexample::drawFeedbackRounds(volume, camera, framebuffer, options, [&] {
            proxy.drawInstances(camera, instances, framebuffer.width(), framebuffer.height());
        });
    }

    gv::VolumeDesc desc;
    gv::Volume volume;
    gvexample::ProxyVolumeProgram proxy;
    gvexample::Framebuffer framebuffer;
};

gv::Camera lookingAt(const glm::vec3& eye, const glm::vec3& target, float aspect) {
    gv::Camera c;
    c.view = glm::lookAt(eye, target, glm::vec3(0.0f, 1.0f, 0.0f));
    c.projection = glm::perspective(glm::radians(40.0f), aspect, 0.05f, 50.0f);
    return c;
}

// 100 trees in a 10 x 10 grid `spacingDeg` apart, every tree 5.5 from the eye and turned
// to show it the same side, against the middle one alone, each in a fresh volume.
struct GridCost {
    gv::FrameStats one, hundred;
    uint32_t levelOne = 0, levelHundred = 0;
};

GridCost gridCost(int size, float spacingDeg, float height) {
    const glm::vec3 eye(0.0f, 0.0f, 5.5f), forward(0.0f, 0.0f, -1.0f);
    const gv::Camera camera = lookingAt(eye, glm::vec3(0.0f), 1.0f);
    Forest a(size, size), b(size, size);
    GridCost c;
    c.one = a.draw(camera, gvexample::forestFacingGrid(eye, forward, 1, 1, spacingDeg, 5.5f, height));
    c.hundred = b.draw(camera, gvexample::forestFacingGrid(eye, forward, 10, 10, spacingDeg, 5.5f, height));
    CHECK(c.one.converged);
    CHECK(c.hundred.converged);
    c.levelOne = gvexample::deepestBrickLevel(a.volume);
    c.levelHundred = gvexample::deepestBrickLevel(b.volume);
    MESSAGE(size << "^2, trees " << height << " tall, " << spacingDeg << " deg apart: 1 tree " << c.one.bricksProduced
                 << " bricks produced, " << c.one.slotsUsed << " resident; 100 trees " << c.hundred.bricksProduced
                 << " produced, " << c.hundred.slotsUsed << " resident (" << double(c.hundred.slotsUsed) / double(std::max(1u, c.one.slotsUsed))
                 << "x); deepest level " << c.levelOne << " and " << c.levelHundred);
    return c;
}

} // namespace

TEST_CASE("instancing: 100 trees at one distance cost the bricks of one tree, not 100 times them") {
    GV_REQUIRE_CONTEXT();
    // Small on screen (about 25 pixels): level 2, whose bricks are larger than a tree's
    // silhouette wiggles between instances: exactly one tree's bricks.
    const GridCost coarse = gridCost(320, 3.0f, 0.3f);
    CHECK(coarse.hundred.bricksProduced == coarse.one.bricksProduced);
    CHECK(coarse.hundred.slotsUsed == coarse.one.slotsUsed);
    CHECK(coarse.levelHundred == coarse.levelOne);
    // Twice as large (level 3): still shared, 100 separate volumes would hold 100x. What remains
    // is the union of 100 slightly different pixel grids over the same tree: each instance's
    // rays graze different bricks at the silhouette. The LOD is the same everywhere (the corner
    // trees are 23 degrees off-axis, where cones are cos 23 = 0.92 narrower: 0.12 of a level,
    // and the middle tree sits at 2.68, far from a level boundary). At most a quarter more.
    const GridCost fine = gridCost(512, 3.6f, 0.4f);
    CHECK(fine.one.slotsUsed > 50u);
    CHECK(fine.hundred.slotsUsed <= fine.one.slotsUsed + fine.one.slotsUsed / 4);
    CHECK(fine.hundred.bricksProduced <= fine.one.bricksProduced + fine.one.bricksProduced / 4);
    CHECK(fine.levelHundred == fine.levelOne);
}

TEST_CASE("instancing: per-instance shading parameters change the image and produce no brick") {
    GV_REQUIRE_CONTEXT();
    const int width = 192, height = 128;
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 24.0f, 5.5f, float(width) / float(height));
    std::vector<gvexample::ProxyInstance> instances = gvexample::forestLayout(40, 2.2f);
    for (auto& instance : instances) instance.params = gvexample::ForestLook{}.params();  // all summer
    Forest f(width, height);
    REQUIRE(f.draw(camera, instances).converged);
    const gv::Image summer = f.framebuffer.readColor();
    for (auto& instance : instances) instance.params = gvexample::ForestLook{1.0f, 1.1f, 0.7f}.params();  // all autumn
    const gv::FrameStats s = f.draw(camera, instances);
    const gv::Image autumn = f.framebuffer.readColor();
    const gv::ImageDiff d = gv::compareImages(summer, autumn);
    MESSAGE("summer -> autumn: " << s.bricksProduced << " bricks, " << s.requests << " requests; image mean change "
                                 << d.meanAbs << " steps, " << d.differingPixels << " pixels");
    CHECK(s.bricksProduced == 0u);
    CHECK(s.subdivisions == 0u);
    CHECK(d.meanAbs > 2.0);
}

TEST_CASE("instancing: an instanced draw equals a single proxy draw and the compute renderer") {
    GV_REQUIRE_CONTEXT();
    const int size = 128;
    const gv::Camera orbit = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
    // The whole tree (both objects), turned: with neutral per-instance parameters the hook's
    // world-space lighting must equal the renderer's tree-space lighting.
    const glm::mat4 model = glm::rotate(glm::mat4(1.0f), 0.6f, glm::vec3(0.0f, 1.0f, 0.0f)) * orbit.model;
    const gv::Camera camera = gvexample::withModel(orbit, model);
    gvexample::ProxyInstance instance;
    instance.volumeModel = instance.boxModel = model;
    instance.params = gvexample::ForestLook{}.params();

    Forest f(size, size);
    REQUIRE(f.draw(camera, {instance}).converged);
    const gv::Image instanced = f.framebuffer.readColor();
    gv::RenderOptions frozen = quality();
    frozen.freezeCache = true;
    gvexample::drawFeedbackRounds(f.volume, camera, f.framebuffer, frozen,
                                  [&] { f.proxy.draw(camera, model, size, size, instance.params); });
    const gv::Image single = f.framebuffer.readColor();
    gv::RenderTarget target(size, size);
    frozen.lightDirection = gvexample::treeLightDirection(model, gvexample::SceneLight().direction);
    f.volume.renderFrame(camera, target, frozen);
    const gv::Image compute = gv::readTexture(target.color);
    const gv::ImageDiff same = gvtest::checkImage(instanced, single, "instancing_instanced_vs_single", {2, 0.05, 0.0});
    const gv::ImageDiff other = gvtest::checkImage(instanced, compute, "instancing_instanced_vs_compute", {16, 1.0, 0.0});
    MESSAGE("instanced vs single draw: max " << same.maxAbs << ", mean " << same.meanAbs << " steps; vs compute renderer: max "
                                             << other.maxAbs << ", mean " << other.meanAbs);
}

TEST_CASE("instancing: trees and rocks share one cache, and the forest matches its golden") {
    GV_REQUIRE_CONTEXT();
    const int width = 192, height = 128;
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 24.0f, 5.5f, float(width) / float(height));
    const std::vector<gvexample::ProxyInstance> forest = gvexample::forestLayout(100, 2.2f);
    std::vector<gvexample::ProxyInstance> trees, rocks;
    for (const auto& instance : forest) {
        // forestInstance's box is the object's cell: the rock's starts at tree-space x = 0.5.
        const glm::vec3 cellMin = glm::vec3(glm::inverse(instance.volumeModel) * instance.boxModel * glm::vec4(0, 0, 0, 1));
        (cellMin.x > 0.25f ? rocks : trees).push_back(instance);
    }
    REQUIRE(!trees.empty());
    REQUIRE(!rocks.empty());
    auto resident = [&](const std::vector<gvexample::ProxyInstance>& instances, gv::Image* image) {
        Forest f(width, height);
        const gv::FrameStats s = f.draw(camera, instances);
        CHECK(s.converged);
        if (image) *image = f.framebuffer.readColor();
        return s.slotsUsed;
    };
    gv::Image image;
    const uint32_t t = resident(trees, nullptr), r = resident(rocks, nullptr), both = resident(forest, &image);
    MESSAGE(trees.size() << " trees alone: " << t << " bricks resident; " << rocks.size() << " rocks alone: " << r
                         << "; both in one cache: " << both);
    // One cache holds both objects' bricks: more than either alone, no more than the two (the
    // coarse levels, whose bricks cover both cells, are shared).
    CHECK(both > std::max(t, r));
    CHECK(both <= t + r);
    const gv::ImageDiff d = gvtest::checkGolden(gvexample::onBackground(image), "interop/09_forest", {24, 0.5, 0.0});
    MESSAGE("forest vs golden: max " << d.maxAbs << ", mean " << d.meanAbs << " steps");
}
