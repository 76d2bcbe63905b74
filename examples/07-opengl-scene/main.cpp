// 07-opengl-scene: a GigaVoxels volume inside an ordinary lit OpenGL scene, composited by depth
// in both orders (docs/tutorials/07-opengl-scene.md).
//
//   --order gl-first      draw the meshes, hand their depth texture to renderFrame
//                         (RenderOptions::inputDepth: rays stop at the geometry), then blend the
//                         voxels' premultiplied colour over the GL colour
//   --order voxels-first  render the volume alone, write its colour and depth into the
//                         framebuffer (gl_FragDepth = voxel depth), then draw the meshes, which
//                         the depth test hides behind the voxels where they are behind
//   --order both          (default) both every frame: a split screen, gl-first on the left and
//                         voxels-first on the right; headless, the agreement of the two images
//
// The scene (floor, a cube cutting into the sphere, a ring around it, a ball) is in
// opengl_scene.hpp; the GL helpers are examples/scenes/gl_scene.hpp.
#include "gl_scene.hpp"
#include "harness.hpp"
#include "opengl_scene.hpp"
#include "sphere.hpp"

#include <gv/error.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

enum class Order { GlFirst, VoxelsFirst, Both };

double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

} // namespace

int main(int argc, char** argv) {
    Order order = Order::Both;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--order", "gl-first|voxels-first|both", "compositing order (default both: a split screen)",
         [&](const std::string& v) {
             if (v == "gl-first") order = Order::GlFirst;
             else if (v == "voxels-first") order = Order::VoxelsFirst;
             else if (v == "both") order = Order::Both;
             else return v + ": use gl-first, voxels-first or both";
             return std::string();
         }},
    };
    // Step back and up a little from the harness's defaults, so the whole ring and the floor show.
    gvexample::ExampleOptions defaults;
    defaults.distance = gvexample::OpenGlScene::kDistance;
    defaults.elevation = gvexample::OpenGlScene::kElevation;
    gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "07-opengl-scene", "a GigaVoxels sphere in a lit OpenGL scene, composited by depth both ways", extras,
        defaults);

    std::unique_ptr<gvexample::OpenGlScene> scenes[2];
    std::unique_ptr<gvexample::Framebuffer> split;

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = std::make_shared<gvexample::SphereGpuProducer>();
        scene.start = [&](gv::Volume&) {
            for (auto& s : scenes) s = std::make_unique<gvexample::OpenGlScene>(options.width, options.height);
            split = std::make_unique<gvexample::Framebuffer>(options.width, options.height);
            std::printf("gv-07-opengl-scene: %zu meshes, order %s\n", scenes[0]->objects.size(),
                        order == Order::GlFirst ? "gl-first" : order == Order::VoxelsFirst ? "voxels-first" : "both");
        };
        scene.draw = [&](gv::Volume& volume, gv::Camera& camera, const gv::RenderOptions& ro, const gvexample::DrawInfo& info,
                         gv::FrameStats& stats) -> const gv::gl::Texture& {
            const int frame = info.frame;
            const bool headless = info.headless;
            const gvexample::CompositeOrder orders[2] = {gvexample::CompositeOrder::GlFirst,
                                                        gvexample::CompositeOrder::VoxelsFirst};
            for (int k = 0; k < 2; ++k) {
                if ((order == Order::GlFirst && k == 1) || (order == Order::VoxelsFirst && k == 0)) continue;
                const auto t0 = std::chrono::steady_clock::now();
                const gv::FrameStats s = scenes[k]->render(volume, camera, orders[k], ro);
                gvexample::accumulate(stats, s);
                glFinish();
                const double ms = msSince(t0);
                if (headless || frame % 60 == 0)
                    std::printf("frame %d (%s): %s; frame with GL passes %.1f ms\n", frame + 1,
                                gvexample::compositeOrderName(orders[k]), gvexample::frameStatsLine(s).c_str(), ms);
            }
            if (order == Order::GlFirst) return scenes[0]->framebuffer.color();
            if (order == Order::VoxelsFirst) return scenes[1]->framebuffer.color();
            // Split screen: left half gl-first, right half voxels-first.
            const int half = options.width / 2;
            glCopyImageSubData(scenes[0]->framebuffer.color().id(), GL_TEXTURE_2D, 0, 0, 0, 0, split->color().id(),
                               GL_TEXTURE_2D, 0, 0, 0, 0, half, options.height, 1);
            glCopyImageSubData(scenes[1]->framebuffer.color().id(), GL_TEXTURE_2D, 0, half, 0, 0, split->color().id(),
                               GL_TEXTURE_2D, 0, half, 0, 0, options.width - half, options.height, 1);
            if (headless && frame + 1 == info.frames) {
                const gv::Image a = scenes[0]->framebuffer.readColor(), b = scenes[1]->framebuffer.readColor();
                const gv::ImageDiff d = gv::compareImages(b, a);
                size_t far = 0;
                for (size_t p = 0; p < a.rgba.size(); p += 4)
                    for (size_t c = 0; c < 3; ++c)
                        if (std::abs(int(a.rgba[p + c]) - int(b.rgba[p + c])) > 16) {
                            ++far;
                            break;
                        }
                std::printf("gv-07-opengl-scene: voxels-first vs gl-first: mean %.3f steps, %zu pixels differ, "
                            "%zu (%.2f %%) by more than 16 steps\n",
                            d.meanAbs, d.differingPixels, far, 100.0 * double(far) / double(a.width * a.height));
            }
            return split->color();
        };
        return scene;
    });
}
