// The hypertexture variants of examples/04-hypertexture (issue: Procedural producers, item 2;
// docs/tutorials/04-hypertexture.md): a golden image per variant; skin against a CPU march of the
// same field (gv::noise); lazy against skin (same image, >= 30 % fewer bricks, a sound oracle);
// inherit against skin; dynamic's parameter edits without production.
// Images are 96^2 or smaller and trees shallow: llvmpipe on 2 cores.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "harness.hpp"
#include "hypertexture_variants.hpp"

#include "gv/gl/objects.hpp"
#include "gv/noise.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <thread>
#include <vector>

namespace {

using gvexample::HyperParams;
using gvexample::HyperProducer;
using gvexample::HyperVariant;

gv::Camera camera() { return gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f); }

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.specular = 0.25f;
    o.shininess = 32.0f;
    return o;
}

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A volume of one variant, its producer and the hook's live parameters.
struct Scene {
    std::shared_ptr<HyperProducer> producer;
    std::shared_ptr<HyperParams> live;
    std::unique_ptr<gv::Volume> volume;

    Scene(HyperVariant variant, const HyperParams& params, uint32_t maxDepth, size_t brickMb = 24) {
        producer = std::make_shared<HyperProducer>(variant, params);
        live = std::make_shared<HyperParams>(producer->params());
        gv::VolumeDesc d;
        d.tree.maxDepth = maxDepth;
        d.tree.brickPoolBytes = brickMb << 20;
        d.tree.nodePoolBytes = size_t(2) << 20;
        gvexample::configureHyperTree(d, variant, live);
        volume = std::make_unique<gv::Volume>(d, producer);
    }
};

struct Render {
    gv::FrameStats stats;
    gv::ProducerTotals totals;
    gv::Image image;
    std::vector<float> depth;  // GL window-space, bottom row first
    uint64_t computed() const { return totals.bricksData + totals.bricksUniform; }
};

Render render(Scene& scene, int size, const gv::Camera& cam = camera()) {
    gv::RenderTarget target(size, size);
    Render r;
    r.stats = scene.volume->renderFrame(cam, target, quality());
    gv::gl::checkGlError("renderFrame");
    r.totals = scene.volume->producerTotals();
    r.image = gv::readTexture(target.color);
    r.depth.resize(size_t(size) * size_t(size));
    glGetTextureImage(target.depth.id(), 0, GL_RED, GL_FLOAT, GLsizei(r.depth.size() * sizeof(float)), r.depth.data());
    return r;
}

// Bricks computed: every brick a producer filled, kept or found uniform (ProducerTotals; for GPU
// producers FrameStats::bricksProduced counts the same bricks, its bricksConstant the uniform
// subset one round late, so adding the two would count uniform bricks twice).
std::string describe(const char* name, const Render& r) {
    return std::string(name) + ": " + std::to_string(r.stats.rounds) + " rounds, " + std::to_string(r.computed()) +
           " bricks computed (" + std::to_string(r.totals.bricksData) + " kept, " +
           std::to_string(r.totals.bricksUniform) + " uniform), nodes " + std::to_string(r.totals.nodesEmpty) +
           " empty / " + std::to_string(r.totals.nodesConstant) + " constant / " + std::to_string(r.totals.nodesData) +
           " data, production " + std::to_string(r.stats.productionMs) + " ms, render " +
           std::to_string(r.stats.renderMs) + " ms";
}

void goldenCase(HyperVariant variant, int size, uint32_t depth, const gvtest::Tolerance& tolerance) {
    const auto start = std::chrono::steady_clock::now();
    Scene scene(variant, HyperParams{}, depth);
    const Render r = render(scene, size);
    MESSAGE(describe(gvexample::hyperVariantName(variant), r) << "; " << seconds(start) << " s");
    CHECK(r.stats.converged);
    CHECK(r.stats.starved == 0);
    CHECK(r.stats.raysTruncated == 0);
    CHECK(r.stats.bricksProduced == r.computed());  // GPU producers: every brick filled this call
    gvtest::checkGolden(r.image, std::string("procedural/hypertexture-") + gvexample::hyperVariantName(variant), tolerance);
}

} // namespace

