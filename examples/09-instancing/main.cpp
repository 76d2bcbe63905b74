// 09-instancing: many instances of one volume, two different objects in one cache
// (docs/tutorials/09-instancing.md).
//
// A forest: trees and rocks standing on a GL ground plane. Both objects are produced into one
// GigaVoxels tree (examples/scenes/forest.glsl), each in its own cell of tree space, so every
// instance of either reads and feeds the same node and brick pools. All instances are one
// instanced draw of proxy boxes (gvexample::ProxyVolumeProgram::drawInstances): each instance
// has its own model matrix (where it stands, how it is turned, how tall it is) and its own
// shading parameters (season, brightness, autumn hue: forest_shade.glsl), applied per sample in
// the fragment shader, so they cost no brick. Rays of each instance ask for the level their own
// footprint needs: near trees get fine bricks, far ones share coarse bricks.
//
//   --instances N      how many (default 100)
//   --layout forest    (default) a jittered grid on the ground, one in four a rock
//   --layout grid      a 10 x 10 grid of trees at the same distance, each turned to show the
//                      eye the same side: they cost the bricks of one tree (--instances 1 shows
//                      the middle one alone; compare the "bricks" of the two runs)
//   --season S         every tree's season, 0 summer .. 1 autumn (default: each its own)
#include "forest.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    int instanceCount = 100;
    bool grid = false;
    float season = -1.0f;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--instances", "N", "number of instances (default 100)",
         [&](const std::string& v) {
             double d = 0.0;
             const std::string e = gvexample::parseWholeNumber(v, 1, 100000, d);
             instanceCount = int(d);
             return e;
         }},
        {"--layout", "forest|grid", "where the instances stand (default forest)",
         [&](const std::string& v) {
             if (v == "forest") grid = false;
             else if (v == "grid") grid = true;
             else return v + ": use forest or grid";
             return std::string();
         }},
        {"--season", "S", "every tree's season, 0 summer .. 1 autumn (default: each its own)",
         gvexample::numberInto(season, 0, 1)},
    };
    gvexample::ExampleOptions defaults;
    defaults.distance = 5.5f;
    defaults.elevation = 24.0f;
    gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "09-instancing", "many instances of one volume, two objects in one cache", extras, defaults);

    const float extent = 2.2f;  // the forest covers the ground square [-extent, extent]^2
    std::unique_ptr<gvexample::ProxyVolumeProgram> proxy;
    std::unique_ptr<gvexample::SceneRenderer> renderer;
    std::unique_ptr<gvexample::Framebuffer> framebuffer;
    std::unique_ptr<gvexample::Mesh> ground;
    const gvexample::SceneLight light;

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = std::make_shared<gvexample::ForestProducer>();
        scene.configure = [](gv::VolumeDesc& d) { d = gvexample::forestTree(d); };
        scene.start = [&](gv::Volume& volume) {
            gvexample::ProxyProgramDesc proxyDesc;
            proxyDesc.shadeHookGlsl = gvexample::forestShadeHook();
            proxy = std::make_unique<gvexample::ProxyVolumeProgram>(volume, proxyDesc);
            renderer = std::make_unique<gvexample::SceneRenderer>();
            framebuffer = std::make_unique<gvexample::Framebuffer>(options.width, options.height);
            ground = std::make_unique<gvexample::Mesh>(gvexample::planeMesh());
            std::printf("gv-09-instancing: %d instances (%s), one volume, one cache\n", instanceCount,
                        grid ? "a grid at one distance" : "a forest of trees and rocks");
        };
        scene.draw = [&](gv::Volume& volume, gv::Camera& camera, const gv::RenderOptions& frameOptions, const gvexample::DrawInfo&,
                         gv::FrameStats& stats) -> const gv::gl::Texture& {
            gv::RenderOptions ro = frameOptions;
            ro.lightDirection = light.direction;  // world space: forest_shade.glsl lights in world space
            ro.ambient = light.ambient;
            std::vector<gvexample::ProxyInstance> instances;
            if (grid) {
                const glm::vec3 eye = glm::vec3(glm::inverse(camera.view)[3]);
                const glm::vec3 forward = glm::normalize(-eye);
                const int columns = int(std::ceil(std::sqrt(float(instanceCount))));
                instances = gvexample::forestFacingGrid(eye, forward, columns, (instanceCount + columns - 1) / columns, 3.6f,
                                                        glm::length(eye), 0.4f);
                instances.resize(size_t(instanceCount));
            } else {
                instances = gvexample::forestLayout(instanceCount, extent);
            }
            if (season >= 0.0f)
                for (auto& instance : instances) instance.params.x = season;
            const glm::mat4 groundModel = glm::scale(glm::mat4(1.0f), glm::vec3(2.4f * extent, 1.0f, 2.4f * extent));
            gvexample::Material soil;
            soil.color = glm::vec3(0.30f, 0.36f, 0.20f);
            soil.checker = 2.0f;
            gvexample::accumulate(stats, gvexample::drawFeedbackRounds(volume, camera, *framebuffer, ro, [&] {
                if (!grid) renderer->drawLit(*ground, groundModel, soil, gvexample::clipFromWorld(camera), light);
                proxy->drawInstances(camera, instances, framebuffer->width(), framebuffer->height());
            }));
            return framebuffer->color();
        };
        return scene;
    });
}
