#include "solid_texture.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace gvexample {

namespace {

const char* kSolidTextureGlsl =
#include "solid_texture.glsl.inc"
    ;


}  // namespace

void setSolidTextureUniforms(const gv::gl::Program& program, const SolidTextureParams& p) {
    glUniform1f(program.uniform("u_solid_frequency"), p.frequency);
    glUniform1i(program.uniform("u_solid_octaves"), p.octaves);
    glUniform1f(program.uniform("u_solid_veins"), p.veins);
    glUniform1f(program.uniform("u_solid_warp"), p.warp);
    glUniform1f(program.uniform("u_solid_domain_warp"), p.domainWarp);
    glUniform3fv(program.uniform("u_solid_light_colour"), 1, &p.lightColour.x);
    glUniform3fv(program.uniform("u_solid_dark_colour"), 1, &p.darkColour.x);
}

std::string SolidTextureProducer::glsl() const { return kSolidTextureGlsl; }

gv::VolumeDesc solidTextureTree(gv::VolumeDesc desc) {
    desc.tree.channels = {{gv::ChannelFormat::RGBA8, "color"}};
    return desc;
}

SolidMeshProgram::SolidMeshProgram(const gv::Volume& volume, const SolidTextureParams& params, bool direct) : params_(params) {
    gv::gl::Defines defines = volume.glslDefines();
    defines.emplace_back("SOLID_MESH", "1");
    if (direct) defines.emplace_back("SOLID_DIRECT", "1");
    program_ = buildStages(defaultAssembler(), "solid_texture", kSolidTextureGlsl, defines);
}

void SolidMeshProgram::draw(const Mesh& mesh, const glm::mat4& model, const glm::mat4& treeFromWorld,
                            const glm::mat4& clipFromWorld, const SceneLight& light, bool unlit) const {
    program_.use();
    setSolidTextureUniforms(program_, params_);
    const glm::mat4 clip = clipFromWorld * model, tree = treeFromWorld * model;
    const glm::mat3 normal = glm::transpose(glm::inverse(glm::mat3(model)));
    const glm::vec3 l = glm::normalize(light.direction);
    glUniformMatrix4fv(program_.uniform("u_clip_from_object"), 1, GL_FALSE, glm::value_ptr(clip));
    glUniformMatrix4fv(program_.uniform("u_tree_from_object"), 1, GL_FALSE, glm::value_ptr(tree));
    glUniformMatrix3fv(program_.uniform("u_normal_from_object"), 1, GL_FALSE, glm::value_ptr(normal));
    glUniform3fv(program_.uniform("u_light_dir"), 1, &l.x);
    glUniform1f(program_.uniform("u_ambient"), light.ambient);
    glUniform1i(program_.uniform("u_unlit"), unlit ? 1 : 0);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    mesh.draw();
    glDisable(GL_CULL_FACE);
}

SolidTextureScene::SolidTextureScene()
    : torus_(torusMesh(0.3f, 96, 32)), ball_(uvSphereMesh(64, 32)), cube_(cubeMesh()) {
    using glm::vec3;
    const glm::mat4 I(1.0f);
    // Every mesh inside the world cube [-1, 1]^3, the texture's space (outside it a fragment would
    // read the cube's border).
    shapes_ = {{&torus_, glm::translate(I, vec3(0.15f, 0.05f, -0.25f)) * glm::rotate(I, glm::radians(60.0f), vec3(1, 0, 0.3f)) *
                             glm::scale(I, vec3(0.95f))},
               {&ball_, glm::translate(I, vec3(-0.5f, -0.1f, 0.3f)) * glm::scale(I, vec3(0.9f))},
               {&cube_, glm::translate(I, vec3(0.35f, -0.55f, 0.5f)) * glm::rotate(I, glm::radians(30.0f), vec3(0, 1, 0)) *
                            glm::scale(I, vec3(0.55f))}};
}

glm::mat4 SolidTextureScene::treeFromWorld() {
    return glm::translate(glm::mat4(1.0f), glm::vec3(0.5f)) * glm::scale(glm::mat4(1.0f), glm::vec3(0.5f));
}

void SolidTextureScene::draw(const SolidMeshProgram& program, const gv::Camera& camera, bool unlit) const {
    for (const Shape& s : shapes_) program.draw(*s.mesh, s.model, treeFromWorld(), clipFromWorld(camera), light, unlit);
}

} // namespace gvexample
