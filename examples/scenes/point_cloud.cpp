#include "point_cloud.hpp"

#include "gl_scene.hpp"

#include <gv/error.hpp>
#include <gv/producer.hpp>

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <string>

namespace gvexample {

namespace {

const char* kPointCloudGlsl =
#include "point_cloud.glsl.inc"
    ;


gv::gl::Program compute(const char* name, const char* define) {
    return gv::gl::buildComputeProgram(defaultAssembler().assembleText(name, kPointCloudGlsl, {{define, "1"}}));
}

struct GpuChunk {
    glm::vec4 boxMin, boxMax;  // w: first / count as uint bits
};

float uintBits(uint32_t u) {
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

}  // namespace

PointCloud::PointCloud(const PointCloudParams& params) : params_(params) {
    if (params.points == 0 || params.clusters == 0 || params.grid == 0 || params.grid > 256)
        throw gv::Error(gv::ErrorCode::BadArgument, "PointCloud: points and clusters must be at least 1, grid in [1, 256]");
    // Foliage: clusters of points (Gaussian blobs of a few centimetres) in a ring around the voxel
    // sphere, greens and yellows, each point semi-transparent.
    std::mt19937 rng(params.seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::normal_distribution<float> n(0.0f, 1.0f);
    struct Cluster { glm::vec3 centre; float radius; glm::vec3 colour; };
    std::vector<Cluster> clusters(params.clusters);
    for (Cluster& c : clusters) {
        const float a = 6.2831853f * u(rng);
        const float r = std::sqrt(glm::mix(params.ringInner * params.ringInner, params.ringOuter * params.ringOuter, u(rng)));
        c.centre = glm::vec3(r * std::cos(a), params.height * (2.0f * u(rng) - 1.0f), r * std::sin(a));
        c.radius = 0.02f + 0.04f * u(rng);
        c.colour = glm::mix(glm::vec3(0.18f, 0.45f, 0.12f), glm::vec3(0.75f, 0.72f, 0.2f), u(rng));
    }
    std::vector<glm::vec4> points(params.points);
    std::vector<uint32_t> cell(params.points);
    const glm::vec3 boxMin(-params.ringOuter - 0.3f, -params.height - 0.3f, -params.ringOuter - 0.3f);
    const glm::vec3 boxMax = -boxMin;
    const glm::vec3 extent = boxMax - boxMin;
    const uint32_t g = params.grid;
    for (uint32_t i = 0; i < params.points; ++i) {
        const Cluster& c = clusters[i % params.clusters];
        const glm::vec3 p = glm::clamp(c.centre + c.radius * glm::vec3(n(rng), n(rng), n(rng)), boxMin, boxMax);
        const glm::vec3 shade = c.colour * (0.8f + 0.4f * u(rng));
        points[i] = glm::vec4(p, uintBits(gv::packUnorm4x8(glm::vec4(glm::min(shade, glm::vec3(1.0f)), params.alpha))));
        const glm::uvec3 q = glm::min(glm::uvec3((p - boxMin) / extent * float(g)), glm::uvec3(g - 1));
        cell[i] = q.x + g * (q.y + g * q.z);
    }
    // Counting sort into cells: each chunk a contiguous range of the vertex buffer.
    std::vector<uint32_t> start(size_t(g) * g * g + 1, 0);
    for (uint32_t c : cell) ++start[c + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    positions_.resize(points.size());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (uint32_t i = 0; i < params.points; ++i) positions_[fill[cell[i]]++] = points[i];
    std::vector<GpuChunk> chunks;
    for (size_t c = 0; c + 1 < start.size(); ++c) {
        if (start[c] == start[c + 1]) continue;
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (uint32_t i = start[c]; i < start[c + 1]; ++i) {
            lo = glm::min(lo, glm::vec3(positions_[i]));
            hi = glm::max(hi, glm::vec3(positions_[i]));
        }
        chunks.push_back({glm::vec4(lo, uintBits(start[c])), glm::vec4(hi, uintBits(start[c + 1] - start[c]))});
    }
    chunkCount_ = uint32_t(chunks.size());
    pairCount_ = 1;
    while (pairCount_ < chunkCount_) pairCount_ *= 2;

    vertices_ = gv::gl::Buffer({positions_.size() * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, positions_.data(), false, "points"});
    chunks_ = gv::gl::Buffer({chunks.size() * sizeof(GpuChunk), gv::gl::BufferMapping::None, false, chunks.data(), false, "point-chunks"});
    pairs_ = gv::gl::Buffer({size_t(pairCount_) * 8, gv::gl::BufferMapping::None, false, nullptr, true, "point-chunk-keys"});
    commands_ = gv::gl::Buffer({size_t(chunkCount_) * 16, gv::gl::BufferMapping::None, false, nullptr, true, "point-draws"});
    counts_ = gv::gl::Buffer({8, gv::gl::BufferMapping::None, false, nullptr, true, "point-counts"});

    hizProgram_ = compute("point_cloud_hiz.comp", "PC_HIZ");
    cullProgram_ = compute("point_cloud_cull.comp", "PC_CULL");
    sortProgram_ = compute("point_cloud_sort.comp", "PC_SORT");
    emitProgram_ = compute("point_cloud_emit.comp", "PC_EMIT");
    drawProgram_ = buildStages(defaultAssembler(), "point_cloud", kPointCloudGlsl, {});
    glCreateVertexArrays(1, &vao_);
    glVertexArrayVertexBuffer(vao_, 0, vertices_.id(), 0, sizeof(glm::vec4));
    glEnableVertexArrayAttrib(vao_, 0);
    glVertexArrayAttribFormat(vao_, 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao_, 0, 0);
    glEnableVertexArrayAttrib(vao_, 1);
    glVertexArrayAttribFormat(vao_, 1, 4, GL_UNSIGNED_BYTE, GL_TRUE, 12);
    glVertexArrayAttribBinding(vao_, 1, 0);
    glGenQueries(1, &timer_);
}

PointCloud::~PointCloud() {
    if (vao_) glDeleteVertexArrays(1, &vao_);
    if (timer_) glDeleteQueries(1, &timer_);
}

CullStats PointCloud::cull(const gv::Camera& camera, const gv::gl::Texture& voxelDepth, bool occlusion) {
    const int w = voxelDepth.width(), h = voxelDepth.height();
    if (w != hizWidth_ || h != hizHeight_) {
        hizLevels_ = 1;
        while ((std::max(w, h) >> hizLevels_) > 0) ++hizLevels_;
        hiz_ = gv::gl::Texture({GL_TEXTURE_2D, GL_R32F, w, h, 1, hizLevels_, GL_NEAREST, "point-hiz"});
        hizWidth_ = w;
        hizHeight_ = h;
    }
    glBeginQuery(GL_TIME_ELAPSED, timer_);
    // The pyramid: level 0 is the cone pass's depth, each level the max of 2 x 2 of the one below.
    glCopyImageSubData(voxelDepth.id(), GL_TEXTURE_2D, 0, 0, 0, 0, hiz_.id(), GL_TEXTURE_2D, 0, 0, 0, 0, w, h, 1);
    hizProgram_.use();
    for (int level = 1; level < hizLevels_; ++level) {
        glBindImageTexture(0, hiz_.id(), level - 1, GL_FALSE, 0, GL_READ_ONLY, GL_R32F);
        glBindImageTexture(1, hiz_.id(), level, GL_FALSE, 0, GL_WRITE_ONLY, GL_R32F);
        const int lw = std::max(w >> level, 1), lh = std::max(h >> level, 1);
        glDispatchCompute(GLuint((lw + 7) / 8), GLuint((lh + 7) / 8), 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
    }
    counts_.clearToZero();
    const uint32_t largest = 0xFFFFFFFFu;  // the key that sorts last: the padding past the kept chunks
    glClearNamedBufferData(pairs_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &largest);
    const glm::mat4 clipFromWorld = camera.projection * camera.view;
    const glm::vec3 eye(glm::inverse(camera.view)[3]);
    cullProgram_.use();
    glUniformMatrix4fv(cullProgram_.uniform("u_clip_from_world"), 1, GL_FALSE, glm::value_ptr(clipFromWorld));
    glUniform3fv(cullProgram_.uniform("u_eye"), 1, &eye.x);
    glUniform2f(cullProgram_.uniform("u_viewport"), float(w), float(h));
    glUniform1i(cullProgram_.uniform("u_hiz_levels"), hizLevels_);
    glUniform1i(cullProgram_.uniform("u_occlusion"), occlusion ? 1 : 0);
    glUniform1ui(cullProgram_.uniform("u_chunk_count"), chunkCount_);
    glUniform1i(cullProgram_.uniform("u_hiz"), 12);
    hiz_.bindUnit(12);
    chunks_.bindBase(GL_SHADER_STORAGE_BUFFER, 0);
    pairs_.bindBase(GL_SHADER_STORAGE_BUFFER, 1);
    counts_.bindBase(GL_SHADER_STORAGE_BUFFER, 2);
    glDispatchCompute((chunkCount_ + 63) / 64, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    // How many were kept (two words read back): the sort and the draw cover those alone.
    uint32_t counts[2] = {0, 0};
    counts_.download(0, sizeof counts, counts);
    kept_ = counts[0];
    uint32_t size = 1;
    while (size < kept_) size *= 2;
    // Bitonic sort of the kept (key, chunk) pairs: back to front.
    sortProgram_.use();
    const GLint k = sortProgram_.uniform("u_k"), j = sortProgram_.uniform("u_j");
    glUniform1ui(sortProgram_.uniform("u_size"), size);
    for (uint32_t block = 2; block <= size; block *= 2)
        for (uint32_t stride = block / 2; stride > 0; stride /= 2) {
            glUniform1ui(k, block);
            glUniform1ui(j, stride);
            glDispatchCompute((size + 63) / 64, 1, 1);
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        }
    emitProgram_.use();
    glUniform1ui(emitProgram_.uniform("u_chunk_count"), kept_);
    commands_.bindBase(GL_SHADER_STORAGE_BUFFER, 2);
    glDispatchCompute((kept_ + 63) / 64, 1, 1);
    glMemoryBarrier(GL_COMMAND_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    glEndQuery(GL_TIME_ELAPSED);
    GLuint64 ns = 0;
    glGetQueryObjectui64v(timer_, GL_QUERY_RESULT, &ns);
    CullStats s;
    s.chunks = chunkCount_;
    s.chunksDrawn = counts[0];
    s.pointsDrawn = counts[1];
    s.gpuMs = double(ns) * 1e-6;
    return s;
}

void PointCloud::drawState(const gv::Camera& camera, float pointSize) const {
    drawProgram_.use();
    const glm::mat4 clipFromWorld = camera.projection * camera.view;
    glUniformMatrix4fv(drawProgram_.uniform("u_clip_from_world"), 1, GL_FALSE, glm::value_ptr(clipFromWorld));
    glUniform1f(drawProgram_.uniform("u_point_size"), pointSize);
    glEnable(GL_PROGRAM_POINT_SIZE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_FALSE);  // semi-transparent: tested against the voxels, not against each other
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glBindVertexArray(vao_);
}

void PointCloud::drawCulled(const gv::Camera& camera, float pointSize) const {
    drawState(camera, pointSize);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, commands_.id());
    if (kept_ > 0) glMultiDrawArraysIndirect(GL_POINTS, nullptr, GLsizei(kept_), 0);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glDisable(GL_PROGRAM_POINT_SIZE);
}

void PointCloud::drawAll(const gv::Camera& camera, float pointSize) const {
    drawState(camera, pointSize);
    glDrawArrays(GL_POINTS, 0, GLsizei(positions_.size()));
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glDisable(GL_PROGRAM_POINT_SIZE);
}

void PointCloud::drawSorted(const gv::Camera& camera, float pointSize) {
    const glm::vec3 eye(glm::inverse(camera.view)[3]);
    std::vector<float> distance(positions_.size());
    for (size_t i = 0; i < positions_.size(); ++i) distance[i] = glm::length(glm::vec3(positions_[i]) - eye);
    std::vector<uint32_t> order(positions_.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return distance[a] > distance[b] || (distance[a] == distance[b] && a < b); });
    sortedIndices_ = gv::gl::Buffer({order.size() * 4, gv::gl::BufferMapping::None, false, order.data(), false, "points-sorted"});
    drawState(camera, pointSize);
    glVertexArrayElementBuffer(vao_, sortedIndices_.id());
    glDrawElements(GL_POINTS, GLsizei(order.size()), GL_UNSIGNED_INT, nullptr);
    glVertexArrayElementBuffer(vao_, 0);
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glDisable(GL_PROGRAM_POINT_SIZE);
}

uint64_t PointCloud::countVisible(const gv::Camera& camera, const std::vector<float>& windowDepth, int width, int height) const {
    const glm::mat4 clipFromWorld = camera.projection * camera.view;
    uint64_t visible = 0;
    for (const glm::vec4& p : positions_) {
        const glm::vec4 clip = clipFromWorld * glm::vec4(glm::vec3(p), 1.0f);
        if (clip.w <= 0.0f) continue;
        const glm::vec3 ndc = glm::vec3(clip) / clip.w;
        if (glm::any(glm::greaterThan(glm::abs(ndc), glm::vec3(1.0f)))) continue;
        const int x = std::min(int((ndc.x * 0.5f + 0.5f) * float(width)), width - 1);
        const int y = std::min(int((ndc.y * 0.5f + 0.5f) * float(height)), height - 1);
        visible += ndc.z * 0.5f + 0.5f < windowDepth[size_t(height - 1 - y) * size_t(width) + size_t(x)];
    }
    return visible;
}

} // namespace gvexample
