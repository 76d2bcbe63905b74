// The producer checking mode (VolumeDesc::validateProducers, issue "Image correctness"): every
// empty or constant answer is checked against the producer's own brick fill at the node's level
// and the level above it (docs/architecture.md, "Constant and empty nodes"). Every shipped
// producer must pass; a producer that breaks the rule must be caught, naming the node.
#include "common/gl_fixture.hpp"
#include "common/sphere_scene.hpp"

#include "forest.hpp"
#include "harness.hpp"
#include "hypertexture_variants.hpp"
#include "scene_list.hpp"
#include "sphere.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <memory>
#include <string>

namespace {

// A camera far away and one close to the surface, so that coarse and fine levels both answer.
const float kDistances[2] = {3.2f, 1.6f};

// Renders `scene` (the harness's way of making its volume) at 64^2 from both distances with the
// checking mode on; returns what it found.
gv::ProducerValidation checkScene(gvexample::Scene scene, uint32_t maxDepth, const std::string& name,
                                  uint32_t levelsAhead = gv::RenderOptions{}.levelsAhead) {
    gvexample::ExampleOptions options;
    options.width = options.height = 64;
    options.maxDepth = maxDepth ? maxDepth : 8;
    gv::VolumeDesc desc = gvexample::volumeDescFor(options);
    desc.tree.brickPoolBytes = size_t(24) << 20;
    desc.tree.nodePoolBytes = size_t(2) << 20;
    desc.workerThreads = 2;
    if (scene.configure) scene.configure(desc);
    desc.validateProducers = true;
    gv::Volume volume(desc, scene.producer);
    if (scene.start) scene.start(volume);
    gv::RenderTarget target(options.width, options.height);
    uint64_t checkedInStats = 0;
    for (float distance : kDistances) {
        gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, distance, 1.0f);
        gv::RenderOptions ro;
        ro.mode = gv::RenderMode::Quality;
        ro.levelsAhead = levelsAhead;
        if (scene.beforeFrame) scene.beforeFrame(volume, 0, 1, camera, ro);
        const gv::FrameStats s = volume.renderFrame(camera, target, ro);
        checkedInStats += s.answersChecked;
    }
    const gv::ProducerValidation v = volume.producerValidation();
    MESSAGE(name << ": " << v.checked << " empty/constant answers checked, " << v.inconsistent << " inconsistent"
                 << (v.hasFirst ? ", first: " + v.first.describe(scene.producer->name()) : std::string()));
    CHECK(v.enabled);
    CHECK(checkedInStats <= v.checked);
    return v;
}

// The simple sphere with an oracle that breaks the rule on purpose: `constantMargin` voxels is
// too thin for the coverage ramp (CONSTANT where the brick's border is still ramping), or, with
// `emptyAtParent`, EMPTY where the parent's brick still holds the surface.
const char* kBadOracleGlsl = R"(
uniform float u_bad_constant_margin;
uniform float u_bad_empty_margin;
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    float voxel = boxSize / float(GV_BRICK_SIZE);
    vec3 nearest = clamp(u_sphere_centre, boxMin, boxMin + boxSize);
    vec3 farthest = max(abs(boxMin - u_sphere_centre), abs(boxMin + boxSize - u_sphere_centre));
    constantValue = 0u;
    if (length(nearest - u_sphere_centre) > u_sphere_radius + u_bad_empty_margin * voxel) return GV_ANSWER_EMPTY;
    if (length(farthest) < u_sphere_radius - u_bad_constant_margin * voxel) {
        constantValue = packUnorm4x8(vec4(u_sphere_colour, 1.0));
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}
)";

