#include "forest.hpp"

#include <gv/gl/objects.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace gvexample {

namespace {

const char* kForestGlsl =
#include "forest.glsl.inc"
    ;
const char* kForestShadeGlsl =
#include "forest_shade.glsl.inc"
    ;

// A small deterministic generator (the layout must not depend on the standard library's).
struct Lcg {
    uint32_t state;
    float next() {  // [0, 1)
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / 16777216.0f;
    }
};

} // namespace

glm::mat4 forestCell(ForestObject object) {
    const glm::mat4 I(1.0f);
    if (object == ForestObject::Tree) return glm::scale(I, glm::vec3(0.5f, 1.0f, 0.5f));
    return glm::translate(I, glm::vec3(0.5f, 0.0f, 0.0f)) * glm::scale(I, glm::vec3(0.5f));
}

glm::vec3 forestBase(ForestObject object) {
    return object == ForestObject::Tree ? glm::vec3(0.25f, 0.0f, 0.25f) : glm::vec3(0.75f, 0.0f, 0.25f);
}

ProxyInstance forestInstance(ForestObject object, const glm::vec3& base, float yaw, float height, const ForestLook& look) {
    const glm::mat4 I(1.0f);
    ProxyInstance instance;
    instance.volumeModel = glm::translate(I, base) * glm::rotate(I, yaw, glm::vec3(0.0f, 1.0f, 0.0f)) *
                           glm::scale(I, glm::vec3(height)) * glm::translate(I, -forestBase(object));
    instance.boxModel = instance.volumeModel * forestCell(object);
    instance.params = look.params();
    return instance;
}

std::vector<ProxyInstance> forestLayout(int count, float extent, uint32_t seed) {
    std::vector<ProxyInstance> out;
    if (count <= 0) return out;
    Lcg rng{seed * 2654435761u + 12345u};
    const int side = int(std::ceil(std::sqrt(float(count))));
    const float cell = 2.0f * extent / float(side);
    for (int i = 0; i < count; ++i) {
        const int gx = i % side, gz = i / side;
        const glm::vec3 base(-extent + (float(gx) + 0.2f + 0.6f * rng.next()) * cell, 0.0f,
                             -extent + (float(gz) + 0.2f + 0.6f * rng.next()) * cell);
        const float yaw = 6.2831853f * rng.next();
        const bool rock = rng.next() < 0.25f;
        ForestLook look;
        look.season = rng.next() < 0.5f ? 0.0f : 0.4f + 0.6f * rng.next();
        look.brightness = 0.8f + 0.35f * rng.next();
        look.hue = rng.next();
        const float height = (rock ? 0.9f : 1.0f) * cell * (1.1f + 0.5f * rng.next());
        out.push_back(forestInstance(rock ? ForestObject::Rock : ForestObject::Tree, base, yaw, height, look));
    }
    return out;
}

std::vector<ProxyInstance> forestFacingGrid(const glm::vec3& eye, const glm::vec3& forward, int columns, int rows,
                                            float spacingDeg, float distance, float height, const ForestLook& look) {
    std::vector<ProxyInstance> out;
    const glm::mat4 I(1.0f);
    const float baseYaw = std::atan2(-forward.x, -forward.z);  // the middle tree's front faces the eye
    const float basePitch = std::asin(glm::clamp(forward.y, -1.0f, 1.0f));
    // The object's middle, which the grid's rays aim at (the tree's cell centre).
    const glm::vec3 middle = forestBase(ForestObject::Tree) + glm::vec3(0.0f, 0.5f, 0.0f);
    for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < columns; ++c) {
            const float yaw = baseYaw + glm::radians(spacingDeg * (float(c) - 0.5f * float(columns - 1)));
            const float pitch = basePitch + glm::radians(spacingDeg * (float(r) - 0.5f * float(rows - 1)));
            // The rotation that takes the middle tree's line of sight to this one's: the eye
            // then sees every tree from the same side, at the same distance.
            const glm::mat4 turn = glm::rotate(I, yaw, glm::vec3(0.0f, 1.0f, 0.0f)) * glm::rotate(I, pitch, glm::vec3(1.0f, 0.0f, 0.0f));
            const glm::vec3 centre = eye + glm::vec3(turn * glm::vec4(0.0f, 0.0f, -distance, 0.0f));
            ProxyInstance instance;
            instance.volumeModel = glm::translate(I, centre) * turn * glm::scale(I, glm::vec3(height)) * glm::translate(I, -middle);
            instance.boxModel = instance.volumeModel * forestCell(ForestObject::Tree);
            instance.params = look.params();
            out.push_back(instance);
        }
    }
    return out;
}

gv::VolumeDesc forestTree(gv::VolumeDesc d) {
    d.tree.channels = {{gv::ChannelFormat::RGBA8, "colour"}};
    d.shading.normals = gv::NormalSource::Gradient;
    d.shading.gradientSign = -1.0f;  // opacity grows inwards
    return d;
}

std::string forestShadeHook() { return kForestShadeGlsl; }

std::string ForestProducer::glsl() const { return kForestGlsl; }

void ForestProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform4f(program.uniform("u_forest_noise"), p_.crownAmplitude, p_.crownFrequency, p_.rockAmplitude, p_.rockFrequency);
    glUniform1i(program.uniform("u_forest_octaves"), p_.octaves);
    glUniform1f(program.uniform("u_forest_ramp"), p_.ramp);
    glUniform3f(program.uniform("u_forest_inside"), 0.10f, 0.14f, 0.07f);
}

} // namespace gvexample
