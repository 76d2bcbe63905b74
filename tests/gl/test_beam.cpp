// The compute renderer's beam pre-pass (RenderOptions::beamPrepass, glsl/gv/beam.comp): each
// tile's rays start past the empty space that one wide cone per tile found in front of them.
// It must change nothing but where the rays start: every image here, beam on and beam off, is the
// same to the bit (colour and depth), over views that stress the tile's cone: inside the cube,
// orthographic, a viewport of partial tiles, a coarser and a finer level of detail, wide cones,
// clip planes, a fuzzy volume. And it must save descents, or it is not worth its pass.
#include "common/gl_fixture.hpp"
#include "common/sphere_scene.hpp"

#include "gv/image.hpp"
#include "gv/log.hpp"
#include "gv/volume.hpp"

#include "harness.hpp"
#include "scenes/hypertexture.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <memory>
#include <utility>
#include <string>
#include <vector>

namespace {

struct BeamCase {
    std::string name;
    gv::Camera camera;
    int width = 256, height = 256;
    gv::RenderOptions options;  // beamPrepass is set by the check
};

struct BeamOutcome {
    int colourDiff = 0, depthDiffPixels = 0;
    size_t drawnPixels = 0;  // with the beam: pixels with some opacity
    double descentsWith = 0.0, descentsWithout = 0.0;
    bool converged = false;
};

// Converges the view (quality rounds, beam on), then renders the frozen cache with the beam on
// and off and compares both images and both depth images.
BeamOutcome compareBeam(gv::Volume& volume, const BeamCase& c) {
    gv::RenderTarget target(c.width, c.height);
    gv::RenderOptions q = c.options;
    q.mode = gv::RenderMode::Quality;
    q.maxQualityRounds = 200;
    BeamOutcome out;
    out.converged = volume.renderFrame(c.camera, target, q).converged;
    gv::RenderOptions frozen = c.options;
    frozen.freezeCache = true;
    frozen.collectRenderStats = true;
    frozen.beamPrepass = gv::FeatureSwitch::On;
    out.descentsWith = volume.renderFrame(c.camera, target, frozen).descentsPerRay;
    const gv::Image colourWith = gv::readTexture(target.color);
    const std::vector<float> depthWith = gvexample::readDepth(target.depth);
    for (size_t i = 3; i < colourWith.rgba.size(); i += 4) out.drawnPixels += colourWith.rgba[i] != 0 ? 1 : 0;
    frozen.beamPrepass = gv::FeatureSwitch::Off;
    out.descentsWithout = volume.renderFrame(c.camera, target, frozen).descentsPerRay;
    const gv::Image colourWithout = gv::readTexture(target.color);
    const std::vector<float> depthWithout = gvexample::readDepth(target.depth);
    out.colourDiff = gv::compareImages(colourWith, colourWithout).maxAbs;
    for (size_t i = 0; i < depthWith.size(); ++i)
        if (depthWith[i] != depthWithout[i]) ++out.depthDiffPixels;
    return out;
}

BeamCase makeCase(std::string name, const gv::Camera& camera, int width = 256, int height = 256) {
    BeamCase c;
    c.name = std::move(name);
    c.camera = camera;
    c.width = width;
    c.height = height;
    return c;
}

gv::Camera lookFrom(glm::vec3 eye, glm::vec3 at, float fovDegrees, float aspect) {
    gv::Camera c;
    c.view = glm::lookAt(eye, at, glm::vec3(0.0f, 1.0f, 0.0f));
    c.projection = glm::perspective(glm::radians(fovDegrees), aspect, 0.01f, 100.0f);
    return c;
}

} // namespace

