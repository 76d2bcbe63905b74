#include "density_ball.hpp"

#include <gv/gl/objects.hpp>
#include <gv/noise.hpp>

#include <algorithm>

namespace gvexample {

namespace {

const char* kDensityBallGlsl =
#include "density_ball.glsl.inc"
    ;

} // namespace

float densityBallDensity(const DensityBallParams& p, const glm::vec3& x) {
    float d = 1.0f - glm::length(x - p.centre) / p.radius;
    if (p.noise > 0.0f) d += p.noise * gv::noise::fbm(x * p.frequency, p.octaves, 2.0f, 0.5f);
    return std::clamp(d, 0.0f, 1.0f);
}

gv::VolumeDesc densityBallTree(gv::VolumeDesc d, bool lit) {
    d.tree.channels = {{gv::ChannelFormat::R16F, "density"}};
    d.shading.transferFunction = true;
    d.shading.normals = lit ? gv::NormalSource::Gradient : gv::NormalSource::None;
    d.shading.gradientSign = -1.0f;  // densities grow inwards
    return d;
}

std::string DensityBallGpuProducer::glsl() const { return kDensityBallGlsl; }

void DensityBallGpuProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform3fv(program.uniform("u_db_centre"), 1, &p_.centre.x);
    glUniform1f(program.uniform("u_db_radius"), p_.radius);
    glUniform1f(program.uniform("u_db_noise"), p_.noise);
    glUniform1f(program.uniform("u_db_frequency"), p_.frequency);
    glUniform1i(program.uniform("u_db_octaves"), p_.octaves);
}

} // namespace gvexample
