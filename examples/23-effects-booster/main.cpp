// 23-effects-booster: GigaVoxels as an effects booster for OpenGL (seed §7.6). The simple sphere
// stands on a rasterised floor in front of a mirror, a glass slab before it. The GL surfaces'
// fragment shaders cast cones into the sphere's tree: the floor gets a soft shadow from a sphere
// light and cone-traced ambient occlusion, the mirror a glossy reflection whose cone widens with
// the roughness (and so reads coarser, cheaper levels), the slab a refraction (Snell's law at
// both faces). examples/scenes/effects_booster.*; docs/tutorials/23-effects-booster.md.
#include "effects_booster.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include <cstdio>
#include <memory>
#include <string>

int main(int argc, char** argv) {
    gvexample::BoosterParams params;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--roughness", "R", "the mirror's roughness, 0 (a perfect mirror) to 1 (default 0)", gvexample::numberInto(params.roughness, 0.0, 1.0)},
        {"--ior", "N", "the slab's refractive index (default 1.5)", gvexample::numberInto(params.ior, 1.0, 3.0)},
        {"--thickness", "T", "the slab's thickness, world units (default 0.3)", gvexample::numberInto(params.thickness, 0.0, 2.0)},
        {"--light-radius", "R", "radius of the sphere light (default 0.3)", gvexample::numberInto(params.lightRadius, 0.0, 10.0)},
    };
    gvexample::ExampleOptions defaults;
    defaults.distance = 4.6f;
    defaults.elevation = 18.0f;
    defaults.azimuth = 20.0f;
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "23-effects-booster", "cone-traced shadows, reflections and refractions on OpenGL surfaces", extras, defaults);

    std::unique_ptr<gvexample::EffectsBooster> booster;
    std::unique_ptr<gvexample::SceneRenderer> renderer;
    std::unique_ptr<gvexample::Framebuffer> framebuffer;
    std::unique_ptr<gv::RenderTarget> target;

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = std::make_shared<gvexample::SphereGpuProducer>();
        scene.start = [&](gv::Volume& volume) {
            booster = std::make_unique<gvexample::EffectsBooster>(volume);
            renderer = std::make_unique<gvexample::SceneRenderer>();
            framebuffer = std::make_unique<gvexample::Framebuffer>(options.width, options.height);
            target = std::make_unique<gv::RenderTarget>(options.width, options.height);
            std::printf("gv-23-effects-booster: mirror roughness %.2f, slab index %.2f thickness %.2f\n", double(params.roughness),
                        double(params.ior), double(params.thickness));
        };
        scene.draw = [&](gv::Volume& volume, gv::Camera& camera, const gv::RenderOptions& ro, const gvexample::DrawInfo& info,
                         gv::FrameStats& stats) -> const gv::gl::Texture& {
            gv::RenderOptions lit = ro;
            lit.lightDirection = gvexample::treeLightDirection(camera.model, glm::normalize(params.lightCentre));
            gvexample::accumulate(stats, volume.renderFrame(camera, *target, lit));  // the sphere itself
            // The surfaces' cones are rays of the frame's rounds: what they miss is produced.
            const gv::FrameStats s = gvexample::feedbackRounds(volume, camera, options.width, options.height, lit, [&] {
                framebuffer->bind();
                framebuffer->clear(glm::vec4(params.background, 1.0f));
                renderer->composite(*target, gvexample::Composite::DepthTested);
                booster->drawAll(params, camera, options.height);
            });
            gvexample::accumulate(stats, s);
            if (info.headless || info.frame % 60 == 0)
                std::printf("gv-23-effects-booster: frame %d, the surfaces' cones: %s\n", info.frame + 1, gvexample::frameStatsLine(s).c_str());
            return framebuffer->color();
        };
        return scene;
    });
}
