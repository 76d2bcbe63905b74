// The Mandelbulb example's producer (issue: Procedural producers, item 1; examples/03-mandelbulb):
// a golden image, an independent render of the same distance estimate at 256^2
// (tests/common/field_reference.hpp), the zoom path down to level >= 12, and the renderer's
// gradient normals (specular costs no brick). Images are 96^2 or smaller but for the reference's,
// trees shallow where the point allows: llvmpipe on 2 cores.
#include "common/field_reference.hpp"
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "harness.hpp"
#include "mandelbulb.hpp"

#include "gv/error.hpp"
#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <random>
#include <vector>

namespace {

using gvexample::MandelbulbGpuProducer;
using gvexample::MandelbulbParams;

gv::VolumeDesc treeDesc(uint32_t maxDepth, size_t brickMb = 16) {
    gv::VolumeDesc d;
    d.tree.maxDepth = maxDepth;
    d.tree.brickPoolBytes = brickMb << 20;
    d.tree.nodePoolBytes = size_t(2) << 20;
    d.workerThreads = 2;
    gvexample::configureMandelbulbTree(d);
    return d;
}

gv::Camera camera() { return gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f); }

gv::RenderOptions quality(float specular = 0.3f) {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.specular = specular;
    o.shininess = 32.0f;
    return o;
}

double seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::vector<float> readDepth(const gv::RenderTarget& target) {
    std::vector<float> depth(size_t(target.width()) * size_t(target.height()));
    glGetTextureImage(target.depth.id(), 0, GL_RED, GL_FLOAT, GLsizei(depth.size() * sizeof(float)), depth.data());
    return depth;
}

double emptyShare(const gv::ProducerTotals& t) {
    const uint64_t answers = t.nodesEmpty + t.nodesConstant + t.nodesData;
    return answers ? double(t.nodesEmpty) / double(answers) : 0.0;
}

} // namespace

TEST_CASE("mandelbulb: quality render at 96^2 matches its golden, uniform bricks free their slot") {
    GV_REQUIRE_CONTEXT();
    const auto start = std::chrono::steady_clock::now();
    gv::Volume volume(treeDesc(8), std::make_shared<MandelbulbGpuProducer>());
    gv::RenderTarget target(96, 96);
    const gv::FrameStats s = volume.renderFrame(camera(), target, quality());
    gv::gl::checkGlError("renderFrame");
    const gv::Image image = gv::readTexture(target.color);
    const gv::ProducerTotals t = volume.producerTotals();
    MESSAGE("96^2: " << s.rounds << " rounds, " << t.bricksData << " bricks kept, " << t.bricksUniform
                     << " uniform (slot freed), empty share of oracle answers " << emptyShare(t) * 100.0
                     << " %, deepest level " << gvexample::deepestBrickLevel(volume) << ", " << seconds(start) << " s");
    CHECK(s.converged);
    CHECK(s.starved == 0);
    CHECK(t.bricksUniform > 0);  // bricks without surface come out uniform and free their slot
    // GPU producers count a brick in FrameStats::bricksProduced when its job runs; whether it was
    // uniform is known one round later (FrameStats::bricksConstant, ProducerTotals).
    CHECK(s.bricksProduced == t.bricksData + t.bricksUniform);
    CHECK(s.bricksConstant == t.bricksUniform);
    CHECK(emptyShare(t) > 0.2);
    // llvmpipe reproduces the golden up to one step in a few pixels (bricks land in other atlas
    // positions when the request order varies); the tolerance covers other Mesa versions.
    const gv::ImageDiff g = gvtest::checkGolden(image, "procedural/mandelbulb", {24, 0.5, 0.0});
    MESSAGE("golden: max " << g.maxAbs << ", mean " << g.meanAbs << ", " << g.differingPixels << " pixels differ");
}

