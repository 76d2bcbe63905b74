// Spheres in bricks (19-sphere-ray-tracing): a GPU producer of millions of spheres for a
// gv::Space, one at most per cell of a grid^3 grid inside a torus, 8 at most per leaf brick
// (sphere_field.glsl), and the CPU mirror of its spheres for references.
#pragma once

#include <gv/space.hpp>

#include <glm/glm.hpp>

#include <cstdint>
#include <memory>
#include <string>

namespace gvexample {

struct SphereField {
    uint32_t grid = 512;         // cells per axis, a power of two in [4, 1024]
    float probability = 0.8f;    // share of the torus's cells holding a sphere
    uint32_t leafLevel() const;  // log2(grid) - 1
};

class SphereFieldProducer : public gv::SpaceGpuProducer {
public:
    explicit SphereFieldProducer(const SphereField& field) : field_(field) {}
    std::string name() const override { return "sphere field"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;
    const SphereField& field() const { return field_; }

private:
    SphereField field_;
};

// A Space for the field: an octree to the leaf level, sphere bricks of 8, pools for a
// width x height view of it.
gv::SpaceDesc sphereFieldSpaceDesc(const SphereField& field, int width, int height);

// The CPU mirror of gv_field_sphere: whether cell c holds a sphere, with its centre, radius and
// RGBA8 colour (float arithmetic as the shader's, so both agree to a few ulps).
bool fieldSphere(const SphereField& field, const glm::uvec3& c, glm::vec3& centre, float& radius, uint32_t& color);
// Spheres the field holds (counted on the CPU: every cell of the torus's bounding box).
uint64_t countFieldSpheres(const SphereField& field);

// The default view: the torus from above and in front.
gv::SpaceCamera sphereFieldCamera();

} // namespace gvexample