// llvmpipe is deterministic (the same image run after run); the tolerances cover other Mesa
// versions' rounding, as for the other goldens.
TEST_CASE("hypertexture: density, quality render at 96^2 matches its golden") {
    GV_REQUIRE_CONTEXT();
    goldenCase(HyperVariant::Density, 96, 7, {24, 0.5, 0.0});
}

TEST_CASE("hypertexture: skin, quality render at 96^2 matches its golden") {
    GV_REQUIRE_CONTEXT();
    goldenCase(HyperVariant::Skin, 96, 7, {24, 0.5, 0.0});
}

TEST_CASE("hypertexture: lazy, quality render at 96^2 matches its golden") {
    GV_REQUIRE_CONTEXT();
    goldenCase(HyperVariant::Lazy, 96, 7, {24, 0.5, 0.0});
}

TEST_CASE("hypertexture: inherit, quality render at 96^2 matches its golden") {
    GV_REQUIRE_CONTEXT();
    goldenCase(HyperVariant::Inherit, 96, 7, {24, 0.5, 0.0});
}

TEST_CASE("hypertexture: dynamic, quality render at 64^2 matches its golden") {
    GV_REQUIRE_CONTEXT();
    // 64^2: every sample of the stored skin runs the noise hook (the slowest variant to render).
    goldenCase(HyperVariant::Dynamic, 64, 6, {24, 0.5, 0.0});
}

TEST_CASE("hypertexture: skin's silhouette and depth agree with a CPU march of D(p) on gv::noise") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 64;
    constexpr uint32_t kDepth = 7;
    const auto start = std::chrono::steady_clock::now();
    const HyperParams params;
    Scene scene(HyperVariant::Skin, params, kDepth);
    const gv::Camera cam = camera();
    const Render r = render(scene, kSize, cam);
    REQUIRE(r.stats.converged);

    // Reference: per pixel, march the band-limited field of the level the renderer picks for the
    // pixel's cone at the current distance (lod = log2(1 / (B * diameter)), level = ceil), and
    // report where the coverage ramp holds 0.5 (D = (0.5 - rampOffset) * voxel), the opacity at
    // which the renderer reports depth. Independent of the tree: only the field and the camera.
    const glm::mat4 treeFromNdc = glm::inverse(cam.projection * cam.view * cam.model);
    auto ray = [&](float x, float y, glm::vec3& origin, glm::vec3& dir) {
        const glm::vec2 ndc = glm::vec2(x, y) / float(kSize) * 2.0f - 1.0f;
        const glm::vec4 n = treeFromNdc * glm::vec4(ndc, -1.0f, 1.0f), f = treeFromNdc * glm::vec4(ndc, 1.0f, 1.0f);
        origin = glm::vec3(n) / n.w;
        dir = glm::normalize(glm::vec3(f) / f.w - origin);
    };
    std::vector<float> refT(size_t(kSize) * kSize, -1.0f), refFootprint(size_t(kSize) * kSize, 0.0f);
    auto trace = [&](int row0, int row1) {
        for (int y = row0; y < row1; ++y)
            for (int x = 0; x < kSize; ++x) {
                glm::vec3 o, d, o1, d1;
                ray(float(x) + 0.5f, float(y) + 0.5f, o, d);
                ray(float(x) + 1.5f, float(y) + 0.5f, o1, d1);
                const float slope = glm::length(d1 - d);  // cone diameter per unit t (one pixel)
                // Level at t: the march is re-run when the hit's level differs from the guess.
                float t = -1.0f;
                float tGuess = glm::length(params.centre - o);
                for (int pass = 0; pass < 3; ++pass) {
                    const float lod = std::log2(1.0f / (8.0f * std::max(slope * tGuess, 1e-7f)));
                    const uint32_t level = uint32_t(std::clamp(std::ceil(lod), 0.0f, float(kDepth)));
                    const float voxel = 1.0f / (8.0f * float(1u << level));
                    const int n = gvexample::hyperOctavesAt(params, voxel);
                    t = gvexample::hyperTrace(params, n, (0.5f - params.rampOffset) * voxel, o, d, 0.0f, 10.0f, 20000);
                    if (t < 0.0f) break;
                    const float lodHit = std::log2(1.0f / (8.0f * std::max(slope * t, 1e-7f)));
                    if (uint32_t(std::clamp(std::ceil(lodHit), 0.0f, float(kDepth))) == level) break;
                    tGuess = t;
                }
                refT[size_t(y) * kSize + size_t(x)] = t;
                refFootprint[size_t(y) * kSize + size_t(x)] = t > 0.0f ? slope * t : 0.0f;
            }
    };
    std::thread half([&] { trace(0, kSize / 2); });
    trace(kSize / 2, kSize);
    half.join();

    size_t agree = 0, both = 0, gvHits = 0, refHits = 0;
    double depthErrorFootprints = 0.0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t i = size_t(y) * kSize + size_t(x);
            const bool gvHit = r.depth[i] < 1.0f, refHit = refT[i] > 0.0f;
            agree += gvHit == refHit;
            gvHits += gvHit;
            refHits += refHit;
            if (!(gvHit && refHit)) continue;
            glm::vec3 o, d;
            ray(float(x) + 0.5f, float(y) + 0.5f, o, d);
            const glm::vec2 ndc = (glm::vec2(float(x), float(y)) + 0.5f) / float(kSize) * 2.0f - 1.0f;
            const glm::vec4 h = treeFromNdc * glm::vec4(ndc, r.depth[i] * 2.0f - 1.0f, 1.0f);
            const float tGv = glm::dot(glm::vec3(h) / h.w - o, d);
            depthErrorFootprints += std::abs(double(tGv) - double(refT[i])) / double(refFootprint[i]);
            ++both;
        }
    const double agreement = double(agree) / double(kSize * kSize);
    MESSAGE("silhouette agreement " << agreement * 100.0 << " % (" << kSize * kSize - agree << " pixels differ; hits "
                                    << gvHits << " GigaVoxels, " << refHits << " reference); mean |depth difference| "
                                    << (both ? depthErrorFootprints / double(both) : 0.0) << " pixel footprints over "
                                    << both << " pixels; " << seconds(start) << " s");
    CHECK(refHits > size_t(kSize * kSize / 5));
    CHECK(agreement >= 0.97);
    REQUIRE(both > 0);
    CHECK(depthErrorFootprints / double(both) < 2.0);
}

