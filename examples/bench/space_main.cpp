// gv-bench-space: GigaSpace frame times (docs/performance.md, "GigaSpace"), side by side in one
// run. The Menger sponge (17) seen from its corner at zoom 5 and zoom 20 (the same view 3^15
// times smaller; nodes to zoom + 4 levels, as the cone asks), with descents from the anchor
// (the default) and from the root. Each case: warm-up frames, then the median GPU time of the
// render pass over --frames frames.
#include "harness.hpp"
#include "menger.hpp"

#include <gv/gl/gl.hpp>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace {

double medianRenderMs(gv::Space& space, const gv::SpaceCamera& camera, gv::SpaceTarget& target,
                      const gv::SpaceRenderOptions& options, int frames, uint32_t& anchorLevel) {
    for (int i = 0; i < 3; ++i) anchorLevel = space.renderFrame(camera, target, options).anchorLevel;  // warm-up
    std::vector<double> ms;
    for (int i = 0; i < frames; ++i) {
        const gv::SpaceFrameStats s = space.renderFrame(camera, target, options);
        ms.push_back(s.renderGpuMs > 0.01 ? s.renderGpuMs : s.renderMs);  // llvmpipe's GPU timer reads ~0
    }
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    gvexample::ExampleOptions defaults;
    defaults.width = 1920;
    defaults.height = 1080;
    defaults.frames = 20;
    auto o = gvexample::parseOptions(argc, argv, "bench-space", "GigaSpace frame times: Menger zoom 5 against zoom 20",
                                     {}, defaults);
    bool headless = true;
    o.headless = true;
    auto context = gvexample::createExampleContext(o, headless);
    gv::SpaceTarget target(o.width, o.height);
    std::printf("| case | anchor | anchor level | render ms (median of %d; GPU timer, else wall clock) |\n|---|---|---|---|\n", o.frames);
    double ms[2][2] = {};
    for (int useAnchor = 1; useAnchor >= 0; --useAnchor)
        for (int i = 0; i < 2; ++i) {
            const uint32_t zoom = i == 0 ? 5 : 20;
            gv::Space space(gvexample::mengerSpaceDesc(zoom + 4), nullptr);
            gvexample::buildMenger(space);
            gv::SpaceRenderOptions options;
            options.useAnchor = useAnchor != 0;
            uint32_t anchorLevel = 0;
            ms[useAnchor][i] = medianRenderMs(space, gvexample::mengerCornerCamera(zoom), target, options, o.frames, anchorLevel);
            std::printf("| Menger zoom %u, %dx%d | %s | %u | %.3f |\n", zoom, o.width, o.height, useAnchor ? "on" : "off (root)",
                        anchorLevel, ms[useAnchor][i]);
        }
    std::printf("\nzoom 20 / zoom 5: %.3f with the anchor, %.3f from the root\n", ms[1][1] / ms[1][0], ms[0][1] / ms[0][0]);
    return 0;
}