TEST_CASE("mandelbulb: the C++ twin of the distance estimate agrees with the GLSL") {
    GV_REQUIRE_CONTEXT();
    // Points near the surface (where the zoom target is found) and anywhere in the cube.
    constexpr size_t kPoints = 4096;
    const MandelbulbParams params;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<glm::vec4> points(kPoints);
    for (size_t i = 0; i < kPoints; ++i) {
        glm::vec3 p(unit(rng), unit(rng), unit(rng));
        if (i % 2 == 0) {  // march from a random point on a sphere towards the centre
            const glm::vec3 d = glm::normalize(p - 0.5f + 1e-3f);
            const glm::vec3 o = 0.5f + 0.48f * d;
            const float t = gvexample::mandelbulbTrace(params, o, -d, 0.0f, 0.48f, 1e-5f, 4000);
            p = o - d * (t < 0.0f ? 0.3f : t);
        }
        points[i] = glm::vec4(p, 0.0f);
    }
    auto producer = std::make_shared<MandelbulbGpuProducer>(params);
    gv::gl::ShaderAssembler assembler = gvtest::assembler();
    assembler.addVirtualFile("gv_producer.glsl", producer->glsl());
    gv::gl::ProgramCache programs(assembler);
    const gv::gl::Program& probe = programs.computeFromText("mandelbulb_probe.comp", R"GLSL(
#include "gv/config.glsl"
#include "gv_producer.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 6) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 7) writeonly buffer Values { vec4 values[]; };
void main() {
    uint i = gl_GlobalInvocationID.x;
    float trap;
    float de = mb_estimate(points[i].xyz, trap);
    values[i] = vec4(de, trap, 0.0, 0.0);
}
)GLSL");
    probe.use();
    producer->setUniforms(probe);
    gv::gl::Buffer in({kPoints * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, points.data(), false,
                       "mandelbulb-points"});
    gv::gl::Buffer out({kPoints * sizeof(glm::vec4), gv::gl::BufferMapping::Coherent, true, nullptr, true,
                        "mandelbulb-values"});
    in.bindBase(GL_SHADER_STORAGE_BUFFER, 6);
    out.bindBase(GL_SHADER_STORAGE_BUFFER, 7);
    glDispatchCompute(GLuint(kPoints / 64), 1, 1);
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    gv::gl::Fence fence;
    fence.insert();
    REQUIRE(fence.wait());
    gv::gl::checkGlError("mandelbulb probe");
    const glm::vec4* got = out.mappedAs<const glm::vec4>();
    // The iteration is chaotic: a last-bit difference of acos/atan/pow (llvmpipe vs libm) grows
    // with the derivative, so the two agree closely only where orbits escape early. Measured on
    // llvmpipe: relative 7e-3 at most where DE > 100 level-12 voxels (points in the bulb's gaps
    // escape late), 2.8 level-12 voxels (1/32768 of the cube: the zoom's level) at most near the
    // surface, the trap within 0.01 for 96 % of the points. A wrong formula differs by O(1).
    const float voxel12 = 1.0f / (8.0f * 4096.0f);
    double maxFarRel = 0.0, maxNearAbs = 0.0;
    size_t trapClose = 0;
    for (size_t i = 0; i < kPoints; ++i) {
        float trap = 0.0f;
        const float de = gvexample::mandelbulbEstimate(params, glm::vec3(points[i]), &trap);
        const double diff = std::abs(double(got[i].x) - double(de));
        if (std::min(de, got[i].x) > 100.0f * voxel12) maxFarRel = std::max(maxFarRel, diff / double(de));
        else maxNearAbs = std::max(maxNearAbs, diff);
        trapClose += std::abs(got[i].y - trap) <= 0.01f;
    }
    MESSAGE("C++ vs GLSL estimate over " << kPoints << " points: far from the surface max relative difference "
            << maxFarRel << "; near it max |difference| " << maxNearAbs / double(voxel12)
            << " level-12 voxels; trap within 0.01 at " << trapClose << " points");
    CHECK(maxFarRel < 0.03);
    CHECK(maxNearAbs < 8.0 * double(voxel12));
    CHECK(trapClose >= kPoints * 9 / 10);
}

