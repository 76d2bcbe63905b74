// 12-lens-effects: the CSG scene through lens maps (seed §6.3.3; docs/tutorials/12-lens-effects.md).
//
//   --lens fisheye     equidistant 180 degree fisheye (--fov to change it)
//   --lens panorama    equirectangular 360 x 180 degrees (best at --width 2H --height H)
//   --lens magnifier   the camera's view, magnified by --zoom over a disc of --radius
//   --lens ray-map     a ray map of the example's own: an RGBA32F texture of barrel-distorted
//                      directions (--barrel), as a user's map of a real lens would be
//
// Each pixel's cone is as wide as the map's footprint there (RenderOptions::lensMap,
// gv_lens_ray): the magnifier's disc reads finer levels, a fisheye's or the barrel's compressed
// rim coarser ones, and only what the lens shows is produced.
#include "harness.hpp"
#include "lens_effects.hpp"

#include <memory>
#include <string>

int main(int argc, char** argv) {
    auto settings = std::make_shared<gvexample::LensEffectSettings>();
    const std::vector<gvexample::ExtraOption> extras = {
        {"--lens", "fisheye|panorama|magnifier|ray-map", "the lens (default fisheye)",
         [&](const std::string& v) { return gvexample::parseLensEffect(v, settings->lens); }},
        {"--fov", "DEG", "fisheye field of view, degrees (default 180)", gvexample::numberInto(settings->fieldOfViewDeg, 1.0, 360.0)},
        {"--zoom", "Z", "magnifier zoom (default 2.5; below 1 shrinks)", gvexample::numberInto(settings->zoom, 0.0625, 16.0)},
        {"--radius", "R", "magnifier radius, 1 = half the image height (default 0.35)",
         gvexample::numberInto(settings->magnifierRadius, 0.01, 4.0)},
        {"--barrel", "K", "ray-map barrel distortion (default 0.6; 0 = the plain camera)", gvexample::numberInto(settings->barrel, 0.0, 4.0)},
    };
    // The defaults follow the lens (read ahead of the other options, which may override them):
    // wide lenses from inside the scene's ring of objects, the others nearer than the harness's
    // orbit; a panorama at 2:1, where its pixels keep angles.
    gvexample::LensEffect lens = gvexample::LensEffect::Fisheye;
    for (int i = 1; i + 1 < argc; ++i)
        if (std::string(argv[i]) == "--lens") gvexample::parseLensEffect(argv[i + 1], lens);  // a bad one is reported below
    gvexample::ExampleOptions defaults;
    const bool wide = lens == gvexample::LensEffect::Fisheye || lens == gvexample::LensEffect::Panorama;
    defaults.distance = wide ? 0.8f : 1.9f;
    if (lens == gvexample::LensEffect::Panorama) defaults.width = 2 * defaults.height;
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "12-lens-effects", "the CSG scene through a fisheye, a panorama, a magnifier or a ray map", extras, defaults);
    return gvexample::runExample(options, [&] { return gvexample::lensEffectScene(settings, options); });
}
