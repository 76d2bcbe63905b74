// Acceptance tests of the ray-guided core on the simple sphere (issue: Ray-guided core).
// Images are 128^2 or smaller so the suite stays fast on a 2-core llvmpipe; the sphere at the
// size users see (512^2) is in tests/gl/test_user_size.cpp, run on one backend only.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/sphere_reference.hpp"
#include "common/sphere_scene.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/error.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>

namespace {

using gvexample::SphereParams;
using gvtest::camera;
using gvtest::checkAgainstAnalytic;
using gvtest::cpuSphere;
using gvtest::gpuSphere;
using gvtest::quality;
using gvtest::renderImage;
using gvtest::treeDesc;

long residentKiB() {
    std::ifstream statm("/proc/self/statm");
    long pages = 0, resident = 0;
    statm >> pages >> resident;
    return resident * 4;  // 4 KiB pages
}

// True when the segment from `eye` to `q` enters the sphere: q is hidden by it (or inside it).
bool hiddenBySphere(const glm::vec3& eye, const glm::vec3& q, const glm::vec3& centre, float radius) {
    const glm::vec3 d = q - eye;
    const float length = glm::length(d);
    const glm::vec3 dir = d / length;
    const glm::vec3 oc = eye - centre;
    const float b = glm::dot(oc, dir);
    const float disc = b * b - (glm::dot(oc, oc) - radius * radius);
    if (disc < 0.0f) return false;
    const float tEnter = -b - std::sqrt(disc);
    return tEnter >= 0.0f && tEnter <= length;
}

} // namespace

TEST_CASE("sphere: quality mode converges to zero requests and matches the analytic reference") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(treeDesc(), gpuSphere());
    gv::RenderTarget target(128, 128);
    gv::FrameStats s;
    const gv::Image image = renderImage(volume, target, camera(), quality(), &s);
    MESSAGE("converged in " << s.rounds << " rounds, " << s.bricksProduced << " bricks, " << s.subdivisions << " subdivisions");
    CHECK(s.converged);
    CHECK(s.lastRequests == 0);
    CHECK(s.starved == 0);
    checkAgainstAnalytic(image, camera(), "sphere_vs_analytic", 35.0);
    // llvmpipe is deterministic; the tolerance covers other Mesa versions' rounding.
    gvtest::checkGolden(image, "core/sphere_gpu_quality", {24, 0.5, 0.0});
}

TEST_CASE("sphere: any renderer workgroup shape gives the same image, impossible shapes are refused") {
    GV_REQUIRE_CONTEXT();
    // 100^2 is not a multiple of any shape below but 4 x 4: the edge groups run partly outside.
    gv::RenderTarget target(100, 100);
    gv::Image images[4];
    const uint32_t shapes[4][2] = {{8, 8}, {16, 4}, {3, 5}, {32, 32}};
    for (int i = 0; i < 4; ++i) {
        gv::VolumeDesc d = treeDesc();
        d.renderGroupWidth = shapes[i][0];
        d.renderGroupHeight = shapes[i][1];
        gv::Volume volume(d, gpuSphere());
        gv::FrameStats s;
        images[i] = renderImage(volume, target, camera(), quality(), &s);
        CHECK(s.converged);
    }
    for (int i = 1; i < 4; ++i) {
        const gv::ImageDiff d = gv::compareImages(images[i], images[0]);
        MESSAGE("shape " << shapes[i][0] << " x " << shapes[i][1] << ": max " << d.maxAbs << ", mean " << d.meanAbs
                         << ", " << d.differingPixels << " pixels differ");
        // Not bit-exact: which rays share a SIMD batch changes with the shape, and llvmpipe's
        // rounding with it (one step in a handful of pixels).
        CHECK(d.maxAbs <= 1);
        CHECK(d.differingPixels <= 20);
    }
    for (const auto& bad : {std::pair<uint32_t, uint32_t>{0, 8}, {64, 32}}) {
        gv::VolumeDesc d = treeDesc();
        d.renderGroupWidth = bad.first;
        d.renderGroupHeight = bad.second;
        bool threw = false;
        try {
            gv::Volume volume(d, gpuSphere());
        } catch (const gv::Error& e) {
            threw = true;
            CHECK(std::string(e.what()).find("renderGroupWidth") != std::string::npos);
            CHECK(e.code() == gv::ErrorCode::BadArgument);
        }
        CHECK(threw);
    }
}

