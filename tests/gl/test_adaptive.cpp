// Adaptive resolution (RenderOptions::adaptiveResolution; glsl/gv/upsample.comp): a frame whose
// camera moved is rendered at a reduced size and upsampled with depth-aware weights, a frame
// whose camera stood still at full size. Checked against the full-size render of the same view.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/sphere_scene.hpp"

#include "gv/error.hpp"
#include "gv/image.hpp"
#include "gv/volume.hpp"

#include "gl_scene.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <string>

TEST_CASE("adaptive resolution: in motion a reduced frame upsampled close to the full one, at rest the full one") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 512;  // the size users see: outliers counted there
    gv::RenderTarget target(kSize, kSize);
    gv::RenderOptions adaptive = gvtest::quality();
    adaptive.adaptiveResolution = 2;

    // The reference: the full-size frame of the view, on a volume of its own.
    gv::Volume full(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
    gv::FrameStats fullStats;
    const gv::Image reference = gvtest::renderImage(full, target, gvtest::camera(35.0f, 20.0f), gvtest::quality(), &fullStats);

    gv::Volume volume(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
    gv::FrameStats stats;
    gvtest::renderImage(volume, target, gvtest::camera(30.0f, 20.0f), adaptive, &stats);  // the first frame: a move
    CHECK(stats.renderScale == 2);
    const gv::Image moving = gvtest::renderImage(volume, target, gvtest::camera(35.0f, 20.0f), adaptive, &stats);
    CHECK(stats.renderScale == 2);
    CHECK(stats.converged);
    const uint32_t movingSlots = stats.slotsUsed;
    // Half the width and height: cones twice as wide, a level coarser, about a quarter of the bricks.
    MESSAGE("bricks in use: " << movingSlots << " in motion (after two frames), " << fullStats.slotsUsed << " at full size");
    CHECK(double(movingSlots) < 0.5 * double(fullStats.slotsUsed));

    // Upsampled: close to the full frame away from the silhouette, where the reduced frame's
    // pixels are four times as large.
    gvtest::Tolerance close = gvtest::meanAndOutliers(2.0, 0);
    close.minPsnr = 30.0;
    close.edgeMargin = 3;
    const gvtest::ImageCheck c = gvtest::checkImage(moving, reference, "adaptive/moving", close);
    MESSAGE("in motion vs full size: mean " << c.meanAbs << "/255, PSNR " << c.psnr << " dB, outliers "
                                            << c.outliers.outliers << " of " << c.outliers.counted);

    // The camera stops: the same matrices again render at full size, the full frame's image.
    const gv::Image still = gvtest::renderImage(volume, target, gvtest::camera(35.0f, 20.0f), adaptive, &stats);
    CHECK(stats.renderScale == 1);
    gvtest::checkImage(still, reference, "adaptive/still", gvtest::meanAndOutliers(0.5, 0));
}

TEST_CASE("adaptive resolution: the depth of an upsampled pixel is one of its neighbours', never a blend across an edge") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 128;
    gv::RenderTarget target(kSize, kSize);
    gv::RenderOptions adaptive = gvtest::quality();
    adaptive.adaptiveResolution = 4;
    gv::Volume volume(gvtest::treeDesc(10), gvtest::gpuSphere());
    gv::FrameStats stats;
    gvtest::renderImage(volume, target, gvtest::camera(), adaptive, &stats);
    REQUIRE(stats.renderScale == 4);
    const std::vector<float> depth = gvexample::readDepth(target.depth);
    // Along the silhouette the sphere's depth and the background's (1) meet: an averaged depth
    // would fall between the sphere's farthest visible depth and 1.
    int between = 0, background = 0;
    float sphereFar = 0.0f;
    for (float d : depth)
        if (d < 1.0f) sphereFar = std::max(sphereFar, d);
    for (float d : depth) {
        background += d == 1.0f;
        between += d > sphereFar + 1e-6f && d < 1.0f;
    }
    CHECK(background > 1000);
    CHECK(between == 0);
}

TEST_CASE("adaptive resolution: bad factors are refused naming the field, depth inputs keep the full size") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(gvtest::treeDesc(8), gvtest::gpuSphere());
    gv::RenderTarget target(32, 32);
    gv::RenderOptions o = gvtest::quality();
    o.adaptiveResolution = 0;
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("adaptiveResolution"), gv::Error);
    o.adaptiveResolution = 9;
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("adaptiveResolution"), gv::Error);
    // Depth inputs are the target's size: such a render stays at full size, moving or not.
    gv::RenderTarget depthSource(32, 32);
    o.adaptiveResolution = 2;
    o.inputDepth = &depthSource.depth;
    const gv::FrameStats s = volume.renderFrame(gvtest::camera(10.0f, 5.0f), target, o);
    CHECK(s.renderScale == 1);
}
