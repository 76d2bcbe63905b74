// The CSG scene example's producer (issue: Procedural producers, item 3; examples/05-csg-scene):
// a golden image, an independent reference at 256^2 (CPU sphere tracing of the C++ twin of the
// field, tests/common/field_reference.hpp), the GPU bricks against the C++ twin, the node oracle's
// bound, and edits: invalidating what an edit changed re-produces a fraction of the bricks and
// gives the image of a fresh volume. Images are 96^2 but for the reference's, the tree 1024^3
// virtual voxels: llvmpipe on 2 cores.
#include "common/field_reference.hpp"
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "csg.hpp"
#include "harness.hpp"

#include "gv/error.hpp"
#include "gv/gl/objects.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <memory>
#include <random>
#include <vector>

namespace {

using gvexample::CsgDefaultScene;
using gvexample::CsgGpuProducer;
using gvexample::CsgScene;

constexpr int kSize = 96;

gv::VolumeDesc treeDesc(uint32_t maxDepth = 7) {
    gv::VolumeDesc d;
    d.tree.maxDepth = maxDepth;
    d.tree.brickPoolBytes = size_t(24) << 20;
    d.tree.nodePoolBytes = size_t(2) << 20;
    d.workerThreads = 2;
    return d;
}

gv::Camera camera() { return gvexample::orbitCamera(30.0f, 28.0f, 2.7f, 1.0f); }

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    return o;
}

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Rendered {
    gv::Image image;
    gv::FrameStats stats;
};

Rendered render(gv::Volume& volume, gv::RenderTarget& target) {
    Rendered r;
    r.stats = volume.renderFrame(camera(), target, quality());
    gv::gl::checkGlError("renderFrame");
    r.image = gv::readTexture(target.color);
    return r;
}

// A fresh volume of `scene`, converged.
Rendered renderFresh(const CsgScene& scene) {
    gv::Volume volume(treeDesc(), std::make_shared<CsgGpuProducer>(scene));
    gv::RenderTarget target(kSize, kSize);
    return render(volume, target);
}

double emptyOrConstantShare(const gv::ProducerTotals& t) {
    const uint64_t answers = t.nodesEmpty + t.nodesConstant + t.nodesData;
    return answers ? double(t.nodesEmpty + t.nodesConstant) / double(answers) : 0.0;
}

// The edit of the edit test: the pillar (under plain unions) moves by a quarter of its radius.
CsgScene editedScene(const CsgScene& base) {
    CsgScene s = base;
    s.primitives[CsgDefaultScene::kPillar].centre += glm::vec3(-0.04f, 0.0f, 0.03f);
    return s;
}

} // namespace

TEST_CASE("csg: quality render at 96^2 matches its golden and empty space costs no brick") {
    GV_REQUIRE_CONTEXT();
    const auto start = std::chrono::steady_clock::now();
    gv::Volume volume(treeDesc(), std::make_shared<CsgGpuProducer>());
    gv::RenderTarget target(kSize, kSize);
    const Rendered r = render(volume, target);
    const gv::ProducerTotals t = volume.producerTotals();
    MESSAGE("96^2: " << r.stats.rounds << " rounds, " << t.bricksData << " bricks kept, " << t.bricksUniform
                     << " uniform (slot freed); oracle: " << t.nodesEmpty << " empty, " << t.nodesConstant
                     << " constant, " << t.nodesData << " data (" << emptyOrConstantShare(t) * 100.0
                     << " % empty or constant), " << seconds(start) << " s");
    CHECK(r.stats.converged);
    CHECK(r.stats.starved == 0);
    CHECK(t.nodesEmpty > 0);
    CHECK(emptyOrConstantShare(t) > 0.25);
    // Bricks that the Lipschitz bound could not rule out but hold no surface come out uniform
    // (the zero normal outside the band) and free their slot; they are a minority.
    CHECK(t.bricksUniform > 0);
    CHECK(double(t.bricksUniform) < 0.25 * double(t.bricksData));
    // llvmpipe is deterministic; the tolerance covers other Mesa versions' rounding.
    gvtest::checkGolden(r.image, "procedural/csg-scene", {24, 0.5, 0.0});
}