TEST_CASE("sphere: descents restarted from the left node's parent or from the ancestor stack visit fewer nodes for the same image, requests and bricks") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(96, 96);
    constexpr int kTraversals = 3;
    gv::Image images[kTraversals];
    gv::FrameStats converge[kTraversals], counted[kTraversals];
    const gv::Traversal traversals[kTraversals] = {gv::Traversal::Restart, gv::Traversal::ParentRestart,
                                                   gv::Traversal::AncestorStack};
    for (int i = 0; i < kTraversals; ++i) {
        gv::VolumeDesc d = treeDesc();
        // Buffer bricks: in an atlas a brick's rounding depends on its slot, and which slot it
        // gets on which ray's request wins the race (1/255 at one pixel now and then).
        d.tree.brickStorage = gv::BrickStorage::Buffer;
        d.traversal = traversals[i];
        gv::Volume volume(d, gpuSphere());
        images[i] = renderImage(volume, target, camera(), quality(), &converge[i]);
        gv::RenderOptions stats;
        stats.freezeCache = true;
        stats.collectRenderStats = true;
        renderImage(volume, target, camera(), stats, &counted[i]);
        CHECK(converge[i].converged);
    }
    for (int i = 1; i < kTraversals; ++i) {
        const gv::ImageDiff diff = gv::compareImages(images[i], images[0]);
        MESSAGE("restart: " << counted[0].descentsPerRay << " descents, " << counted[0].nodeVisitsPerRay
                            << " node visits per ray; traversal " << i << ": " << counted[i].descentsPerRay
                            << " descents, " << counted[i].nodeVisitsPerRay << " node visits; images: max "
                            << diff.maxAbs << ", " << diff.differingPixels << " pixels differ; " << converge[0].requests
                            << " / " << converge[i].requests << " requests, " << converge[0].bricksProduced << " / "
                            << converge[i].bricksProduced << " bricks");
        // The same nodes are found, so everything downstream is identical, not merely close.
        CHECK(diff.maxAbs == 0);
        CHECK(converge[i].requests == converge[0].requests);
        CHECK(converge[i].bricksProduced == converge[0].bricksProduced);
        CHECK(counted[i].descentsPerRay == counted[0].descentsPerRay);
        CHECK(counted[i].nodeVisitsPerRay < 0.75 * counted[0].nodeVisitsPerRay);
    }
    // The stack starts most descents a level or two above the node they end at.
    CHECK(counted[2].nodeVisitsPerRay < counted[1].nodeVisitsPerRay);
    CHECK(counted[2].nodeVisitsPerRay < 0.65 * counted[0].nodeVisitsPerRay);

    // A 27-tree, whose node boxes are not exact in binary: the stack's common ancestor, found
    // from integer coordinates, is still the node a descent from the root passes.
    {
        gv::Image n3[2];
        gv::FrameStats n3Converge[2];
        const gv::Traversal integerTraversals[2] = {gv::Traversal::Restart, gv::Traversal::AncestorStack};
        for (int i = 0; i < 2; ++i) {
            gv::VolumeDesc d = treeDesc(6, 0, 3);
            d.tree.brickStorage = gv::BrickStorage::Buffer;
            d.traversal = integerTraversals[i];
            gv::Volume volume(d, gpuSphere());
            n3[i] = renderImage(volume, target, camera(), quality(), &n3Converge[i]);
            CHECK(n3Converge[i].converged);
        }
        const gv::ImageDiff diff = gv::compareImages(n3[1], n3[0]);
        MESSAGE("N = 3, restart against ancestor stack: max " << diff.maxAbs << ", " << diff.differingPixels
                                                              << " pixels differ; " << n3Converge[0].bricksProduced << " / "
                                                              << n3Converge[1].bricksProduced << " bricks");
        CHECK(diff.maxAbs == 0);
        CHECK(n3Converge[1].bricksProduced == n3Converge[0].bricksProduced);
    }

    gv::VolumeDesc bad = treeDesc();
    bad.traversal = static_cast<gv::Traversal>(7);
    try {
        gv::Volume volume(bad, gpuSphere());
        FAIL("a traversal that is not a Traversal value was accepted");
    } catch (const gv::Error& e) {
        CHECK(std::string(e.what()).find("VolumeDesc::traversal") != std::string::npos);
    }
}

