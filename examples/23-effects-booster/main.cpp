// 23-effects-booster: GigaVoxels as an effects booster for OpenGL (seed §7.6). The simple sphere
// stands on a rasterised floor in front of a mirror, a glass slab before it. The GL surfaces'
// fragment shaders cast cones into the sphere's tree: the floor gets a soft shadow from a sphere
// light and cone-traced ambient occlusion, the mirror a glossy reflection whose cone widens with
// the roughness (and so reads coarser, cheaper levels), the slab a refraction (Snell's law at
// both faces). examples/scenes/effects_booster.*; docs/tutorials/23-effects-booster.md.
//
// --meshes: the scene is GL meshes instead (a ball, a box, a torus), rasterised for the picture
// and voxelized coarsely by a gv::MeshProducer for the cones; --animate circles the torus, and
// each move voxelizes again only what its old and new boxes touch.
#include "effects_booster.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include <cstdio>
#include <memory>
#include <string>

int main(int argc, char** argv) {
    gvexample::BoosterParams params;
    bool meshes = false, animate = false;
    float speed = 8.0f;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--roughness", "R", "the mirror's roughness, 0 (a perfect mirror) to 1 (default 0)", gvexample::numberInto(params.roughness, 0.0, 1.0)},
        {"--ior", "N", "the slab's refractive index (default 1.5)", gvexample::numberInto(params.ior, 1.0, 3.0)},
        {"--thickness", "T", "the slab's thickness, world units (default 0.3)", gvexample::numberInto(params.thickness, 0.0, 2.0)},
        {"--light-radius", "R", "radius of the sphere light (default 0.3)", gvexample::numberInto(params.lightRadius, 0.0, 10.0)},
        {"--meshes", "", "GL meshes rasterised, their coarse voxelization for the cones (default --max-depth 7)",
         [&](const std::string&) {
             meshes = true;
             return std::string();
         }},
        {"--animate", "", "--meshes: circle the torus, voxelizing again only its region (headless: 12 frames)",
         [&](const std::string&) {
             animate = true;
             return std::string();
         }},
        {"--speed", "DEG", "--animate: degrees per frame (default 8)", gvexample::numberInto(speed, -90.0, 90.0)},
    };
    gvexample::ExampleOptions defaults;
    defaults.distance = 4.6f;
    defaults.elevation = 18.0f;
    defaults.azimuth = 20.0f;
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--meshes") defaults.maxDepth = 7;  // a coarse voxelization is enough for cones
    gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "23-effects-booster", "cone-traced shadows, reflections and refractions on OpenGL surfaces", extras, defaults);

    if (animate && !meshes) gvexample::usageError(options.name, "--animate moves a mesh: give --meshes too");
    if (animate && options.headless && options.frames == 0) options.frames = 12;
    std::shared_ptr<gvexample::BoosterMeshScene> meshScene;  // made with the context (its GL meshes)
    std::unique_ptr<gvexample::EffectsBooster> booster;
    std::unique_ptr<gvexample::SceneRenderer> renderer;
    std::unique_ptr<gvexample::Framebuffer> framebuffer;
    std::unique_ptr<gv::RenderTarget> target;

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        if (meshes) meshScene = std::make_shared<gvexample::BoosterMeshScene>();
        if (meshScene) {
            scene.producer = meshScene->producer();
            scene.configure = [&](gv::VolumeDesc& d) {
                d.tree = meshScene->producer()->treeDesc(d.tree);
                d.shading = meshScene->producer()->shadingDesc();
            };
        } else {
            scene.producer = std::make_shared<gvexample::SphereGpuProducer>();
        }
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
            const glm::vec3 lightDirection = glm::normalize(params.lightCentre);
            lit.lightDirection = gvexample::treeLightDirection(camera.model, lightDirection);
            if (meshScene && animate) meshScene->moveTorus(volume, speed * float(info.frame));
            // The sphere itself, or nothing: the meshes are rasterised in the rounds below.
            if (!meshScene) gvexample::accumulate(stats, volume.renderFrame(camera, *target, lit));
            // The surfaces' cones are rays of the frame's rounds: what they miss is produced.
            const gv::FrameStats s = gvexample::feedbackRounds(volume, camera, options.width, options.height, lit, [&] {
                framebuffer->bind();
                framebuffer->clear(glm::vec4(params.background, 1.0f));
                if (meshScene) meshScene->draw(*renderer, camera, lightDirection);
                else renderer->composite(*target, gvexample::Composite::DepthTested);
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