TEST_CASE("hypertexture: lazy gives skin's image with >= 30 % fewer bricks, and node answers that match the C++ twin") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 96;
    constexpr uint32_t kDepth = 8;
    const auto start = std::chrono::steady_clock::now();
    const HyperParams params;
    Scene skin(HyperVariant::Skin, params, kDepth), lazy(HyperVariant::Lazy, params, kDepth);
    const Render a = render(skin, kSize), b = render(lazy, kSize);
    MESSAGE(describe("skin", a));
    MESSAGE(describe("lazy", b));
    CHECK(a.stats.converged);
    CHECK(b.stats.converged);
    const double reduction = 1.0 - double(b.computed()) / double(a.computed());
    MESSAGE("lazy computes " << reduction * 100.0 << " % fewer bricks than skin (the issue asks for >= 30 %); "
            << seconds(start) << " s");
    CHECK(reduction >= 0.30);
    CHECK(b.totals.nodesEmpty + b.totals.nodesConstant >= a.totals.nodesEmpty + a.totals.nodesConstant);
    const gv::ImageDiff same = gvtest::checkImage(b.image, a.image, "hypertexture_lazy_vs_skin", {8, 1.0, 0.0});
    MESSAGE("lazy vs skin: mean " << same.meanAbs << " steps, max " << same.maxAbs << ", " << same.differingPixels
                                  << " pixels differ");

    // Where the saving comes from: skin's bricks that came out uniform (the library turned them
    // into constant nodes after computing them) and how many of them the lazy oracle proves
    // without a brick, by refinement depth (0: the interval bound alone).
    {
        const std::vector<uint32_t> words = skin.volume->readNodes();
        const gv::CacheManager& cache = skin.volume->cache();
        uint32_t uniform = 0, proven[5] = {0, 0, 0, 0, 0};
        for (uint32_t tile = 1; tile < cache.tileEnd(); ++tile) {
            if (!cache.isAllocated(gv::TileId{tile})) continue;
            for (uint32_t c = 0; c < cache.nodesPerTile(); ++c) {
                const uint32_t node = tile * cache.nodesPerTile() + c;
                const gv::NodeBox box = skin.volume->nodeBox(gv::NodeId{node});
                if ((words[2 * node] & gv::layout::GV_NODE_CONSTANT_BIT) == 0u ||
                    gvexample::hyperClassify(params, HyperVariant::Skin, box) != gv::NodeKind::Data)
                    continue;
                ++uniform;  // the oracle said DATA, the brick came out uniform
                for (int depth = 0; depth < 5; ++depth) {
                    HyperParams refined = params;
                    refined.lazyDepth = depth;
                    proven[depth] += gvexample::hyperClassify(refined, HyperVariant::Lazy, box) != gv::NodeKind::Data;
                }
            }
        }
        MESSAGE("skin's " << uniform << " uniform bricks: the lazy oracle proves " << proven[0] << " (interval), "
                          << proven[1] << ", " << proven[2] << ", " << proven[3] << ", " << proven[4]
                          << " (refinement depth 1..4)");
        CHECK(uniform > 0);
        CHECK(proven[3] > proven[0]);
    }

    // The GPU oracle agrees with hyperClassify for every node of the cache: an EMPTY / CONSTANT
    // answer of the C++ twin is a constant node on the GPU (DATA nodes may be constant too: their
    // brick came out uniform).
    for (Scene* s : {&skin, &lazy}) {
        const std::vector<uint32_t> words = s->volume->readNodes();
        const gv::CacheManager& cache = s->volume->cache();
        const HyperVariant variant = s->producer->variant();
        uint32_t checked = 0, mismatched = 0;
        for (uint32_t tile = 1; tile < cache.tileEnd(); ++tile) {
            if (!cache.isAllocated(gv::TileId{tile})) continue;
            for (uint32_t c = 0; c < cache.nodesPerTile(); ++c) {
                const uint32_t node = tile * cache.nodesPerTile() + c;
                const gv::NodeKind kind = gvexample::hyperClassify(params, variant, s->volume->nodeBox(gv::NodeId{node}));
                const bool constant = (words[2 * node] & gv::layout::GV_NODE_CONSTANT_BIT) != 0u;
                const uint32_t value = words[2 * node + 1];
                ++checked;
                if (kind == gv::NodeKind::Empty) mismatched += !(constant && value == 0u);
                if (kind == gv::NodeKind::Constant) mismatched += !(constant && value != 0u);
            }
        }
        MESSAGE(std::string(gvexample::hyperVariantName(variant)) << ": " << checked << " nodes checked against the C++ oracle, "
                                                     << mismatched << " differ");
        CHECK(checked > 100);
        CHECK(mismatched == 0);
    }
}