TEST_CASE("sphere: levels made ahead converge in fewer rounds to the image of one level per round, the same every run") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(128, 128);
    struct Run {
        gv::Image image;
        gv::FrameStats stats;
    };
    const auto converge = [&](std::shared_ptr<const gv::Producer> producer, uint32_t levelsAhead) {
        gv::VolumeDesc d = treeDesc();
        // Buffer bricks: in an atlas a brick's rounding depends on its slot (see the traversal test).
        d.tree.brickStorage = gv::BrickStorage::Buffer;
        gv::Volume volume(d, std::move(producer));
        gv::RenderOptions o = quality();
        o.levelsAhead = levelsAhead;
        Run r;
        r.image = renderImage(volume, target, camera(), o, &r.stats);
        CHECK(r.stats.converged);
        return r;
    };
    for (const bool gpu : {true, false}) {
        CAPTURE(gpu);
        const Run one = converge(gpu ? gpuSphere() : cpuSphere(), 0);
        const Run ahead = converge(gpu ? gpuSphere() : cpuSphere(), 3);
        const Run again = converge(gpu ? gpuSphere() : cpuSphere(), 3);
        const gv::ImageDiff d = gv::compareImages(ahead.image, one.image);
        MESSAGE((gpu ? "GPU" : "CPU") << " producer: one level per round " << one.stats.rounds << " rounds, "
                                      << one.stats.tilesUsed << " tiles, " << one.stats.slotsUsed << " bricks; three ahead "
                                      << ahead.stats.rounds << " rounds, " << ahead.stats.tilesUsed << " tiles ("
                                      << ahead.stats.predictedSubdivisions << " predicted), " << ahead.stats.slotsUsed
                                      << " bricks; images max " << d.maxAbs << ", " << d.differingPixels << " pixels differ");
        CHECK(one.stats.predictedSubdivisions == 0);
        CHECK(ahead.stats.predictedSubdivisions > 0);
        CHECK(ahead.stats.rounds < one.stats.rounds);
        // Nodes made ahead of the rays, bricks only where they land: a few more tiles, no more
        // bricks (the levels skipped need none).
        CHECK(ahead.stats.tilesUsed > one.stats.tilesUsed);
        CHECK(ahead.stats.tilesUsed < 2 * one.stats.tilesUsed);
        CHECK(ahead.stats.slotsUsed <= one.stats.slotsUsed);
        // The same converged image: identical here; up to 3/255 at 0.2 % of the pixels of the
        // example's 1080p sphere in an atlas (rays drawn from other brick slots).
        CHECK(d.maxAbs <= 4);
        CHECK(d.differingPixels < target.width() * target.height() / 50);
        // The largest levels ahead any ray asked for (request_ahead.comp), not the wish of whichever
        // ray won the request: the same tree every run.
        CHECK(again.stats.rounds == ahead.stats.rounds);
        CHECK(again.stats.requests == ahead.stats.requests);
        CHECK(again.stats.tilesUsed == ahead.stats.tilesUsed);
        CHECK(again.stats.slotsUsed == ahead.stats.slotsUsed);
        CHECK(gv::compareImages(again.image, ahead.image).maxAbs == 0);
    }
    gv::Volume volume(treeDesc(), gpuSphere());
    gv::RenderOptions bad = quality();
    bad.levelsAhead = 4;
    try {
        volume.renderFrame(camera(), target, bad);
        FAIL("levelsAhead = 4 was accepted");
    } catch (const gv::Error& e) {
        CHECK(std::string(e.what()).find("RenderOptions::levelsAhead") != std::string::npos);
    }
}

TEST_CASE("sphere: GPU and CPU producers, mapped and device-local pools, give the same image") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(96, 96);
    gv::Image images[4];
    const gv::PoolPlacement placements[2] = {gv::PoolPlacement::Mapped, gv::PoolPlacement::DeviceLocal};
    for (int i = 0; i < 4; ++i) {
        gv::Volume volume(treeDesc(10, 0, 2, placements[i % 2]), i < 2 ? gpuSphere() : cpuSphere());
        CHECK(volume.placement() == placements[i % 2]);
        gv::FrameStats s;
        images[i] = renderImage(volume, target, camera(), quality(), &s);
        CHECK(s.converged);
    }
    // Same producer, other placement: the same image up to the last bit in a few pixels (the
    // request order, hence where bricks sit in the atlas, varies between runs on multi-threaded
    // drivers, and hardware filter weights depend on the atlas position; 2 pixels on the H100).
    gvtest::checkImage(images[1], images[0], "gpu_device_local_vs_mapped", {1, 1.0 / 255.0, 0.0});
    // GPU = CPU: mean within 1/255 of full scale (1.0 in 8-bit steps). llvmpipe gives identical
    // images; on the H100, packUnorm/half rounding differs in the last bit for ~2 % of pixels
    // (max 1 step, mean 0.010 steps measured).
    gvtest::checkImage(images[2], images[0], "cpu_mapped_vs_gpu", {4, 1.0, 0.0});
    gvtest::checkImage(images[3], images[0], "cpu_device_local_vs_gpu", {4, 1.0, 0.0});
}