TEST_CASE("beam pre-pass: the same sphere images to the bit, with fewer descents") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
    std::vector<BeamCase> cases;
    cases.push_back(makeCase("orbit 512^2", gvtest::camera(30.0f, 20.0f), 512, 512));
    cases.push_back(makeCase("partial tiles 301x203", gvtest::camera(-50.0f, 35.0f), 301, 203));
    {
        BeamCase c = makeCase("inside the cube, near the surface", lookFrom({0.9f, 0.8f, 0.95f}, {0.5f, 0.5f, 0.5f}, 70.0f, 1.0f));
        cases.push_back(c);
    }
    {
        BeamCase c = makeCase("orthographic", gvtest::camera(75.0f, -10.0f));
        c.camera.projection = glm::ortho(-0.9f, 0.9f, -0.9f, 0.9f, 0.1f, 10.0f);
        cases.push_back(c);
    }
    {
        BeamCase c = makeCase("far away: the cube within a tile", lookFrom({0.5f, 0.5f, 60.0f}, {0.5f, 0.5f, 0.5f}, 40.0f, 1.0f));
        cases.push_back(c);
    }
    {
        BeamCase c = makeCase("lod bias +1.5 (finer levels)", gvtest::camera(10.0f, 60.0f));
        c.options.lodBias = 1.5f;
        cases.push_back(c);
    }
    {
        BeamCase c = makeCase("aperture 6 (wide cones, coarse levels)", gvtest::camera(200.0f, 5.0f));
        c.options.apertureScale = 6.0f;
        cases.push_back(c);
    }
    {
        BeamCase c = makeCase("clip planes", gvtest::camera(120.0f, 25.0f));
        c.options.clipPlanes = {glm::vec4(1.0f, 0.0f, 0.0f, 0.55f), glm::vec4(0.0f, -1.0f, 0.0f, -0.3f)};
        cases.push_back(c);
    }
    // A cube a few pixels wide whose centre falls on a tile's centre: the corners of the tile's
    // growing box all pass it by, and a shortcut that took "every corner misses the cube" for
    // "the tile misses it" drew nothing (the corners' box is wider than the cube by then).
    cases.push_back(makeCase("the cube under 4 pixels, between the tile's corners", gvexample::orbitCamera(0.0f, 0.0f, 48.0f, 1.0f), 68, 68));
    for (const BeamCase& c : cases) {
        CAPTURE(c.name);
        const BeamOutcome o = compareBeam(volume, c);
        MESSAGE(c.name << ": descents per ray " << o.descentsWithout << " without the beam, " << o.descentsWith << " with it");
        CHECK(o.converged);
        CHECK(o.colourDiff == 0);
        CHECK(o.depthDiffPixels == 0);
        CHECK(o.descentsWith <= o.descentsWithout);
        CHECK(o.drawnPixels > 0);  // every view shows some of the sphere
    }
    // Where the rays cross much empty space before the sphere, the pass must save a good part of
    // their descents (measured: 13.2 -> 9.5 per ray at 256^2 on the orbit view).
    const BeamOutcome orbit = compareBeam(volume, cases.front());
    CHECK(orbit.descentsWith < 0.85 * orbit.descentsWithout);
}

TEST_CASE("beam pre-pass: the same fuzzy hypertexture image to the bit") {
    GV_REQUIRE_CONTEXT();
    gvexample::HypertextureParams ht;
    gv::VolumeDesc d = gvtest::treeDesc(5);
    d.tree.brickPoolBytes = 128u << 20;
    gv::Volume volume(d, std::make_shared<gvexample::HypertextureGpuProducer>(ht));
    const BeamOutcome o = compareBeam(volume, makeCase("hypertexture", gvtest::camera(40.0f, 15.0f)));
    MESSAGE("hypertexture: descents per ray " << o.descentsWithout << " without the beam, " << o.descentsWith << " with it");
    CHECK(o.converged);
    CHECK(o.colourDiff == 0);
    CHECK(o.depthDiffPixels == 0);
    CHECK(o.descentsWith <= o.descentsWithout);
}

