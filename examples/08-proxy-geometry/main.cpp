// 08-proxy-geometry: proxies that decide where rays run (docs/tutorials/08-proxy-geometry.md).
//
//   --proxy box     (default) the volume is placed and rotated in the world by a model matrix and
//                   drawn by rasterising its box: the fragment shader (gl_scene_proxy.glsl)
//                   builds each pixel's cone from the draw's matrices and traces it with the
//                   GLSL API; pixels outside the box's footprint run nothing. The fragments' rays
//                   feed the cache through Volume::beginFrame / endFrame. --clip S draws a clip
//                   box of side S instead (the volume's box scaled about its centre, rotating the
//                   other way): the rays start and stop at its faces.
//   --proxy mesh    a mesh proxy by depth peeling: a turned cube's front faces and back faces into
//                   two depth textures, then renderFrame starts rays at the first and ends them at
//                   the second (RenderOptions::inputNearDepth / inputDepth): the volume carved
//                   into the cube (its corners rounded by the ball's own skin)
//   --proxy torus   the same for a concave mesh, a torus through the ball: depth peeling into as
//                   many front / back pairs as its rays have intervals inside it (3 pairs), one
//                   renderFrame per interval, composited front to back
//   --proxy layers  clipping by depth layers: the same two layers split each ray into three
//                   intervals, drawn with their own transfer function (a faint glass outside the
//                   cube, embers inside it) and blended front to back
//
// The volume is a density ball (examples/scenes/density_ball.hpp): an R16F scalar coloured only
// by transfer functions, so all three layers come from one produced tree.
#include "density_ball.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"
#include "proxy_scene.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cstdio>
#include <memory>
#include <string>

namespace {

enum class Proxy { Box, Mesh, Torus, Layers };

} // namespace

int main(int argc, char** argv) {
    Proxy proxy = Proxy::Box;
    float angle = 30.0f, spin = -1.0f, clip = 0.0f;
    const auto number = gvexample::numberInto;  // the harness's float option parser
    const std::vector<gvexample::ExtraOption> extras = {
        {"--proxy", "box|mesh|torus|layers", "proxy technique (default box)",
         [&](const std::string& v) {
             if (v == "box") proxy = Proxy::Box;
             else if (v == "mesh") proxy = Proxy::Mesh;
             else if (v == "torus") proxy = Proxy::Torus;
             else if (v == "layers") proxy = Proxy::Layers;
             else return v + ": use box, mesh, torus or layers";
             return std::string();
         }},
        {"--angle", "DEG", "rotation of the volume (and of the cube) at frame 1 (default 30)", number(angle, -3600, 3600)},
        {"--spin", "DEG", "rotation added per frame (default 0 headless, 0.5 in a window)", number(spin, -360, 360)},
        {"--clip", "S", "box: a clip box of side S (0.2-1) of the volume's, rotating the other way", number(clip, 0.2, 1.0)},
    };
    gvexample::ExampleOptions defaults;
    defaults.distance = gvexample::ProxyDemo::kDistance;
    gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "08-proxy-geometry", "proxy boxes, depth-peeled mesh proxies and clip layers", extras, defaults);

    using gvexample::ProxyDemo;
    const gv::TransferFunction embers = ProxyDemo::embers(), glass = ProxyDemo::glass();

    std::unique_ptr<gvexample::ProxyScene> scene;
    std::unique_ptr<gvexample::Mesh> cutter, torus;
    const gvexample::SceneLight light;

    return gvexample::runExample(options, [&] {
        gvexample::Scene example;
        example.producer = std::make_shared<gvexample::DensityBallGpuProducer>(ProxyDemo::ball());
        example.configure = [](gv::VolumeDesc& d) { d = gvexample::densityBallTree(d); };
        example.start = [&](gv::Volume& volume) {
            volume.setTransferFunction(embers);
            scene = std::make_unique<gvexample::ProxyScene>(volume, options.width, options.height);
            cutter = std::make_unique<gvexample::Mesh>(gvexample::cubeMesh());
            torus = std::make_unique<gvexample::Mesh>(gvexample::torusMesh(0.2f, 64, 24));
            std::printf("gv-08-proxy-geometry: proxy %s%s\n",
                        proxy == Proxy::Box    ? "box"
                        : proxy == Proxy::Mesh ? "mesh (a depth-peeled cube)"
                        : proxy == Proxy::Torus ? "torus (depth-peeled into 3 interval pairs)"
                                               : "layers (3 clip intervals)",
                        proxy == Proxy::Box && clip > 0.0f ? ", clip box" : "");
        };
        example.draw = [&](gv::Volume& volume, gv::Camera& worldCamera, const gv::RenderOptions& ro,
                           const gvexample::DrawInfo& info, gv::FrameStats& stats) -> const gv::gl::Texture& {
            const float perFrame = spin >= 0.0f ? spin : (info.headless ? 0.0f : 0.5f);
            const float a = glm::radians(angle + perFrame * float(info.frame));
            const glm::mat4 I(1.0f);
            const glm::mat4 volumeModel = ProxyDemo::volumeModel(a, worldCamera.model);
            const gv::Camera camera = gvexample::withModel(worldCamera, volumeModel);
            gv::RenderOptions o = ro;
            o.lightDirection = gvexample::treeLightDirection(volumeModel, light.direction);
            o.ambient = light.ambient;
            const glm::mat4 box = clip > 0.0f ? ProxyDemo::clipBox(a, worldCamera.model, clip) : volumeModel;
            gv::FrameStats s;
            const gv::gl::Texture* image = nullptr;
            if (proxy == Proxy::Box) {
                s = scene->drawBox(volume, camera, box, o);
                image = &scene->framebuffer.color();
            } else if (proxy == Proxy::Mesh) {
                s = scene->drawCarved(volume, camera, *cutter, ProxyDemo::cutter(a), o);
                image = &scene->target.color;
            } else if (proxy == Proxy::Torus) {
                // Turned like the cube and tipped a little: rays near the hole's rim cross the ring
                // twice, and the ball shows through the hole.
                const glm::mat4 ring = ProxyDemo::cutter(a) * glm::rotate(I, glm::radians(15.0f), glm::vec3(1.0f, 0.0f, 0.0f)) *
                                       glm::scale(I, glm::vec3(1.2f));
                s = scene->drawCarvedPeeled(volume, camera, *torus, ring, o, 3);
                image = &scene->framebuffer.color();
            } else {
                s = scene->drawLayers(volume, camera, *cutter, ProxyDemo::cutter(a), {glass, embers, glass}, o);
                image = &scene->framebuffer.color();
            }
            if (info.headless && info.frame + 1 == info.frames && proxy == Proxy::Box) {
                // The box's footprint: the only pixels that ran a fragment shader.
                scene->front.bind();
                scene->front.clear();
                gvexample::Mesh cube(gvexample::cubeMesh());
                scene->renderer.drawDepth(cube, box * glm::translate(I, glm::vec3(0.5f)), gvexample::clipFromWorld(camera),
                                          gvexample::SceneRenderer::Faces::Back);
                size_t covered = 0;
                for (float d : scene->front.readDepth()) covered += d < 1.0f;
                std::printf("gv-08-proxy-geometry: the box covers %zu of %d pixels (%.1f %%): only those run a ray\n", covered,
                            options.width * options.height, 100.0 * double(covered) / double(options.width * options.height));
            }
            gvexample::accumulate(stats, s);
            worldCamera = camera;  // the volume as drawn: the viewer's overlay follows its rotation
            return *image;
        };
        return example;
    });
}
