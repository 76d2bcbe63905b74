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
#include "lens_effects.hpp"

#include <memory>

int main(int argc, char** argv) {
    auto settings = std::make_shared<gvexample::DepthOfFieldSettings>();
    const std::vector<gvexample::ExtraOption> extras = {
        {"--aperture", "R", "lens radius, world units (default 0.15; 0 = pinhole; the sphere's radius is 0.8)",
         gvexample::numberInto(settings->aperture, 0.0, 10.0)},
        {"--focus", "F", "distance of the focal plane in front of the eye, world units (default 2.0; the eye is --distance from the centre)",
         gvexample::numberInto(settings->focus, 0.01, 1000.0)},
    };
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "11-depth-of-field", "the simple sphere through a thin lens: cone-traced depth of field", extras);
    return gvexample::runExample(options, [&] { return gvexample::depthOfFieldScene(settings); });
}
