#include "gl_scene.hpp"

#include <gv/error.hpp>
#include <gv/layout.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace gvexample {

namespace {

const char* kMeshGlsl =
#include "gl_scene_mesh.glsl.inc"
    ;
const char* kCompositeGlsl =
#include "gl_scene_composite.glsl.inc"
    ;
const char* kProxyGlsl =
#include "gl_scene_proxy.glsl.inc"
    ;

constexpr float kPi = 3.14159265358979f;

void addQuad(MeshData& m, const glm::vec3& origin, const glm::vec3& u, const glm::vec3& v, const glm::vec3& normal) {
    const uint32_t base = uint32_t(m.positions.size());
    for (int i = 0; i < 4; ++i) {
        m.positions.push_back(origin + float(i & 1) * u + float(i >> 1) * v);
        m.normals.push_back(normal);
    }
    for (uint32_t i : {0u, 1u, 3u, 0u, 3u, 2u}) m.indices.push_back(base + i);
}

// Rows flipped so that row 0 is the top one (GL's first row is the bottom one).
template <class T> void flipRows(std::vector<T>& values, int width, int height) {
    for (int y = 0; y < height / 2; ++y)
        std::swap_ranges(values.begin() + ptrdiff_t(y) * width, values.begin() + ptrdiff_t(y + 1) * width,
                         values.begin() + ptrdiff_t(height - 1 - y) * width);
}

} // namespace

gv::gl::Program buildStages(const gv::gl::ShaderAssembler& assembler, const std::string& name, const char* text,
                            gv::gl::Defines defines) {
    gv::gl::Defines vertexDefines = defines;
    vertexDefines.emplace_back("GLS_VERTEX_STAGE", "1");
    return gv::gl::buildGraphicsProgram(assembler.assembleText(name + ".vert", text, vertexDefines),
                                        assembler.assembleText(name + ".frag", text, defines));
}

const gv::gl::ShaderAssembler& defaultAssembler() {
    static const gv::gl::ShaderAssembler assembler;
    return assembler;
}

// [SECTION] meshes
MeshData cubeMesh() {
    MeshData m;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            glm::vec3 n(0.0f), u(0.0f), v(0.0f);
            n[axis] = side ? 1.0f : -1.0f;
            u[(axis + 1) % 3] = 1.0f;
            v[(axis + 2) % 3] = 1.0f;
            if (!side) std::swap(u, v);  // counter-clockwise seen from outside
            addQuad(m, 0.5f * n - 0.5f * u - 0.5f * v, u, v, n);
        }
    return m;
}

MeshData planeMesh() {
    MeshData m;
    addQuad(m, glm::vec3(-0.5f, 0.0f, 0.5f), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1), glm::vec3(0, 1, 0));
    return m;
}

MeshData uvSphereMesh(int slices, int stacks) {
    MeshData m;
    for (int j = 0; j <= stacks; ++j) {
        const float theta = kPi * float(j) / float(stacks);  // from +y down
        for (int i = 0; i <= slices; ++i) {
            const float phi = 2.0f * kPi * float(i) / float(slices);
            const glm::vec3 n(std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi));
            m.positions.push_back(0.5f * n);
            m.normals.push_back(n);
        }
    }
    const uint32_t row = uint32_t(slices + 1);
    for (uint32_t j = 0; j < uint32_t(stacks); ++j)
        for (uint32_t i = 0; i < uint32_t(slices); ++i) {
            const uint32_t a = j * row + i, b = a + row;
            for (uint32_t k : {a, b, a + 1, a + 1, b, b + 1}) m.indices.push_back(k);
        }
    return m;
}

MeshData torusMesh(float tube, int rings, int sides) {
    MeshData m;
    for (int i = 0; i <= rings; ++i) {
        const float u = 2.0f * kPi * float(i) / float(rings);
        const glm::vec3 radial(std::sin(u), 0.0f, std::cos(u));
        for (int j = 0; j <= sides; ++j) {
            const float v = 2.0f * kPi * float(j) / float(sides);
            const glm::vec3 n = std::cos(v) * radial + std::sin(v) * glm::vec3(0, 1, 0);
            m.positions.push_back(0.5f * radial + tube * n);
            m.normals.push_back(n);
        }
    }
    const uint32_t row = uint32_t(sides + 1);
    for (uint32_t i = 0; i < uint32_t(rings); ++i)
        for (uint32_t j = 0; j < uint32_t(sides); ++j) {
            const uint32_t a = i * row + j, b = a + row;
            for (uint32_t k : {a, b, a + 1, a + 1, b, b + 1}) m.indices.push_back(k);
        }
    return m;
}

