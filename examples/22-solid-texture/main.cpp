// 22-solid-texture: rasterised GL meshes carved out of marble (seed §8.3.1.1, solid textures and
// cached procedural textures; docs/tutorials/22-solid-texture.md). The marble is a GPU producer
// (fractal Perlin noise through a sine, examples/scenes/solid_texture.*); the meshes' fragment
// shaders read it from a GigaVoxels tree at their footprint's level (gv_query_region), so only
// the texels on visible surfaces, at the resolution the screen needs, are ever produced, and
// they stay cached for the next frames. --direct evaluates the marble per fragment instead (the
// reference); --compare renders both and prints how far apart they are.
#include "gl_scene.hpp"
#include "harness.hpp"
#include "solid_texture.hpp"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace {

enum class Draw { Cached, Direct, Compare };

}  // namespace

int main(int argc, char** argv) {
    Draw mode = Draw::Cached;
    gvexample::SolidTextureParams params;
    double octaves = params.octaves;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--direct", "", "evaluate the marble per fragment instead of reading it from the tree",
         [&](const std::string&) {
             mode = Draw::Direct;
             return std::string();
         }},
        {"--compare", "", "render cached and direct, write the cached image and print their difference",
         [&](const std::string&) {
             mode = Draw::Compare;
             return std::string();
         }},
        {"--octaves", "N", "noise octaves at most (default 8; the footprint decides how many are in)",
         [&](const std::string& v) { return gvexample::parseWholeNumber(v, 1, 16, octaves); }},
        {"--frequency", "F", "octave 0 per tree unit (default 5)", gvexample::numberInto(params.frequency, 0.1, 100.0)},
    };
    gvexample::ExampleOptions defaults;
    defaults.distance = 4.0f;
    // One level ahead, not three: the marble is data everywhere, so a round that makes levels
    // ahead subdivides every child of each new tile, most of which no fragment reads. At 512^2
    // (llvmpipe): 3 levels 4 rounds, 20 592 tiles, 1.93 s; 1 level 6 rounds, 6 951 tiles, 1.62 s;
    // none 9 rounds, 5 083 tiles, 1.64 s.
    defaults.levelsAhead = 1;
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "22-solid-texture", "GL meshes textured with marble cached in a GigaVoxels tree", extras, defaults);
    params.octaves = int(octaves);

    std::unique_ptr<gvexample::SolidTextureScene> shapes;
    std::unique_ptr<gvexample::SolidMeshProgram> cached, direct;
    std::unique_ptr<gvexample::Framebuffer> framebuffer, reference;
    const glm::vec4 background(0.08f, 0.09f, 0.11f, 1.0f);

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = std::make_shared<gvexample::SolidTextureProducer>(params);
        scene.configure = [](gv::VolumeDesc& d) { d = gvexample::solidTextureTree(d); };
        scene.start = [&](gv::Volume& volume) {
            shapes = std::make_unique<gvexample::SolidTextureScene>();
            cached = std::make_unique<gvexample::SolidMeshProgram>(volume, params, false);
            direct = std::make_unique<gvexample::SolidMeshProgram>(volume, params, true);
            framebuffer = std::make_unique<gvexample::Framebuffer>(options.width, options.height);
            reference = std::make_unique<gvexample::Framebuffer>(options.width, options.height);
            std::printf("gv-22-solid-texture: marble, %d octaves at most, %s\n", params.octaves,
                        mode == Draw::Direct ? "evaluated per fragment (--direct)"
                                             : "read from the tree at each fragment's footprint");
        };
        scene.draw = [&](gv::Volume& volume, gv::Camera& camera, const gv::RenderOptions& ro, const gvexample::DrawInfo& info,
                         gv::FrameStats& stats) -> const gv::gl::Texture& {
            if (mode == Draw::Direct) {
                framebuffer->bind();
                framebuffer->clear(background);
                shapes->draw(*direct, camera);
                return framebuffer->color();
            }
            // The meshes' fragments are the rays: rounds of the frame until they ask for nothing.
            const gv::FrameStats s = gvexample::drawFeedbackRounds(volume, camera, *framebuffer, ro, [&] {
                framebuffer->clear(background);
                shapes->draw(*cached, camera);
            });
            gvexample::accumulate(stats, s);
            if (info.headless || info.frame % 60 == 0)
                std::printf("frame %d: %s\n", info.frame + 1, gvexample::frameStatsLine(s).c_str());
            if (mode == Draw::Compare && info.frame + 1 == info.frames) {
                reference->bind();
                reference->clear(background);
                shapes->draw(*direct, camera);
                const gv::ImageDiff d = gv::compareImages(framebuffer->readColor(), reference->readColor());
                std::printf("gv-22-solid-texture: cached against direct: PSNR %.1f dB, mean %.3f steps, max %d\n", d.psnr,
                            d.meanAbs, d.maxAbs);
            }
            return framebuffer->color();
        };
        return scene;
    });
}