TEST_CASE("csg: the GPU producer's bricks equal the C++ twin of the field") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(treeDesc(), std::make_shared<CsgGpuProducer>());
    gv::RenderTarget target(48, 48);
    REQUIRE(volume.renderFrame(camera(), target, quality()).converged);
    const CsgScene scene = gvexample::defaultCsgScene();
    const gv::TreeLayout& l = volume.layout();
    const gv::CacheManager& cache = volume.cache();
    const uint32_t side = l.brickSide, border = l.desc.brickBorder;
    uint32_t bricks = 0, worst = 0, over1 = 0, voxels = 0;
    for (uint32_t slot = 1; slot < cache.slotEnd() && bricks < 48; slot += 7) {
        const gv::NodeId owner = cache.slotOwner(gv::SlotId{slot});
        if (owner == gv::kNoNode) continue;
        ++bricks;
        const gv::NodeBox box = volume.nodeBox(owner);
        const std::vector<uint32_t> c0 = volume.readBrick(gv::SlotId{slot}, 0), c1 = volume.readBrick(gv::SlotId{slot}, 1);
        for (uint32_t v = 0; v < l.voxelsPerBrick; v += 3) {
            const glm::vec3 xyz(float(v % side), float((v / side) % side), float(v / (side * side)));
            const glm::vec3 p = box.min + (xyz - float(border) + 0.5f) * box.voxelSize;
            glm::vec4 colour, normal;
            gvexample::csgVoxel(scene, p, box.voxelSize, colour, normal);
            const glm::vec4 gpu[2] = {gv::unpackUnorm4x8(c0[v]), gv::unpackUnorm4x8(c1[v])};
            const glm::vec4 cpu[2] = {colour, normal};
            for (int c = 0; c < 2; ++c)
                for (int k = 0; k < 4; ++k) {
                    const uint32_t steps = uint32_t(std::lround(std::abs(gpu[c][k] - cpu[c][k]) * 255.0f));
                    worst = std::max(worst, steps);
                    over1 += steps > 1;
                }
            ++voxels;
        }
    }
    MESSAGE(bricks << " bricks, " << voxels << " voxels: largest difference " << worst << " steps, " << over1
                   << " components above 1 step");
    REQUIRE(bricks > 20);
    // The same float arithmetic in the same order; a normal right at the band's edge or a tie in a
    // min may still flip on a last-bit difference.
    CHECK(double(over1) < 1e-3 * double(voxels) * 8.0);
}

TEST_CASE("csg: the node oracle's answers hold everywhere in the node (1-Lipschitz field with the smooth union)") {
    // No GL: the C++ twin of gv_produce_node against dense sampling of the twin of the voxels.
    const CsgScene scene = gvexample::defaultCsgScene();
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    uint32_t counts[3] = {0, 0, 0}, wrong = 0;
    for (int i = 0; i < 3000; ++i) {
        const uint32_t level = 1 + uint32_t(i % 6);
        const float size = 1.0f / float(1u << level);
        gv::NodeBox box;
        box.size = size;
        box.level = level;
        box.voxelSize = size / 8.0f;
        // Nodes of the tree's grid near the scene's surface, where answers are hard.
        box.min = glm::floor(glm::vec3(unit(rng), 0.1f + 0.6f * unit(rng), unit(rng)) / size) * size;
        const gv::NodeAnswer a = gvexample::csgClassify(scene, box);
        ++counts[uint32_t(a.kind)];
        if (a.kind == gv::NodeKind::Data) continue;
        // Every voxel centre of the brick, border included, and of a finer level inside.
        for (uint32_t finer = 0; finer < 2; ++finer) {
            const float voxel = box.voxelSize / float(1u << finer);
            const int n = int(10u << finer);
            for (int z = 0; z < n; z += 1 + int(finer))
                for (int y = 0; y < n; y += 1 + int(finer))
                    for (int x = 0; x < n; ++x) {
                        const glm::vec3 p = box.min + (glm::vec3(float(x), float(y), float(z)) - 0.5f) * voxel;
                        glm::vec4 colour, normal;
                        gvexample::csgVoxel(scene, p, voxel, colour, normal);
                        if (a.kind == gv::NodeKind::Empty ? colour.a != 0.0f : colour.a != 1.0f) ++wrong;
                    }
        }
    }
    MESSAGE("3000 nodes: " << counts[0] << " empty, " << counts[1] << " constant, " << counts[2] << " data; "
                           << wrong << " voxels contradict their node's answer");
    CHECK(counts[uint32_t(gv::NodeKind::Empty)] > 300);
    CHECK(counts[uint32_t(gv::NodeKind::Constant)] > 30);
    CHECK(wrong == 0);
    // The k/4 correction of the bounds: the smooth union's surface lies inside csgSceneBounds.
    const gvexample::CsgBox bounds = gvexample::csgSceneBounds(scene);
    uint32_t inside = 0, outsideBounds = 0;
    for (int i = 0; i < 20000; ++i) {
        const glm::vec3 p(unit(rng), unit(rng), unit(rng));
        if (gvexample::csgEvaluate(scene, p).distance >= 0.0f) continue;
        ++inside;
        outsideBounds += glm::any(glm::lessThan(p, bounds.min)) || glm::any(glm::greaterThan(p, bounds.max));
    }
    CHECK(inside > 1000);
    CHECK(outsideBounds == 0);
}

