#include "effects_booster.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>

namespace gvexample {

namespace {

const char* kBoosterGlsl =
#include "effects_booster.glsl.inc"
    ;


}  // namespace

EffectsBooster::EffectsBooster(const gv::Volume& volume) {
    program_ = buildStages(defaultAssembler(), "effects_booster", kBoosterGlsl, volume.glslDefines());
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

namespace {

// A library mesh (tree space) as the GL mesh that draws it: per-vertex normals (the mesh's, or
// the area-weighted face normals).
MeshData glMeshOf(const gv::Mesh& m) {
    MeshData d;
    d.positions = m.positions;
    d.normals = m.normals;
    if (d.normals.empty()) {
        d.normals.assign(m.positions.size(), glm::vec3(0.0f));
        for (const glm::uvec3& t : m.triangles) {
            const glm::vec3 n = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
            for (int k = 0; k < 3; ++k) d.normals[t[k]] += n;
        }
        for (glm::vec3& n : d.normals) n = glm::length(n) > 0.0f ? glm::normalize(n) : glm::vec3(0, 1, 0);
    }
    for (const glm::uvec3& t : m.triangles) d.indices.insert(d.indices.end(), {t.x, t.y, t.z});
    return d;
}

}  // namespace

BoosterMeshScene::BoosterMeshScene() {
    // Tree space: the floor quad's height (-0.96 world) is tree y 0.02.
    gv::Mesh ball = gv::makeSphereMesh(glm::vec3(0.38f, 0.22f, 0.5f), 0.2f, 48);
    ball.baseColorFactor = glm::vec4(0.9f, 0.45f, 0.2f, 1.0f);
    gv::Mesh box = gv::makeBoxMesh(glm::vec3(0.58f, 0.02f, 0.42f), glm::vec3(0.76f, 0.34f, 0.6f));
    box.baseColorFactor = glm::vec4(0.3f, 0.5f, 0.85f, 1.0f);
    gv::Mesh torus = gv::makeTorusMesh(glm::vec3(0.5f), 0.33f, 0.12f, 96, 32);
    torus.baseColorFactor = glm::vec4(0.35f, 0.8f, 0.4f, 1.0f);
    std::vector<gv::MeshInstance> instances;
    for (gv::Mesh* m : {&ball, &box, &torus}) {
        gv::validateMesh(*m);
        gl_.push_back(std::make_unique<Mesh>(glMeshOf(*m)));
        Material mat;
        mat.color = glm::vec3(m->baseColorFactor);
        materials_.push_back(mat);
        const bool isTorus = m == &torus;
        instances.push_back({std::make_shared<const gv::MeshBvh>(std::move(*m)), isTorus ? torusTransform(0.0f) : glm::mat4(1.0f)});
    }
    producer_ = std::make_shared<gv::MeshProducer>(std::move(instances));
}

glm::mat4 BoosterMeshScene::torusTransform(float orbitDegrees) {
    const float a = glm::radians(orbitDegrees);
    const glm::vec3 centre(0.5f + 0.26f * std::cos(a), 0.5f, 0.5f + 0.26f * std::sin(a));
    return glm::translate(glm::mat4(1.0f), centre) * glm::rotate(glm::mat4(1.0f), glm::radians(70.0f), glm::vec3(1, 0, 0)) *
           glm::scale(glm::mat4(1.0f), glm::vec3(0.3f)) * glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f));
}

bool BoosterMeshScene::moveTorus(gv::Volume& volume, float orbitDegrees) {
    if (orbitDegrees == orbit_) return false;
    const size_t torus = producer_->instances().size() - 1;
    // Only the nodes its old and new boxes reach are voxelized again; the rest stays cached.
    for (const gv::MeshBounds& b : producer_->setInstanceTransform(torus, torusTransform(orbitDegrees))) producer_->invalidate(volume, b);
    orbit_ = orbitDegrees;
    ++moves;
    return true;
}

void BoosterMeshScene::draw(const SceneRenderer& renderer, const gv::Camera& camera, const glm::vec3& lightDirection) const {
    SceneLight light;
    light.direction = lightDirection;
    const std::vector<gv::MeshInstance>& instances = producer_->instances();
    for (size_t i = 0; i < instances.size(); ++i)
        renderer.drawLit(*gl_[i], camera.model * instances[i].transform, materials_[i], clipFromWorld(camera), light);
}

glm::mat4 reflectionAbout(const Quad& mirror) {
    const glm::vec3 n = glm::normalize(glm::cross(mirror.u, mirror.v));
    // x -> x - 2 (n . (x - c)) n
    glm::mat4 r = glm::mat4(glm::mat3(1.0f) - 2.0f * glm::outerProduct(n, n));
    r[3] = glm::vec4(2.0f * glm::dot(n, mirror.centre) * n, 1.0f);
    return r;
}

} // namespace gvexample
