// 22-solid-texture's claims (examples/22-solid-texture): GL meshes reading a marble solid texture
// from the tree at their footprint look like the marble evaluated per fragment; what is produced
// follows the visible surface; a second frame of the same view produces nothing.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"
#include "solid_texture.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <memory>

namespace {

const glm::vec4 kBackground(0.0f, 0.0f, 0.0f, 1.0f);

gv::VolumeDesc tree() {
    gv::VolumeDesc d;
    d.tree.maxDepth = 10;
    d.tree.brickPoolBytes = size_t(160) << 20;
    d.tree.nodePoolBytes = size_t(8) << 20;
    d.workerThreads = 2;
    return gvexample::solidTextureTree(d);
}

gv::RenderOptions rounds() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.maxQualityRounds = 32;
    o.levelsAhead = 1;  // what the example uses (its main.cpp says why)
    return o;
}

gv::Camera view(int width, int height) { return gvexample::orbitCamera(30.0f, 20.0f, 4.0f, float(width) / float(height)); }

// The frame's rounds drawing the meshes with the cached texture into `fb`, restricted to the
// scissor box (x, width) when given.
gv::FrameStats drawCached(gv::Volume& volume, const gvexample::SolidTextureScene& scene, const gvexample::SolidMeshProgram& program,
                          const gvexample::Framebuffer& fb, int scissorWidth = 0) {
    const gv::Camera cam = view(fb.width(), fb.height());
    return gvexample::feedbackRounds(volume, cam, fb.width(), fb.height(), rounds(), [&] {
        fb.bind();
        fb.clear(kBackground);
        if (scissorWidth > 0) {
            glEnable(GL_SCISSOR_TEST);
            glScissor(0, 0, scissorWidth, fb.height());
        }
        scene.draw(program, cam, true);
        glDisable(GL_SCISSOR_TEST);
    });
}

size_t coveredPixels(const gv::Image& image) {
    size_t n = 0;
    for (size_t p = 0; p < image.rgba.size(); p += 4) n += (image.rgba[p] | image.rgba[p + 1] | image.rgba[p + 2]) != 0;
    return n;
}

}  // namespace

TEST_CASE("solid texture: the cached marble matches the per-fragment marble at 512^2, and a second frame produces nothing") {
    GV_REQUIRE_CONTEXT();
    const int size = 512;
    gv::Volume volume(tree(), std::make_shared<gvexample::SolidTextureProducer>());
    const gvexample::SolidTextureScene scene;
    const gvexample::SolidMeshProgram cached(volume, {}, false), direct(volume, {}, true);
    gvexample::Framebuffer fb(size, size), reference(size, size);

    const gv::FrameStats first = drawCached(volume, scene, cached, fb);
    MESSAGE("first frame: " << gvexample::frameStatsLine(first));
    REQUIRE(first.converged);
    const gv::Image image = fb.readColor();
    reference.bind();
    reference.clear(kBackground);
    scene.draw(direct, view(size, size), true);
    const gv::Image expected = reference.readColor();
    gvtest::Tolerance t = gvtest::meanAndOutliers(1.0, 0, 24);
    t.minPsnr = 35.0;
    const gvtest::ImageCheck c = gvtest::checkImage(image, expected, "solid_texture_cached_vs_direct", t);
    MESSAGE("cached against direct: PSNR " << c.psnr << " dB, mean " << c.meanAbs << ", max " << c.maxAbs << ", "
                                           << c.outliers.outliers << " outliers > 24 of " << c.outliers.counted);

    const gv::FrameStats second = drawCached(volume, scene, cached, fb);
    CHECK(second.rounds == 1);
    CHECK(second.requests == 0);
    CHECK(second.bricksProduced == 0);
    CHECK(second.subdivisions == 0);
    CHECK(gv::compareImages(fb.readColor(), image).maxAbs == 0);
}

TEST_CASE("solid texture: the bricks produced follow the visible surface") {
    GV_REQUIRE_CONTEXT();
    const int size = 256;
    const gvexample::SolidTextureScene scene;
    const auto produce = [&](int scissorWidth, size_t& covered) {
        gv::Volume volume(tree(), std::make_shared<gvexample::SolidTextureProducer>());
        const gvexample::SolidMeshProgram cached(volume, {}, false);
        gvexample::Framebuffer fb(size, size);
        const gv::FrameStats s = drawCached(volume, scene, cached, fb, scissorWidth);
        REQUIRE(s.converged);
        covered = coveredPixels(fb.readColor());
        return volume.cache().stats().slotsUsed;
    };
    size_t coveredAll = 0, coveredHalf = 0;
    const uint32_t all = produce(0, coveredAll), half = produce(size / 2, coveredHalf);
    const double pixelRatio = double(coveredHalf) / double(coveredAll), brickRatio = double(half) / double(all);
    MESSAGE("whole view: " << coveredAll << " pixels, " << all << " bricks; left half: " << coveredHalf << " pixels, " << half
                           << " bricks (ratios " << pixelRatio << " / " << brickRatio << ")");
    CHECK(pixelRatio > 0.3);
    CHECK(pixelRatio < 0.7);
    CHECK(brickRatio > 0.75 * pixelRatio);  // the bricks follow the pixels drawn, give or take the
    CHECK(brickRatio < 1.25 * pixelRatio);  // bricks that straddle the cut
}
