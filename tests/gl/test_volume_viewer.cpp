// Real volume data on the GPU (issue "Real volume data"): the ch2 MRI template (mricron-data),
// halved, converted to a brick file and streamed by gv::BrickFileProducer, must converge to the
// image of a brute-force dense ray march of the same voxels and transfer function computed
// here; rendering reads only bricks the index calls non-empty; thresholds at production time
// and at render time both work; a clipping plane starts the rays.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/volume_files.hpp"

#include "gl_scene.hpp"
#include "harness.hpp"
#include "volume_scene.hpp"

#include <gv/data/brick_file_producer.hpp>
#include <gv/image.hpp>
#include <gv/volume.hpp>

#include <doctest/doctest.h>
#include <glm/gtc/packing.hpp>
#define GLM_ENABLE_EXPERIMENTAL
#include <glm/gtx/component_wise.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>

namespace {

constexpr int kSize = 96;

// The MRI halved by a 2x2x2 box filter (91 x 109 x 91): a real volume at test cost. Empty
// without mricron-data (the caller fails the test: the package is a declared dependency).
struct HalfMri {
    glm::uvec3 dims{0};
    std::vector<float> voxels;
    std::string brickFile;
    HalfMri() = default;
    HalfMri(HalfMri&&) = default;
    ~HalfMri() {
        if (!brickFile.empty()) std::remove(brickFile.c_str());  // one per process: do not pile up
    }
};

const HalfMri& halfMri() {
    static HalfMri mri = [] {
        HalfMri m;
        const std::string path = gvexample::defaultVolumePath();
        if (path.empty()) return m;
        auto source = gv::openVolume(path);
        const glm::uvec3 full = source->info().dims;
        const std::vector<float> all = gvtest::readAll(*source);
        m.dims = (full + glm::uvec3(1)) / 2u;
        m.voxels.assign(size_t(m.dims.x) * m.dims.y * m.dims.z, 0.0f);
        for (uint32_t z = 0; z < m.dims.z; ++z)
            for (uint32_t y = 0; y < m.dims.y; ++y)
                for (uint32_t x = 0; x < m.dims.x; ++x) {
                    float sum = 0.0f;
                    for (uint32_t c = 0; c < 8; ++c) {
                        const glm::uvec3 p(2 * x + (c & 1), 2 * y + ((c >> 1) & 1), 2 * z + (c >> 2));
                        if (p.x < full.x && p.y < full.y && p.z < full.z) sum += all[(size_t(p.z) * full.y + p.y) * full.x + p.x];
                    }
                    m.voxels[(size_t(z) * m.dims.y + y) * m.dims.x + x] = sum / 8.0f;
                }
        gv::VolumeInfo info;
        info.path = "ch2 halved";
        info.dims = m.dims;
        info.spacing = source->info().spacing * 2.0f;
        auto half = gv::makeGeneratedVolume(info, [&m](uint32_t z, float* slice) {
            std::copy_n(m.voxels.data() + size_t(z) * m.dims.x * m.dims.y, size_t(m.dims.x) * m.dims.y, slice);
        });
        // Per process: ctest runs the cases of both backends at once.
        m.brickFile = gvtest::outputPath("volume_viewer_ch2_half_" + std::to_string(::getpid()) + ".gvb");
        gv::convertVolume(*half, m.brickFile);
        return m;
    }();
    return mri;
}

// halfMri(), required: names the package to install when the template is missing.
const HalfMri& requireHalfMri() {
    const HalfMri& mri = halfMri();
    REQUIRE_MESSAGE(!mri.voxels.empty(), "the ch2 MRI template is missing: install the Debian package mricron-data (./gv.sh deps)");
    return mri;
}

gv::VolumeDesc baseDesc() {
    gv::VolumeDesc d;
    d.tree.brickPoolBytes = size_t(16) << 20;
    d.tree.nodePoolBytes = size_t(2) << 20;
    d.workerThreads = 2;
    return d;
}

gv::RenderOptions finestQuality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    // Cones far narrower than a pixel: the renderer samples level 0 every half voxel, like the
    // dense reference (which knows no mip levels).
    o.apertureScale = 0.05f;
    o.lodBias = 8.0f;
    return o;
}

