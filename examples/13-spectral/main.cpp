// 13-spectral: a ball of a dichroic medium on a white light table, rendered in K wavelength
// bands (seed §6.3.3, special colour spaces; docs/tutorials/13-spectral.md).
//
// The march carries K bands of transmittance instead of RGB (RenderOptions::spectral,
// GV_SPECTRAL_BANDS), and a display pass turns them into the image by CIE 1931 colour matching.
// The medium's absorption has a window in the green and a clearer one in the deep red: its
// rim, thin, comes out green, its centre red. With --bands 3 each window is averaged with the
// opaque wavelengths around it and the ball turns a flat dark colour: what RGB cannot follow.
//   --bands K                  1..16 (default 16)
//   --display cie|groups|log-depth   CIE 1931 into sRGB, the bands' RGB groups, or the log of
//                              the optical depth (default cie)
//   --density D                extinction per tree unit at the ball's densest (default 4)
#include "harness.hpp"
#include "spectral_scene.hpp"

#include <memory>

int main(int argc, char** argv) {
    auto settings = std::make_shared<gvexample::SpectralSceneSettings>();
    double bands = settings->bands;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--bands", "K", "wavelength bands, 1..16 (default 16)",
         [&](const std::string& v) {
             const std::string problem = gvexample::parseWholeNumber(v, 1.0, double(gv::kMaxSpectralBands), bands);
             settings->bands = uint32_t(bands);
             return problem;
         }},
        {"--display", "cie|groups|log-depth", "how the bands are shown (default cie)",
         [&](const std::string& v) { return gvexample::parseSpectralDisplay(v, settings->display); }},
        {"--density", "D", "extinction per tree unit at the ball's densest (default 4)",
         gvexample::numberInto(settings->density, 0.01, 1000.0)},
    };
    // The ball's density is linear: level 5 (256 voxels across) holds all there is, and a
    // transparent ball asks for every level its rays cross, so deeper levels would cost bricks
    // and show nothing.
    gvexample::ExampleOptions defaults;
    defaults.maxDepth = gvexample::kSpectralSceneDepth;
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "13-spectral", "a dichroic ball on a light table, rendered in K wavelength bands", extras, defaults);
    return gvexample::runExample(options, [&] { return gvexample::spectralScene(settings); });
}