TEST_CASE("hypertexture: the lazy oracle's EMPTY / CONSTANT answers hold for the field at every finer level") {
    // No GL: random boxes around the surface at levels 1..8, half of them within the skin's
    // displacement (where the interval bound cannot decide and the refinement answers); where
    // the lazy oracle answers EMPTY or CONSTANT, the band-limited field of that level and of every
    // finer one, sampled inside the bordered box, must stay on the answered side of the ramp.
    const HyperParams params;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    uint32_t empty = 0, constant = 0, data = 0, refined = 0, violations = 0;
    for (int i = 0; i < 4000; ++i) {
        const uint32_t level = 1 + uint32_t(i % 8);
        gv::NodeBox box;
        box.level = level;
        box.size = 1.0f / float(1u << level);
        box.voxelSize = box.size / 8.0f;
        // Boxes near the sphere: a random direction at a radius within the skin.
        glm::vec3 dir(unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f);
        dir = glm::normalize(dir + glm::vec3(1e-4f));
        const float spread = i % 2 == 0 ? 0.5f : 0.12f;
        const float radius = params.radius + (unit(rng) - 0.5f) * spread;
        const glm::vec3 p = params.centre + radius * dir;
        box.min = glm::floor(p / box.size) * box.size;
        const gv::NodeKind kind = gvexample::hyperClassify(params, HyperVariant::Lazy, box);
        if (kind == gv::NodeKind::Data) {
            ++data;
            continue;
        }
        (kind == gv::NodeKind::Empty ? empty : constant)++;
        HyperParams intervalOnly = params;
        intervalOnly.lazyDepth = 0;
        const bool byRefinement = gvexample::hyperClassify(intervalOnly, HyperVariant::Lazy, box) == gv::NodeKind::Data;
        refined += byRefinement;
        for (int s = 0; s < (byRefinement ? 512 : 64); ++s) {
            const glm::vec3 q = box.min - box.voxelSize + glm::vec3(unit(rng), unit(rng), unit(rng)) * (box.size + 2.0f * box.voxelSize);
            for (uint32_t l = level; l <= 12; ++l) {
                const float voxel = 1.0f / (8.0f * float(1u << l));
                const float d = gvexample::hyperField(params, q, gvexample::hyperOctavesAt(params, voxel));
                const float coverage = gvexample::hyperCoverage(params, d, voxel);
                if (kind == gv::NodeKind::Empty && coverage > 0.0f) ++violations;
                if (kind == gv::NodeKind::Constant && coverage < 1.0f) ++violations;
            }
        }
    }
    MESSAGE("lazy oracle on 4000 boxes: " << empty << " empty, " << constant << " constant (" << refined
                                          << " of them by the refinement), " << data << " data; " << violations
                                          << " samples on the wrong side");
    CHECK(empty > 100);
    CHECK(constant > 100);
    CHECK(refined > 200);
    CHECK(violations == 0);
}

