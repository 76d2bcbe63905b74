// Deep zoom (issue: Image correctness): a camera close to the sphere's surface, at the distance
// where a pixel is about one voxel of the tree's deepest level D (B = 8, octree: 8 * 2^D voxels
// per axis), straight down and at 45 degrees, against the analytic sphere in double precision.
// 128^2, quality mode; llvmpipe on 2 cores: ~1 s a view straight down, ~2-4 s at 45 degrees.
//
// Measured (Mesa llvmpipe, the surface point the default orbit camera faces, tree coordinates
// ~0.64-0.83 where a float's spacing (ulp) is 2^-24 = 6.0e-8; outliers over 24/255, counted
// over all 16384 pixels, no silhouette in view), before and after the march's fix:
//   D    voxel (ulp)    straight down   45 degrees   60 degrees (not converged in 64 rounds)
//   16   1.9e-6 (32)    0               0            0
//   18   4.8e-7 (8)     0               0            0
//   19   2.4e-7 (4)     1 -> 0          0            0
//   20   1.2e-7 (2)     14 -> 0         27 -> 0      92 -> 0
// Before, every outlier was a dark speck (deviation 166: the sphere lit by the ambient term only),
// none a hole to the background, from float precision along the ray (not the node boxes: they
// are exact dyadic floats up to level 24):
//  1. The step past a node's exit face (cone_march.glsl, "nudge") was 4 * 2^-23 * max(1, |t|,
//     |origin|) = 4.8e-7 for any camera inside the unit cube: 1 voxel at level 18, 2 at 19, 4 at
//     20. A node exit skipped that much of the next node: past the one-voxel coverage ramp into
//     a constant interior node, lit with the normal the ray brought in: none. Now 2 ulps of the
//     exit point's magnitude.
//  2. p = origin + t * dir is quantised to 1 ulp (half a voxel at level 20). For rays nearly
//     parallel to a node face p rounds into the node on the other side, whose exit lies behind
//     t: the march was zero length, t moved on by a nudge, again and again, and the ray crossed
//     the shell without a sample (the 45-degree dashes along faces). Now a brick is marched for
//     at least half a voxel (its border holds the neighbour's voxels).
// The deepest correct depth is 20, the deepest gv::TreeLayout::make accepts (B * N^maxDepth <=
// 2^23). With that rule lifted in a scratch build, depths 21, 22 and 24 gave 0 outliers too, but
// only because this view has no detail there: no ray asks for a level deeper than 21. That is the
// next limit, the cone: coneNear = distance(near0, near1) of two absolute near-plane points
// (camera.glsl), whose rounding (~1 ulp each) is as large as their distance (error 30 % at 20,
// ~100 % at 21, 8x at 24); past it, ray origins (1.4 voxels of wobble a pixel at 20, 15 at 24),
// brick coordinates and the producers' voxel centres in float. Depth 24 needs the cone from the
// pixel angle, origins from the eye, node-relative sample points and producers that place voxels
// exactly; it is refused until then (last case).
// The reference (tests/common/sphere_reference.cpp) is computed in double: a float one would have
// sufficed for these views (it matched exactly), the double one keeps the comparison independent
// of the renderer's precision.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/sphere_reference.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/cache_manager.hpp"
#include "gv/error.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

using gvexample::SphereParams;

constexpr int kSize = 128;
constexpr double kFovYDeg = 40.0;  // the orbit camera's

// A camera looking at the surface point that the default orbit camera (azimuth 30, elevation 20)
// faces, from `tiltDeg` away from its normal (0: straight down), at the distance where the cone
// there (the pixel footprint) is 2^-(D - 0.5) / B tree units: lod = D - 0.5, so rays there ask
// for level D and blend it with D - 1 (like the Mandelbulb's zoom path). The near plane follows
// the distance (the rays start on it). The model is the orbit camera's: world = 2 * tree - 1.
gv::Camera closeCamera(const SphereParams& s, uint32_t depth, double tiltDeg) {
    const double az = glm::radians(30.0), el = glm::radians(20.0);
    const glm::dvec3 normal(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    const glm::dvec3 tangent = glm::normalize(glm::cross(glm::dvec3(0.0, 1.0, 0.0), normal));
    const glm::dvec3 point = glm::dvec3(s.centre) + double(s.radius) * normal;
    const double cone = std::exp2(-(double(depth) - 0.5)) / 8.0;
    const double pixelAngle = 2.0 * std::tan(glm::radians(kFovYDeg) * 0.5) / double(kSize);
    const double treeDistance = cone / pixelAngle;
    const double tilt = glm::radians(tiltDeg);
    const glm::dvec3 eye = point + treeDistance * (std::cos(tilt) * normal + std::sin(tilt) * tangent);
    const double worldDistance = 2.0 * treeDistance;
    gv::Camera c;
    c.model = glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f)) * glm::scale(glm::mat4(1.0f), glm::vec3(2.0f));
    c.view = glm::lookAt(glm::vec3(2.0 * eye - 1.0), glm::vec3(2.0 * point - 1.0), glm::vec3(0.0f, 1.0f, 0.0f));
    c.projection = glm::perspective(float(glm::radians(kFovYDeg)), 1.0f, float(0.25 * worldDistance),
                                    float(256.0 * worldDistance));
    return c;
}

