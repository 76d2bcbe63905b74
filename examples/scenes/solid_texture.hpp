// A cached solid texture (examples/22-solid-texture; seed §8.3.1.1): marble defined everywhere in
// tree space, produced on the GPU into a GigaVoxels tree only where the fragments of rasterised GL
// meshes read it, at the level their footprint needs, and kept across frames. The same marble
// evaluated per fragment (direct) is the reference and what the cache saves.
#pragma once

#include "gl_scene.hpp"

#include <gv/gl/shader.hpp>
#include <gv/producer.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <vector>

namespace gvexample {

struct SolidTextureParams {
    float frequency = 5.0f;        // octave 0 per tree unit
    int octaves = 8;               // at most (the footprint decides how many are in)
    float veins = 2.5f;            // veins per tree unit along the stripe direction
    float warp = 3.0f;             // radians per unit of fbm: how far the noise bends the veins
    float domainWarp = 0.08f;      // tree units: three more fbm sums displace the point first (0: off, 4x cheaper)
    glm::vec3 lightColour{0.93f, 0.91f, 0.86f};
    glm::vec3 darkColour{0.32f, 0.27f, 0.30f};
};

void setSolidTextureUniforms(const gv::gl::Program& program, const SolidTextureParams& p);

class SolidTextureProducer final : public gv::GpuProducer {
public:
    explicit SolidTextureProducer(SolidTextureParams p = {}) : p_(p) {}
    std::string name() const override { return "marble solid texture (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override { setSolidTextureUniforms(program, p_); }
    const SolidTextureParams& params() const { return p_; }

private:
    SolidTextureParams p_;
};

// The tree of a solid texture: one RGBA8 colour channel, no normals (the meshes bring theirs).
gv::VolumeDesc solidTextureTree(gv::VolumeDesc desc);

// GL meshes textured with the marble: read from `volume`'s tree (between volume.beginFrame and
// endFrame, asking for what is missing), or evaluated per fragment (`direct`).
class SolidMeshProgram {
public:
    SolidMeshProgram(const gv::Volume& volume, const SolidTextureParams& params, bool direct);
    // `treeFromWorld` places the texture: the world point of a fragment -> tree space [0,1]^3.
    // Depth-tested and written; `unlit`: the texture's colour alone.
    void draw(const Mesh& mesh, const glm::mat4& model, const glm::mat4& treeFromWorld, const glm::mat4& clipFromWorld,
              const SceneLight& light, bool unlit = false) const;

private:
    SolidTextureParams params_;
    gv::gl::Program program_;
};

// The example's meshes (a torus, a ball and a cube in the world cube [-1, 1]^3, which the texture
// maps onto tree space), shared by examples/22-solid-texture and tests/gl/test_solid_texture.cpp.
class SolidTextureScene {
public:
    SolidTextureScene();
    // Every mesh with `program`'s texture into the bound framebuffer.
    void draw(const SolidMeshProgram& program, const gv::Camera& camera, bool unlit = false) const;
    // The world cube [-1, 1]^3 -> tree space [0, 1]^3.
    static glm::mat4 treeFromWorld();
    SceneLight light;

private:
    Mesh torus_, ball_, cube_;
    struct Shape { const Mesh* mesh; glm::mat4 model; };
    std::vector<Shape> shapes_;
};

} // namespace gvexample