class BadSphereGpu final : public gv::GpuProducer {
public:
    BadSphereGpu(float constantMargin, float emptyMargin) : constantMargin_(constantMargin), emptyMargin_(emptyMargin) {}
    std::string name() const override { return "bad sphere (GPU)"; }
    std::string glsl() const override {
        // The sphere's own voxels, with the oracle above instead of its own.
        std::string text = sphere_.glsl();
        const size_t at = text.find("uint gv_produce_node(");
        const size_t end = text.find("\nvoid gv_produce_voxel(");
        REQUIRE(at != std::string::npos);
        REQUIRE(end != std::string::npos);
        return text.substr(0, at) + kBadOracleGlsl + text.substr(end);
    }
    void setUniforms(const gv::gl::Program& program) const override {
        sphere_.setUniforms(program);
        glUniform1f(program.uniform("u_bad_constant_margin"), constantMargin_);
        glUniform1f(program.uniform("u_bad_empty_margin"), emptyMargin_);
    }

private:
    gvexample::SphereGpuProducer sphere_;
    float constantMargin_, emptyMargin_;
};

class BadSphereCpu final : public gv::CpuProducer {
public:
    explicit BadSphereCpu(float constantMargin) : constantMargin_(constantMargin) {}
    std::string name() const override { return "bad sphere (CPU)"; }
    gv::NodeAnswer classify(const gv::NodeBox& box) const override {
        const gvexample::SphereParams p;
        const glm::vec3 farthest = glm::max(glm::abs(box.min - p.centre), glm::abs(box.min + box.size - p.centre));
        if (glm::length(farthest) < p.radius - constantMargin_ * box.voxelSize)
            return gv::NodeAnswer::constant(gv::packUnorm4x8(glm::vec4(p.colour, 1.0f)));
        return sphere_.classify(box);
    }
    gv::BrickResult produceBrick(const gv::NodeBox& box, gv::BrickVoxels& voxels) const override {
        return sphere_.produceBrick(box, voxels);
    }

private:
    gvexample::SphereCpuProducer sphere_;
    float constantMargin_;
};

void checkCaught(const gv::ProducerValidation& v, const std::string& producerName, bool atParent) {
    CHECK(v.inconsistent > 0);
    REQUIRE(v.hasFirst);
    const std::string text = v.first.describe(producerName);
    MESSAGE(text);
    CHECK(text.find("node " + std::to_string(v.first.node) + " (level " + std::to_string(v.first.box.level)) !=
          std::string::npos);
    CHECK(text.find(producerName) != std::string::npos);
    CHECK(v.first.atParentLevel == atParent);
    CHECK(v.first.box.level > 0);
    // The voxel named lies in the node's brick (its box grown by the border) or, for the level
    // above, within one parent voxel of it.
    const float reach = (atParent ? 2.0f : 1.0f) * v.first.box.voxelSize;
    for (int a = 0; a < 3; ++a) {
        CHECK(v.first.where[a] > v.first.box.min[a] - reach);
        CHECK(v.first.where[a] < v.first.box.min[a] + v.first.box.size + reach);
    }
}

} // namespace