// ---- At 256^2 against the independent reference -----------------------------------------------
// 96^2 PSNR comparisons once hid a few hundred dark specks on the sphere. This case compares at
// 256^2 with CPU sphere tracing of the C++ twin of the field, lit as the renderer lights
// (gvtest::renderCsgReference: the colour and the analytic gradient that the producer stores,
// ambient + Lambert from the default light; silhouettes and colour edges 4x4-supersampled), by
// three measures:
//   outliers    no pixel off by more than 24/255 two pixels away from the reference's edges
//               (silhouettes, colour and shading steps), and a PSNR floor;
//   window      a pixel outside the range of the reference's 3x3 neighbourhood by more than 24
//               (no edge band, so it sees the bite's rim, which the band hides) must be what the
//               producer's voxels give there (gvtest::csgVoxelModel: csgVoxel on each level's
//               regular grid, reconstructed and marched as the renderer documents it, no tree),
//               else the tree, the oracle or the renderer is wrong there;
//   silhouette  coverage (alpha >= 128) agrees, and the mean difference where both are opaque.
// Measured on llvmpipe (Mesa 22.3.6), 256^2: 0 outliers among 54.9k counted pixels (24.3k of the
// reference's 32.2k opaque ones), max deviation 17 there; PSNR 29.10 dB; 105 window outliers,
// all on the rim of the bite, where the voxels blend the box face's normal with the cut's (a
// bright line a pixel wide, up to 64 steps above the reference, a dark one on the shadowed
// side), all explained by the voxel model (worst 2 steps against it; over the whole image the
// model agrees within 6 steps, PSNR 56.7 dB). The previous reference (2x2 rays everywhere)
// measures 28.9 dB here (0 outliers, max 17), 24.8 dB at 96^2. 35 rounds and 9.1k bricks of 8 kB
// cold (the 24 MiB pool of the other cases starves at 256^2: never converged, 341 outliers in
// the blurred coarse regions left); a 128^2 render first converges the coarse levels in cheap
// rounds: 21 + 24 rounds, 9.5 s of CPU instead of 10.3 (the same image).
namespace {

constexpr int kRefSize = 256;
constexpr double kRefPsnrFloor = 28.0;  // measured 29.10 dB

} // namespace