TEST_CASE("mandelbulb: the node oracle's safety factor 1 loses no surface against factor 2") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(64, 64);
    // 0.25 is the negative control: the same comparison must see the surface it loses.
    const float factors[3] = {1.0f, 2.0f, 0.25f};
    gv::Image images[3];
    double share[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < 3; ++i) {
        MandelbulbParams p;
        p.emptySafety = factors[i];
        gv::Volume volume(treeDesc(7), std::make_shared<MandelbulbGpuProducer>(p));
        const gv::FrameStats s = volume.renderFrame(camera(), target, quality());
        CHECK(s.converged);
        images[i] = gv::readTexture(target.color);
        share[i] = emptyShare(volume.producerTotals());
        MESSAGE("safety " << factors[i] << ": empty share " << share[i] * 100.0 << " %, " << s.bricksProduced
                          << " bricks produced, " << volume.producerTotals().bricksData << " kept");
    }
    CHECK(share[0] > share[1]);
    // A lost surface region shows as missing pixels; 1 vs 2 measured identical on llvmpipe.
    const gv::ImageDiff same = gvtest::checkImage(images[0], images[1], "mandelbulb_safety_1_vs_2", {4, 0.05, 0.0});
    const gv::ImageDiff lost = gv::compareImages(images[2], images[1]);
    MESSAGE("safety 1 vs 2: max " << same.maxAbs << ", mean " << same.meanAbs << "; 0.25 vs 2: max " << lost.maxAbs
                                  << ", mean " << lost.meanAbs << ", " << lost.differingPixels << " pixels differ");
    CHECK(lost.meanAbs > 0.05);
    CHECK(lost.maxAbs > 4);
}

// ---- At 256^2 against the independent reference -----------------------------------------------
// 96^2 comparisons once hid a few hundred dark specks on the sphere. This case compares at 256^2
// with an independent render of the producer's own estimate (gvtest::renderMandelbulbReference,
// on the GPU: the opacity ramp clamp(1 - DE / voxel, 0, 1) at the level each sample's cone asks
// for, continuous, composited and lit as the renderer does: gradient normals of that opacity,
// the orbit-trap colour, specular 0.3), by three measures:
//   outliers    no pixel off by more than 24/255 two pixels away from the reference's edges, and
//               a PSNR floor. At 256^2 the bulb's detail makes nearly each of its pixels an edge
//               (a neighbour more than 24 steps away): the count sees the background (no stray
//               opacity) and a handful of the bulb's pixels (4 of 19k), hence
//   window      a pixel outside the range of the reference's 3x3 neighbourhood by more than 24
//               (no edge band: it covers the whole bulb) must be what the producer's voxels give
//               there (gvtest::mandelbulbVoxelModel: mandelbulbVoxel on each level's regular grid,
//               reconstructed and marched as the renderer documents it, no tree), else the tree,
//               the oracle or the renderer is wrong there;
//   depth       silhouette agreement, and the ray parameter where opacity reached 0.5.
// Measured on llvmpipe (Mesa 22.3.6), 256^2: 0 outliers among 43.1k counted pixels (4 of the
// bulb's 19.2k), max deviation 12 there; PSNR 34.67 dB; 49 window outliers, all explained by the
// voxel model (worst 18 steps against it): the trap colour of voxels just inside the surface
// (orange) that trilinear filtering mixes into the blue skin, and the normals of the voxels'
// trilinear opacity, where the continuous reference sees neither. Silhouettes agree at 99.8 %,
// depth within 0.33 footprints (GigaVoxels 0.2 in front). The previous reference (96^2 sphere
// tracing, hits and depth only: 98.2 % and 0.87 footprints), lit where DE < half a footprint,
// measures at 256^2 PSNR 24.2 dB and 6 outliers (max 44) of the kind above. 22 rounds, 9.4k
// bricks produced, 5.9k kept (4 kB each), 6 s of CPU; a 128^2 render first saves nothing here.
namespace {

constexpr int kRefSize = 256;
constexpr uint32_t kRefDepth = 8;
constexpr double kRefPsnrFloor = 33.0;  // measured 34.67 dB

} // namespace