TEST_CASE("sphere: lazy - virtual resolution does not change the work, 8192^3 vs 1024^3") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(128, 128);
    gv::FrameStats deep, shallow;
    gv::Volume v8192(treeDesc(10), gpuSphere());  // 8 * 2^10 = 8192
    renderImage(v8192, target, camera(), quality(), &deep);
    gv::Volume v1024(treeDesc(7), gpuSphere());   // 8 * 2^7 = 1024
    renderImage(v1024, target, camera(), quality(), &shallow);
    MESSAGE("bricks 8192^3: " << deep.bricksProduced << ", 1024^3: " << shallow.bricksProduced);
    CHECK(deep.converged);
    CHECK(shallow.converged);
    const double ratio = double(deep.bricksProduced) / double(shallow.bricksProduced);
    CHECK(ratio <= 1.5);
    CHECK(ratio >= 1.0 / 1.5);
}

TEST_CASE("sphere: lazy - a view of a quarter of the sphere produces < 40% of the bricks") {
    GV_REQUIRE_CONTEXT();
    const gv::Camera full = camera(0.0f, 0.0f);
    gv::Camera quarter = full;
    // Same pixel size, a quarter of the frustum: the top-left quadrant of the full view.
    quarter.projection = glm::translate(glm::mat4(1.0f), glm::vec3(1.0f, -1.0f, 0.0f)) *
                         glm::scale(glm::mat4(1.0f), glm::vec3(2.0f, 2.0f, 1.0f)) * full.projection;
    gv::FrameStats fullStats, quarterStats;
    {
        gv::Volume v(treeDesc(), gpuSphere());
        gv::RenderTarget target(128, 128);
        renderImage(v, target, full, quality(), &fullStats);
    }
    {
        gv::Volume v(treeDesc(), gpuSphere());
        gv::RenderTarget target(64, 64);
        renderImage(v, target, quarter, quality(), &quarterStats);
    }
    const double share = double(quarterStats.bricksProduced) / double(fullStats.bricksProduced);
    MESSAGE("full view " << fullStats.bricksProduced << " bricks, quarter view " << quarterStats.bricksProduced
                         << " (" << share * 100.0 << " %)");
    CHECK(share < 0.40);
}