TEST_CASE("csg: a 256^2 render has no outlier against CPU sphere tracing of the C++ field") {
    GV_REQUIRE_CONTEXT();
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpuStart = std::clock();
    gv::VolumeDesc desc = treeDesc();
    desc.tree.brickPoolBytes = size_t(80) << 20;  // 10k slots of 8 kB (two RGBA8 channels of 10^3)
    gv::Volume volume(desc, std::make_shared<CsgGpuProducer>());
    {
        gv::RenderTarget coarse(kRefSize / 2, kRefSize / 2);
        REQUIRE(render(volume, coarse).stats.converged);
    }
    gv::RenderTarget target(kRefSize, kRefSize);
    const Rendered r = render(volume, target);
    REQUIRE(r.stats.converged);
    const double gvSeconds = seconds(start), gvCpu = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;

    const CsgScene scene = gvexample::defaultCsgScene();
    size_t rays = 0;
    const gv::Image reference = gvtest::renderCsgReference(scene, camera(), kRefSize, kRefSize, quality(), &rays);
    const double refSeconds = seconds(start) - gvSeconds;

    gvtest::Tolerance tolerance{255, 255.0, kRefPsnrFloor};
    tolerance.outlierThreshold = 24;
    tolerance.maxOutliers = 0;
    tolerance.edgeMargin = 2;
    const gvtest::ImageCheck c = gvtest::checkImage(r.image, reference, "csg_256_vs_sphere_traced", tolerance);
    const gvtest::CountedShare share = gvtest::countedShare(c.outliers, reference);

    const gvtest::WindowReport window = gvtest::countWindowOutliers(r.image, reference, 24, 1);
    const gvtest::Explanation why = gvtest::explainPixels(
        r.image, window.where, gvtest::csgVoxelModel(scene, treeDesc().tree.maxDepth), camera(), quality());
    gvtest::reportUnexplained(r.image, reference, window, why, "csg_256");

    size_t agree = 0, refHits = 0, channels = 0;
    double interior = 0.0;
    for (size_t i = 0; i < reference.rgba.size(); i += 4) {
        const bool refHit = reference.rgba[i + 3] >= 128, gvHit = r.image.rgba[i + 3] >= 128;
        agree += refHit == gvHit;
        refHits += refHit;
        if (reference.rgba[i + 3] == 255 && r.image.rgba[i + 3] >= 250)
            for (size_t k = 0; k < 3; ++k, ++channels)
                interior += std::abs(int(r.image.rgba[i + k]) - int(reference.rgba[i + k]));
    }
    const double agreement = double(agree) / double(kRefSize * kRefSize);
    interior /= double(std::max<size_t>(channels, 1));
    MESSAGE("256^2: " << gvtest::describeReferenceCheck(c, share, kRefPsnrFloor, window, why)
                      << "; silhouette agreement " << agreement * 100.0 << " %, " << interior
                      << " steps mean where both are opaque; GigaVoxels " << r.stats.rounds << " rounds after the "
                      << kRefSize / 2 << "^2 ones, " << volume.producerTotals().bricksData << " bricks kept, "
                      << gvSeconds << " s wall, " << gvCpu << " s CPU; reference " << rays << " rays, " << refSeconds
                      << " s; explanations " << seconds(start) - gvSeconds - refSeconds << " s");
    CHECK(share.countedOpaque > share.opaque / 2);  // the count sees the surfaces, not only the background
    CHECK(refHits > size_t(kRefSize * kRefSize / 3));
    CHECK(why.unexplained == 0);
    CHECK(agreement >= 0.98);
    CHECK(interior < 4.0);
}