TEST_CASE("mandelbulb: a 256^2 render agrees with an independent render of the distance estimate") {
    GV_REQUIRE_CONTEXT();
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpuStart = std::clock();
    const auto producer = std::make_shared<MandelbulbGpuProducer>();
    const gv::Camera cam = camera();
    gv::Volume volume(treeDesc(kRefDepth, 40), producer);  // 10k slots of 4 kB
    gv::RenderTarget target(kRefSize, kRefSize);
    const gv::FrameStats s = volume.renderFrame(cam, target, quality());
    REQUIRE(s.converged);
    const gv::Image image = gv::readTexture(target.color);
    const std::vector<float> depth = readDepth(target);
    const double gvSeconds = seconds(start), gvCpu = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;

    std::vector<glm::vec2> hits;
    const gv::Image reference =
        gvtest::renderMandelbulbReference(*producer, cam, kRefSize, kRefSize, quality(), kRefDepth, &hits);
    const double refSeconds = seconds(start) - gvSeconds;

    // The reference composites to the opacity threshold like the renderer (alpha 253): its edges
    // are those of the image with such alpha taken as opaque.
    const gv::Image edges = gvtest::opaqueEdges(reference);
    gvtest::Tolerance tolerance{255, 255.0, kRefPsnrFloor};
    tolerance.outlierThreshold = 24;
    tolerance.maxOutliers = 0;
    tolerance.edgeMargin = 2;
    tolerance.edgeSource = &edges;
    const gvtest::ImageCheck c = gvtest::checkImage(image, reference, "mandelbulb_256_vs_reference", tolerance);
    const gvtest::CountedShare share = gvtest::countedShare(c.outliers, reference);

    const gvtest::WindowReport window = gvtest::countWindowOutliers(image, reference, 24, 1);
    const gvtest::Explanation why = gvtest::explainPixels(
        image, window.where, gvtest::mandelbulbVoxelModel(producer->params(), kRefDepth), cam, quality());
    gvtest::reportUnexplained(image, reference, window, why, "mandelbulb_256");

    // Silhouette and depth, both as the ray parameter from the near plane (tree units), the
    // difference in footprints there.
    const glm::mat4 treeFromNdc = glm::inverse(cam.projection * cam.view * cam.model);
    size_t agree = 0, both = 0, refHits = 0, gvHits = 0;
    double depthFootprints = 0.0, depthSigned = 0.0;
    for (int y = 0; y < kRefSize; ++y)
        for (int x = 0; x < kRefSize; ++x) {
            const size_t i = size_t(y) * kRefSize + size_t(x);
            const bool gvHit = depth[i] < 1.0f, refHit = hits[i].x >= 0.0f;
            agree += gvHit == refHit;
            gvHits += gvHit;
            refHits += refHit;
            if (!(gvHit && refHit)) continue;
            const glm::vec2 pixel = glm::vec2(float(x), float(y)) + 0.5f;
            const gvtest::PixelRay ray = gvtest::pixelRay(treeFromNdc, pixel, glm::vec2(float(kRefSize)));
            const glm::vec2 ndc = pixel / float(kRefSize) * 2.0f - 1.0f;
            const glm::vec4 h = treeFromNdc * glm::vec4(ndc, depth[i] * 2.0f - 1.0f, 1.0f);
            const double difference = double(glm::dot(glm::vec3(h) / h.w - ray.origin, ray.dir)) - double(hits[i].x);
            depthFootprints += std::abs(difference) / double(hits[i].y);
            depthSigned += difference / double(hits[i].y);
            ++both;
        }
    const double agreement = double(agree) / double(kRefSize * kRefSize);
    MESSAGE("256^2: " << gvtest::describeReferenceCheck(c, share, kRefPsnrFloor, window, why)
                      << "; silhouette agreement " << agreement * 100.0 << " % (hits: " << gvHits
                      << " GigaVoxels, " << refHits << " reference), mean |depth difference| "
                      << (both ? depthFootprints / double(both) : 0.0) << " footprints (signed "
                      << (both ? depthSigned / double(both) : 0.0) << ", < 0: GigaVoxels in front); GigaVoxels "
                      << s.rounds << " rounds, " << volume.producerTotals().bricksData << " bricks kept, " << gvSeconds
                      << " s wall, " << gvCpu << " s CPU; reference " << refSeconds << " s; explanations "
                      << seconds(start) - gvSeconds - refSeconds << " s");
    CHECK(refHits > size_t(kRefSize * kRefSize / 5));
    CHECK(why.unexplained == 0);
    CHECK(agreement >= 0.98);
    REQUIRE(both > 0);
    CHECK(depthFootprints / double(both) < 1.0);
    CHECK(std::abs(depthSigned / double(both)) < 0.5);
}