TEST_CASE("sphere: lazy - no brick is produced whose node is entirely hidden behind the surface") {
    GV_REQUIRE_CONTEXT();
    // Proxy: the region that the rendered sphere's opaque core hides from the eye is convex (a
    // cone behind a spherical cap), so a node box is entirely hidden exactly when its 8 corners
    // are. The core: rays reach full opacity at most 1.25 voxels of the level they blend with
    // (one above the finest: 2 finest voxels) inside r, plus half a step; we take r minus 4
    // finest voxels. No brick may belong to a node hidden by it. (Bricks entirely behind the
    // centre plane do exist: the silhouette's anti-aliased fringe is seen past the tangent circle.)
    const gv::Camera cam = camera(0.0f, 0.0f);
    gv::Volume volume(treeDesc(), gpuSphere());
    gv::RenderTarget target(128, 128);
    gv::FrameStats s;
    renderImage(volume, target, cam, quality(), &s);
    REQUIRE(s.converged);
    const glm::vec3 eye = glm::vec3(glm::inverse(cam.view * cam.model) * glm::vec4(0, 0, 0, 1));
    const SphereParams sphere;
    uint32_t finestLevel = 0;
    for (uint32_t slot = 1; slot < volume.layout().brickCount; ++slot) {
        const gv::NodeId owner = volume.cache().slotOwner(gv::SlotId{slot});
        if (owner != gv::kNoNode) finestLevel = std::max(finestLevel, volume.nodeBox(owner).level);
    }
    const float coreRadius = sphere.radius - 4.0f * volume.nodeBox(gv::kRootNode).voxelSize / float(1u << finestLevel);
    uint32_t hidden = 0, behindCentrePlane = 0, total = 0;
    for (uint32_t slot = 1; slot < volume.layout().brickCount; ++slot) {
        const gv::NodeId owner = volume.cache().slotOwner(gv::SlotId{slot});
        if (owner == gv::kNoNode) continue;
        ++total;
        const gv::NodeBox box = volume.nodeBox(owner);
        bool allHidden = true;
        for (int c = 0; c < 8 && allHidden; ++c) {
            const glm::vec3 corner = box.min + box.size * glm::vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
            allHidden = hiddenBySphere(eye, corner, sphere.centre, coreRadius);
        }
        hidden += allHidden ? 1 : 0;
        if (allHidden) MESSAGE("hidden brick: used in frame " << volume.lastUsedFrame(gv::SlotId{slot}) << " of " << volume.frame() << ", level " << box.level << " min " << box.min.x << "," << box.min.y << "," << box.min.z << " size " << box.size);
        behindCentrePlane += box.min.z + box.size < sphere.centre.z ? 1 : 0;
    }
    MESSAGE(total << " bricks in cache (finest level " << finestLevel << "), " << hidden << " entirely hidden, " << behindCentrePlane
                  << " entirely behind the centre plane; converged in " << s.rounds << " rounds");
    CHECK(total > 100);
    CHECK(hidden == 0);
    // Rays ask ahead while the coarse levels show them nearly transparent (GV_ASK_AHEAD_OPACITY),
    // so the view converges in fewer rounds than one per missing region along grazing rays,
    // still with no hidden brick; asking for the first missing region only, it takes more.
    // Counted with every round rendering the whole target (coarseFirst and redoTiles add rounds
    // of their own, cheaper ones) and one level per round (levelsAhead makes several levels a
    // round, which leaves fewer rounds for asking ahead to save: measured on its own below).
    gv::RenderOptions wholeRounds = quality();
    wholeRounds.coarseFirst = false;
    wholeRounds.redoTiles = false;
    gv::RenderOptions predicting = wholeRounds;
    wholeRounds.levelsAhead = 0;
    gv::Volume askingAhead(treeDesc(), gpuSphere());
    gv::FrameStats a;
    renderImage(askingAhead, target, cam, wholeRounds, &a);
    REQUIRE(a.converged);
    gv::Volume firstOnly(treeDesc(), gpuSphere());
    gv::RenderOptions noAskAhead = wholeRounds;
    noAskAhead.askAhead = false;
    gv::FrameStats f;
    renderImage(firstOnly, target, cam, noAskAhead, &f);
    REQUIRE(f.converged);
    MESSAGE("asking ahead: " << a.rounds << " rounds, " << a.slotsUsed << " bricks; first missing region only: " << f.rounds
                             << " rounds, " << f.slotsUsed << " bricks; the defaults: " << s.rounds << " rounds (" << s.coarseRounds
                             << " coarse, " << s.partialRounds << " partial), " << s.slotsUsed << " bricks");
    CHECK(a.rounds <= 10);  // 8 measured, 14 without asking ahead
    CHECK(a.rounds + 4 <= f.rounds);
    CHECK(a.slotsUsed <= f.slotsUsed + f.slotsUsed / 50);  // the same bricks, within 2 %
    // Levels made ahead (the default levelsAhead): fewer whole rounds again, the same bricks
    // within 2 %, and still none hidden (the defaults' cache above).
    gv::Volume ahead(treeDesc(), gpuSphere());
    gv::FrameStats p;
    renderImage(ahead, target, cam, predicting, &p);
    REQUIRE(p.converged);
    MESSAGE("levels made ahead: " << p.rounds << " whole rounds, " << p.slotsUsed << " bricks, " << p.predictedSubdivisions
                                  << " predicted subdivisions");
    CHECK(p.predictedSubdivisions > 0);
    CHECK(p.rounds + 1 <= a.rounds);  // 7 against 8 measured
    CHECK(p.slotsUsed <= a.slotsUsed + a.slotsUsed / 50);
    // The coarse image and the partial rounds produce the same bricks, within 2 %.
    CHECK(s.slotsUsed <= a.slotsUsed + a.slotsUsed / 50);
    CHECK(s.coarseRounds > 0);
    CHECK(s.partialRounds > 0);
}

