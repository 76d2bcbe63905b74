#include "sphere_field.hpp"

#include <gv/error.hpp>
#include <gv/hash.hpp>
#include <gv/gl/gl.hpp>
#include <gv/gl/objects.hpp>

#include <algorithm>
#include <cmath>

namespace gvexample {

namespace {
const char* kGlsl =
#include "sphere_field.glsl.inc"
    ;

float fieldTorus(const glm::vec3& p) {
    const glm::vec2 q(glm::length(glm::vec2(p.x, p.z) - glm::vec2(0.5f)) - 0.3f, p.y - 0.5f);
    return glm::length(q) - 0.13f;
}
} // namespace

uint32_t SphereField::leafLevel() const {
    uint32_t l = 0;
    while ((2u << l) < grid) ++l;
    return l;
}

std::string SphereFieldProducer::glsl() const { return kGlsl; }

void SphereFieldProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform1ui(program.uniform("u_grid"), field_.grid);
    glUniform1ui(program.uniform("u_leaf_level"), field_.leafLevel());
    glUniform1f(program.uniform("u_probability"), field_.probability);
}

gv::SpaceDesc sphereFieldSpaceDesc(const SphereField& field, int width, int height) {
    if (field.grid < 4 || field.grid > 1024 || (field.grid & (field.grid - 1)) != 0)
        throw gv::Error(gv::ErrorCode::BadArgument, "SphereField: grid " + std::to_string(field.grid) +
                                                        " must be a power of two in [4, 1024]");
    gv::SpaceDesc desc;
    desc.branching = 2;
    desc.maxDepth = field.leafLevel();
    // A leaf per pixel where the torus fills the view, and the tiles above them (measured: 0.2
    // tiles a pixel starved at 256^2, the leaves seen through gaps have ancestors of their own).
    const double pixels = double(width) * double(height);
    desc.brickCount = uint32_t(std::clamp(pixels * 1.0, 4096.0, 4.0e6));
    desc.tileCount = uint32_t(std::clamp(pixels * 0.6, 4096.0, 2.0e6));
    desc.brickTypes = {gv::sphereBrickType(8)};
    desc.brickWords = desc.brickTypes[0].words;
    desc.lodResolution = 1.0f;  // unused: interior nodes have no brick, leaves are terminal
    return desc;
}

bool fieldSphere(const SphereField& field, const glm::uvec3& c, glm::vec3& centre, float& radius, uint32_t& color) {
    const float cell = 1.0f / float(field.grid);
    centre = glm::vec3(c) * cell + 0.5f * cell;
    radius = 0.0f;
    color = 0;
    if (fieldTorus(centre) > 0.0f) return false;
    const uint32_t h = gv::gv_hash(c.x + field.grid * (c.y + field.grid * c.z));
    if (float(h & 0xFFFFu) >= field.probability * 65536.0f) return false;
    radius = cell * (0.22f + 0.25f * float((h >> 16) & 0xFFu) / 255.0f);
    const uint32_t j = gv::gv_hash(h);
    const glm::vec3 jitter =
        glm::vec3(float(j & 0x3FFu), float((j >> 10) & 0x3FFu), float((j >> 20) & 0x3FFu)) / 511.5f - 1.0f;
    centre += jitter * (0.5f * cell - radius);
    const uint32_t k = gv::gv_hash(j);
    color = 0xFF000000u | (0x60u + (k & 0x9Fu)) | ((0x60u + ((k >> 8) & 0x9Fu)) << 8) | ((0x60u + ((k >> 16) & 0x9Fu)) << 16);
    return true;
}

uint64_t countFieldSpheres(const SphereField& field) {
    uint64_t n = 0;
    const uint32_t lo = uint32_t(std::floor(0.07 * field.grid)), hi = uint32_t(std::ceil(0.93 * field.grid));
    const uint32_t ylo = uint32_t(std::floor(0.36 * field.grid)), yhi = uint32_t(std::ceil(0.64 * field.grid));
    glm::vec3 c;
    float r;
    uint32_t color;
    for (uint32_t z = lo; z < hi; ++z)
        for (uint32_t y = ylo; y < yhi; ++y)
            for (uint32_t x = lo; x < hi; ++x) n += fieldSphere(field, glm::uvec3(x, y, z), c, r, color) ? 1 : 0;
    return n;
}

gv::SpaceCamera sphereFieldCamera() {
    gv::SpaceCamera camera;
    camera.eye = glm::dvec3(0.5, 1.25, 1.45);
    camera.target = glm::dvec3(0.5, 0.45, 0.5);
    camera.fovYDegrees = 42.0;
    return camera;
}

} // namespace gvexample