Mesh::Mesh(const MeshData& data) : indexCount_(GLsizei(data.indices.size())) {
    std::vector<float> interleaved;
    interleaved.reserve(data.positions.size() * 6);
    for (size_t i = 0; i < data.positions.size(); ++i)
        for (const glm::vec3* v : {&data.positions[i], &data.normals[i]})
            interleaved.insert(interleaved.end(), {v->x, v->y, v->z});
    vertices_ = gv::gl::Buffer({interleaved.size() * sizeof(float), gv::gl::BufferMapping::None, false,
                                interleaved.data(), false, "gl-scene-vertices"});
    indices_ = gv::gl::Buffer({data.indices.size() * sizeof(uint32_t), gv::gl::BufferMapping::None, false,
                               data.indices.data(), false, "gl-scene-indices"});
    glCreateVertexArrays(1, &vao_);
    glVertexArrayVertexBuffer(vao_, 0, vertices_.id(), 0, 6 * sizeof(float));
    glVertexArrayElementBuffer(vao_, indices_.id());
    for (GLuint attribute : {0u, 1u}) {
        glEnableVertexArrayAttrib(vao_, attribute);
        glVertexArrayAttribFormat(vao_, attribute, 3, GL_FLOAT, GL_FALSE, attribute * 3 * sizeof(float));
        glVertexArrayAttribBinding(vao_, attribute, 0);
    }
    gv::gl::checkGlError("gvexample::Mesh");
}

Mesh::~Mesh() {
    if (vao_) glDeleteVertexArrays(1, &vao_);
}

Mesh::Mesh(Mesh&& o) noexcept { *this = std::move(o); }

Mesh& Mesh::operator=(Mesh&& o) noexcept {
    if (this != &o) {
        if (vao_) glDeleteVertexArrays(1, &vao_);
        vao_ = std::exchange(o.vao_, 0);
        vertices_ = std::move(o.vertices_);
        indices_ = std::move(o.indices_);
        indexCount_ = std::exchange(o.indexCount_, 0);
    }
    return *this;
}

void Mesh::draw() const {
    glBindVertexArray(vao_);
    glDrawElements(GL_TRIANGLES, indexCount_, GL_UNSIGNED_INT, nullptr);
}

void Mesh::drawInstanced(GLsizei instances) const {
    glBindVertexArray(vao_);
    glDrawElementsInstanced(GL_TRIANGLES, indexCount_, GL_UNSIGNED_INT, nullptr, instances);
}

// [SECTION] framebuffer
Framebuffer::Framebuffer(int width, int height, bool withColor)
    : depth_({GL_TEXTURE_2D, GL_DEPTH_COMPONENT32F, width, height, 1, 1, GL_NEAREST, "gl-scene-depth"}) {
    glCreateFramebuffers(1, &fbo_);
    if (withColor) {
        color_ = gv::gl::Texture({GL_TEXTURE_2D, GL_RGBA8, width, height, 1, 1, GL_NEAREST, "gl-scene-color"});
        glNamedFramebufferTexture(fbo_, GL_COLOR_ATTACHMENT0, color_.id(), 0);
    } else {
        glNamedFramebufferDrawBuffer(fbo_, GL_NONE);
        glNamedFramebufferReadBuffer(fbo_, GL_NONE);
    }
    glNamedFramebufferTexture(fbo_, GL_DEPTH_ATTACHMENT, depth_.id(), 0);
    if (glCheckNamedFramebufferStatus(fbo_, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw gv::Error(gv::ErrorCode::GlError, "gvexample::Framebuffer " + std::to_string(width) + "x" +
                                                    std::to_string(height) + " is incomplete");
}

Framebuffer::~Framebuffer() {
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
}

Framebuffer::Framebuffer(Framebuffer&& o) noexcept { *this = std::move(o); }

Framebuffer& Framebuffer::operator=(Framebuffer&& o) noexcept {
    if (this != &o) {
        if (fbo_) glDeleteFramebuffers(1, &fbo_);
        fbo_ = std::exchange(o.fbo_, 0);
        color_ = std::move(o.color_);
        depth_ = std::move(o.depth_);
    }
    return *this;
}

void Framebuffer::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width(), height());
}

