#include "sphere.hpp"

#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>

#include <algorithm>
#include <cmath>

namespace gvexample {

namespace {

const char* kSphereGlsl =
#include "sphere.glsl.inc"
    ;

glm::vec2 distanceRange(const SphereParams& p, const gv::NodeBox& box, float grow) {
    const glm::vec3 lo = box.min - grow, hi = box.min + box.size + grow;
    const glm::vec3 nearest = glm::clamp(p.centre, lo, hi);
    const glm::vec3 farthest = glm::max(glm::abs(lo - p.centre), glm::abs(hi - p.centre));
    return {glm::length(nearest - p.centre), glm::length(farthest)};
}

} // namespace

float sphereCoverage(float sdf, float voxelSize, float rampOffset) { return std::clamp(rampOffset - sdf / voxelSize, 0.0f, 1.0f); }

std::string SphereGpuProducer::glsl() const { return kSphereGlsl; }

void SphereGpuProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform3fv(program.uniform("u_sphere_centre"), 1, &p_.centre.x);
    glUniform1f(program.uniform("u_sphere_radius"), p_.radius);
    glUniform3fv(program.uniform("u_sphere_colour"), 1, &p_.colour.x);
    glUniform1f(program.uniform("u_sphere_ramp_offset"), p_.rampOffset);
}

gv::NodeAnswer SphereCpuProducer::classify(const gv::NodeBox& box) const {
    const float voxel = box.voxelSize;
    const glm::vec2 range = distanceRange(p_, box, voxel);
    if (range.x > p_.radius + voxel) return gv::NodeAnswer::empty();
    if (range.y < p_.radius - voxel) return gv::NodeAnswer::constant(gv::packUnorm4x8(glm::vec4(p_.colour, 1.0f)));
    return gv::NodeAnswer::data();
}

gv::BrickResult SphereCpuProducer::produceBrick(const gv::NodeBox&, gv::BrickVoxels& v) const {
    const uint32_t s = v.side();
    for (uint32_t z = 0; z < s; ++z)
        for (uint32_t y = 0; y < s; ++y)
            for (uint32_t x = 0; x < s; ++x) {
                const glm::vec3 offset = v.centre(x, y, z) - p_.centre;
                const float distance = glm::length(offset);
                const float coverage = sphereCoverage(distance - p_.radius, v.voxelSize(), p_.rampOffset);
                const glm::vec3 normal = distance > 0.0f ? offset / distance : glm::vec3(0, 0, 1);
                v.set(0, x, y, z, glm::vec4(p_.colour * coverage, coverage));
                v.set(1, x, y, z, glm::vec4(normal * 0.5f + 0.5f, 1.0f));
            }
    return {};
}

} // namespace gvexample