TEST_CASE("csg: an invalidated edit re-produces a fraction of the bricks and gives the fresh image") {
    GV_REQUIRE_CONTEXT();
    const auto start = std::chrono::steady_clock::now();
    const CsgScene before = gvexample::defaultCsgScene(), after = editedScene(before);
    const Rendered fresh = renderFresh(after);
    REQUIRE(fresh.stats.converged);
    uint64_t bricks[2] = {0, 0};
    for (const gvexample::CsgInvalidation mode : {gvexample::CsgInvalidation::Finest, gvexample::CsgInvalidation::AllLevels}) {
        const bool all = mode == gvexample::CsgInvalidation::AllLevels;
        CAPTURE(all);
        auto producer = std::make_shared<CsgGpuProducer>(before);
        gv::Volume volume(treeDesc(), producer);
        gv::RenderTarget target(kSize, kSize);
        const Rendered first = render(volume, target);
        REQUIRE(first.stats.converged);
        if (!all) {
            // The scene is uniforms: the new one takes effect in the next production, but rays
            // find every brick they need cached, so nothing is produced: the old image.
            producer->setScene(after);
            const Rendered stale = render(volume, target);
            CHECK(stale.stats.bricksProduced == 0);
            CHECK(gv::compareImages(stale.image, first.image).maxAbs == 0);
            CHECK(gv::compareImages(fresh.image, first.image).meanAbs > 0.2);  // the edit shows
        }
        producer->setScene(after);
        const uint32_t calls = gvexample::invalidateCsgEdit(volume, before, after, CsgDefaultScene::kPillar, mode);
        const Rendered edited = render(volume, target);
        CHECK(edited.stats.converged);
        bricks[all] = edited.stats.bricksProduced;
        const double share = double(edited.stats.bricksProduced) / double(fresh.stats.bricksProduced);
        MESSAGE(std::string(all ? "AllLevels: " : "Finest: ") << calls << " invalidate calls, " << edited.stats.bricksProduced
                << " bricks re-produced against " << fresh.stats.bricksProduced << " for a fresh volume ("
                << share * 100.0 << " %); " << seconds(start) << " s");
        // Mean within 1/255 of full scale; measured: max 1 step in a few pixels, from atlas
        // filtering at other brick positions.
        gvtest::checkImage(edited.image, fresh.image, all ? "csg_edit_all_levels_vs_fresh" : "csg_edit_vs_fresh",
                           {255, 1.0, 0.0});
        CHECK(share < 0.5);
    }
    CHECK(bricks[1] >= bricks[0]);
}

TEST_CASE("csg: invalidating hidden data re-produces no brick and keeps the image (clearCache too)") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(treeDesc(), std::make_shared<CsgGpuProducer>());
    gv::RenderTarget target(kSize, kSize);
    const Rendered first = render(volume, target);
    REQUIRE(first.stats.converged);

    // Deep inside the plinth, below its top: no ray reaches it, so the nodes there hold no brick;
    // their ancestors lose theirs, which converged rays do not ask for again. A box outside the
    // unit cube meets nothing.
    volume.invalidate(glm::vec3(0.36f, 0.14f, 0.36f), glm::vec3(0.40f, 0.18f, 0.40f));
    volume.invalidate(glm::vec3(1.5f), glm::vec3(2.0f));
    const Rendered hidden = render(volume, target);
    MESSAGE("hidden box: " << hidden.stats.bricksProduced << " bricks, " << hidden.stats.subdivisions << " subdivisions");
    CHECK(hidden.stats.bricksProduced == 0);
    CHECK(hidden.stats.subdivisions == 0);
    gvtest::checkImage(hidden.image, first.image, "csg_invalidate_hidden", {0, 0.0, 0.0});

    volume.clearCache();
    const Rendered cleared = render(volume, target);
    CHECK(cleared.stats.converged);
    CHECK(cleared.stats.bricksProduced > first.stats.bricksProduced / 2);
    // Brick slots differ after a clear; atlas filtering can round differently in the last bit.
    const gv::ImageDiff d = gvtest::checkImage(cleared.image, first.image, "csg_clear_cache", {2, 0.05, 0.0});
    MESSAGE("clearCache: " << cleared.stats.bricksProduced << " bricks against " << first.stats.bricksProduced
                           << " for the first render; image max " << d.maxAbs << ", mean " << d.meanAbs << " steps");
}

TEST_CASE("csg: bad scenes are refused with the entry named") {
    CsgScene s = gvexample::defaultCsgScene();
    s.operations[2].k = 0.0f;  // the smooth union
    CHECK_THROWS_WITH_AS(CsgGpuProducer{s}, doctest::Contains("operation 2"), gv::Error);
    s = gvexample::defaultCsgScene();
    s.operations[0].a = gvexample::CsgRef{4, true};
    CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("earlier"), gv::Error);
    s = gvexample::defaultCsgScene();
    s.primitives[CsgDefaultScene::kBox].size.w = 1.0f;
    CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("rounding"), gv::Error);
    s = gvexample::defaultCsgScene();
    while (s.primitives.size() <= CsgScene::kMaxPrimitives) s.add(gvexample::CsgPrimitive::sphere(glm::vec3(0.5f), 0.1f, glm::vec3(1.0f)));
    CHECK_THROWS_WITH_AS(s.validate(), doctest::Contains("at most 16"), gv::Error);
}
