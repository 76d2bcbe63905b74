// Animation at rendering time (examples/25-time-series --mode fan|flip-book): colour-map cycling
// and flip-book bricks change the image every frame and produce nothing while they play.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "harness.hpp"
#include "render_animation.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <memory>

namespace {

constexpr int kSize = 128;

gv::VolumeDesc small() {
    gv::VolumeDesc d;
    d.tree.maxDepth = 7;
    d.tree.brickPoolBytes = size_t(48) << 20;
    d.tree.nodePoolBytes = size_t(4) << 20;
    d.workerThreads = 2;
    return d;
}

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.maxQualityRounds = 64;
    return o;
}

gv::Camera view() { return gvexample::orbitCamera(30.0f, 40.0f, 3.0f, 1.0f); }

}  // namespace

TEST_CASE("render animation: cycling the fan's colour map changes the image, produces nothing, and a period comes back") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(gvexample::fanTree(small()), std::make_shared<gvexample::FanProducer>());
    gv::RenderTarget target(kSize, kSize);
    volume.setTransferFunction(gvexample::fanColours(0.0f));
    const gv::FrameStats firstFrame = volume.renderFrame(view(), target, quality());
    MESSAGE("fan: " << gvexample::frameStatsLine(firstFrame));
    REQUIRE(firstFrame.converged);
    const gv::Image start = gv::readTexture(target.color);
    size_t drawn = 0;
    for (size_t p = 3; p < start.rgba.size(); p += 4) drawn += start.rgba[p] > 128;
    MESSAGE("the fan covers " << drawn << " pixels");
    REQUIRE(drawn > 1000);
    uint64_t produced = 0;
    gv::Image half;
    for (int f = 1; f <= 8; ++f) {  // an eighth of a period a frame
        volume.setTransferFunction(gvexample::fanColours(float(f) / 8.0f));
        const gv::FrameStats s = volume.renderFrame(view(), target, quality());
        produced += s.bricksProduced + s.subdivisions;
        if (f == 4) half = gv::readTexture(target.color);
    }
    const gv::Image period = gv::readTexture(target.color);
    const gv::ImageDiff moved = gv::compareImages(half, start), back = gv::compareImages(period, start);
    MESSAGE("half a period: mean " << moved.meanAbs << " steps; a whole period: max " << back.maxAbs << "; produced " << produced);
    CHECK(produced == 0);
    CHECK(moved.meanAbs > 5.0);
    CHECK(back.maxAbs <= 1);
}

TEST_CASE("render animation: a flip-book's moment equals a still of it, and playing produces nothing") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(kSize, kSize);
    auto time = std::make_shared<float>(0.0f);
    const gvexample::FlipBookParams params;
    gv::Volume book(gvexample::flipBookTree(small(), params, time), std::make_shared<gvexample::FlipBookProducer>(params));
    REQUIRE(book.renderFrame(view(), target, quality()).converged);
    const gv::Image first = gv::readTexture(target.color);
    // The first play may still ask for bricks its rays did not need before (where the ball left,
    // rays see further); a second play of the same moments produces nothing.
    uint64_t produced = 0;
    for (int play = 0; play < 2; ++play)
        for (int f = 0; f <= 12; ++f) {
            *time = 2.0f * float(f) / 12.0f;
            const gv::FrameStats s = book.renderFrame(view(), target, quality());
            if (play == 1) produced += s.bricksProduced + s.subdivisions;
        }
    const gv::Image last = gv::readTexture(target.color);
    CHECK(produced == 0);
    CHECK(gv::compareImages(last, first).meanAbs > 2.0);  // the ball moved

    // Moment 1 of the book against a still of moment 1 (every component holds it).
    *time = 1.0f;
    REQUIRE(book.renderFrame(view(), target, quality()).converged);
    const gv::Image moment = gv::readTexture(target.color);
    gvexample::FlipBookParams stillParams = params;
    stillParams.only = 1;
    auto stillTime = std::make_shared<float>(1.0f);
    gv::Volume still(gvexample::flipBookTree(small(), stillParams, stillTime), std::make_shared<gvexample::FlipBookProducer>(stillParams));
    REQUIRE(still.renderFrame(view(), target, quality()).converged);
    const gv::Image expected = gv::readTexture(target.color);
    const gvtest::ImageCheck c = gvtest::checkImage(moment, expected, "flip_book_moment_1", gvtest::meanAndOutliers(1.0, 0, 24));
    MESSAGE("moment 1 against its still: mean " << c.meanAbs << ", max " << c.maxAbs);
}