void Framebuffer::clear(const glm::vec4& color, float depth) const {
    glDepthMask(GL_TRUE);
    if (color_.id()) {
        glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glClearNamedFramebufferfv(fbo_, GL_COLOR, 0, &color.x);
    }
    glClearNamedFramebufferfv(fbo_, GL_DEPTH, 0, &depth);
}

gv::Image Framebuffer::readColor() const {
    glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    return gv::readTexture(color_);
}

std::vector<float> Framebuffer::readDepth() const { return gvexample::readDepth(depth_); }

std::vector<float> readDepth(const gv::gl::Texture& texture) {
    glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    const int w = texture.width(), h = texture.height();
    std::vector<float> depth(size_t(w) * size_t(h));
    const GLenum f = texture.desc().format;
    const bool depthFormat = f == GL_DEPTH_COMPONENT32F || f == GL_DEPTH_COMPONENT24 || f == GL_DEPTH_COMPONENT16 ||
                             f == GL_DEPTH_COMPONENT32;
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTextureImage(texture.id(), 0, depthFormat ? GL_DEPTH_COMPONENT : GL_RED, GL_FLOAT,
                      GLsizei(depth.size() * sizeof(float)), depth.data());
    gv::gl::checkGlError("gvexample::readDepth");
    flipRows(depth, w, h);
    return depth;
}

// [SECTION] scene renderer
struct SceneRenderer::Programs {
    gv::gl::Program mesh, composite;
};

SceneRenderer::SceneRenderer(const gv::gl::ShaderAssembler* assembler) : p_(std::make_unique<Programs>()) {
    const gv::gl::ShaderAssembler& a = assembler ? *assembler : defaultAssembler();
    p_->mesh = buildStages(a, "gl_scene_mesh", kMeshGlsl, {});
    p_->composite = buildStages(a, "gl_scene_composite", kCompositeGlsl, {});
    glCreateVertexArrays(1, &emptyVao_);
}

SceneRenderer::~SceneRenderer() {
    if (emptyVao_) glDeleteVertexArrays(1, &emptyVao_);
}

void SceneRenderer::drawLit(const Mesh& mesh, const glm::mat4& model, const Material& material,
                            const glm::mat4& clipFromWorld, const SceneLight& light) const {
    const gv::gl::Program& p = p_->mesh;
    p.use();
    const glm::mat4 clip = clipFromWorld * model;
    const glm::mat3 normal = glm::transpose(glm::inverse(glm::mat3(model)));
    const glm::vec3 l = glm::normalize(light.direction);
    glUniformMatrix4fv(p.uniform("u_clip_from_object"), 1, GL_FALSE, glm::value_ptr(clip));
    glUniformMatrix4fv(p.uniform("u_world_from_object"), 1, GL_FALSE, glm::value_ptr(model));
    glUniformMatrix3fv(p.uniform("u_normal_from_object"), 1, GL_FALSE, glm::value_ptr(normal));
    glUniform3fv(p.uniform("u_colour"), 1, &material.color.x);
    glUniform3fv(p.uniform("u_light_dir"), 1, &l.x);
    glUniform1f(p.uniform("u_ambient"), light.ambient);
    glUniform1f(p.uniform("u_checker"), material.checker);
    glUniform1i(p.uniform("u_unlit"), material.unlit ? 1 : 0);
    glUniform1i(p.uniform("u_peel"), 0);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    mesh.draw();
    glDisable(GL_CULL_FACE);
}

