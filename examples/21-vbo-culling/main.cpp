// 21-vbo-culling: GigaVoxels as a dynamic VBO culler and sorter (seed §8.3.2). Ten million
// semi-transparent "foliage" points around the opaque voxel sphere are stored in chunks (cells of
// a grid, contiguous in the vertex buffer). After the cone pass has drawn the sphere, a compute
// pass keeps the chunks in the frustum that the voxels' depth does not hide, sorts them back to
// front and writes the indirect draw list, so that the points blend in order and hidden ones cost
// nothing (examples/scenes/point_cloud.*; docs/tutorials/21-vbo-culling.md).
//
//   (default)   culled and sorted chunks, one glMultiDrawArraysIndirect
//   --all       every point in stored order, no culling (what culling saves; unsorted)
//   --sorted    every point sorted back to front on the CPU (the reference image)
//   --compare   culled against sorted: the image difference, and the points drawn against the
//               points visible
#include "gl_scene.hpp"
#include "harness.hpp"
#include "point_cloud.hpp"
#include "sphere.hpp"

#include <cstdio>
#include <memory>
#include <string>

namespace {

enum class Draw { Culled, All, Sorted, Compare };

}  // namespace

int main(int argc, char** argv) {
    Draw mode = Draw::Culled;
    gvexample::PointCloudParams params;
    double points = params.points, pointSize = 2.0;
    const auto flag = [&](Draw d) {
        return [&mode, d](const std::string&) {
            mode = d;
            return std::string();
        };
    };
    const std::vector<gvexample::ExtraOption> extras = {
        {"--points", "N", "points (default 10485760)", [&](const std::string& v) { return gvexample::parseWholeNumber(v, 1, 67108864, points); }},
        {"--point-size", "PIXELS", "size of the drawn points (default 2)",
         [&](const std::string& v) { return gvexample::parseNumber(v, 1, 16, pointSize); }},
        {"--all", "", "draw every point in stored order, without culling or sorting", flag(Draw::All)},
        {"--sorted", "", "draw every point sorted back to front on the CPU (the reference)", flag(Draw::Sorted)},
        {"--compare", "", "culled against sorted: the image difference and the points drawn against visible", flag(Draw::Compare)},
    };
    gvexample::ExampleOptions defaults;
    defaults.distance = 4.4f;
    defaults.elevation = 30.0f;
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "21-vbo-culling", "millions of points culled by the voxels' visibility and sorted back to front", extras, defaults);
    params.points = uint32_t(points);

    std::unique_ptr<gvexample::PointCloud> cloud;
    std::unique_ptr<gvexample::SceneRenderer> renderer;
    std::unique_ptr<gvexample::Framebuffer> framebuffer, reference;
    std::unique_ptr<gv::RenderTarget> target;
    const glm::vec4 background(0.08f, 0.09f, 0.11f, 1.0f);

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = std::make_shared<gvexample::SphereGpuProducer>();
        scene.start = [&](gv::Volume&) {
            cloud = std::make_unique<gvexample::PointCloud>(params);
            renderer = std::make_unique<gvexample::SceneRenderer>();
            framebuffer = std::make_unique<gvexample::Framebuffer>(options.width, options.height);
            reference = std::make_unique<gvexample::Framebuffer>(options.width, options.height);
            target = std::make_unique<gv::RenderTarget>(options.width, options.height);
            std::printf("gv-21-vbo-culling: %u points in %u chunks\n", cloud->pointCount(), cloud->chunkCount());
        };
        scene.draw = [&](gv::Volume& volume, gv::Camera& camera, const gv::RenderOptions& ro, const gvexample::DrawInfo& info,
                         gv::FrameStats& stats) -> const gv::gl::Texture& {
            gvexample::accumulate(stats, volume.renderFrame(camera, *target, ro));  // the cone pass: colour and depth
            const auto voxels = [&](const gvexample::Framebuffer& fb) {
                fb.bind();
                fb.clear(background);
                renderer->composite(*target, gvexample::Composite::DepthTested);  // writes the voxels' depth
            };
            voxels(*framebuffer);
            if (mode == Draw::All) {
                cloud->drawAll(camera, float(pointSize));
            } else if (mode == Draw::Sorted) {
                cloud->drawSorted(camera, float(pointSize));
            } else {
                const gvexample::CullStats c = cloud->cull(camera, target->depth);
                cloud->drawCulled(camera, float(pointSize));
                if (info.headless || info.frame % 60 == 0)
                    std::printf("gv-21-vbo-culling: frame %d: %u of %u chunks drawn, %llu of %u points (%.1f %%); cull + sort %.3f ms GPU\n",
                                info.frame + 1, c.chunksDrawn, c.chunks, static_cast<unsigned long long>(c.pointsDrawn),
                                cloud->pointCount(), 100.0 * double(c.pointsDrawn) / double(cloud->pointCount()), c.gpuMs);
                if (mode == Draw::Compare && info.frame + 1 == info.frames) {
                    voxels(*reference);
                    cloud->drawSorted(camera, float(pointSize));
                    const gv::ImageDiff d = gv::compareImages(framebuffer->readColor(), reference->readColor());
                    const uint64_t visible = cloud->countVisible(camera, gvexample::readDepth(target->depth), options.width, options.height);
                    std::printf("gv-21-vbo-culling: culled against every point sorted: mean %.3f steps, max %d; points drawn %.1f %%, "
                                "visible %.1f %%\n",
                                d.meanAbs, d.maxAbs, 100.0 * double(c.pointsDrawn) / double(cloud->pointCount()),
                                100.0 * double(visible) / double(cloud->pointCount()));
                }
            }
            return framebuffer->color();
        };
        return scene;
    });
}