TEST_CASE("hypertexture: inherit is close to skin and counts which bricks read their parent") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 96;
    constexpr uint32_t kDepth = 7;
    const auto start = std::chrono::steady_clock::now();
    HyperParams params;
    params.countSums = true;
    Scene skin(HyperVariant::Skin, params, kDepth), inherit(HyperVariant::Inherit, params, kDepth);
    const Render a = render(skin, kSize), b = render(inherit, kSize);
    const HyperProducer::InheritCounts c = inherit.producer->inheritCounts();
    MESSAGE(describe("skin", a));
    MESSAGE(describe("inherit", b));
    MESSAGE("inherit: " << c.inherited << " bricks read their parent's sum, " << c.afresh << " had no resident parent; "
                        << c.voxelsInherited << " sums inherited, " << c.voxelsAfresh << " computed afresh; "
                        << seconds(start) << " s");
    CHECK(b.stats.converged);
    CHECK(c.inherited + c.afresh == b.computed());  // one count per brick filled
    CHECK(c.inherited > 10 * c.afresh);
    CHECK(c.voxelsInherited > 0);
    // Sums kept only near the surface (the default band): about as many bricks as skin.
    CHECK(double(b.computed()) <= 1.15 * double(a.computed()));
    // Inherited sums carry the parent's trilinear interpolation error (the finest octave of a level
    // has ~2.7 voxels per wavelength): measured mean 0.26, max 19 steps, 48.0 dB on llvmpipe.
    const gv::ImageDiff d = gvtest::checkImage(b.image, a.image, "hypertexture_inherit_vs_skin", {96, 1.0, 35.0});
    MESSAGE("inherit vs skin: mean " << d.meanAbs << " steps, max " << d.maxAbs << ", PSNR " << d.psnr << " dB");
}