// The brute-force reference: every pixel's ray (gv/camera.glsl's, through the pixel centre from
// the near plane) marched in tree space in quarter-voxel steps through the level-0 voxels
// (stored as the renderer stores them: normalised, rounded to half floats), trilinear with the
// background (0) outside, the transfer function's opacity per opacityLength tree units,
// composited front to back until 0.99 opacity. No tree, no bricks, no mip levels.
// `clip` (w = offset, world space) starts or stops the rays at the plane, like renderClipped, or,
// with `removedTf`, draws the removed side with that transfer function. `light` (tree space, w =
// ambient) lights samples by central differences one voxel each way (gv_gradient_normal).
struct ReferenceOptions {
    const glm::vec4* clip = nullptr;
    const gv::TransferFunction* removedTf = nullptr;
    const glm::vec4* light = nullptr;
};

gv::Image denseReference(const HalfMri& mri, const gv::BrickFileProducer& producer, const gv::Camera& camera,
                         const gv::TransferFunction& tf, const ReferenceOptions& ro = {}) {
    const glm::vec4* clip = ro.clip;
    const float cube = float(producer.file().pyramid().brickSize) * std::ldexp(1.0f, int(producer.maxDepth()));
    std::vector<float> v(mri.voxels.size());
    for (size_t i = 0; i < v.size(); ++i) v[i] = glm::unpackHalf1x16(glm::packHalf1x16(producer.normalise(mri.voxels[i])));
    const glm::uvec3 d = mri.dims;
    auto at = [&](int x, int y, int z) {
        return x < 0 || y < 0 || z < 0 || x >= int(d.x) || y >= int(d.y) || z >= int(d.z) ? 0.0f : v[(size_t(z) * d.y + size_t(y)) * d.x + size_t(x)];
    };
    auto trilinear = [&](const glm::vec3& u) {
        const glm::vec3 fl = glm::floor(u), w = u - fl;
        const glm::ivec3 i(fl);
        float s = 0.0f;
        for (int c = 0; c < 8; ++c) {
            const glm::ivec3 k(c & 1, (c >> 1) & 1, c >> 2);
            const float weight = (k.x ? w.x : 1 - w.x) * (k.y ? w.y : 1 - w.y) * (k.z ? w.z : 1 - w.z);
            s += weight * at(i.x + k.x, i.y + k.y, i.z + k.z);
        }
        return s;
    };
    const glm::mat4 treeFromNdc = glm::inverse(camera.projection * camera.view * camera.model);
    const glm::mat4 worldFromTree = camera.model;
    const glm::vec3 boxMax = glm::vec3(d) / cube;  // the volume's part of the tree cube
    const float dt = 0.25f / cube;
    gv::Image image(kSize, kSize);
    for (int yTop = 0; yTop < kSize; ++yTop)
        for (int x = 0; x < kSize; ++x) {
            const glm::vec2 ndc((float(x) + 0.5f) / kSize * 2.0f - 1.0f, (float(kSize - 1 - yTop) + 0.5f) / kSize * 2.0f - 1.0f);
            glm::vec4 n = treeFromNdc * glm::vec4(ndc, -1, 1), f = treeFromNdc * glm::vec4(ndc, 1, 1);
            const glm::vec3 o = glm::vec3(n) / n.w, dir = glm::normalize(glm::vec3(f) / f.w - o);
            const glm::vec3 inv = 1.0f / dir;
            const glm::vec3 t0 = (glm::vec3(0.0f) - o) * inv, t1 = (boxMax - o) * inv;
            float tMin = std::max(0.0f, glm::compMax(glm::min(t0, t1))), tMax = glm::compMin(glm::max(t0, t1));
            float tSwitch = INFINITY;  // where a ray crosses into (or out of) the removed side
            bool startRemoved = false;
            if (clip && ro.removedTf) {
                const glm::vec3 wo = glm::vec3(worldFromTree * glm::vec4(o, 1)), wd = glm::vec3(worldFromTree * glm::vec4(dir, 0));
                const float side = glm::dot(glm::vec3(*clip), wo) - clip->w, rate = glm::dot(glm::vec3(*clip), wd);
                startRemoved = side > 0.0f;
                const float tPlane = std::abs(rate) > 1e-12f ? -side / rate : INFINITY;
                if (tPlane > 0.0f) tSwitch = tPlane;
            } else if (clip) {
                // The plane n.p = w in world space; the side n.p > w is removed.
                const glm::vec3 wo = glm::vec3(worldFromTree * glm::vec4(o, 1)), wd = glm::vec3(worldFromTree * glm::vec4(dir, 0));
                const float side = glm::dot(glm::vec3(*clip), wo) - clip->w, rate = glm::dot(glm::vec3(*clip), wd);
                const float tPlane = std::abs(rate) > 1e-12f ? -side / rate : INFINITY;
                if (side > 0.0f) tMin = tPlane > 0.0f ? std::max(tMin, tPlane) : INFINITY;
                else if (tPlane > 0.0f) tMax = std::min(tMax, tPlane);
            }
            glm::vec4 acc(0.0f);
            for (float t = tMin; t < tMax && acc.a < 0.99f; t += dt) {
                const glm::vec3 u = (o + t * dir) * cube - 0.5f;
                const float s = trilinear(u);
                const bool removed = startRemoved != (t >= tSwitch);
                glm::vec4 c = (removed ? *ro.removedTf : tf).lookup(s);
                if (ro.light && c.a > 0.0f) {
                    const glm::vec3 g(trilinear(u + glm::vec3(1, 0, 0)) - trilinear(u - glm::vec3(1, 0, 0)),
                                      trilinear(u + glm::vec3(0, 1, 0)) - trilinear(u - glm::vec3(0, 1, 0)),
                                      trilinear(u + glm::vec3(0, 0, 1)) - trilinear(u - glm::vec3(0, 0, 1)));
                    const float len = glm::length(g);
                    const glm::vec3 normal = len > 1e-6f ? -g / len : glm::vec3(0.0f);
                    const float diffuse = std::max(glm::dot(normal, glm::normalize(glm::vec3(*ro.light))), 0.0f);
                    c = glm::vec4(glm::vec3(c) * (ro.light->w + (1.0f - ro.light->w) * diffuse), c.a);
                }
                const float alpha = 1.0f - std::pow(std::max(1.0f - c.a, 0.0f), dt / tf.opacityLength);
                acc += (1.0f - acc.a) * glm::vec4(glm::vec3(c) * alpha, alpha);
            }
            uint8_t* p = image.pixel(x, yTop);
            for (int c = 0; c < 4; ++c) p[c] = uint8_t(std::lround(std::clamp(acc[c], 0.0f, 1.0f) * 255.0f));
        }
    return image;
}

} // namespace

