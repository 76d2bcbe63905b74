// Opacity-driven level of detail (RenderOptions::opacityLod, GV_OPACITY_LOD; seed §11.4, issue
// "Cone effects", must-have 5): behind what a ray already holds its cone is read wider, so the
// semi-transparent depths of a fuzzy volume cost fewer samples and bricks, for an image that
// stays close to the default's.
#include "common/gl_fixture.hpp"
#include "common/sphere_scene.hpp"

#include "gv/error.hpp"
#include "gv/image.hpp"
#include "gv/volume.hpp"

#include "scenes/hypertexture.hpp"

#include <doctest/doctest.h>

#include <memory>

namespace {

struct Outcome {
    gv::Image image;
    gv::FrameStats converge, counted;
};

Outcome converge(float opacityLod) {
    gv::VolumeDesc d = gvtest::treeDesc(5);
    d.tree.brickPoolBytes = 120u << 20;
    gv::Volume volume(d, std::make_shared<gvexample::HypertextureGpuProducer>(gvexample::HypertextureParams{}));
    gv::RenderTarget target(128, 128);
    const gv::Camera cam = gvtest::camera(40.0f, 15.0f);
    gv::RenderOptions q = gvtest::quality();
    q.opacityLod = opacityLod;
    Outcome o;
    o.converge = volume.renderFrame(cam, target, q);
    gv::RenderOptions counted;
    counted.opacityLod = opacityLod;
    counted.freezeCache = true;
    counted.collectRenderStats = true;
    o.counted = volume.renderFrame(cam, target, counted);
    o.image = gv::readTexture(target.color);
    return o;
}

} // namespace

TEST_CASE("opacity LOD: a fuzzy hypertexture takes fewer samples and bricks, within 35 dB of the default image") {
    GV_REQUIRE_CONTEXT();
    const Outcome base = converge(0.0f);
    REQUIRE(base.converge.converged);
    double lastPsnr = 1e9;
    for (const float strength : {0.5f, 1.0f}) {
        CAPTURE(strength);
        const Outcome o = converge(strength);
        REQUIRE(o.converge.converged);
        const gv::ImageDiff diff = gv::compareImages(o.image, base.image);
        MESSAGE("strength " << strength << ": " << diff.psnr << " dB against the default; samples per ray "
                            << o.counted.samplesPerRay << " (default " << base.counted.samplesPerRay << "), bricks "
                            << o.converge.slotsUsed << " (default " << base.converge.slotsUsed << ")");
        CHECK(diff.psnr >= 35.0);
        CHECK(o.counted.samplesPerRay < base.counted.samplesPerRay);
        CHECK(o.converge.slotsUsed <= base.converge.slotsUsed);
        CHECK(diff.psnr <= lastPsnr);  // stronger, further from the default
        lastPsnr = diff.psnr;
    }
}

TEST_CASE("opacity LOD: a strength outside [0, 4] is refused, naming the field") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(gvtest::treeDesc(5), gvtest::gpuSphere());
    gv::RenderTarget target(32, 32);
    gv::RenderOptions bad;
    bad.opacityLod = -1.0f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, bad), doctest::Contains("RenderOptions::opacityLod"), gv::Error);
    bad.opacityLod = 5.0f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, bad), doctest::Contains("RenderOptions::opacityLod"), gv::Error);
}