TEST_CASE("quality rounds: the coarse first image and the partial rounds converge to the image of whole rounds") {
    GV_REQUIRE_CONTEXT();
    // Buffer bricks: in an atlas a brick's rounding depends on its slot, and the slots differ
    // between the two ways of converging.
    gv::VolumeDesc d = gvtest::treeDesc(10);
    d.tree.brickPoolBytes = 96u << 20;  // within llvmpipe's 128 MiB storage blocks
    d.tree.brickStorage = gv::BrickStorage::Buffer;
    const gv::Camera cam = gvtest::camera(30.0f, 20.0f);
    gv::RenderTarget target(256, 256);
    gv::FrameStats fast, whole;
    gv::Volume fastVolume(d, gvtest::gpuSphere());
    const gv::Image fastImage = gvtest::renderImage(fastVolume, target, cam, gvtest::quality(), &fast);
    gv::RenderOptions wholeRounds = gvtest::quality();
    wholeRounds.coarseFirst = false;
    wholeRounds.redoTiles = false;
    gv::Volume wholeVolume(d, gvtest::gpuSphere());
    const gv::Image wholeImage = gvtest::renderImage(wholeVolume, target, cam, wholeRounds, &whole);
    const gv::ImageDiff diff = gv::compareImages(fastImage, wholeImage);
    MESSAGE("coarse first + partial rounds: " << fast.rounds << " rounds (" << fast.coarseRounds << " coarse, " << fast.partialRounds
                                              << " partial), " << fast.slotsUsed << " bricks, " << fast.totalMs << " ms; whole rounds: "
                                              << whole.rounds << " rounds, " << whole.slotsUsed << " bricks, " << whole.totalMs
                                              << " ms; images: max " << diff.maxAbs << ", " << diff.differingPixels << " pixels differ");
    CHECK(fast.converged);
    CHECK(whole.converged);
    CHECK(fast.coarseRounds > 0);
    CHECK(fast.partialRounds > 0);
    CHECK(diff.maxAbs == 0);
    CHECK(fast.slotsUsed <= whole.slotsUsed + whole.slotsUsed / 50);
    // The last round renders the whole target and asks for nothing: nothing more to ask for.
    gv::RenderOptions again;
    again.collectRenderStats = true;
    const gv::FrameStats next = fastVolume.renderFrame(cam, target, again);
    CHECK(next.requests == 0);
}

TEST_CASE("brick occupancy: the march skips fetches of zeros and draws the same image to the bit") {
    GV_REQUIRE_CONTEXT();
    // Two volumes converge the same view with the sub-block bits on and off (TreeDesc::
    // brickOccupancy); buffer bricks, so that the slots' places cannot round differently.
    struct Scene {
        const char* name;
        gv::VolumeDesc desc;
        std::shared_ptr<const gv::Producer> producer;
        gv::Camera camera;
    };
    // 120 MiB: within llvmpipe's 128 MiB storage blocks; at 256^2 the close view and the
    // hypertexture need more (they starve), so the views are 192^2.
    gv::VolumeDesc sphereDesc = gvtest::treeDesc(10);
    sphereDesc.tree.brickPoolBytes = 120u << 20;
    gv::VolumeDesc htDesc = gvtest::treeDesc(5);
    htDesc.tree.brickPoolBytes = 120u << 20;
    const Scene scenes[] = {
        {"sphere", sphereDesc, gvtest::gpuSphere(), gvtest::camera(30.0f, 20.0f)},
        {"sphere, close and grazing", sphereDesc, gvtest::gpuSphere(), lookFrom({0.9f, 0.8f, 0.95f}, {0.5f, 0.5f, 0.5f}, 70.0f, 1.0f)},
        {"fuzzy hypertexture", htDesc, std::make_shared<gvexample::HypertextureGpuProducer>(), gvtest::camera(40.0f, 15.0f)},
    };
    for (const Scene& sc : scenes) {
        CAPTURE(std::string(sc.name));
        gv::Image images[2];
        double ms[2] = {0.0, 0.0}, convergeMs[2] = {0.0, 0.0};
        for (int on = 0; on < 2; ++on) {
            gv::VolumeDesc d = sc.desc;
            d.tree.brickStorage = gv::BrickStorage::Buffer;
            d.tree.brickOccupancy = on == 1;
            gv::Volume volume(d, sc.producer);
            CHECK(volume.layout().occupancy == (on == 1));
            gv::RenderTarget target(192, 192);
            gv::FrameStats s;
            gvtest::renderImage(volume, target, sc.camera, gvtest::quality(), &s);
            CAPTURE(s.starvedOnly);
            CHECK(s.converged);
            convergeMs[on] = s.totalMs;
            gv::RenderOptions frozen;
            frozen.freezeCache = true;
            images[on] = gvtest::renderImage(volume, target, sc.camera, frozen, &s);
            ms[on] = s.renderMs;
        }
        const gv::ImageDiff diff = gv::compareImages(images[1], images[0]);
        MESSAGE(std::string(sc.name) << ": frozen frame " << ms[0] << " ms without the bits, " << ms[1] << " ms with them; converging "
                                     << convergeMs[0] << " / " << convergeMs[1] << " ms; max diff " << diff.maxAbs);
        CHECK(diff.maxAbs == 0);
    }
}

