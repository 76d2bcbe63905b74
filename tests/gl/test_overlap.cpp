// Overlapped progressive frames (RenderOptions::overlapProduction): the CPU reads, plans and
// produces frame k - 1's feedback while the GPU renders frame k. Device-local pools only, so
// these tests ask for them (llvmpipe's Auto is mapped). The overlap may change when data arrives,
// never what a converged view looks like, and anything that needs the cache first (a sequential
// frame, beginFrame, clearCache, invalidate) finishes the pending frame.
#include "common/gl_fixture.hpp"
#include "common/sphere_scene.hpp"

#include "gv/image.hpp"
#include "gv/log.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>

#include <string>

namespace {

// Buffer bricks: in an atlas a brick's rounding depends on its slot, and the two ways of
// converging may allocate slots in another order.
gv::VolumeDesc deviceLocalTree() {
    gv::VolumeDesc d = gvtest::treeDesc(10, 0, 2, gv::PoolPlacement::DeviceLocal);
    d.tree.brickStorage = gv::BrickStorage::Buffer;
    d.tree.brickPoolBytes = 64u << 20;
    return d;
}

// Progressive frames of `camera` until one reports converged (and one more when overlapped:
// that report is of the frame before, so the last frame drew the converged cache as well).
int convergeProgressive(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& camera, bool overlap) {
    gv::RenderOptions o;
    o.overlapProduction = overlap;
    for (int frame = 1; frame <= 200; ++frame) {
        if (volume.renderFrame(camera, target, o).converged) {
            if (overlap) volume.renderFrame(camera, target, o);
            return frame;
        }
    }
    return -1;
}

} // namespace

TEST_CASE("overlap: progressive frames with production overlapped converge to the sequential image, one frame later") {
    GV_REQUIRE_CONTEXT();
    const gv::Camera cam = gvtest::camera(30.0f, 20.0f);
    gv::RenderTarget target(128, 128);
    gv::Volume sequential(deviceLocalTree(), gvtest::gpuSphere());
    const int sequentialFrames = convergeProgressive(sequential, target, cam, false);
    const gv::Image reference = gv::readTexture(target.color);

    gv::Volume overlapped(deviceLocalTree(), gvtest::gpuSphere());
    gv::RenderOptions o;
    o.overlapProduction = true;
    // The first frame has no feedback to read yet; the second reads the first's.
    const gv::FrameStats first = overlapped.renderFrame(cam, target, o);
    CHECK(first.requests == 0);
    CHECK_FALSE(first.converged);
    const gv::FrameStats second = overlapped.renderFrame(cam, target, o);
    CHECK(second.requests > 0);
    CHECK(second.bricksProduced + second.subdivisions > 0);
    const int overlappedFrames = convergeProgressive(overlapped, target, cam, true) + 2;
    MESSAGE("progressive frames to converge: " << sequentialFrames << " sequential, " << overlappedFrames << " overlapped");
    REQUIRE(sequentialFrames > 0);
    REQUIRE(overlappedFrames > 2);
    const gv::ImageDiff diff = gv::compareImages(gv::readTexture(target.color), reference);
    CHECK(diff.maxAbs == 0);
    CHECK(overlapped.cache().stats().slotsUsed > 0);
    // One frame of latency per level of the tree at most: not a runaway.
    CHECK(overlappedFrames <= 2 * sequentialFrames + 2);
}

TEST_CASE("overlap: an orbit, then a quality frame, clearCache, invalidate and beginFrame each finish the pending frame") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(96, 96);
    gv::Volume volume(deviceLocalTree(), gvtest::gpuSphere());
    gv::RenderOptions o;
    o.overlapProduction = true;
    for (int f = 0; f < 12; ++f) volume.renderFrame(gvtest::camera(30.0f + 8.0f * float(f), 20.0f), target, o);
    const gv::Camera cam = gvtest::camera(30.0f, 20.0f);
    // A quality frame runs sequentially after the pending frame is planned and produced.
    const gv::FrameStats q = volume.renderFrame(cam, target, gvtest::quality());
    CHECK(q.converged);
    const gv::Image converged = gv::readTexture(target.color);
    // Overlapped again from a converged cache: nothing to ask, the same image.
    volume.renderFrame(cam, target, o);
    CHECK(volume.renderFrame(cam, target, o).converged);
    CHECK(gv::compareImages(gv::readTexture(target.color), converged).maxAbs == 0);
    // clearCache with a frame pending, then back to the same image.
    volume.renderFrame(cam, target, o);
    volume.clearCache();
    CHECK(convergeProgressive(volume, target, cam, true) > 0);
    CHECK(gv::compareImages(gv::readTexture(target.color), converged).maxAbs == 0);
    // invalidate with a frame pending.
    volume.renderFrame(cam, target, o);
    volume.invalidate(glm::vec3(0.4f), glm::vec3(0.6f));
    CHECK(convergeProgressive(volume, target, cam, true) > 0);
    CHECK(gv::compareImages(gv::readTexture(target.color), converged).maxAbs == 0);
    // beginFrame / endFrame with a frame pending: the external frame reads its own feedback.
    volume.renderFrame(cam, target, o);
    gv::setLogSink([](gv::LogLevel, const std::string&) {});  // the no-ray warning of a frame without draws
    volume.beginFrame(cam, 96, 96);
    const gv::FrameStats external = volume.endFrame();
    gv::setLogSink(nullptr);
    CHECK_FALSE(external.raysMade);  // no draws: the external frame saw none of the overlapped render's rays
}

TEST_CASE("overlap: left out where it cannot apply (mapped pools), so those frames run as before") {
    GV_REQUIRE_CONTEXT();
    gv::VolumeDesc d = gvtest::treeDesc(10, 0, 2, gv::PoolPlacement::Mapped);
    gv::Volume volume(d, gvtest::gpuSphere());
    gv::RenderTarget target(64, 64);
    gv::RenderOptions o;
    o.overlapProduction = true;
    // Sequential: the first frame's own feedback is read and produced in the same call.
    const gv::FrameStats first = volume.renderFrame(gvtest::camera(), target, o);
    CHECK(first.requests > 0);
}