TEST_CASE("volume viewer: the real MRI converges to a dense ray march of the same voxels (PSNR >= 35 dB)") {
    GV_REQUIRE_CONTEXT();
    const HalfMri& mri = requireHalfMri();
    auto file = std::make_shared<gv::BrickFile>(mri.brickFile);
    auto producer = std::make_shared<gv::BrickFileProducer>(file);
    gv::Volume volume(producer->treeDesc(baseDesc(), false), producer);
    const gv::TransferFunction tf = gvexample::viewerTransferFunction("mri");
    volume.setTransferFunction(tf);
    const gv::Camera camera = gvexample::withModel(gvexample::orbitCamera(30.0f, 20.0f, 4.4f, 1.0f), gvexample::viewerModel(*producer));
    gv::RenderTarget target(kSize, kSize);
    const gv::FrameStats s = volume.renderFrame(camera, target, finestQuality());
    CHECK(s.converged);
    const gv::Image actual = gvexample::onBackground(gv::readTexture(target.color));
    const gv::Image expected = gvexample::onBackground(denseReference(mri, *producer, camera, tf));
    // PSNR over the composited image; a few pixels on silhouettes may differ by a step's worth
    // of opacity (half-voxel renderer steps against quarter-voxel reference steps).
    const gv::ImageDiff d = gvtest::checkImage(actual, expected, "volume_viewer_mri_dense", {255, 3.0, 35.0});
    size_t covered = 0;
    const gv::Image raw = gv::readTexture(target.color);
    for (int i = 0; i < kSize * kSize; ++i) covered += raw.rgba[size_t(i) * 4 + 3] > 128;
    MESSAGE("PSNR " << d.psnr << " dB, max " << d.maxAbs << ", mean " << d.meanAbs << "; " << covered << " opaque pixels; "
                    << s.rounds << " rounds, " << s.bricksProduced << " bricks, " << file->payloadReads() << " payload reads");
    CHECK(covered > kSize * kSize / 5);  // the head fills a good part of the view
}

