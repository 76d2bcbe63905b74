// 25-time-series: volumes that change with time (seed §9.1). This example holds the animations
// made at rendering time, where the bricks stay and what the renderer makes of them changes
// (docs/tutorials/25-time-series.md):
//   --mode fan        the seed's animated fan: indexed voxels coloured through a transfer
//                     function rotated every frame (colour-map cycling)
//   --mode flip-book  a moving ball stored at three moments per voxel, blended by a renderer
//                     hook at the frame's time
// Streaming a 4D dataset step by step (issue "Animation and time", must-have 3) is not here yet;
// the dynamic hypertexture (04-hypertexture --variant dynamic) is the third animation of this kind.
#include "harness.hpp"
#include "render_animation.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

int main(int argc, char** argv) {
    std::string mode = "fan";
    float period = 60.0f;  // frames per colour cycle / per play of the flip-book
    const std::vector<gvexample::ExtraOption> extras = {
        {"--mode", "fan|flip-book", "which animation (default fan)",
         [&](const std::string& v) {
             if (v != "fan" && v != "flip-book") return v + ": use fan or flip-book";
             mode = v;
             return std::string();
         }},
        {"--period", "FRAMES", "frames per colour cycle or per play of the flip-book (default 60)", gvexample::numberInto(period, 1.0, 100000.0)},
    };
    gvexample::ExampleOptions defaults;
    defaults.elevation = 40.0f;
    defaults.distance = 3.0f;
    defaults.maxDepth = 8;
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "25-time-series", "animation at rendering time: colour-map cycling and flip-book bricks", extras, defaults);

    auto time = std::make_shared<float>(0.0f);
    const gvexample::FlipBookParams book;
    uint64_t bricksWhilePlaying = 0;
    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        if (mode == "fan") {
            scene.producer = std::make_shared<gvexample::FanProducer>();
            scene.configure = [](gv::VolumeDesc& d) { d = gvexample::fanTree(d); };
            scene.start = [](gv::Volume& volume) { volume.setTransferFunction(gvexample::fanColours(0.0f)); };
            scene.beforeFrame = [&](gv::Volume& volume, int frame, int, gv::Camera&, gv::RenderOptions&) {
                volume.setTransferFunction(gvexample::fanColours(float(frame) / period));  // produces nothing
            };
        } else {
            scene.producer = std::make_shared<gvexample::FlipBookProducer>(book);
            scene.configure = [&](gv::VolumeDesc& d) { d = gvexample::flipBookTree(d, book, time); };
            scene.beforeFrame = [&](gv::Volume&, int frame, int, gv::Camera&, gv::RenderOptions&) {
                const float phase = std::fmod(float(frame) / period, 2.0f);
                *time = 2.0f * (phase < 1.0f ? phase : 2.0f - phase);  // there and back, moments 0..2
            };
        }
        scene.afterFrame = [&](gv::Volume&, int frame, const gv::FrameStats& s) {
            if (frame > 0) bricksWhilePlaying += s.bricksProduced;
        };
        scene.finish = [&](gv::Volume&) {
            std::printf("gv-25-time-series: %s: %llu bricks produced after the first frame\n", mode.c_str(),
                        static_cast<unsigned long long>(bricksWhilePlaying));
        };
        return scene;
    });
}
