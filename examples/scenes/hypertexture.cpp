#include "hypertexture.hpp"

#include <gv/gl/objects.hpp>

#include <algorithm>
#include <cmath>

namespace gvexample {

namespace {

const char* kHypertextureGlsl =
#include "hypertexture.glsl.inc"
    ;

float hash(int x, int y, int z) {
    uint32_t h = uint32_t(x) * 73856093u ^ uint32_t(y) * 19349663u ^ uint32_t(z) * 83492791u;
    h ^= h >> 13u;
    h *= 0x5bd1e995u;
    h ^= h >> 15u;
    return float(h & 0xFFFFFFu) / 16777216.0f;
}

float valueNoise(const glm::vec3& p) {
    const glm::vec3 fl = glm::floor(p);
    const int x = int(fl.x), y = int(fl.y), z = int(fl.z);
    const glm::vec3 f = p - fl;
    const glm::vec3 u = f * f * (3.0f - 2.0f * f);
    auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
    const float x00 = lerp(hash(x, y, z), hash(x + 1, y, z), u.x), x10 = lerp(hash(x, y + 1, z), hash(x + 1, y + 1, z), u.x);
    const float x01 = lerp(hash(x, y, z + 1), hash(x + 1, y, z + 1), u.x);
    const float x11 = lerp(hash(x, y + 1, z + 1), hash(x + 1, y + 1, z + 1), u.x);
    return lerp(lerp(x00, x10, u.y), lerp(x01, x11, u.y), u.z);
}

} // namespace

float hypertextureDensity(const HypertextureParams& h, const glm::vec3& p) {
    float n = 0.0f, amplitude = 0.5f, frequency = 12.0f;
    for (int octave = 0; octave < 4; ++octave) {
        n += amplitude * valueNoise(p * frequency);
        amplitude *= 0.5f;
        frequency *= 2.0f;
    }
    const float distance = glm::length(p - h.centre);
    return std::clamp((h.radius - distance) / h.shell + (n - 0.47f) * 2.0f, 0.0f, 1.0f);
}

float hypertextureVoxelAlpha(const HypertextureParams& h, const glm::vec3& p, float voxelSize) {
    return 1.0f - std::exp(-h.extinction * hypertextureDensity(h, p) * voxelSize);
}

std::string HypertextureGpuProducer::glsl() const { return kHypertextureGlsl; }

void HypertextureGpuProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform3fv(program.uniform("u_ht_centre"), 1, &p_.centre.x);
    glUniform1f(program.uniform("u_ht_radius"), p_.radius);
    glUniform1f(program.uniform("u_ht_shell"), p_.shell);
    glUniform1f(program.uniform("u_ht_extinction"), p_.extinction);
    glUniform3fv(program.uniform("u_ht_colour"), 1, &p_.colour.x);
}

} // namespace gvexample