void SceneRenderer::drawDepth(const Mesh& mesh, const glm::mat4& model, const glm::mat4& clipFromWorld,
                              Faces faces, const gv::gl::Texture* peelAfter) const {
    const gv::gl::Program& p = p_->mesh;
    p.use();
    glUniform1i(p.uniform("u_peel"), peelAfter ? 1 : 0);
    if (peelAfter) {
        peelAfter->bindUnit(0);
        glUniform1i(p.uniform("u_peel_after"), 0);
    }
    const glm::mat4 clip = clipFromWorld * model;
    glUniformMatrix4fv(p.uniform("u_clip_from_object"), 1, GL_FALSE, glm::value_ptr(clip));
    glUniformMatrix4fv(p.uniform("u_world_from_object"), 1, GL_FALSE, glm::value_ptr(model));
    glUniform1i(p.uniform("u_unlit"), 1);
    glUniform1f(p.uniform("u_checker"), 0.0f);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glColorMaski(0, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    if (faces == Faces::Both) {
        glDisable(GL_CULL_FACE);
    } else {
        glEnable(GL_CULL_FACE);
        glCullFace(faces == Faces::Front ? GL_BACK : GL_FRONT);
    }
    mesh.draw();
    glDisable(GL_CULL_FACE);
    glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

void SceneRenderer::composite(const gv::gl::Texture& color, const gv::gl::Texture* depth, Composite mode) const {
    if (!depth && mode != Composite::Under)
        throw gv::Error(gv::ErrorCode::BadArgument, "SceneRenderer::composite: Over and DepthTested need a depth texture");
    const gv::gl::Program& p = p_->composite;
    p.use();
    // Inputs written by compute shaders (the library's renderer) are fetched as textures.
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
    color.bindUnit(12);
    if (depth) depth->bindUnit(13);
    glUniform1i(p.uniform("u_has_depth"), depth ? 1 : 0);
    glBindVertexArray(emptyVao_);
    glDisable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    switch (mode) {
    case Composite::Over:
        // Colour everywhere, no depth test (and so no depth write) ...
        glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        glDisable(GL_DEPTH_TEST);
        glUniform1i(p.uniform("u_discard_empty"), 1);
        glUniform1i(p.uniform("u_discard_far"), 0);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        // ... then the nearer depth, colour writes off.
        glColorMaski(0, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        glDepthMask(GL_TRUE);
        glUniform1i(p.uniform("u_discard_empty"), 0);
        glUniform1i(p.uniform("u_discard_far"), 1);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        break;
    case Composite::DepthTested:
        glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LEQUAL);
        glDepthMask(GL_TRUE);
        glUniform1i(p.uniform("u_discard_empty"), 1);
        glUniform1i(p.uniform("u_discard_far"), 0);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        break;
    case Composite::Under:
        glBlendFunc(GL_ONE_MINUS_DST_ALPHA, GL_ONE);
        glDisable(GL_DEPTH_TEST);
        glUniform1i(p.uniform("u_discard_empty"), 1);
        glUniform1i(p.uniform("u_discard_far"), 0);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        break;
    }
    glDisable(GL_BLEND);
    glDepthFunc(GL_LESS);
}

gv::Camera withModel(gv::Camera camera, const glm::mat4& model) {
    camera.model = model;
    return camera;
}

glm::vec3 treeLightDirection(const glm::mat4& model, const glm::vec3& worldDirection) {
    // RenderOptions::lightDirection is a tree-space direction that the renderer turns into the
    // world by the model (gv_world_from_tree) before lighting there: its inverse, normalised.
    return glm::normalize(glm::inverse(glm::mat3(model)) * worldDirection);
}

// [SECTION] depth layers
void accumulate(gv::FrameStats& a, const gv::FrameStats& b) {
    const bool first = a.rounds == 0;
    a.frame = b.frame;
    a.rounds += b.rounds;
    a.converged = first ? b.converged : a.converged && b.converged;
    a.requests += b.requests;
    a.served += b.served;
    a.subdivisions += b.subdivisions;
    a.loads += b.loads;
    a.starved += b.starved;
    a.deferred += b.deferred;
    a.overflowed += b.overflowed;
    a.cancelled += b.cancelled;
    a.tilesEvicted += b.tilesEvicted;
    a.slotsEvicted += b.slotsEvicted;
    a.nodesProduced += b.nodesProduced;
    a.bricksProduced += b.bricksProduced;
    a.bricksConstant += b.bricksConstant;
    a.bytesUploaded += b.bytesUploaded;
    a.lastRequests += b.lastRequests;
    a.raysTruncated += b.raysTruncated;
    a.raysMade = a.raysMade || b.raysMade;  // a frame of several passes made rays if one of them did
    a.tilesUsed = b.tilesUsed;
    a.slotsUsed = b.slotsUsed;
    a.renderMs += b.renderMs;
    a.productionMs += b.productionMs;
    a.totalMs += b.totalMs;
    a.planMs += b.planMs;
    a.renderGpuMs += b.renderGpuMs;
    a.productionGpuMs += b.productionGpuMs;
}

gv::FrameStats renderDepthLayers(gv::Volume& volume, const gv::Camera& camera, gv::RenderTarget& scratch,
                                 const std::vector<const gv::gl::Texture*>& layers,
                                 const std::vector<gv::TransferFunction>& tfs, const gv::RenderOptions& options,
                                 const SceneRenderer& renderer, const Framebuffer& out) {
    if (layers.size() != tfs.size() + 1)
        throw gv::Error(gv::ErrorCode::BadArgument, "renderDepthLayers: " + std::to_string(layers.size()) +
                                                        " layers bound " + std::to_string(layers.size() - 1) +
                                                        " intervals, but " + std::to_string(tfs.size()) +
                                                        " transfer functions were given (one per interval)");
    out.bind();
    out.clear(glm::vec4(0.0f));
    gv::FrameStats total;
    for (size_t k = 0; k < tfs.size(); ++k) {
        volume.setTransferFunction(tfs[k]);
        gv::RenderOptions o = options;
        o.inputNearDepth = layers[k];
        o.inputDepth = layers[k + 1];
        accumulate(total, volume.renderFrame(camera, scratch, o));
        out.bind();
        renderer.composite(scratch.color, nullptr, Composite::Under);
    }
    return total;
}

// [SECTION] proxy volume
namespace {

// std430 twin of GvxProxyInstance (gl_scene_proxy.glsl).
struct GpuProxyInstance {
    glm::mat4 clipFromMesh, treeFromNdc, clipFromTree, boxFromTree, worldFromTree;
    glm::vec4 params;
};
static_assert(sizeof(GpuProxyInstance) == 5 * 64 + 16, "GvxProxyInstance is std430: 5 mat4 + vec4");

GpuProxyInstance proxyMatrices(const glm::mat4& clipFromWorld, const glm::mat4& volumeModel, const glm::mat4& boxModel,
                               const glm::vec4& params) {
    GpuProxyInstance g;
    g.clipFromTree = clipFromWorld * volumeModel;
    g.treeFromNdc = glm::inverse(g.clipFromTree);
    g.clipFromMesh = clipFromWorld * boxModel * glm::translate(glm::mat4(1.0f), glm::vec3(0.5f));
    g.boxFromTree = glm::inverse(boxModel) * volumeModel;
    g.worldFromTree = volumeModel;
    g.params = params;
    return g;
}

} // namespace

ProxyVolumeProgram::ProxyVolumeProgram(const gv::Volume& volume, bool feedback, const gv::gl::ShaderAssembler* assembler)
    : ProxyVolumeProgram(volume, ProxyProgramDesc{feedback, {}, assembler}) {}

ProxyVolumeProgram::ProxyVolumeProgram(const gv::Volume& volume, const ProxyProgramDesc& desc)
    : box_(std::make_unique<Mesh>(cubeMesh())) {
    gv::gl::Defines defines = volume.glslDefines();
    if (!desc.feedback) defines.emplace_back("GV_NO_FEEDBACK", "1");
    if (!desc.shadeHookGlsl.empty()) defines.emplace_back("GV_CUSTOM_SHADE", "1");
    defines.emplace_back("GVX_BINDING_INSTANCES", std::to_string(kProxyInstanceBinding));
    assembler_ = std::make_unique<gv::gl::ShaderAssembler>(desc.assembler ? *desc.assembler : defaultAssembler());
    assembler_->addVirtualFile("gvx_proxy_hook.glsl", desc.shadeHookGlsl);
    program_ = buildStages(*assembler_, "gl_scene_proxy", kProxyGlsl, defines);
    defines_ = defines;
}

ProxyVolumeProgram::~ProxyVolumeProgram() = default;

void ProxyVolumeProgram::setDrawState() const {
    // Back faces: one fragment per covered pixel, also with the camera inside the box.
    glEnable(GL_CULL_FACE);
    glCullFace(GL_FRONT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_TRUE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

void ProxyVolumeProgram::resetDrawState() const {
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glDepthFunc(GL_LESS);
}

void ProxyVolumeProgram::draw(const gv::Camera& camera, const glm::mat4& boxModel, int width, int height,
                              const glm::vec4& params) const {
    const GpuProxyInstance g = proxyMatrices(clipFromWorld(camera), camera.model, boxModel, params);
    program_.use();
    glUniformMatrix4fv(program_.uniform("u_clip_from_mesh"), 1, GL_FALSE, glm::value_ptr(g.clipFromMesh));
    glUniformMatrix4fv(program_.uniform("u_tree_from_ndc"), 1, GL_FALSE, glm::value_ptr(g.treeFromNdc));
    glUniformMatrix4fv(program_.uniform("u_clip_from_tree"), 1, GL_FALSE, glm::value_ptr(g.clipFromTree));
    glUniformMatrix4fv(program_.uniform("u_box_from_tree"), 1, GL_FALSE, glm::value_ptr(g.boxFromTree));
    glUniformMatrix4fv(program_.uniform("u_world_from_tree"), 1, GL_FALSE, glm::value_ptr(g.worldFromTree));
    glUniform4fv(program_.uniform("u_instance_params"), 1, glm::value_ptr(g.params));
    glUniform2f(program_.uniform("u_inv_viewport"), 1.0f / float(width), 1.0f / float(height));
    setDrawState();
    box_->draw();
    resetDrawState();
}

void ProxyVolumeProgram::drawInstances(const gv::Camera& camera, const std::vector<ProxyInstance>& instances, int width,
                                       int height) const {
    if (instances.empty()) return;
    // Far to near: the eye is the view matrix's inverse translation.
    const glm::vec3 eye = glm::vec3(glm::inverse(camera.view)[3]);
    std::vector<std::pair<float, size_t>> order(instances.size());
    for (size_t i = 0; i < instances.size(); ++i) {
        const glm::vec3 centre = glm::vec3(instances[i].boxModel * glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
        order[i] = {glm::length(centre - eye), i};
    }
    std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<GpuProxyInstance> gpu;
    gpu.reserve(instances.size());
    const glm::mat4 cfw = clipFromWorld(camera);
    for (const auto& [distance, i] : order) {
        (void)distance;
        gpu.push_back(proxyMatrices(cfw, instances[i].volumeModel, instances[i].boxModel, instances[i].params));
    }
    const size_t bytes = gpu.size() * sizeof(GpuProxyInstance);
    if (instanceCapacity_ < bytes) {
        gv::gl::BufferDesc desc;
        desc.bytes = bytes;
        desc.label = "gl-scene-proxy-instances";
        instanceBuffer_ = gv::gl::Buffer(desc);
        instanceCapacity_ = bytes;
    }
    instanceBuffer_.upload(0, bytes, gpu.data());
    instanceBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, kProxyInstanceBinding);
    if (!instanced_.id()) {  // compiled on first use: most users draw single boxes
        gv::gl::Defines defines = defines_;
        defines.emplace_back("GVX_INSTANCED", "1");
        instanced_ = buildStages(*assembler_, "gl_scene_proxy", kProxyGlsl, defines);
    }
    instanced_.use();
    glUniform2f(instanced_.uniform("u_inv_viewport"), 1.0f / float(width), 1.0f / float(height));
    setDrawState();
    box_->drawInstanced(GLsizei(gpu.size()));
    resetDrawState();
}

gv::FrameStats feedbackRounds(gv::Volume& volume, const gv::Camera& camera, int width, int height,
                              const gv::RenderOptions& options, const std::function<void()>& pass) {
    const uint32_t rounds = options.mode == gv::RenderMode::Quality ? std::max(1u, options.maxQualityRounds) : 1u;
    gv::FrameStats total;
    for (uint32_t r = 0; r < rounds; ++r) {
        volume.beginFrame(camera, width, height, options);
        pass();
        const gv::FrameStats s = volume.endFrame();
        accumulate(total, s);
        total.converged = s.converged;  // rounds of one frame: the last one decides
        if (s.converged) break;
    }
    return total;
}

gv::FrameStats drawFeedbackRounds(gv::Volume& volume, const gv::Camera& camera, const Framebuffer& target,
                                  const gv::RenderOptions& options, const std::function<void()>& draw) {
    return feedbackRounds(volume, camera, target.width(), target.height(), options, [&] {
        target.bind();
        target.clear(glm::vec4(0.0f));
        draw();
    });
}

} // namespace gvexample