TEST_CASE("mandelbulb: the zoom path reaches level >= 12 without error") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 32, kFrames = 8;
    const auto start = std::chrono::steady_clock::now();
    const MandelbulbParams params;
    const gvexample::ZoomPath path =
        gvexample::makeZoomPath(params, 30.0f, 20.0f, 3.2f, gvexample::defaultZoomAim(), kSize, 13);
    gv::Volume volume(treeDesc(14), std::make_shared<MandelbulbGpuProducer>(params));
    gv::RenderTarget target(kSize, kSize);
    uint32_t deepest = 0;
    uint64_t bricks = 0, truncated = 0;
    gv::FrameStats last;
    try {
        for (int f = 0; f < kFrames; ++f) {
            last = volume.renderFrame(path.camera(float(f) / float(kFrames - 1), 1.0f), target, quality());
            deepest = std::max(deepest, gvexample::deepestBrickLevel(volume));
            bricks += last.bricksProduced;
            truncated += last.raysTruncated;
        }
        gv::gl::checkGlError("zoom");
    } catch (const gv::Error& e) {
        FAIL("zoom path threw gv::Error (" << gv::errorCodeName(e.code()) << "): " << e.what());
    }
    const double share = emptyShare(volume.producerTotals());
    const gv::Image image = gv::readTexture(target.color);
    size_t covered = 0;
    for (size_t i = 3; i < image.rgba.size(); i += 4) covered += image.rgba[i] > 128;
    MESSAGE("zoom " << kFrames << " frames at " << kSize << "^2: deepest level " << deepest << ", " << bricks
                    << " bricks, empty share " << share * 100.0 << " %, end distance " << path.endDistance
                    << " world, " << covered << " covered pixels at the end, " << seconds(start) << " s");
    CHECK(deepest >= 12);
    CHECK(share > 0.0);
    CHECK(last.converged);
    CHECK(truncated == 0);
    CHECK(covered > size_t(kSize * kSize / 4));  // the end view looks at the surface
}

TEST_CASE("mandelbulb: gradient normals - specular changes the image, not the cache") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(treeDesc(7), std::make_shared<MandelbulbGpuProducer>());
    gv::RenderTarget target(64, 64);
    const gv::FrameStats first = volume.renderFrame(camera(), target, quality(0.0f));
    REQUIRE(first.converged);
    const gv::Image matte = gv::readTexture(target.color);
    const gv::FrameStats second = volume.renderFrame(camera(), target, quality(0.5f));
    const gv::Image shiny = gv::readTexture(target.color);
    CHECK(second.bricksProduced == 0);
    CHECK(second.subdivisions == 0);
    CHECK(second.converged);
    const gv::ImageDiff d = gv::compareImages(shiny, matte);
    size_t brighter = 0;
    for (size_t i = 0; i < shiny.rgba.size(); i += 4) {
        const int sum = shiny.rgba[i] + shiny.rgba[i + 1] + shiny.rgba[i + 2];
        const int before = matte.rgba[i] + matte.rgba[i + 1] + matte.rgba[i + 2];
        brighter += sum > before + 6;
    }
    MESSAGE("specular 0.5 vs 0: " << d.differingPixels << " pixels differ (max " << d.maxAbs << "), " << brighter
                                  << " brighter; first render " << first.bricksProduced << " bricks, second "
                                  << second.bricksProduced);
    CHECK(d.differingPixels > 50);
    CHECK(brighter > 50);
    // Highlights only add light: no pixel gets darker.
    size_t darker = 0;
    for (size_t i = 0; i < shiny.rgba.size(); i += 4)
        for (int c = 0; c < 3; ++c) darker += shiny.rgba[i + size_t(c)] + 1 < matte.rgba[i + size_t(c)];
    CHECK(darker == 0);
}
