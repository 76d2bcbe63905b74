// runExample: an example's run loop, headless or as the viewer's one scene in a window. Here,
// not in the harness, because it needs the viewer (Dear ImGui, GLFW), which the scenes and the
// tests that link them do without.
#include "harness.hpp"
#include "viewer.hpp"

#include <gv/error.hpp>
#include <gv/gl/context.hpp>
#include <gv/gl/gl.hpp>
#include <gv/image.hpp>

#include <cstdio>
#include <string>

namespace gvexample {

int runExample(const ExampleOptions& o, const std::function<std::shared_ptr<const gv::Producer>()>& makeProducer) {
    return runExample(o, [&] {
        Scene scene;
        scene.producer = makeProducer();
        return scene;
    });
}

std::vector<ScriptCommand> loadScriptOrExit(const ExampleOptions& o) {
    if (o.script.empty()) return {};
    try {
        return loadScript(o.script);
    } catch (const gv::Error& e) {
        usageError(o.name, std::string("--script ") + e.what());
    }
}

int runExample(const ExampleOptions& options, const std::function<Scene()>& makeScene) {
    const std::vector<ScriptCommand> script = loadScriptOrExit(options);
    try {
        bool headless = options.headless;
        const std::unique_ptr<gv::gl::Context> context = createExampleContext(options, headless);
        // No window could open: run as --headless would, converging in quality mode (unless a
        // mode was given) and writing NAME.png, instead of one progressive frame of the window's.
        ExampleOptions o = options;
        if (headless && !options.headless) {
            o.headless = true;
            if (!o.modeGiven) o.mode = gv::RenderMode::Quality;
            if (o.out.empty()) o.out = o.name + ".png";
        }
        if (!headless || !script.empty()) {
            // In a window (or replaying a script), the example is the viewer's one scene: its
            // keys, camera and panels.
            ViewerOptions viewerOptions;
            viewerOptions.example = o;
            viewerOptions.depthGiven = true;  // the example chose its depth already
            const SceneEntry entry{o.name, "this example's scene", [&](const ExampleOptions&) {
                                       ViewerScene v;
                                       v.scene = makeScene();
                                       return v;
                                   }};
            return runViewerIn(*context, headless, viewerOptions, {entry}, 0, script);
        }

        const Scene scene = makeScene();
        gv::VolumeDesc desc = volumeDescFor(o);
        if (scene.configure) scene.configure(desc);
        const std::unique_ptr<gv::Volume> volumePtr = makeExampleVolume(o, desc, scene.producer);
        gv::Volume& volume = *volumePtr;
        if (scene.start) scene.start(volume);
        const gv::TreeLayout& l = volume.layout();
        std::printf("gv-%s: tree N=%u B=%u depth %u (%llu^3 virtual voxels), %u tiles, %u bricks, %s pools, %s bricks\n",
                    o.name.c_str(), l.desc.branching, l.desc.brickSize, l.desc.maxDepth,
                    static_cast<unsigned long long>(l.virtualResolution()), l.tileCount, l.brickCount,
                    volume.placement() == gv::PoolPlacement::Mapped ? "mapped" : "device-local",
                    volume.brickStorage() == gv::BrickStorage::Atlas ? "atlas" : "buffer");

        gv::RenderTarget target(o.width, o.height);
        gv::RenderOptions ro;
        ro.mode = o.mode;
        ro.productionBudgetMs = o.budgetMs;
        ro.levelsAhead = o.levelsAhead;
        ro.collectRenderStats = o.stats;
        ro.clipPlanes = o.cuts;
        const int frames = o.frames > 0 ? o.frames : 1;
        const gv::gl::Texture* image = &target.color;
        for (int f = 0; f < frames; ++f) {
            gv::Camera camera = orbitCamera(o.azimuth, o.elevation, o.distance, float(o.width) / float(o.height));
            if (scene.beforeFrame) scene.beforeFrame(volume, f, frames, camera, ro);
            gv::FrameStats s;
            if (scene.draw) image = &scene.draw(volume, camera, ro, DrawInfo{f, frames, true}, s);
            else s = volume.renderFrame(camera, target, ro);
            if (scene.afterFrame) scene.afterFrame(volume, f, s);
            std::printf("frame %d (%s): %s\n", f + 1, renderModeName(o.mode), frameStatsLine(s).c_str());
            if (o.stats)
                std::printf("  last render: %llu rays in the volume box, %.1f samples and %.1f node descents per ray\n",
                            (unsigned long long)s.statRays, s.samplesPerRay, s.descentsPerRay);
        }
        if (scene.finish) scene.finish(volume);
        if (!o.out.empty()) writeExamplePng(o.name, o.out, *image);
        return 0;
    } catch (const gv::Error& e) {
        return exampleError(options.name, e);
    }
}

} // namespace gvexample
