// Soft shadows of a GigaVoxels volume on an OpenGL floor, from a spherical light (example
// 10-soft-shadows, docs/tutorials/10-soft-shadows.md; the viewer's scene list; gv-bench's
// "shadows" section; tests/gl/test_shadow_floor.cpp). One frame, gl-first like 07:
//
//   floor       its fragment shader (soft_shadows.glsl) marches one gv_shadow_cone per fragment
//               towards the light (FloorShadows::PerFragment), inside the frame's feedback
//               rounds, so what the cones miss is produced like what primary rays miss; or
//               samples the visibility texture of the shadow-map pass (FloorShadows::ShadowMap),
//               a compute pass of one cone per texel over the floor square, in rounds of its own
//   volume      Volume::renderFrame with RenderOptions::inputDepth = the floor's depth (rays
//               stop at it) and RenderOptions::shadows towards the same light, composited over
//
// The light is a sphere in world space. The volume's self-shadowing is the renderer's
// directional one (RenderOptions::lightDirection, lightAngularRadius): the direction from the
// volume's centre to the light's, and the angle the light's radius subtends there.
//
// GL resources: the shadow map is written on image unit kShadowMapImageUnit and read on texture
// unit kShadowMapTextureUnit, above the library's units and gl_scene.hpp's, so both passes run
// with the pools bound.
#pragma once

#include "gl_scene.hpp"
#include "harness.hpp"

#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <memory>
#include <optional>
#include <string>

namespace gvexample {

constexpr unsigned kShadowMapImageUnit = 7;     // GVX_SHADOW_MAP_IMAGE of soft_shadows.glsl
constexpr unsigned kShadowMapTextureUnit = 14;  // the floor's u_shadow_map

// A spherical light (world space).
struct SphereLight {
    glm::vec3 centre{1.4f, 2.2f, 1.0f};
    float radius = 0.3f;  // 0: a point light, hard shadows
};

// The floor: the square y = height, |x - centre.x| <= halfSize, |z - centre.y| <= halfSize (world).
struct FloorSquare {
    glm::vec2 centre{0.0f};
    float halfSize = 3.0f;
    float height = -0.96f;  // under the voxel sphere of the harness's placement (its bottom at -0.8)
};

enum class FloorShadows {
    None,         // neither the floor nor the volume shadowed (the cost baseline)
    PerFragment,  // (b) each floor fragment marches its own cone
    ShadowMap,    // (c) the floor samples the shadow-map pass's visibility texture
};
const char* floorShadowsName(FloorShadows shadows);

struct SoftShadowParams {
    SphereLight light;
    FloorSquare floor;
    FloorShadows shadows = FloorShadows::PerFragment;
    // The volume's self-shadowing (RenderOptions::shadows): by default on exactly when the floor
    // is shadowed; set to separate the two (gv-bench times each alone).
    std::optional<bool> selfShadows;
    int shadowMapSize = 512;      // texels per side of the visibility texture over the floor
    // Cones per floor point: 1 = one cone as wide as the light (the method); more = the
    // brute-force reference, that many thin cones (radius 0) to points spread over the light's
    // disc, averaged (gv-bench's comparison). A multiple of 8.
    int lightSamples = 1;
    glm::vec3 floorAlbedo{0.78f, 0.77f, 0.74f};
    float ambient = 0.25f;        // the floor's and the volume's
};

// "" when the light can light the floor, else what is wrong, naming `lightOption` /
// `radiusOption` (the example's flags): a negative or non-finite radius or position, or a light
// that reaches down to the floor (its sphere must lie wholly above it).
std::string checkSoftShadowLight(const SphereLight& light, const FloorSquare& floor, const std::string& lightOption,
                                 const std::string& radiusOption);

class SoftShadowScene {
public:
    // Compiles the programs with `volume`'s defines: draw that volume (or one of the same desc).
    SoftShadowScene(const gv::Volume& volume, int width, int height, SoftShadowParams params = {});
    ~SoftShadowScene();
    SoftShadowScene(const SoftShadowScene&) = delete;
    SoftShadowScene& operator=(const SoftShadowScene&) = delete;

    // One frame (the floor, then the volume over it) into `framebuffer`; returns the passes'
    // statistics summed. `options` are the run's (mode, freeze, ...); the light, ambient and
    // shadow fields are set from params.
    gv::FrameStats render(gv::Volume& volume, const gv::Camera& camera, gv::RenderOptions options);

    // The pieces of render(), for tests and the benchmark:
    // the floor alone into `target` (bound and cleared to transparent black first), lit, or its
    // visibility in the colour when `visibilityOnly`; with FloorShadows::ShadowMap the
    // shadow-map pass runs first.
    gv::FrameStats drawFloor(gv::Volume& volume, const gv::Camera& camera, const gv::RenderOptions& options,
                             const Framebuffer& target, bool visibilityOnly = false);
    // The shadow-map pass alone, in feedback rounds (options.mode Quality: until converged).
    gv::FrameStats computeShadowMap(gv::Volume& volume, const gv::Camera& camera, const gv::RenderOptions& options);
    // The visibility texture (R16F, params.shadowMapSize^2; row j is z = cz - h + (j + 0.5) 2h / size).
    const gv::gl::Texture& shadowMap() const { return shadowMap_; }
    std::vector<float> readShadowMap() const;
    // `options` with the volume's self-shadowing towards the light (params.selfShadows; unset:
    // none for FloorShadows::None) for a volume placed by `model`.
    gv::RenderOptions volumeOptions(gv::RenderOptions options, const glm::mat4& model) const;

    SoftShadowParams params;  // edits apply from the next frame (shadowMapSize and lightSamples excepted)
    Framebuffer framebuffer;  // render()'s picture: opaque where the floor or voxels are
    gv::RenderTarget target;  // the volume's pass

private:
    struct Programs;
    void useFloorProgram(const gv::gl::Program& program, const gv::Camera& camera, bool visibilityOnly) const;
    void setConeUniforms(const gv::gl::Program& program, const glm::mat4& model) const;
    std::unique_ptr<Programs> p_;
    SceneRenderer renderer_;
    gv::gl::Texture shadowMap_;
    GLuint emptyVao_ = 0;
};

// The scene of example 10 and of the viewer's list: the simple sphere (GPU producer) over the
// floor, drawn by a SoftShadowScene made once the volume exists. `params` is shared with the
// caller (the viewer's parameters edit it: light radius, light height; no brick changes).
Scene softShadowScene(std::shared_ptr<SoftShadowParams> params, int width, int height);

} // namespace gvexample
