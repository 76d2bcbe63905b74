#include "effects_booster.hpp"

#include <glm/gtc/type_ptr.hpp>

#include <cmath>

namespace gvexample {

namespace {

const char* kBoosterGlsl =
#include "effects_booster.glsl.inc"
    ;

const gv::gl::ShaderAssembler& assembler() {
    static const gv::gl::ShaderAssembler a;
    return a;
}

}  // namespace

EffectsBooster::EffectsBooster(const gv::Volume& volume) {
    gv::gl::Defines defines = volume.glslDefines();
    gv::gl::Defines vertex = defines;
    vertex.emplace_back("GLS_VERTEX_STAGE", "1");
    program_ = gv::gl::buildGraphicsProgram(assembler().assembleText("effects_booster.vert", kBoosterGlsl, vertex),
                                            assembler().assembleText("effects_booster.frag", kBoosterGlsl, defines));
    glCreateVertexArrays(1, &vao_);
}

EffectsBooster::~EffectsBooster() {
    if (vao_) glDeleteVertexArrays(1, &vao_);
}

void EffectsBooster::draw(BoosterSurface surface, const BoosterParams& p, const gv::Camera& camera, int height,
                          bool opacityOnly) const {
    const Quad& q = surface == BoosterSurface::Floor ? p.floor : surface == BoosterSurface::Mirror ? p.mirror : p.slab;
    const glm::vec3& albedo = surface == BoosterSurface::Floor ? p.floorAlbedo : surface == BoosterSurface::Mirror ? p.mirrorTint : p.glassTint;
    const glm::mat4 treeFromWorld = glm::inverse(camera.model);
    const float treePerWorld = std::cbrt(std::abs(glm::determinant(glm::mat3(treeFromWorld))));
    const glm::vec3 eye(glm::inverse(camera.view)[3]);
    const float pixelSlope = 2.0f / (float(height) * camera.projection[1][1]);  // world diameter per unit distance
    const glm::vec4 treeLight(glm::vec3(treeFromWorld * glm::vec4(p.lightCentre, 1.0f)), p.lightRadius * treePerWorld);
    const glm::vec3 lightDir = glm::normalize(p.lightCentre - q.centre);
    const glm::mat4 clipFromWorld = camera.projection * camera.view;
    program_.use();
    glUniformMatrix4fv(program_.uniform("u_clip_from_world"), 1, GL_FALSE, glm::value_ptr(clipFromWorld));
    glUniform3fv(program_.uniform("u_quad_centre"), 1, &q.centre.x);
    glUniform3fv(program_.uniform("u_quad_u"), 1, &q.u.x);
    glUniform3fv(program_.uniform("u_quad_v"), 1, &q.v.x);
    glUniform1i(program_.uniform("u_material"), int(surface));
    glUniform1i(program_.uniform("u_output"), opacityOnly ? 1 : 0);
    glUniformMatrix4fv(program_.uniform("u_tree_from_world"), 1, GL_FALSE, glm::value_ptr(treeFromWorld));
    glUniform1f(program_.uniform("u_tree_per_world"), treePerWorld);
    glUniform3fv(program_.uniform("u_eye"), 1, &eye.x);
    glUniform1f(program_.uniform("u_pixel_slope"), pixelSlope);
    glUniform4fv(program_.uniform("u_tree_light"), 1, &treeLight.x);
    glUniform3fv(program_.uniform("u_light_dir"), 1, &lightDir.x);
    glUniform3fv(program_.uniform("u_environment"), 1, &p.environment.x);
    glUniform3fv(program_.uniform("u_albedo"), 1, &albedo.x);
    glUniform1f(program_.uniform("u_ambient"), p.ambient);
    glUniform1f(program_.uniform("u_roughness"), p.roughness);
    glUniform1f(program_.uniform("u_ior"), p.ior);
    glUniform1f(program_.uniform("u_thickness"), p.thickness);
    glUniform1f(program_.uniform("u_ao_distance"), p.aoDistance);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glBindVertexArray(0);
}

glm::mat4 reflectionAbout(const Quad& mirror) {
    const glm::vec3 n = glm::normalize(glm::cross(mirror.u, mirror.v));
    // x -> x - 2 (n . (x - c)) n
    glm::mat4 r = glm::mat4(glm::mat3(1.0f) - 2.0f * glm::outerProduct(n, n));
    r[3] = glm::vec4(2.0f * glm::dot(n, mirror.centre) * n, 1.0f);
    return r;
}

} // namespace gvexample
