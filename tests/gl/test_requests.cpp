// The request path of the frame protocol (ARCHITECTURE.md §2) under pressure: a request buffer
// too small for one frame, a tree deep enough to stress float precision, per-frame budgets and
// the three priority policies. The common claim: whatever the path, once rays ask for nothing the
// image is the one an unconstrained cache gives, because a converged ray reads exactly the bricks
// of its wanted level (and their parents for blending), whichever order they arrived in.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/resident_bricks.hpp"
#include "common/sphere_reference.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/layout.hpp"
#include "gv/log.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

// The same converged image reached by another production order: at most one 8-bit step in a
// handful of pixels (atlas filter weights depend on where a brick sits in the atlas).
const gvtest::Tolerance kSameImage{1, 1.0 / 255.0, 0.0};  // max 1 step, mean 1/255 of a step

namespace {

using gvexample::SphereParams;

std::shared_ptr<const gv::Producer> gpuSphere() { return std::make_shared<gvexample::SphereGpuProducer>(); }

gv::VolumeDesc sphereTree(uint32_t maxDepth = 10) {
    gv::VolumeDesc d;
    d.tree.maxDepth = maxDepth;
    d.tree.brickPoolBytes = size_t(16) << 20;
    d.tree.nodePoolBytes = size_t(2) << 20;
    d.workerThreads = 2;
    return d;
}

// 200 brick slots (199 usable) for the orbit view at 128^2, which needs ~700.
gv::VolumeDesc tooSmallForTheOrbit() {
    gv::VolumeDesc d = sphereTree();
    d.tree.brickCount = 200;
    return d;
}

gv::Camera orbit() { return gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f); }

gv::RenderOptions quality(uint32_t rounds = 64) {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.maxQualityRounds = rounds;
    return o;
}

gv::Image render(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& camera, const gv::RenderOptions& options,
                 gv::FrameStats* stats = nullptr) {
    const gv::FrameStats s = volume.renderFrame(camera, target, options);
    if (stats) *stats = s;
    gv::gl::checkGlError("renderFrame");
    return gv::readTexture(target.color);
}

// The reference every constrained run must reach: default request capacity, no budgets.
gv::Image unconstrained(const gv::Camera& camera, int size) {
    gv::Volume volume(sphereTree(), gpuSphere());
    gv::RenderTarget target(size, size);
    gv::FrameStats s;
    const gv::Image image = render(volume, target, camera, quality(), &s);
    REQUIRE(s.converged);
    return image;
}

struct ProgressiveRun {
    gv::Image image;
    uint32_t frames = 0;          // frames rendered, the converged one included
    bool converged = false;
    uint32_t maxLoads = 0, maxSubdivisions = 0;  // largest per-frame counts seen
    uint64_t deferred = 0;        // summed over the frames
};

// Progressive frames until a render asks for nothing (bounded).
ProgressiveRun runProgressive(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& camera, uint32_t maxFrames) {
    ProgressiveRun r;
    const gv::RenderOptions progressive;
    for (uint32_t f = 0; f < maxFrames && !r.converged; ++f) {
        const gv::FrameStats s = volume.renderFrame(camera, target, progressive);
        ++r.frames;
        r.converged = s.converged;
        r.maxLoads = std::max(r.maxLoads, uint32_t(s.loads));
        r.maxSubdivisions = std::max(r.maxSubdivisions, uint32_t(s.subdivisions));
        r.deferred += s.deferred;
    }
    gv::gl::checkGlError("progressive frames");
    r.image = gv::readTexture(target.color);
    return r;
}

} // namespace