TEST_CASE("volume viewer: rendering reads only bricks the index calls non-empty, each once") {
    GV_REQUIRE_CONTEXT();
    const HalfMri& mri = requireHalfMri();
    auto file = std::make_shared<gv::BrickFile>(mri.brickFile);
    auto producer = std::make_shared<gv::BrickFileProducer>(file);
    gv::Volume volume(producer->treeDesc(baseDesc(), true), producer);
    volume.setTransferFunction(gvexample::viewerTransferFunction("mri"));
    const gv::Camera camera = gvexample::withModel(gvexample::orbitCamera(-50.0f, 10.0f, 4.4f, 1.0f), gvexample::viewerModel(*producer));
    gv::RenderTarget target(kSize, kSize);
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    const gv::FrameStats s = volume.renderFrame(camera, target, o);
    CHECK(s.converged);
    const gv::brickfile::Pyramid& p = file->pyramid();
    uint64_t read = 0, readEmpty = 0, readUniform = 0, nonEmpty = 0, empty = 0;
    for (uint64_t i = 0; i < p.brickCount; ++i) {
        const auto& e = file->entry(i);
        const bool isEmpty = (e.flags & gv::brickfile::SubtreeEmpty) != 0;
        empty += isEmpty;
        nonEmpty += !isEmpty && !(e.flags & gv::brickfile::Uniform);
        if (!producer->wasRead(i)) continue;
        ++read;
        readEmpty += isEmpty;
        readUniform += (e.flags & gv::brickfile::Uniform) != 0;
    }
    const gv::ProducerTotals totals = volume.producerTotals();
    MESSAGE(file->payloadReads() << " payload reads of " << nonEmpty << " non-empty bricks in the index (" << empty
                                 << " empty); oracle: " << totals.nodesEmpty << " empty nodes answered without a read; "
                                 << totals.bricksKeptEmpty << " empty bricks kept for the blend, " << producer->parentReads()
                                 << " parent reads to classify");
    CHECK(read > 0);
    CHECK(readEmpty == 0);
    CHECK(readUniform == 0);
    // No brick loaded twice (the cache holds them all); classifying a brick's children reads it
    // once more, to see whether its voxels near an empty child are empty too (parentReads).
    CHECK(file->payloadReads() == read + producer->parentReads());
    CHECK(producer->parentReads() <= read);
    CHECK(read <= nonEmpty);
    // The other bricks produced are empty in the index and kept as bricks of background where a
    // neighbour is not empty (the parent's blend needs them; docs/architecture.md), without a read.
    CHECK(read + totals.bricksKeptEmpty == s.bricksProduced + s.bricksConstant);
    CHECK(totals.nodesEmpty > 0);
}