gv::VolumeDesc treeDesc(uint32_t maxDepth) {
    gv::VolumeDesc d;
    d.tree.maxDepth = maxDepth;
    d.tree.brickPoolBytes = size_t(64) << 20;  // 45 degrees at depth 18 keeps ~2.7k bricks (8 KB each)
    d.tree.nodePoolBytes = size_t(4) << 20;
    d.workerThreads = 2;
    return d;
}

struct ZoomView {
    gv::FrameStats stats;
    gv::OutlierReport outliers;
    uint32_t deepestBrickLevel = 0;
    size_t holes = 0;  // pixels not opaque (alpha < 250): every ray here should meet the surface
};

// Converges one view and compares it with the analytic sphere; on outliers the images go to
// build/test-output/deep_zoom_*.png (red in .outliers.png).
ZoomView renderView(uint32_t depth, double tiltDeg) {
    const auto start = std::chrono::steady_clock::now();
    const std::string name = "deep_zoom_d" + std::to_string(depth) + "_tilt" + std::to_string(int(tiltDeg));
    const SphereParams sphere;
    const gv::Camera cam = closeCamera(sphere, depth, tiltDeg);
    gv::Volume volume(treeDesc(depth), std::make_shared<gvexample::SphereGpuProducer>(sphere));
    gv::RenderTarget target(kSize, kSize);
    gv::RenderOptions options;
    options.mode = gv::RenderMode::Quality;
    ZoomView v;
    v.stats = volume.renderFrame(cam, target, options);
    gv::gl::checkGlError("renderFrame");
    const gv::Image image = gv::readTexture(target.color);
    const gv::Image reference = gvtest::renderSphereReference(sphere, cam, kSize, kSize, options);
    v.outliers = gv::countOutliers(image, reference, gv::OutlierOptions{});
    for (size_t i = 3; i < image.rgba.size(); i += 4) v.holes += image.rgba[i] < 250;
    const gv::CacheManager& cache = volume.cache();
    for (uint32_t s = 1; s < cache.slotEnd(); ++s) {
        const gv::NodeId owner = cache.slotOwner(gv::SlotId{s});
        if (owner.index != gv::kNoNode.index) v.deepestBrickLevel = std::max(v.deepestBrickLevel, cache.nodeLevel(owner));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    MESSAGE(name << ": " << v.outliers.outliers << " outliers of " << v.outliers.counted << " pixels, max deviation "
                 << v.outliers.maxDeviation << ", " << v.holes << " holes; " << v.stats.rounds << " rounds, "
                 << std::string(v.stats.converged ? "converged" : "NOT converged") << ", " << v.stats.raysTruncated
                 << " rays truncated, deepest brick level " << v.deepestBrickLevel << ", " << v.stats.slotsUsed
                 << " bricks; " << seconds << " s");
    if (v.outliers.outliers) {
        gv::writePng(gvtest::outputPath(name + ".actual.png"), image);
        gv::writePng(gvtest::outputPath(name + ".expected.png"), reference);
        gv::writePng(gvtest::outputPath(name + ".outliers.png"), v.outliers.map);
    }
    return v;
}

} // namespace

TEST_CASE("deep zoom: at depths 16, 18 and 20 a camera close to the surface sees no crack or speck against the analytic sphere") {
    GV_REQUIRE_CONTEXT();
    // Depth 16 straight down; 18 and 20, the deepest accepted, straight down and at 45 degrees
    // (25-65 degrees across the image, levels D-2 to D). 60 degrees is also clean but needs more
    // than the 64 quality rounds: each round a grazing ray gets one more node of its path.
    for (const auto& [depth, tilt] :
         {std::pair<uint32_t, double>{16, 0.0}, {18, 0.0}, {18, 45.0}, {20, 0.0}, {20, 45.0}}) {
        CAPTURE(depth);
        CAPTURE(tilt);
        const ZoomView v = renderView(depth, tilt);
        CHECK(v.stats.converged);
        CHECK(v.stats.raysTruncated == 0);
        CHECK(v.deepestBrickLevel == depth);
        CHECK(v.holes == 0);
        CHECK(v.outliers.counted == size_t(kSize * kSize));  // no silhouette: every pixel counts
        CHECK(v.outliers.outliers == 0);
    }
}

TEST_CASE("deep zoom: depth 24 (16M^3 voxels) is refused: B times 2^D must stay within float precision (2^23)") {
    GV_REQUIRE_CONTEXT();
    for (const uint32_t depth : {21u, 24u}) {
        CAPTURE(depth);
        try {
            gv::Volume volume(treeDesc(depth), std::make_shared<gvexample::SphereGpuProducer>());
            FAIL("a tree of depth " << depth << " was accepted");
        } catch (const gv::Error& e) {
            CHECK(e.code() == gv::ErrorCode::BadArgument);
            CHECK(std::string(e.what()).find("float precision") != std::string::npos);
        }
    }
    // Depth 20 is the deepest accepted.
    CHECK_NOTHROW(gv::TreeLayout::make(treeDesc(20).tree));
}