TEST_CASE("requests: a tiny request buffer overflows, counts it, and still converges") {
    GV_REQUIRE_CONTEXT();
    gv::VolumeDesc d = sphereTree();
    d.tree.requestCapacity = 16;  // the smallest TreeLayout accepts
    gv::Volume volume(d, gpuSphere());
    gv::RenderTarget target(64, 64);
    gv::FrameStats s;
    // 16 requests a round: far more rounds than the default capacity needs (~10 here).
    const gv::Image image = render(volume, target, orbit(), quality(400), &s);
    MESSAGE("capacity 16: " << s.rounds << " rounds, " << s.requests << " requests kept, " << s.overflowed
                            << " overflowed, " << s.bricksProduced << " bricks");
    CHECK(s.overflowed > 0);
    CHECK(s.converged);
    CHECK(s.lastRequests == 0);
    // The CPU reads no more than the buffer holds: at most 16 requests per round get planned.
    CHECK(s.requests <= uint64_t(16) * s.rounds);
    // Dropped requests are asked again by later rounds, so nothing is lost: the same cache content
    // at the wanted levels and the same image, bit for bit.
    gvtest::checkImage(image, unconstrained(orbit(), 64), "requests_tiny_buffer", kSameImage);
}

TEST_CASE("requests: max depth 16 works: a close-up reaches deep levels and converges") {
    GV_REQUIRE_CONTEXT();
    // Harness world frame: tree [0,1]^3 is world [-1,1]^3, so the sphere is centred at the world
    // origin with radius 0.8. The eye sits 0.0005 world units outside the surface (off the axes,
    // so no ray direction component is ~0) and looks at the centre through a 2 degree frustum:
    // a pixel there is ~3e-7 world, finer than a level-16 voxel (0.25 / 2^16 = 3.8e-6 world),
    // so rays want the deepest level everywhere.
    // Known failure (library bug, not fixed here): glsl/gv/cone_march.glsl advances past a node
    // by nudge = boxSize * 1e-4, which from level 11 on is below the float spacing of tree-space
    // coordinates in [0.5, 1) (2^-24); p = origin + t * dir rounds back into the node just left,
    // the same node and tExit come back, and the ray spins to kMaxNodes, ends transparent and
    // asks for nothing. This case then fails (deepest level 12, every pixel a hole) and takes
    // ~9 s instead of ~0.2 s.
    const SphereParams sphere;
    const float radiusWorld = 2.0f * sphere.radius;
    const glm::vec3 dir = glm::normalize(glm::vec3(0.45f, 0.6f, 0.66f));
    gv::Camera camera;
    camera.model = orbit().model;
    camera.view = glm::lookAt(dir * (radiusWorld + 0.0005f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
    // Near and far hug the surface (0.0005 away): a far/near ratio of 500 keeps the float
    // unprojection of the frustum corners (renderer and reference) precise.
    camera.projection = glm::perspective(glm::radians(2.0f), 1.0f, 1e-4f, 0.05f);

    gv::Volume volume(sphereTree(16), gpuSphere());  // 8 * 2^16 = 524288^3 virtual voxels
    CHECK(volume.layout().virtualResolution() == (uint64_t(8) << 16));
    gv::RenderTarget target(64, 64);
    gv::FrameStats s;
    const gv::Image image = render(volume, target, camera, quality(200), &s);
    // Converged only says no ray asked for anything; a ray that gives up (cone_march's visit
    // bound) asks for nothing too, which is why the image is checked below as well.
    CHECK(s.converged);

    uint32_t deepest = 0, bricks = 0;
    for (uint32_t slot = 1; slot < volume.layout().brickCount; ++slot) {
        const gv::NodeId owner = volume.cache().slotOwner(gv::SlotId{slot});
        if (owner == gv::kNoNode) continue;
        ++bricks;
        deepest = std::max(deepest, volume.nodeBox(owner).level);
    }
    MESSAGE("close-up: " << s.rounds << " rounds, " << bricks << " bricks in cache, deepest level " << deepest);
    CHECK(deepest >= 12);
    // Stronger: the footprint is ~20 levels fine, so every ray at the surface wants level 16.
    CHECK(deepest == 16);

    // Every pixel whose analytic ray meets the sphere must be (nearly) opaque: no holes from
    // missing levels or precision loss at depth 16. Early termination stops rays at 0.99.
    const gv::Image reference = gvtest::renderSphereReference(sphere, camera, 64, 64);
    size_t hitPixels = 0, holes = 0, visible = 0;
    for (size_t i = 3; i < image.rgba.size(); i += 4) {
        visible += image.rgba[i] > 0;
        if (reference.rgba[i] == 0) continue;
        ++hitPixels;
        holes += image.rgba[i] < 250;
    }
    MESSAGE(hitPixels << " pixels hit the analytic sphere, " << holes << " holes");
    CHECK(visible > 0);
    CHECK(hitPixels > 0);
    CHECK(holes == 0);
}

TEST_CASE("requests: per-frame budgets defer work without losing it") {
    GV_REQUIRE_CONTEXT();
    gv::VolumeDesc d = sphereTree();
    d.maxLoadsPerFrame = 8;
    d.maxSubdivisionsPerFrame = 4;
    gv::Volume volume(d, gpuSphere());
    gv::RenderTarget target(64, 64);
    const ProgressiveRun r = runProgressive(volume, target, orbit(), 2000);
    MESSAGE("budgeted: converged " << r.converged << " after " << r.frames << " frames, " << r.deferred
                                   << " deferred requests, max " << r.maxLoads << " loads / " << r.maxSubdivisions
                                   << " subdivisions in a frame");
    REQUIRE(r.converged);
    CHECK(r.maxLoads <= 8);
    CHECK(r.maxSubdivisions <= 4);
    CHECK(r.deferred > 0);
    // Converged means every ray found its wanted level: the same image as without budgets, up
    // to one 8-bit step. (With atlas storage, hardware filter weights come from absolute atlas
    // coordinates, so a brick stored in another slot can round the last bit differently; with
    // buffer storage the images were measured bit-identical.)
    const gv::ImageDiff diff = gvtest::checkImage(r.image, unconstrained(orbit(), 64), "requests_budgeted", kSameImage);
    MESSAGE("vs unbudgeted quality render: max " << diff.maxAbs << ", mean " << diff.meanAbs);
}

TEST_CASE("requests: each priority policy converges to the same image") {
    GV_REQUIRE_CONTEXT();
    const gv::PriorityPolicy policies[3] = {gv::PriorityPolicy::CoarseFirst, gv::PriorityPolicy::ParentMissingFirst,
                                            gv::PriorityPolicy::NearestFirst};
    const char* names[3] = {"CoarseFirst", "ParentMissingFirst", "NearestFirst"};
    gv::Image images[3];
    for (int i = 0; i < 3; ++i) {
        gv::VolumeDesc d = sphereTree();
        d.maxLoadsPerFrame = 16;  // a budget, so the policy decides what comes first
        d.policy = policies[i];
        gv::Volume volume(d, gpuSphere());
        gv::RenderTarget target(64, 64);
        const ProgressiveRun r = runProgressive(volume, target, orbit(), 1000);
        MESSAGE(std::string(names[i]) << ": converged " << r.converged << " after " << r.frames << " frames, " << r.deferred << " deferred");
        CHECK(r.converged);
        CHECK(r.maxLoads <= 16);
        CHECK(r.deferred > 0);
        images[i] = r.image;
    }
    gvtest::checkImage(images[1], images[0], "requests_policy_parent_missing_first", kSameImage);
    gvtest::checkImage(images[2], images[0], "requests_policy_nearest_first", kSameImage);
}


namespace {

// The sphere, but the first `failures` bricks throw: a producer bug or a failed file read.
class FlakySphere final : public gv::CpuProducer {
public:
    explicit FlakySphere(int failures) : left_(failures) {}
    std::string name() const override { return "flaky sphere"; }
    gv::NodeAnswer classify(const gv::NodeBox& box) const override { return sphere_.classify(box); }
    gv::BrickResult produceBrick(const gv::NodeBox& box, gv::BrickVoxels& voxels) const override {
        if (left_.fetch_sub(1) > 0) throw std::runtime_error("flaky sphere: brick failed");
        return sphere_.produceBrick(box, voxels);
    }

private:
    gvexample::SphereCpuProducer sphere_;
    mutable std::atomic<int> left_;
};

} // namespace

TEST_CASE("requests: a throwing producer cancels its jobs, the volume stays consistent and converges") {
    GV_REQUIRE_CONTEXT();
    gv::VolumeDesc d = sphereTree(10);
    d.workerThreads = 2;
    gv::Volume volume(d, std::make_shared<FlakySphere>(5));
    gv::RenderTarget target(64, 64);
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.maxQualityRounds = 200;
    CHECK_THROWS_WITH(volume.renderFrame(orbit(), target, o), doctest::Contains("brick failed"));
    gv::gl::checkGlError("after the failed frame");  // e.g. no timer query left open
    gv::FrameStats s;
    for (int i = 0; i < 10 && !s.converged; ++i) {  // each failing call uses up one or two failures
        try {
            s = volume.renderFrame(orbit(), target, o);
        } catch (const std::runtime_error&) {  // the remaining failures
        }
    }
    REQUIRE(s.converged);
    gvtest::checkImage(gv::readTexture(target.color), unconstrained(orbit(), 64), "requests_after_producer_error", {4, 1.0, 0.0});  // CPU vs GPU producer: GPU = CPU bound
}

TEST_CASE("requests: a per-render maxDepth limits that render only") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(sphereTree(10), std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(64, 64);
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.maxDepth = 2;
    gv::FrameStats shallow = volume.renderFrame(orbit(), target, o);
    CHECK(shallow.converged);
    o.maxDepth = 0;  // the tree's depth again: nodes at level 2 must not have become terminal
    const gv::FrameStats full = volume.renderFrame(orbit(), target, o);
    CHECK(full.converged);
    CHECK(full.subdivisions > 0);
    gvtest::checkImage(gv::readTexture(target.color), unconstrained(orbit(), 64), "requests_depth_limit_lifted", kSameImage);
}

TEST_CASE("requests: a cache too small for the view is reported once with the numbers, and a frame loop can stop") {
    // 200 brick slots for a view that needs ~700: every later request starved and a loop until
    // `converged` ran for ever with nothing logged.
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(tooSmallForTheOrbit(), gpuSphere());
    gv::RenderTarget target(128, 128);
    std::vector<std::string> warnings;
    gv::setLogSink([&](gv::LogLevel level, const std::string& m) {
        if (level == gv::LogLevel::Warning) warnings.push_back(m);
    });
    gv::FrameStats s;
    int frames = 0;
    do {
        s = volume.renderFrame(orbit(), target);  // progressive: one round a frame
    } while (!s.converged && !s.starvedOnly && ++frames < 200);
    for (int i = 0; i < 5; ++i) volume.renderFrame(orbit(), target);  // starving on: no new warning
    gv::setLogSink(nullptr);
    MESSAGE("stopped after " << frames + 1 << " frames: " << s.starved << " starved");
    CHECK(s.starvedOnly);
    CHECK_FALSE(s.converged);
    CHECK(frames < 50);
    const gv::Volume::CacheShortfall& shortfall = volume.cacheTooSmall();
    CHECK(shortfall.happened);
    CHECK(shortfall.slotCapacity == 199);
    CHECK(shortfall.slotsUsed == 199);
    CHECK(shortfall.loadsRefused > 0);
    REQUIRE(warnings.size() == 1);
    CAPTURE(warnings[0]);
    CHECK(warnings[0].find("the cache is too small for this view") != std::string::npos);
    CHECK(warnings[0].find("holds 199 of 199 brick slots and asked for " + std::to_string(shortfall.loadsRefused) +
                           " more") != std::string::npos);
    CHECK(warnings[0].find("TreeDesc::brickPoolBytes") != std::string::npos);
    // A cache that holds the view converges without a warning.
    gv::Volume roomy(sphereTree(), gpuSphere());
    const gv::FrameStats q = roomy.renderFrame(orbit(), target, quality());
    CHECK(q.converged);
    CHECK_FALSE(q.starvedOnly);
    CHECK_FALSE(roomy.cacheTooSmall().happened);
}

TEST_CASE("requests: quality mode with a cache too small for the view stops when nothing more can be served") {
    // The coarse first image and the partial rounds (RenderOptions::coarseFirst, redoTiles) must
    // stop like whole rounds do: starved, not after every allowed round.
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(tooSmallForTheOrbit(), gpuSphere());
    gv::RenderTarget target(128, 128);
    gv::setLogSink([](gv::LogLevel, const std::string&) {});
    const gv::FrameStats q = volume.renderFrame(orbit(), target, quality());
    gv::setLogSink(nullptr);
    MESSAGE("quality with 199 slots: " << q.rounds << " rounds (" << q.coarseRounds << " coarse, " << q.partialRounds
                                       << " partial), starved only: " << q.starvedOnly);
    CHECK(q.starvedOnly);
    CHECK_FALSE(q.converged);
    CHECK(q.rounds < 40);
}


TEST_CASE("requests: invalidating a box with a level range drops only those levels' bricks there, and says how many") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(sphereTree(), gpuSphere());
    gv::RenderTarget target(96, 96);
    gv::FrameStats s;
    const gv::Image before = render(volume, target, orbit(), quality(), &s);
    REQUIRE(s.converged);
    const glm::vec3 lo(0.75f, 0.35f, 0.35f), hi(0.95f, 0.65f, 0.65f);  // a patch of the surface (x = 0.9)
    const gv::LevelRange fine{4, 0xFFFFFFFFu};
    const std::map<uint32_t, gvtest::ResidentBrick> resident = gvtest::residentBricks(volume);
    const auto meets = [&](const gv::NodeBox& b) {
        return glm::all(glm::lessThanEqual(b.min, hi)) && glm::all(glm::greaterThanEqual(b.min + b.size, lo));
    };
    uint32_t inRange = 0, coarser = 0;
    for (const auto& [node, r] : resident)
        if (meets(r.box)) (fine.contains(r.box.level) ? inRange : coarser) += 1;
    REQUIRE(inRange > 10);
    REQUIRE(coarser > 0);

    const gv::InvalidationStats dropped = volume.invalidate(lo, hi, 0.0f, fine);
    MESSAGE("box: " << inRange << " resident bricks of levels >= 4, " << coarser << " coarser; dropped " << dropped.bricksDropped
                    << " bricks, " << dropped.subtreesDropped << " subtrees, reopened " << dropped.nodesReopened);
    CHECK(dropped.bricksDropped == inRange);
    const std::map<uint32_t, gvtest::ResidentBrick> now = gvtest::residentBricks(volume);
    for (const auto& [node, r] : resident) {
        const bool keeps = !meets(r.box) || !fine.contains(r.box.level);
        const auto found = now.find(node);
        CHECK_MESSAGE((found != now.end() && found->second.slot == r.slot) == keeps, "node " << node << " level " << r.box.level);
    }

    const gv::Image after = render(volume, target, orbit(), quality(), &s);
    REQUIRE(s.converged);
    MESSAGE("produced again: " << s.bricksProduced << " bricks");
    CHECK(s.bricksProduced > 0);
    // The dropped bricks, and one fill for each reopened empty or constant node that rays reach
    // (it turns uniform again): nothing outside the box and the range.
    CHECK(s.bricksProduced <= uint64_t(dropped.bricksDropped) + dropped.nodesReopened);
    CHECK(gv::compareImages(after, before).maxAbs <= 1);  // the same producer: the same image

    CHECK_THROWS_WITH_AS(volume.invalidate(lo, hi, 0.0f, gv::LevelRange{5, 2}), doctest::Contains("levels.minLevel"), gv::Error);
}