TEST_CASE("volume viewer: a production-time threshold skips bricks, a render-time threshold only edits the transfer function") {
    GV_REQUIRE_CONTEXT();
    const HalfMri& mri = requireHalfMri();
    const gv::Camera base = gvexample::orbitCamera(30.0f, 20.0f, 4.4f, 1.0f);
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    const float threshold = 80.0f;  // source units: above the scalp's soft tissue
    // A render-time threshold: a transfer function whose opacity starts at the threshold.
    auto cutTf = [&](const gv::BrickFileProducer& producer) {
        return gvexample::thresholdTransferFunction(gvexample::viewerTransferFunction("grey"), producer.normalise(threshold));
    };
    uint64_t readsRenderThreshold = 0, readsProductionThreshold = 0, readsBelow = 0;
    gv::Image renderThresholdImage;
    {
        auto file = std::make_shared<gv::BrickFile>(mri.brickFile);
        auto producer = std::make_shared<gv::BrickFileProducer>(file);
        gv::Volume volume(producer->treeDesc(baseDesc(), false), producer);
        const gv::Camera camera = gvexample::withModel(base, gvexample::viewerModel(*producer));
        gv::RenderTarget target(kSize, kSize);
        volume.setTransferFunction(gvexample::viewerTransferFunction("grey"));
        CHECK(volume.renderFrame(camera, target, o).converged);
        const uint64_t reads = file->payloadReads();
        const gv::Image greyImage = gv::readTexture(target.color);
        // Editing the transfer function over the cached bricks: no production, a new image.
        volume.setTransferFunction(cutTf(*producer));
        o.freezeCache = true;
        const gv::FrameStats s = volume.renderFrame(camera, target, o);
        o.freezeCache = false;
        CHECK(s.bricksProduced == 0);
        CHECK(file->payloadReads() == reads);
        CHECK(gv::compareImages(gv::readTexture(target.color), greyImage).meanAbs > 1.0);
    }
    for (bool atProduction : {false, true}) {
        auto file = std::make_shared<gv::BrickFile>(mri.brickFile);
        gv::BrickFileProducerOptions po;
        if (atProduction) po.threshold = threshold;
        auto producer = std::make_shared<gv::BrickFileProducer>(file, po);
        gv::Volume volume(producer->treeDesc(baseDesc(), false), producer);
        const gv::Camera camera = gvexample::withModel(base, gvexample::viewerModel(*producer));
        gv::RenderTarget target(kSize, kSize);
        volume.setTransferFunction(cutTf(*producer));
        CHECK(volume.renderFrame(camera, target, o).converged);
        const gv::Image image = gv::readTexture(target.color);
        uint64_t belowThreshold = 0;  // bricks read although nothing in their subtree reaches the threshold
        for (uint64_t i = 0; i < file->pyramid().brickCount; ++i)
            belowThreshold += producer->wasRead(i) && file->entry(i).subtreeMax < threshold;
        if (!atProduction) {
            CHECK(belowThreshold > 0);
            readsBelow = belowThreshold;
            readsRenderThreshold = file->payloadReads();
            renderThresholdImage = image;
            continue;
        }
        readsProductionThreshold = file->payloadReads();
        CHECK(belowThreshold == 0);
        // The same surfaces, up to where trilinear filtering meets the cut (thresholded voxels
        // against a thresholded interpolation).
        const gv::ImageDiff d = gv::compareImages(gvexample::onBackground(image), gvexample::onBackground(renderThresholdImage));
        MESSAGE("production vs render-time threshold: PSNR " << d.psnr << " dB, mean " << d.meanAbs);
        CHECK(d.psnr > 25.0);
    }
    // Which bricks are read depends on how deep rays go (the cut changes the partial-volume
    // surfaces), so the totals are not compared; what the production threshold saves is every
    // brick below the threshold, which the render-time threshold still reads.
    MESSAGE("payload reads with the threshold " << threshold << ": " << readsRenderThreshold << " at render time ("
                                                << readsBelow << " of bricks entirely below it), " << readsProductionThreshold
                                                << " at production time (none below it)");
}

TEST_CASE("volume viewer: a clipping plane starts the rays at the plane like the dense reference") {
    GV_REQUIRE_CONTEXT();
    const HalfMri& mri = requireHalfMri();
    auto file = std::make_shared<gv::BrickFile>(mri.brickFile);
    auto producer = std::make_shared<gv::BrickFileProducer>(file);
    gv::Volume volume(producer->treeDesc(baseDesc(), false), producer);
    const gv::TransferFunction tf = gvexample::viewerTransferFunction("mri");
    const gv::Camera camera = gvexample::withModel(gvexample::orbitCamera(30.0f, 20.0f, 4.4f, 1.0f), gvexample::viewerModel(*producer));
    gvexample::ClipPlane plane;
    REQUIRE(gvexample::parseClipPlane("0,0,1,0.1", plane).empty());  // cut the face away: the eye is on that side
    gvexample::SceneRenderer renderer;
    gvexample::Framebuffer planeDepth(kSize, kSize, false), out(kSize, kSize);
    gv::RenderTarget scratch(kSize, kSize);
    const gv::FrameStats s = gvexample::renderClipped(volume, camera, plane, tf, nullptr, finestQuality(), renderer, scratch, planeDepth, out);
    CHECK(s.converged);
    const glm::vec4 clip(plane.normal, plane.offset);
    const gv::Image actual = gvexample::onBackground(out.readColor());
    const gv::Image expected = gvexample::onBackground(denseReference(mri, *producer, camera, tf, {&clip, nullptr, nullptr}));
    const gv::ImageDiff d = gvtest::checkImage(actual, expected, "volume_viewer_mri_clipped", {255, 3.0, 35.0});
    MESSAGE("clipped: PSNR " << d.psnr << " dB, max " << d.maxAbs << ", mean " << d.meanAbs);
    // Not the unclipped image: the cut shows the inside.
    gv::RenderTarget full(kSize, kSize);
    volume.setTransferFunction(tf);
    volume.renderFrame(camera, full, finestQuality());
    CHECK(gv::compareImages(gvexample::onBackground(gv::readTexture(full.color)), actual).meanAbs > 5.0);
}