TEST_CASE("quality rounds: a cache that nearly holds the view is not thrashed by the partial rounds") {
    GV_REQUIRE_CONTEXT();
    // Partial rounds stamp only the tiles they draw. Unless what the kept pixels use counts as
    // used (Volume::feedbackRound carries the last whole round's stamps forward), the LRU evicts
    // it to serve the tiles drawn, the next whole round asks for it again, and so on: measured
    // at 46 MiB, 64 rounds, 17 970 bricks produced and 11 942 evicted, against 9 rounds, 6 031
    // and 3 for whole rounds. Sizes around the view's ~7 100 bricks of 8 KiB.
    for (const size_t mib : {44u, 46u, 52u, 56u}) {
        CAPTURE(mib);
        gv::VolumeDesc d = gvtest::treeDesc(10);
        d.tree.brickStorage = gv::BrickStorage::Buffer;
        d.tree.brickPoolBytes = mib << 20;
        const gv::Camera cam = gvtest::camera(30.0f, 20.0f);
        gv::RenderTarget target(256, 256);
        gv::FrameStats fast, whole;
        gv::setLogSink([](gv::LogLevel, const std::string&) {});  // the cache-too-small warning
        {
            gv::Volume volume(d, gvtest::gpuSphere());
            fast = volume.renderFrame(cam, target, gvtest::quality());
        }
        {
            gv::RenderOptions wholeRounds = gvtest::quality();
            wholeRounds.coarseFirst = false;
            wholeRounds.redoTiles = false;
            gv::Volume volume(d, gvtest::gpuSphere());
            whole = volume.renderFrame(cam, target, wholeRounds);
        }
        gv::setLogSink(nullptr);
        MESSAGE(mib << " MiB: coarse + partial " << fast.rounds << " rounds, " << fast.bricksProduced << " bricks produced, "
                    << fast.slotsEvicted << " evicted, converged " << fast.converged << ", starved only " << fast.starvedOnly
                    << "; whole rounds " << whole.rounds << ", " << whole.bricksProduced << ", " << whole.slotsEvicted << ", "
                    << whole.converged << ", " << whole.starvedOnly);
        CHECK(fast.converged == whole.converged);
        CHECK_FALSE((fast.converged && fast.starvedOnly));
        CHECK(fast.slotsEvicted <= whole.slotsEvicted + 200);
        CHECK(fast.bricksProduced <= whole.bricksProduced + whole.bricksProduced / 10);
        CHECK(fast.rounds < 40);
    }
}

TEST_CASE("render options: FeatureSwitch Auto is the GL implementation's measured choice, On and Off force it") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(gvtest::treeDesc(6), gvtest::gpuSphere());
    // On for software rasterizers, off on GPUs (docs/performance.md): the context says which.
    CHECK(volume.featureOn(gv::FeatureSwitch::Auto) == gvtest::context()->info().isSoftware);
    CHECK(volume.featureOn(gv::FeatureSwitch::On));
    CHECK_FALSE(volume.featureOn(gv::FeatureSwitch::Off));
    CHECK(gv::gl::isSoftwareRenderer("llvmpipe (LLVM 15.0.6, 256 bits)"));
    CHECK_FALSE(gv::gl::isSoftwareRenderer("NVIDIA H100 80GB HBM3/PCIe/SSE2"));
    gv::RenderTarget target(32, 32);
    gv::RenderOptions bad;
    bad.beamPrepass = static_cast<gv::FeatureSwitch>(7);
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(30.0f, 20.0f), target, bad),
                         doctest::Contains("RenderOptions::beamPrepass = 7"), gv::Error);
}
