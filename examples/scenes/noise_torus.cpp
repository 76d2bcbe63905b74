#include "noise_torus.hpp"

#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/noise.hpp>

#include <cmath>

namespace gvexample {

namespace {

const char* kNoiseTorusGlsl =
#include "noise_torus.glsl.inc"
    ;

} // namespace

int noiseTorusOctavesAt(const NoiseTorusParams& t, float voxelSize) {
    int n = 0;
    float wavelength = 1.0f / t.frequency;
    while (n < t.octaves && wavelength >= 2.0f * voxelSize) {
        ++n;
        wavelength *= 0.5f;
    }
    return n;
}

float noiseTorusField(const NoiseTorusParams& t, const glm::vec3& p, int octaves) {
    const glm::vec3 q = p - t.centre;
    const float distance = glm::length(glm::vec2(glm::length(glm::vec2(q.x, q.z)) - t.ring, q.y));
    return t.tube - distance + t.amplitude * gv::noise::fbm(p * t.frequency, octaves, 2.0f, 0.5f);
}

std::string NoiseTorusGpuProducer::glsl() const { return kNoiseTorusGlsl; }

void NoiseTorusGpuProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform3fv(program.uniform("u_torus_centre"), 1, &p_.centre.x);
    glUniform1f(program.uniform("u_torus_ring"), p_.ring);
    glUniform1f(program.uniform("u_torus_tube"), p_.tube);
    glUniform1f(program.uniform("u_torus_amplitude"), p_.amplitude);
    glUniform1f(program.uniform("u_torus_frequency"), p_.frequency);
    glUniform1i(program.uniform("u_torus_octaves"), p_.octaves);
    glUniform3fv(program.uniform("u_torus_colour"), 1, &p_.colour.x);
}

} // namespace gvexample
