// 21-vbo-culling's claims (examples/21-vbo-culling): the culled, chunk-sorted draw of the foliage
// points looks like every point drawn sorted back to front one by one, draws no fewer points than
// are visible and few more, and the voxels' depth removes what they hide.
#include "common/gl_fixture.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"
#include "point_cloud.hpp"
#include "sphere.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <memory>

namespace {

struct Views {
    static constexpr int kSize = 512;
    gv::Volume volume;
    gvexample::PointCloud cloud;
    gvexample::SceneRenderer renderer;
    gvexample::Framebuffer framebuffer{kSize, kSize};
    gv::RenderTarget target{kSize, kSize};

    static gv::VolumeDesc desc() {
        gv::VolumeDesc d;
        d.tree.maxDepth = 10;
        d.tree.brickPoolBytes = size_t(320) << 20;  // a converged 512^2 surface (the examples' default)
        d.tree.nodePoolBytes = size_t(8) << 20;
        d.workerThreads = 2;
        return d;
    }
    static gvexample::PointCloudParams points() {
        gvexample::PointCloudParams p;
        p.points = 2u << 20;
        return p;
    }
    Views() : volume(desc(), std::make_shared<gvexample::SphereGpuProducer>()), cloud(points()) {}

    // The voxels (colour and depth) into the framebuffer, from a converged cone pass.
    void voxels(const gv::Camera& camera) {
        gv::RenderOptions o;
        o.mode = gv::RenderMode::Quality;
        o.maxQualityRounds = 64;
        REQUIRE(volume.renderFrame(camera, target, o).converged);
        framebuffer.bind();
        framebuffer.clear(glm::vec4(0.08f, 0.09f, 0.11f, 1.0f));
        renderer.composite(target, gvexample::Composite::DepthTested);
    }
};

gv::Camera orbit(float distance, float elevation) { return gvexample::orbitCamera(30.0f, elevation, distance, 1.0f); }

}  // namespace

TEST_CASE("vbo culling: the culled, sorted draw equals every point sorted, and draws about what is visible") {
    GV_REQUIRE_CONTEXT();
    Views v;
    double worstUnsorted = 0.0, worstCulled = 0.0;
    // Two sides of the ring: the buffer's own order (grid cells, z slowest) is about back to front
    // from one and front to back from the other, so only a sort is right from both.
    for (const float azimuth : {30.0f, 210.0f}) {
        const gv::Camera camera = gvexample::orbitCamera(azimuth, 30.0f, 4.4f, 1.0f);
        v.voxels(camera);
        const gvexample::CullStats c = v.cloud.cull(camera, v.target.depth);
        v.cloud.drawCulled(camera, 2.0f);
        const gv::Image culled = v.framebuffer.readColor();
        v.voxels(camera);
        v.cloud.drawSorted(camera, 2.0f);
        const gv::Image sorted = v.framebuffer.readColor();
        v.voxels(camera);
        v.cloud.drawAll(camera, 2.0f);
        const gv::Image unsorted = v.framebuffer.readColor();
        const gv::ImageDiff d = gv::compareImages(culled, sorted), u = gv::compareImages(unsorted, sorted);
        const uint64_t visible = v.cloud.countVisible(camera, gvexample::readDepth(v.target.depth), Views::kSize, Views::kSize);
        const double n = double(v.cloud.pointCount());
        MESSAGE("azimuth " << azimuth << ": culled + chunk-sorted against every point sorted: mean " << d.meanAbs
                           << " steps, max " << d.maxAbs << "; the buffer's order: mean " << u.meanAbs << "; drawn "
                           << double(c.pointsDrawn) / n << ", visible " << double(visible) / n << " of " << n << " points, "
                           << c.chunksDrawn << " of " << c.chunks << " chunks");
        CHECK(d.meanAbs <= 1.0);            // mean <= 1/255
        CHECK(c.pointsDrawn >= visible);    // nothing visible is left out (conservative chunks)
        CHECK(double(c.pointsDrawn) <= double(visible) + 0.15 * n);
        worstUnsorted = std::max(worstUnsorted, u.meanAbs);
        worstCulled = std::max(worstCulled, d.meanAbs);
    }
    CHECK(worstUnsorted > 2.0 * worstCulled);  // the order matters
}

TEST_CASE("vbo culling: close to the sphere its depth hides the points behind it") {
    GV_REQUIRE_CONTEXT();
    Views v;
    const gv::Camera camera = orbit(2.3f, 10.0f);
    v.voxels(camera);
    const gvexample::CullStats frustumOnly = v.cloud.cull(camera, v.target.depth, false);
    const gvexample::CullStats occluded = v.cloud.cull(camera, v.target.depth, true);
    const uint64_t visible = v.cloud.countVisible(camera, gvexample::readDepth(v.target.depth), Views::kSize, Views::kSize);
    const double n = double(v.cloud.pointCount());
    MESSAGE("frustum only: " << double(frustumOnly.pointsDrawn) / n << " of the points; with the voxels' depth: "
                             << double(occluded.pointsDrawn) / n << "; visible " << double(visible) / n);
    CHECK(occluded.pointsDrawn >= visible);
    CHECK(double(occluded.pointsDrawn) < 0.8 * double(frustumOnly.pointsDrawn));  // the sphere hides a good part
    CHECK(double(occluded.pointsDrawn) <= double(visible) + 0.15 * n);
}