TEST_CASE("hypertexture: inherit with the sum kept everywhere inherits almost every sum") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 48;
    constexpr uint32_t kDepth = 6;
    HyperParams params;
    params.countSums = true;
    params.inheritBand = -1.0f;
    Scene skin(HyperVariant::Skin, params, kDepth), inherit(HyperVariant::Inherit, params, kDepth);
    const Render a = render(skin, kSize), b = render(inherit, kSize);
    const HyperProducer::InheritCounts c = inherit.producer->inheritCounts();
    const double share = double(c.voxelsInherited) / double(std::max<uint64_t>(1, c.voxelsInherited + c.voxelsAfresh));
    MESSAGE(describe("skin", a));
    MESSAGE(describe("inherit, sum everywhere", b));
    MESSAGE("inherited sums " << share * 100.0 << " %; no brick is uniform (the sum channel varies), so "
                              << b.computed() << " bricks against skin's " << a.computed());
    CHECK(b.stats.converged);
    CHECK(share > 0.9);
    CHECK(b.totals.bricksUniform == 0);
    // Measured mean 2.07 steps, PSNR 28.5 dB (max 211 in a few silhouette pixels) on llvmpipe.
    const gv::ImageDiff d = gvtest::checkImage(b.image, a.image, "hypertexture_inherit_everywhere_vs_skin", {255, 3.0, 27.0});
    MESSAGE("inherit (sum everywhere) vs skin: mean " << d.meanAbs << " steps, max " << d.maxAbs << ", PSNR " << d.psnr
                                                      << " dB");
}

TEST_CASE("hypertexture: dynamic - switching the noise produces no brick and changes the image") {
    GV_REQUIRE_CONTEXT();
    // The producer stores the plain sphere within a skin wide enough for the largest amplitude,
    // and rays march that whole skin (the hook's gv_stop), so what they ask for does not depend
    // on the noise: after A converged, B (another offset, amplitude and frequency), then A
    // again, produce nothing, unlike a producer that bakes the noise into its bricks (skin:
    // every brick produced again after Volume::clearCache()).
    constexpr int kSize = 48;
    const auto start = std::chrono::steady_clock::now();
    const HyperParams a;
    HyperParams b = a;
    b.offset = glm::vec3(0.7f, 0.2f, 0.4f);
    b.amplitude = 0.6f * a.amplitude;  // the skin was made for the largest amplitude
    b.frequency = 1.4f * a.frequency;
    b.maxAmplitude = a.amplitude;
    Scene scene(HyperVariant::Dynamic, a, 6);
    const Render first = render(scene, kSize);
    REQUIRE(first.stats.converged);
    CHECK(first.computed() > 0);
    CHECK(first.totals.bricksUniform == 0);  // distances: no brick of the skin is uniform
    *scene.live = b;
    const Render second = render(scene, kSize);
    *scene.live = scene.producer->params();
    const Render third = render(scene, kSize);
    const gv::ImageDiff changed = gv::compareImages(second.image, first.image);
    MESSAGE("A: " << describe("dynamic", first));
    MESSAGE("B: " << second.stats.bricksProduced << " bricks, " << second.stats.subdivisions << " subdivisions, "
                  << second.stats.requests << " requests; A again: " << third.stats.bricksProduced << " bricks, "
                  << third.stats.requests << " requests; B vs A mean |difference| " << changed.meanAbs << " steps over "
                  << changed.differingPixels << " pixels; " << seconds(start) << " s");
    for (const Render* r : {&second, &third}) {
        CHECK(r->stats.converged);
        CHECK(r->stats.bricksProduced == 0);
        CHECK(r->stats.subdivisions == 0);
        CHECK(r->stats.requests == 0);
    }
    CHECK(changed.differingPixels > size_t(kSize * kSize / 10));
    CHECK(changed.meanAbs > 2.0);
    gvtest::checkImage(third.image, first.image, "hypertexture_dynamic_back_to_a", {1, 0.05, 0.0});

    // The image is the early-terminated one: the same noise baked by the skin producer, same
    // tree depth, draws the same surface (the dynamic hook differentiates its own field, skin
    // stores tetrahedral differences of the same field: equal up to filtering).
    Scene skin(HyperVariant::Skin, a, 6);
    const Render baked = render(skin, kSize);
    const gv::ImageDiff d = gv::compareImages(first.image, baked.image);
    MESSAGE("dynamic vs skin (same noise): mean " << d.meanAbs << " steps, max " << d.maxAbs << "; bricks " << first.computed()
                                                << " vs " << baked.computed());
    CHECK(d.meanAbs <= 3.0);
}