TEST_CASE("checking mode: every shipped producer's empty and constant answers agree with its bricks") {
    GV_REQUIRE_CONTEXT();
    for (const gvexample::SceneEntry& entry : gvexample::sceneList()) {
        if (entry.name == "06-volume-viewer") continue;  // real data: tests/gl/test_volume_viewer.cpp
        gvexample::ExampleOptions options;
        options.width = options.height = 64;
        gvexample::ViewerScene v = entry.make(options);
        if (entry.name == "14-simple-bunny" || entry.name == "16-scene-graph") {
            // 4^3 bricks, as tests/gl/test_mesh_producer.cpp says why: the check fills a brick in
            // one invocation, and llvmpipe's loop limit cuts an 8^3 one's nearest-point searches
            // (the scene graph's five instances after the oracle's own searches: a search cut
            // short gives a voxel a far triangle's side, and the check a false inside voxel).
            v.scene.configure = [configure = v.scene.configure](gv::VolumeDesc& d) {
                configure(d);
                d.tree.brickSize = 4;
            };
        }
        // The meshes with one level per round (RenderOptions::levelsAhead 0): levels made ahead
        // classify nodes deep inside the bunny that no ray reaches, and the check's fill of such
        // a node's brick runs an unbounded nearest-point search per voxel in one invocation,
        // which llvmpipe's loop limit cuts short (a farther triangle's side: "outside"). Measured
        // on the CPU (gv::MeshBvh) for the one node it flagged, level 4 at (0.4375, 0.3125,
        // 0.4375): all 216 voxel centres inside (winding number 1.00), the nearest triangle 0.075
        // from the box, beyond the oracle's 0.047 reach: the CONSTANT answer is right.
        const bool mesh = entry.name == "14-simple-bunny" || entry.name == "16-scene-graph";
        const gv::ProducerValidation found =
            checkScene(v.scene, v.maxDepth, entry.name, mesh ? 0u : gv::RenderOptions{}.levelsAhead);
        CHECK_MESSAGE(found.inconsistent == 0, entry.name);
        // Trees whose hook decides opacity have only their constant answers checked.
        if (v.scene.configure) {
            gv::VolumeDesc d;
            v.scene.configure(d);
            if (!d.shading.hookGlsl.empty() && d.shading.hookShades) continue;
        }
        CHECK_MESSAGE(found.checked > 0, entry.name);
    }
    // The hypertexture variants the scene list leaves out, and the forest of example 09.
    for (gvexample::HyperVariant variant :
         {gvexample::HyperVariant::Density, gvexample::HyperVariant::Lazy, gvexample::HyperVariant::Inherit}) {
        gvexample::Scene scene;
        auto live = std::make_shared<gvexample::HyperParams>();
        scene.producer = std::make_shared<gvexample::HyperProducer>(variant, *live);
        scene.configure = [variant, live](gv::VolumeDesc& d) { gvexample::configureHyperTree(d, variant, live); };
        const std::string name = std::string("04-hypertexture ") + gvexample::hyperVariantName(variant);
        const gv::ProducerValidation found = checkScene(scene, 0, name);
        CHECK_MESSAGE(found.inconsistent == 0, name);
    }
    gvexample::Scene forest;
    forest.producer = std::make_shared<gvexample::ForestProducer>();
    forest.configure = [](gv::VolumeDesc& d) { d = gvexample::forestTree(d); };
    CHECK(checkScene(forest, 0, "09-instancing forest").inconsistent == 0);
}

TEST_CASE("checking mode: a producer whose constant answer is too thin for its ramp is caught, naming the node") {
    GV_REQUIRE_CONTEXT();
    gvexample::Scene gpu;
    gpu.producer = std::make_shared<BadSphereGpu>(0.0f, 2.0f);  // constant right up to the ramp
    checkCaught(checkScene(gpu, 0, "bad GPU oracle"), "bad sphere (GPU)", false);
    gvexample::Scene cpu;
    cpu.producer = std::make_shared<BadSphereCpu>(0.0f);
    checkCaught(checkScene(cpu, 0, "bad CPU oracle"), "bad sphere (CPU)", false);
}

TEST_CASE("checking mode: an empty answer the parent's brick contradicts is caught at the level above") {
    GV_REQUIRE_CONTEXT();
    // Empty one voxel outside the surface: the node's own brick is empty there (the ramp ends a
    // quarter voxel inside), the parent's wider ramp is not.
    gvexample::Scene gpu;
    gpu.producer = std::make_shared<BadSphereGpu>(2.0f, 0.6f);
    checkCaught(checkScene(gpu, 0, "bad empty margin"), "bad sphere (GPU)", true);
}

TEST_CASE("checking mode: off by default, and then checks nothing") {
    GV_REQUIRE_CONTEXT();
    const gv::VolumeDesc desc = gvtest::treeDesc(6);
    CHECK_FALSE(desc.validateProducers);
    gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(32, 32);
    gv::RenderOptions ro;
    ro.mode = gv::RenderMode::Quality;
    const gv::FrameStats s = volume.renderFrame(gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f), target, ro);
    CHECK(s.answersChecked == 0);
    const gv::ProducerValidation v = volume.producerValidation();
    CHECK((!v.enabled || std::getenv("GV_VALIDATE_PRODUCERS")));
}
