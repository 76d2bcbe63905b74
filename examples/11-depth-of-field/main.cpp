// 11-depth-of-field: the simple sphere seen through a thin lens (seed §6.3.4; docs/architecture.md,
// "Depth of field").
//
// Every ray from the lens through a pixel passes through one point of the focal plane, so the
// renderer keeps the pixel's central ray and widens its cone to the lens's bi-cone
// (RenderOptions::lensRadius, focusDistance). Out of focus, cones are wide and read coarse levels:
// the blur is the volume's own prefiltering, and it makes the frame cheaper, not dearer (the
// converged default view keeps a fraction of the pinhole view's bricks; --aperture 0 is the
// pinhole). The defaults focus in front of the sphere, so all of it is soft and its far side
// softest.
#include "harness.hpp"
#include "sphere.hpp"

#include <cstdio>
#include <memory>

int main(int argc, char** argv) {
    float aperture = 0.15f, focus = 2.0f;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--aperture", "R", "lens radius, world units (default 0.15; 0 = pinhole; the sphere's radius is 0.8)",
         gvexample::numberInto(aperture, 0.0, 10.0)},
        {"--focus", "F", "distance of the focal plane in front of the eye, world units (default 2.0; the eye is --distance from the centre)",
         gvexample::numberInto(focus, 0.01, 1000.0)},
    };
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "11-depth-of-field", "the simple sphere through a thin lens: cone-traced depth of field", extras);
    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = std::make_shared<gvexample::SphereGpuProducer>();
        scene.start = [&](gv::Volume&) {
            std::printf("gv-11-depth-of-field: lens radius %.3f, focus %.3f (world units)\n", double(aperture), double(focus));
        };
        scene.beforeFrame = [&](gv::Volume&, int, int, gv::Camera&, gv::RenderOptions& ro) {
            ro.lensRadius = aperture;
            ro.focusDistance = focus;
        };
        return scene;
    });
}
