// The lens scenes of the examples and the viewer:
//   * depth of field (examples/11-depth-of-field, docs/tutorials/11-depth-of-field.md): the
//     simple sphere through a thin lens (RenderOptions::lensRadius, focusDistance);
//   * lens effects (examples/12-lens-effects, docs/tutorials/12-lens-effects.md): the CSG scene
//     seen through gv::LensMap, the library's fisheye, panorama and magnifier, or a ray map of
//     the example's own (a barrel-distorted wide angle, made on the CPU into an RGBA32F texture).
#pragma once

#include "harness.hpp"

#include <gv/gl/objects.hpp>

#include <memory>
#include <string>
#include <vector>

namespace gvexample {

struct DepthOfFieldSettings {
    float aperture = 0.15f;  // lens radius, world units (0 = pinhole; the sphere's radius is 0.8)
    float focus = 2.0f;      // focal plane's distance in front of the eye, world units
};
// The scene, its panel (Scene::parameters) included.
Scene depthOfFieldScene(std::shared_ptr<DepthOfFieldSettings> settings);
// Aperture (PageUp / PageDown) and focus; neither invalidates the cache.
std::vector<SceneParameter> depthOfFieldParameters(std::shared_ptr<DepthOfFieldSettings> settings);

enum class LensEffect { Fisheye, Panorama, Magnifier, RayMap };

struct LensEffectSettings {
    LensEffect lens = LensEffect::Fisheye;
    float fieldOfViewDeg = 180.0f;   // fisheye
    float zoom = 2.5f;               // magnifier
    float magnifierRadius = 0.35f;   // magnifier, NDC (1 = half the image height)
    float barrel = 0.6f;             // ray map: directions spread by 1 + barrel * r^2 (r = 1 at the corners)
};

// "fisheye", "panorama", "magnifier", "ray-map"; parseLensEffect returns "" or the fix.
const char* lensEffectName(LensEffect lens);
std::string parseLensEffect(const std::string& text, LensEffect& lens);

// The eye-space ray directions of `projection` (a GL perspective) with barrel distortion: each
// pixel's direction is the projection's with its x and y scaled by 1 + barrel * r^2, r the
// pixel's distance from the centre over the half diagonal (1 at the corners). RGBA32F, w = 0
// (the renderer takes the cone from the neighbouring texels).
gv::gl::Texture barrelRayMap(int width, int height, const glm::mat4& projection, float barrel);

// The scene: the CSG producer, each frame's RenderOptions::lensMap from `settings` (which the
// viewer's panel edits; a barrel edit remakes the map), the ray map made at the options' size,
// and the panel (Scene::parameters).
Scene lensEffectScene(std::shared_ptr<LensEffectSettings> settings, const ExampleOptions& options);
// The viewer's panel: lens (PageUp / PageDown cycles it), field of view, zoom, barrel. None
// invalidates the cache: a lens changes which rays are cast, not what the bricks hold.
std::vector<SceneParameter> lensEffectParameters(std::shared_ptr<LensEffectSettings> settings);

} // namespace gvexample