TEST_CASE("sphere: a 64-brick cache runs 200 frames: starved counted, coarse but correct, no growth") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(treeDesc(10, 65), gpuSphere());  // 64 slots + the null slot
    gv::RenderTarget target(96, 96);
    gv::RenderOptions progressive;
    uint64_t starved = 0;
    long rssAfterWarmup = 0;
    gv::Image image;
    for (int f = 0; f < 200; ++f) {
        const gv::FrameStats s = volume.renderFrame(camera(), target, progressive);
        starved += s.starved;
        CHECK(s.slotsUsed <= 64);
        if (f == 20) rssAfterWarmup = residentKiB();
    }
    gv::gl::checkGlError("200 frames");
    image = gv::readTexture(target.color);
    const long growth = residentKiB() - rssAfterWarmup;
    MESSAGE("starved requests over 200 frames: " << starved << ", resident growth after warm-up " << growth << " KiB");
    CHECK(starved > 0);
    CHECK(growth < 1024);
    const gv::Image reference = gvtest::renderSphereReference(SphereParams{}, camera(), 96, 96);
    const gv::ImageDiff d = gvtest::checkImage(image, reference, "sphere_64_bricks", {255, 255.0, 20.0});
    MESSAGE("PSNR with 64 bricks: " << d.psnr << " dB");
}

TEST_CASE("sphere: after an orbit that evicts, the start view converges to the same image") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(96, 96);
    gv::FrameStats big;
    {
        gv::Volume measure(treeDesc(), gpuSphere());
        renderImage(measure, target, camera(), quality(), &big);
    }
    // Room for one view and a quarter: every other view must evict.
    const uint32_t bricks = uint32_t(double(big.slotsUsed) * 1.25) + 1;
    gv::Volume volume(treeDesc(10, bricks), gpuSphere());
    const gv::Image first = renderImage(volume, target, camera(), quality());
    uint64_t evicted = 0;
    for (int step = 1; step < 8; ++step) {
        gv::FrameStats s;
        renderImage(volume, target, camera(30.0f + 45.0f * float(step), 20.0f), quality(), &s);
        evicted += s.slotsEvicted;
    }
    gv::FrameStats back;
    const gv::Image again = renderImage(volume, target, camera(), quality(), &back);
    MESSAGE("cache of " << bricks << " bricks, " << evicted << " slots evicted during the orbit");
    CHECK(evicted > 0);
    CHECK(back.converged);
    gvtest::checkImage(again, first, "orbit_return", {8, 1.0, 0.0});  // mean <= 1/255 of full scale
}

TEST_CASE("sphere: a 27-tree (N = 3) renders the sphere correctly") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(treeDesc(6, 0, 3), gpuSphere());  // 8 * 3^6 = 5832^3 virtual voxels
    gv::RenderTarget target(128, 128);
    gv::FrameStats s;
    const gv::Image image = renderImage(volume, target, camera(), quality(), &s);
    CHECK(s.converged);
    checkAgainstAnalytic(image, camera(), "sphere_n3", 30.0);
    MESSAGE("N = 3: " << s.bricksProduced << " bricks");
}

TEST_CASE("sphere: depth output and an input depth texture follow GL window-space conventions") {
    GV_REQUIRE_CONTEXT();
    const gv::Camera cam = camera(0.0f, 0.0f);
    gv::Volume volume(treeDesc(), gpuSphere());
    gv::RenderTarget target(64, 64);
    renderImage(volume, target, cam, quality());

    std::vector<float> depth(64 * 64);
    glGetTextureImage(target.depth.id(), 0, GL_RED, GL_FLOAT, GLsizei(depth.size() * 4), depth.data());
    // Centre pixel: the sphere's front point, tree (0.5, 0.5, 0.9), projected like GL would.
    const glm::vec4 clip = cam.projection * cam.view * cam.model * glm::vec4(0.5f, 0.5f, 0.9f, 1.0f);
    const float expected = clip.z / clip.w * 0.5f + 0.5f;
    CHECK(std::abs(depth[32 * 64 + 32] - expected) < 2e-3f);
    CHECK(depth[0] == 1.0f);  // corner: nothing hit

    // A GL depth buffer at the near plane everywhere hides the whole volume: no rays, no requests.
    gv::gl::Texture occluder({GL_TEXTURE_2D, GL_DEPTH_COMPONENT32F, 64, 64, 1, 1, GL_NEAREST, "occluder"});
    const float zero = 0.0f;
    glClearTexImage(occluder.id(), 0, GL_DEPTH_COMPONENT, GL_FLOAT, &zero);
    gv::RenderOptions o = quality();
    o.inputDepth = &occluder;
    gv::FrameStats s;
    const gv::Image hidden = renderImage(volume, target, cam, o, &s);
    CHECK(s.lastRequests == 0);
    size_t visible = 0;
    for (size_t i = 3; i < hidden.rgba.size(); i += 4) visible += hidden.rgba[i] != 0;
    CHECK(visible == 0);
}