TEST_CASE("volume viewer: gradient lighting and a second transfer function on the clipped side match the dense reference") {
    GV_REQUIRE_CONTEXT();
    const HalfMri& mri = requireHalfMri();
    auto file = std::make_shared<gv::BrickFile>(mri.brickFile);
    auto producer = std::make_shared<gv::BrickFileProducer>(file);
    gv::Volume volume(producer->treeDesc(baseDesc(), true), producer);
    const gv::TransferFunction tf = gvexample::viewerTransferFunction("mri"), glass = gvexample::viewerTransferFunction("cool-warm");
    const glm::mat4 model = gvexample::viewerModel(*producer);
    const gv::Camera camera = gvexample::withModel(gvexample::orbitCamera(30.0f, 20.0f, 4.4f, 1.0f), model);
    gv::RenderOptions o = finestQuality();
    const gvexample::SceneLight sceneLight;
    o.lightDirection = gvexample::treeLightDirection(model, sceneLight.direction);
    o.ambient = sceneLight.ambient;
    const glm::vec4 light(o.lightDirection, o.ambient);
    gvexample::ClipPlane plane;
    REQUIRE(gvexample::parseClipPlane("1,0,1,0", plane).empty());
    gvexample::SceneRenderer renderer;
    gvexample::Framebuffer planeDepth(kSize, kSize, false), out(kSize, kSize);
    gv::RenderTarget scratch(kSize, kSize);
    const glm::vec4 clip(plane.normal, plane.offset);
    {
        gv::RenderTarget target(kSize, kSize);
        volume.setTransferFunction(tf);
        CHECK(volume.renderFrame(camera, target, o).converged);
        const gv::Image actual = gvexample::onBackground(gv::readTexture(target.color));
        const gv::Image expected = gvexample::onBackground(denseReference(mri, *producer, camera, tf, {nullptr, nullptr, &light}));
        const gv::ImageDiff d = gvtest::checkImage(actual, expected, "volume_viewer_mri_lit", {255, 3.0, 35.0});
        MESSAGE("lit: PSNR " << d.psnr << " dB, max " << d.maxAbs << ", mean " << d.meanAbs);
    }
    const gv::FrameStats s = gvexample::renderClipped(volume, camera, plane, tf, &glass, o, renderer, scratch, planeDepth, out);
    CHECK(s.converged);
    const gv::Image actual = gvexample::onBackground(out.readColor());
    const gv::Image expected = gvexample::onBackground(denseReference(mri, *producer, camera, tf, {&clip, &glass, &light}));
    const gv::ImageDiff d = gvtest::checkImage(actual, expected, "volume_viewer_mri_two_layers", {255, 3.0, 35.0});
    MESSAGE("two clip layers, lit: PSNR " << d.psnr << " dB, max " << d.maxAbs << ", mean " << d.meanAbs);
}

TEST_CASE("volume viewer: a corrupt brick met while rendering stops the frame with an error naming the brick") {
    GV_REQUIRE_CONTEXT();
    const HalfMri& mri = requireHalfMri();
    // The root brick (the last entry) is the first one any view reads: flip a byte of its payload.
    std::vector<uint8_t> bytes = gvtest::readFile(mri.brickFile);
    const std::string corrupt = gvtest::outputPath("volume_viewer_corrupt_" + std::to_string(::getpid()) + ".gvb");
    {
        const gv::BrickFile good(mri.brickFile);
        const gv::brickfile::IndexEntry& root = good.entry(good.pyramid().brickCount - 1);
        REQUIRE((root.flags & gv::brickfile::Uniform) == 0);
        bytes[size_t(root.offset) + root.storedBytes / 2] ^= 0x40;
    }
    gvtest::writeFile(corrupt, bytes);
    auto file = std::make_shared<gv::BrickFile>(corrupt);  // the index is intact: it opens
    auto producer = std::make_shared<gv::BrickFileProducer>(file);
    gv::Volume volume(producer->treeDesc(baseDesc(), false), producer);
    volume.setTransferFunction(gvexample::viewerTransferFunction("mri"));
    const gv::Camera camera = gvexample::withModel(gvexample::orbitCamera(30.0f, 20.0f, 4.4f, 1.0f), gvexample::viewerModel(*producer));
    gv::RenderTarget target(kSize, kSize);
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    bool threw = false;
    try {
        volume.renderFrame(camera, target, o);
    } catch (const gv::Error& e) {
        threw = true;
        const std::string m = e.what();
        INFO(m);
        CHECK(e.code() == gv::ErrorCode::BadFile);
        CHECK(m.find("volume_viewer_corrupt_") != std::string::npos);
        CHECK(m.find("brick " + std::to_string(file->pyramid().brickCount - 1)) != std::string::npos);
        CHECK(m.find("checksum") != std::string::npos);
    }
    CHECK(threw);
    std::remove(corrupt.c_str());
}

