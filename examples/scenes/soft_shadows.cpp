#include "soft_shadows.hpp"

#include "sphere.hpp"

#include <gv/error.hpp>

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gvexample {

namespace {

const char* kSoftShadowsGlsl =
#include "soft_shadows.glsl.inc"
    ;

// RenderOptions::lightAngularRadius's largest accepted value (gv::Volume refuses more).
constexpr float kMaxLightAngularRadius = 0.5f;

// Tree units per world unit of a model that scales uniformly (what gv_shadow_cone's lengths need).
float treePerWorld(const glm::mat4& model) { return 1.0f / std::cbrt(std::abs(glm::determinant(glm::mat3(model)))); }

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

} // namespace

const char* floorShadowsName(FloorShadows shadows) {
    switch (shadows) {
    case FloorShadows::None: return "none";
    case FloorShadows::PerFragment: return "per fragment";
    case FloorShadows::ShadowMap: return "shadow map";
    }
    return "?";
}

std::string checkSoftShadowLight(const SphereLight& light, const FloorSquare& floor, const std::string& lightOption,
                                 const std::string& radiusOption) {
    if (!std::isfinite(light.radius) || light.radius < 0.0f)
        return radiusOption + " " + std::to_string(light.radius) + ": the light's radius must be a finite number >= 0";
    if (!finite(light.centre)) return lightOption + ": the light's position must be finite";
    if (!(light.centre.y - light.radius > floor.height)) {
        char b[160];
        std::snprintf(b, sizeof b, "the light (height %g, radius %g) reaches the floor at height %g: put it higher or make it smaller",
                      double(light.centre.y), double(light.radius), double(floor.height));
        return lightOption + " / " + radiusOption + ": " + b;
    }
    return "";
}

struct SoftShadowScene::Programs {
    gv::gl::Program floor[3];  // by FloorShadows
    gv::gl::Program shadowMap;
};

SoftShadowScene::SoftShadowScene(const gv::Volume& volume, int width, int height, SoftShadowParams params_)
    : params(params_), framebuffer(width, height), target(width, height), p_(std::make_unique<Programs>()),
      shadowMap_({GL_TEXTURE_2D, GL_R16F, params_.shadowMapSize, params_.shadowMapSize, 1, 1, GL_LINEAR, "soft-shadow-map"}) {
    if (params.lightSamples < 1 || (params.lightSamples > 1 && params.lightSamples % 8 != 0))
        throw gv::Error(gv::ErrorCode::BadArgument, "SoftShadowParams::lightSamples = " + std::to_string(params.lightSamples) +
                                                        ": give 1 (one wide cone) or a multiple of 8 (thin cones)");
    const gv::gl::ShaderAssembler assembler;
    const auto definesFor = [&](int floorShadows, bool volumeDefines) {
        gv::gl::Defines d = volumeDefines ? volume.glslDefines() : gv::gl::Defines{};
        d.emplace_back("GVX_FLOOR_SHADOWS", std::to_string(floorShadows));
        d.emplace_back("GVX_LIGHT_SAMPLES", std::to_string(params.lightSamples));
        d.emplace_back("GVX_SHADOW_MAP_IMAGE", std::to_string(kShadowMapImageUnit));
        return d;
    };
    for (const FloorShadows s : {FloorShadows::None, FloorShadows::PerFragment, FloorShadows::ShadowMap}) {
        const int k = int(s);
        gv::gl::Defines vertex = definesFor(k, false);
        vertex.emplace_back("GLS_VERTEX_STAGE", "1");
        p_->floor[k] = gv::gl::buildGraphicsProgram(
            assembler.assembleText("soft_shadows.vert", kSoftShadowsGlsl, vertex),
            assembler.assembleText("soft_shadows.frag", kSoftShadowsGlsl, definesFor(k, s == FloorShadows::PerFragment)));
    }
    gv::gl::Defines compute = definesFor(0, true);
    compute.emplace_back("GVX_SHADOW_MAP_PASS", "1");
    p_->shadowMap = gv::gl::buildComputeProgram(assembler.assembleText("soft_shadows.comp", kSoftShadowsGlsl, compute));
    glTextureParameteri(shadowMap_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(shadowMap_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glCreateVertexArrays(1, &emptyVao_);
}

SoftShadowScene::~SoftShadowScene() {
    if (emptyVao_) glDeleteVertexArrays(1, &emptyVao_);
}

gv::RenderOptions SoftShadowScene::volumeOptions(gv::RenderOptions options, const glm::mat4& model) const {
    options.ambient = params.ambient;
    const glm::vec3 volumeCentre(model * glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
    const glm::vec3 toLight = params.light.centre - volumeCentre;
    const float distance = glm::length(toLight);
    options.lightDirection = treeLightDirection(model, toLight / distance);
    options.shadows = params.selfShadows.value_or(params.shadows != FloorShadows::None);
    // The light's radius seen from the volume's centre (tan = radius / distance: the renderer's
    // shadow cone reaches a light of that radius at that distance).
    options.lightAngularRadius = std::min(std::atan(params.light.radius / distance), kMaxLightAngularRadius);
    return options;
}

void SoftShadowScene::setConeUniforms(const gv::gl::Program& program, const glm::mat4& model) const {
    const glm::mat4 treeFromWorld = glm::inverse(model);
    const float scale = treePerWorld(model);
    const glm::vec4 light(glm::vec3(treeFromWorld * glm::vec4(params.light.centre, 1.0f)), params.light.radius * scale);
    glUniformMatrix4fv(program.uniform("u_tree_from_world"), 1, GL_FALSE, glm::value_ptr(treeFromWorld));
    glUniform1f(program.uniform("u_tree_per_world"), scale);
    glUniform4fv(program.uniform("u_tree_light"), 1, glm::value_ptr(light));
}

void SoftShadowScene::useFloorProgram(const gv::gl::Program& program, const gv::Camera& camera, bool visibilityOnly) const {
    program.use();
    const FloorSquare& f = params.floor;
    const glm::mat4 clip = clipFromWorld(camera);
    glUniformMatrix4fv(program.uniform("u_clip_from_world"), 1, GL_FALSE, glm::value_ptr(clip));
    glUniform4f(program.uniform("u_floor"), f.centre.x, f.height, f.centre.y, f.halfSize);
    glUniform3fv(program.uniform("u_light_centre"), 1, glm::value_ptr(params.light.centre));
    glUniform3fv(program.uniform("u_albedo"), 1, glm::value_ptr(params.floorAlbedo));
    glUniform1f(program.uniform("u_ambient"), params.ambient);
    glUniform1i(program.uniform("u_output_visibility"), visibilityOnly ? 1 : 0);
    glUniform1i(program.uniform("u_shadow_map"), int(kShadowMapTextureUnit));
}

gv::FrameStats SoftShadowScene::computeShadowMap(gv::Volume& volume, const gv::Camera& camera, const gv::RenderOptions& options) {
    const int size = shadowMap_.width();
    return feedbackRounds(volume, camera, size, size, options, [&] {
        const gv::gl::Program& p = p_->shadowMap;
        p.use();
        glUniform4f(p.uniform("u_floor"), params.floor.centre.x, params.floor.height, params.floor.centre.y, params.floor.halfSize);
        setConeUniforms(p, camera.model);
        shadowMap_.bindImage(kShadowMapImageUnit, GL_WRITE_ONLY);
        const GLuint groups = GLuint((size + 7) / 8);
        glDispatchCompute(groups, groups, 1);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    });
}

std::vector<float> SoftShadowScene::readShadowMap() const {
    std::vector<float> texels(size_t(shadowMap_.width()) * size_t(shadowMap_.height()));
    glGetTextureImage(shadowMap_.id(), 0, GL_RED, GL_FLOAT, GLsizei(texels.size() * sizeof(float)), texels.data());
    return texels;
}

gv::FrameStats SoftShadowScene::drawFloor(gv::Volume& volume, const gv::Camera& camera, const gv::RenderOptions& options,
                                          const Framebuffer& out, bool visibilityOnly) {
    const gv::gl::Program& program = p_->floor[int(params.shadows)];
    const auto draw = [&] {
        useFloorProgram(program, camera, visibilityOnly);
        if (params.shadows == FloorShadows::PerFragment) setConeUniforms(program, camera.model);
        if (params.shadows == FloorShadows::ShadowMap) shadowMap_.bindUnit(kShadowMapTextureUnit);
        glDisable(GL_BLEND);
        glDisable(GL_CULL_FACE);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        glDepthMask(GL_TRUE);
        glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glBindVertexArray(emptyVao_);
        glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
        glBindVertexArray(0);
    };
    // Only the per-fragment cones ask for data; the other floors read none and draw once.
    if (params.shadows == FloorShadows::PerFragment) return drawFeedbackRounds(volume, camera, out, options, draw);
    gv::FrameStats stats;
    if (params.shadows == FloorShadows::ShadowMap) stats = computeShadowMap(volume, camera, options);
    out.bind();
    out.clear(glm::vec4(0.0f));
    draw();
    return stats;
}

gv::FrameStats SoftShadowScene::render(gv::Volume& volume, const gv::Camera& camera, gv::RenderOptions options) {
    gv::FrameStats stats = drawFloor(volume, camera, options, framebuffer);
    // The voxels' rays stop at the floor (gl-first, as in 07-opengl-scene): what it hides is
    // never asked for, and what the volume draws is in front of it.
    gv::RenderOptions ro = volumeOptions(options, camera.model);
    ro.inputDepth = &framebuffer.depth();
    accumulate(stats, volume.renderFrame(camera, target, ro));
    framebuffer.bind();
    renderer_.composite(target, Composite::Over);
    return stats;
}

Scene softShadowScene(std::shared_ptr<SoftShadowParams> params, int width, int height) {
    auto scene = std::make_shared<std::unique_ptr<SoftShadowScene>>();
    Scene s;
    s.producer = std::make_shared<SphereGpuProducer>();
    s.start = [scene, params, width, height](gv::Volume& volume) {
        *scene = std::make_unique<SoftShadowScene>(volume, width, height, *params);
    };
    s.draw = [scene, params](gv::Volume& volume, gv::Camera& camera, const gv::RenderOptions& options, const DrawInfo&,
                             gv::FrameStats& stats) -> const gv::gl::Texture& {
        SoftShadowScene& shadows = **scene;
        const int mapSize = shadows.params.shadowMapSize, samples = shadows.params.lightSamples;
        shadows.params = *params;  // the viewer's edits; the texture's size and the programs stay
        shadows.params.shadowMapSize = mapSize;
        shadows.params.lightSamples = samples;
        accumulate(stats, shadows.render(volume, camera, options));
        return shadows.framebuffer.color();
    };
    // Render-time edits: the light changes no brick. The height keeps the light above the floor
    // for every radius the panel allows.
    const float lowest = params->floor.height + 1.05f;
    s.parameters = {
        {"light radius", 0.0f, 1.0f, 0.05f, [params] { return params->light.radius; },
         [params](float r) { params->light.radius = r; }, SceneParameter::Invalidation::None},
        {"light height", lowest, lowest + 6.0f, 0.1f, [params] { return params->light.centre.y; },
         [params](float y) { params->light.centre.y = y; }, SceneParameter::Invalidation::None},
    };
    return s;
}

} // namespace gvexample