TEST_CASE("sphere: time budget cancels what does not fit, clear cache rebuilds the same image") {
    GV_REQUIRE_CONTEXT();
    // Buffer brick storage, so that the same bricks give the same image to the bit. In an atlas,
    // a brick's texture coordinates round by where its slot lies, and which slot a brick gets
    // depends on which ray's request won the race (its distance orders the requests): 1/255 at
    // one pixel of this 64^2 image in about half the runs.
    gv::VolumeDesc desc = treeDesc();
    desc.tree.brickStorage = gv::BrickStorage::Buffer;
    gv::Volume volume(desc, cpuSphere());
    gv::RenderTarget target(64, 64);
    gv::RenderOptions budget;
    budget.mode = gv::RenderMode::TimeBudget;
    budget.productionBudgetMs = 1e-6;  // spent before the first job
    const gv::FrameStats first = volume.renderFrame(camera(), target, budget);
    CHECK(first.cancelled == first.served);
    CHECK(volume.cache().stats().tilesUsed == 0);

    const gv::Image converged = renderImage(volume, target, camera(), quality());
    CHECK(volume.cache().stats().slotsUsed > 1);
    volume.clearCache();
    CHECK(volume.cache().stats().tilesUsed == 0);
    gv::FrameStats again;
    const gv::Image rebuilt = renderImage(volume, target, camera(), quality(), &again);
    CHECK(again.converged);
    CHECK(again.subdivisions > 0);
    gvtest::checkImage(rebuilt, converged, "clear_cache_rebuild", {0, 0.0, 0.0});

    gv::RenderOptions frozen;
    frozen.freezeCache = true;
    gv::FrameStats f;
    const gv::Image still = renderImage(volume, target, camera(10.0f, 20.0f), frozen, &f);
    CHECK(f.requests == 0);
    CHECK(f.rounds == 1);
}

TEST_CASE("sphere: a close-up from just outside the cube converges with no ray giving up") {
    GV_REQUIRE_CONTEXT();
    // Regression: rays whose point rounded just outside their node's box (the child index is
    // clamped into the parent) computed an exit behind them and looped until the visit bound,
    // so progressive rendering of this view never converged.
    gv::Volume volume(treeDesc(), gpuSphere());
    gv::RenderTarget target(128, 128);  // 96^2 happens to miss the bad rays
    gv::FrameStats s;
    renderImage(volume, target, gvexample::orbitCamera(30.0f, 20.0f, 1.25f, 1.0f), quality(), &s);
    CHECK(s.converged);
    CHECK(s.raysTruncated == 0);
}

TEST_CASE("sphere: with the level blend off each sample reads its level alone, close to the analytic sphere") {
    GV_REQUIRE_CONTEXT();
    // RenderOptions::levelBlend = false (GV_NO_LEVEL_BLEND): one brick fetch per sample. The
    // silhouette moves by up to half a voxel where the blend stood between two levels, so the
    // analytic check keeps its edge margin and PSNR floor; the image must differ from the
    // blended one (the option took effect) yet not by much.
    gv::Volume volume(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
    gv::RenderTarget target(256, 256);
    const gv::Camera cam = gvtest::camera();
    const gv::Image blended = gvtest::renderImage(volume, target, cam, gvtest::quality());
    gv::RenderOptions o = gvtest::quality();
    o.levelBlend = false;
    gv::FrameStats stats;
    const gv::Image single = gvtest::renderImage(volume, target, cam, o, &stats);
    CHECK(stats.converged);
    const gv::ImageDiff d = gv::compareImages(single, blended);
    MESSAGE("level blend off against on: mean " << d.meanAbs << "/255, max " << d.maxAbs << ", " << d.psnr << " dB");
    CHECK(d.maxAbs > 0);
    CHECK(d.psnr > 35.0);
    gvtest::checkAgainstAnalytic(single, cam, "sphere_no_level_blend", 30.0);
}