// Writes `voxels` as a NIfTI file, converts it, and renders it as the example does: the "mri"
// transfer function, gradient lighting, the viewer's model and a light fixed in the world (so
// what the file stores about orientation or spacing is what decides the image).
gv::Image renderNiftiLikeTheViewer(const gvtest::NiftiDesc& desc, const std::vector<float>& voxels, const std::string& name,
                                   float elevation = 20.0f, float ambient = gv::RenderOptions{}.ambient) {
    const std::string tag = std::to_string(::getpid());
    const std::string nii = gvtest::outputPath("volume_viewer_" + name + "_" + tag + ".nii");
    const std::string gvb = gvtest::outputPath("volume_viewer_" + name + "_" + tag + ".gvb");
    gvtest::writeFile(nii, gvtest::niftiBytes(desc, voxels));
    gv::convertVolume(*gv::openVolume(nii), gvb);
    auto producer = std::make_shared<gv::BrickFileProducer>(std::make_shared<gv::BrickFile>(gvb));
    gv::Volume volume(producer->treeDesc(baseDesc(), true), producer);
    volume.setTransferFunction(gvexample::viewerTransferFunction("mri"));
    const glm::mat4 model = gvexample::viewerModel(*producer);
    const gv::Camera camera = gvexample::withModel(gvexample::orbitCamera(30.0f, elevation, 4.0f, 1.0f), model);
    gv::RenderTarget target(kSize, kSize);
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.lightDirection = gvexample::treeLightDirection(model, glm::vec3(0.4f, 0.7f, 0.6f));
    o.ambient = ambient;
    CHECK(volume.renderFrame(camera, target, o).converged);
    std::remove(nii.c_str());
    std::remove(gvb.c_str());
    return gvexample::onBackground(gv::readTexture(target.color));
}

TEST_CASE("volume viewer: a NIfTI stored mirrored and transposed, with the sform saying so, renders like the original") {
    GV_REQUIRE_CONTEXT();
    // An asymmetric scene: a ball off-centre and a bar along x, in RAS voxel order.
    const glm::uvec3 dims(40, 32, 24);
    std::vector<float> ras(size_t(dims.x) * dims.y * dims.z, 0.0f);
    for (uint32_t z = 0; z < dims.z; ++z)
        for (uint32_t y = 0; y < dims.y; ++y)
            for (uint32_t x = 0; x < dims.x; ++x) {
                const float ball = glm::length(glm::vec3(x, y, z) - glm::vec3(11.0f, 18.0f, 13.0f));
                const bool bar = x >= 20 && x < 36 && y >= 6 && y < 11 && z >= 4 && z < 9;
                ras[(size_t(z) * dims.y + y) * dims.x + x] = ball < 7.0f ? 200.0f : bar ? 120.0f : 0.0f;
            }
    // The same voxels stored with x reversed and y, z swapped: voxel (i, j, k) of the stored file
    // is RAS voxel (W - 1 - i, k, j). Its sform maps it back: column 0 -x, column 1 +z, column 2 +y.
    const glm::uvec3 stored(dims.x, dims.z, dims.y);
    std::vector<float> las(ras.size());
    for (uint32_t k = 0; k < stored.z; ++k)
        for (uint32_t j = 0; j < stored.y; ++j)
            for (uint32_t i = 0; i < stored.x; ++i)
                las[(size_t(k) * stored.y + j) * stored.x + i] = ras[(size_t(j) * dims.y + k) * dims.x + (dims.x - 1 - i)];
    gvtest::NiftiDesc a;
    a.dims = dims;
    gvtest::NiftiDesc b;
    b.dims = stored;
    b.sformCode = 1;
    b.srow[0] = glm::vec4(-1.0f, 0.0f, 0.0f, 0.0f);
    b.srow[1] = glm::vec4(0.0f, 0.0f, 1.0f, 0.0f);
    b.srow[2] = glm::vec4(0.0f, 1.0f, 0.0f, 0.0f);
    gvtest::NiftiDesc ignored = b;
    ignored.sformCode = 0;  // the same stored voxels drawn in file order
    const gv::Image original = renderNiftiLikeTheViewer(a, ras, "orient_ras");
    const gv::Image oriented = renderNiftiLikeTheViewer(b, las, "orient_lsa");
    const gv::Image fileOrder = renderNiftiLikeTheViewer(ignored, las, "orient_file_order");
    const gv::ImageDiff same = gvtest::checkImage(oriented, original, "volume_viewer_orientation", {16, 0.25, 45.0});
    const gv::ImageDiff other = gv::compareImages(fileOrder, original);
    MESSAGE("stored LSA with its sform vs RAS: PSNR " << same.psnr << " dB, mean " << same.meanAbs
                                                      << "; the same voxels in file order: mean " << other.meanAbs);
    CHECK(other.meanAbs > 10.0 * std::max(same.meanAbs, 0.1));  // the orientation is what makes them agree
}

