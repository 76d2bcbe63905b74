#include "render_animation.hpp"

#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>

#include <cmath>

namespace gvexample {

namespace {

const char* kRenderAnimationGlsl =
#include "render_animation.glsl.inc"
    ;

glm::vec3 hue(float h) {
    const glm::vec3 k(0.0f, 2.0f / 3.0f, 1.0f / 3.0f);
    return glm::clamp(glm::abs(glm::fract(glm::vec3(h) + k) * 6.0f - 3.0f) - 1.0f, 0.0f, 1.0f);
}

}  // namespace

std::string FanProducer::glsl() const { return std::string("#define RA_FAN 1\n") + kRenderAnimationGlsl; }

void FanProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform3fv(program.uniform("u_ra_centre"), 1, &p_.centre.x);
    glUniform1f(program.uniform("u_ra_radius"), p_.radius);
    glUniform1f(program.uniform("u_ra_blades"), p_.blades);
    glUniform1f(program.uniform("u_ra_thickness"), p_.thickness);
}

gv::VolumeDesc fanTree(gv::VolumeDesc desc) {
    desc.tree.channels = {{gv::ChannelFormat::RGBA8, "index and coverage"}};
    desc.shading.transferFunction = true;             // the hook reads the colour map
    desc.shading.normals = gv::NormalSource::None;    // flat colours
    desc.shading.hookGlsl = std::string("#define RA_FAN_HOOK 1\n") + kRenderAnimationGlsl;
    desc.shading.hookShades = true;
    return desc;
}

gv::TransferFunction fanColours(float phase) {
    gv::TransferFunction tf;
    tf.table.resize(256);
    for (size_t i = 0; i < tf.table.size(); ++i) {
        const float index = float(i) / float(tf.table.size() - 1);
        tf.table[i] = glm::vec4(hue(index + phase), 1.0f);
    }
    return tf;
}

std::string FlipBookProducer::glsl() const { return std::string("#define RA_FLIP_BOOK 1\n") + kRenderAnimationGlsl; }

void FlipBookProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform3fv(program.uniform("u_ra_centre"), 1, &p_.centre.x);
    glUniform1f(program.uniform("u_ra_radius"), p_.radius);
    glUniform3fv(program.uniform("u_ra_step"), 1, &p_.step.x);
    glUniform1i(program.uniform("u_ra_only"), p_.only);
}

gv::VolumeDesc flipBookTree(gv::VolumeDesc desc, const FlipBookParams& params, std::shared_ptr<float> time) {
    desc.tree.channels = {{gv::ChannelFormat::RGBA8, "moments"}};
    desc.shading.normals = gv::NormalSource::Gradient;
    desc.shading.hookGlsl = std::string("#define RA_HOOK 1\n") + kRenderAnimationGlsl;
    desc.shading.hookShades = true;
    desc.shading.linearLevelBlend = true;  // the alpha is one moment's coverage, not the shaded opacity
    const glm::vec3 colour = params.colour;
    desc.shading.setHookUniforms = [time, colour](const gv::gl::Program& program) {
        glUniform1f(program.uniform("u_ra_time"), *time);
        glUniform3fv(program.uniform("u_ra_colour"), 1, &colour.x);
    };
    return desc;
}

} // namespace gvexample
