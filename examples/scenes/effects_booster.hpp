// GigaVoxels as an effects booster for OpenGL surfaces (examples/23-effects-booster; seed §7.6):
// a GL floor, mirror and glass slab whose fragment shaders cast cones into the voxel scene's tree
// (effects_booster.glsl): soft shadows and cone ambient occlusion on the floor, glossy reflection
// in the mirror, refraction through the slab. Their cones feed the cache like rays, inside the
// frame's feedback rounds.
#pragma once

#include "gl_scene.hpp"

#include <gv/gl/shader.hpp>
#include <gv/mesh_producer.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <memory>
#include <vector>

namespace gvexample {

// A rectangle in world space: centre and half-axes (its normal is cross(u, v), either side).
struct Quad {
    glm::vec3 centre{0.0f}, u{1.0f, 0.0f, 0.0f}, v{0.0f, 0.0f, -1.0f};
};

struct BoosterParams {
    Quad floor{{0.0f, -0.96f, 0.75f}, {3.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -2.25f}};  // up to the mirror
    Quad mirror{{0.0f, 0.6f, -1.5f}, {2.0f, 0.0f, 0.0f}, {0.0f, 1.56f, 0.0f}};    // behind the sphere, facing +z
    Quad slab{{0.95f, -0.35f, 1.2f}, {0.4f, 0.0f, 0.0f}, {0.0f, 0.55f, 0.0f}};    // before the sphere's lower right
    float roughness = 0.0f;      // the mirror's: 0 = perfect; the lobe's half-angle is roughness * 45 degrees
    float ior = 1.5f, thickness = 0.3f;
    glm::vec3 lightCentre{1.4f, 2.2f, 1.0f};
    float lightRadius = 0.3f;
    float aoDistance = 0.6f;
    glm::vec3 floorAlbedo{0.78f, 0.77f, 0.74f}, mirrorTint{0.92f, 0.94f, 0.96f}, glassTint{0.9f, 0.97f, 0.95f};
    glm::vec3 environment{0.24f, 0.28f, 0.34f};  // what cones that meet nothing see (mirror, slab)
    glm::vec3 background{0.08f, 0.09f, 0.11f};   // the framebuffer's clear colour
    float ambient = 0.3f;
};

enum class BoosterSurface { Floor = 0, Mirror = 1, Slab = 2 };

class EffectsBooster {
public:
    // Compiled with volume.glslDefines(); draw between volume.beginFrame and endFrame.
    explicit EffectsBooster(const gv::Volume& volume);
    // One surface into the bound framebuffer (depth-tested, written). `camera` is the volume's
    // (its model places the tree in the world). `opacityOnly`: the traced cone's opacity as grey
    // (the floor: one minus the light's visibility), for tests.
    void draw(BoosterSurface surface, const BoosterParams& params, const gv::Camera& camera, int height,
              bool opacityOnly = false) const;
    void drawAll(const BoosterParams& params, const gv::Camera& camera, int height) const {
        for (BoosterSurface s : {BoosterSurface::Floor, BoosterSurface::Mirror, BoosterSurface::Slab}) draw(s, params, camera, height);
    }

private:
    gv::gl::Program program_;
    GLuint vao_ = 0;

public:
    ~EffectsBooster();
    EffectsBooster(const EffectsBooster&) = delete;
    EffectsBooster& operator=(const EffectsBooster&) = delete;
};

// The scene as GL meshes and as their coarse voxelization (--meshes): a ball and a box standing on
// the floor and a torus circling them, rasterised for the picture and voxelized by one
// gv::MeshProducer for the surfaces' cones. Moving the torus changes its instance transform and
// invalidates its old and new boxes: only that region is voxelized again.
class BoosterMeshScene {
public:
    BoosterMeshScene();
    std::shared_ptr<gv::MeshProducer> producer() const { return producer_; }
    // Moves the torus to `orbitDegrees` on its circle; false when it is there already.
    bool moveTorus(gv::Volume& volume, float orbitDegrees);
    // The meshes lit, into the bound framebuffer, placed in the world by camera.model.
    void draw(const SceneRenderer& renderer, const gv::Camera& camera, const glm::vec3& lightDirection) const;
    uint64_t moves = 0;

private:
    static glm::mat4 torusTransform(float orbitDegrees);
    std::shared_ptr<gv::MeshProducer> producer_;
    std::vector<std::unique_ptr<Mesh>> gl_;       // one per instance
    std::vector<Material> materials_;
    float orbit_ = 0.0f;
};

// The mirror's reflection about its plane (world), det -1: a camera whose model is
// reflection(mirror) * model draws the scene the mirror shows.
glm::mat4 reflectionAbout(const Quad& mirror);

} // namespace gvexample