TEST_CASE("volume viewer: anisotropic voxels are lit like isotropic ones of the same object (normals by the inverse transpose)") {
    GV_REQUIRE_CONTEXT();
    // One ball of radius 15 mm, sampled at 1 mm in x and y and at 1 mm or 2 mm in z: the model
    // stretches the second tree by 2 in z, so its gradient normals must be turned by the inverse
    // transpose to light it like the first.
    const auto ballVoxels = [](glm::uvec3 dims, glm::vec3 spacing) {
        std::vector<float> v(size_t(dims.x) * dims.y * dims.z, 0.0f);
        const glm::vec3 centre = glm::vec3(dims) * spacing * 0.5f;
        for (uint32_t z = 0; z < dims.z; ++z)
            for (uint32_t y = 0; y < dims.y; ++y)
                for (uint32_t x = 0; x < dims.x; ++x) {
                    const float r = glm::length((glm::vec3(x, y, z) + 0.5f) * spacing - centre);
                    v[(size_t(z) * dims.y + y) * dims.x + x] = 200.0f * glm::clamp(15.5f - r, 0.0f, 1.0f);
                }
        return v;
    };
    const auto render = [&](glm::uvec3 dims, glm::vec3 spacing, const std::string& name) {
        gvtest::NiftiDesc d;
        d.dims = dims;
        d.spacing = spacing;
        return renderNiftiLikeTheViewer(d, ballVoxels(dims, spacing), name, 35.0f, 0.1f);
    };
    const gv::Image iso = render({40, 40, 40}, {1.0f, 1.0f, 1.0f}, "aniso_iso");
    const gv::Image aniso = render({40, 40, 20}, {1.0f, 1.0f, 2.0f}, "aniso_aniso");
    const gv::ImageDiff d = gv::compareImages(aniso, iso);
    MESSAGE("1 x 1 x 2 mm voxels vs 1 mm voxels of the same ball: PSNR " << d.psnr << " dB, mean " << d.meanAbs << " steps, max "
                                                                         << d.maxAbs);
    // What is left is the coarser z sampling (rings on the 2 mm ball). Normals normalised in
    // tree space, as before the inverse transpose, lit it visibly differently: 25.9 dB, mean 4.4.
    CHECK(d.psnr >= 29.0);
    CHECK(d.meanAbs <= 3.0);
}

TEST_CASE("volume viewer: the checking mode finds the brick index's empty and uniform answers consistent with the level above") {
    GV_REQUIRE_CONTEXT();
    const HalfMri& mri = requireHalfMri();
    auto file = std::make_shared<gv::BrickFile>(mri.brickFile);
    auto producer = std::make_shared<gv::BrickFileProducer>(file);
    gv::VolumeDesc desc = producer->treeDesc(baseDesc(), true);
    desc.validateProducers = true;
    gv::Volume volume(desc, producer);
    volume.setTransferFunction(gvexample::viewerTransferFunction("mri"));
    gv::RenderTarget target(kSize, kSize);
    for (float azimuth : {30.0f, -50.0f}) {
        const gv::Camera camera =
            gvexample::withModel(gvexample::orbitCamera(azimuth, 10.0f, 4.4f, 1.0f), gvexample::viewerModel(*producer));
        CHECK(volume.renderFrame(camera, target, finestQuality()).converged);
    }
    const gv::ProducerValidation v = volume.producerValidation();
    MESSAGE(v.checked << " empty/constant answers checked, " << v.inconsistent << " inconsistent"
                      << (v.hasFirst ? ", first: " + v.first.describe(producer->name()) : std::string()));
    CHECK(v.checked > 0);
    CHECK(v.inconsistent == 0);
}
