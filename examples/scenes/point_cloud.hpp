// Visibility-driven culling and sorting of a large point set (examples/21-vbo-culling; seed
// §8.3.2): "foliage" points in a vertex buffer stored chunk by chunk (the cells of a grid); after
// the voxel scene's cone pass, a compute pass keeps the chunks in the frustum that its depth does
// not hide, sorts them back to front and writes the indirect draw list; the semi-transparent
// points are then blended in that order. The passes are in point_cloud.glsl.
#pragma once

#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace gvexample {

struct PointCloudParams {
    uint32_t points = 10u << 20;        // 10 485 760
    uint32_t clusters = 700;            // "leaves" clouds: Gaussian blobs, in a ring around the sphere
    uint32_t grid = 128;                // chunk cells per axis over the points. box
    float alpha = 0.35f;                // each point's opacity
    float ringInner = 0.95f, ringOuter = 2.0f;  // world radii of the ring (the voxel sphere's is 0.8)
    float height = 0.9f;                // the ring spans y in [-height, height]
    uint32_t seed = 3;
};

struct CullStats {
    uint32_t chunks = 0, chunksDrawn = 0;
    uint64_t pointsDrawn = 0;
    double gpuMs = 0.0;                 // the pyramid, cull, sort and emit passes (GL_TIME_ELAPSED; 0 where none)
};

class PointCloud {
public:
    // Generates the points on the CPU and uploads them chunk by chunk. Needs a current context.
    explicit PointCloud(const PointCloudParams& params);
    ~PointCloud();
    PointCloud(const PointCloud&) = delete;
    PointCloud& operator=(const PointCloud&) = delete;

    // The cone pass's depth (a RenderTarget's R32F window depth, width x height) -> the draw list.
    // `occlusion` false keeps every chunk in the frustum. Reads back two counters.
    CullStats cull(const gv::Camera& camera, const gv::gl::Texture& voxelDepth, bool occlusion = true);
    // Into the bound framebuffer, blended over it and depth-tested against it (no depth writes):
    // the chunks the last cull kept, back to front; every point in stored order; every point
    // sorted back to front on the CPU (the reference).
    void drawCulled(const gv::Camera& camera, float pointSize) const;
    void drawAll(const gv::Camera& camera, float pointSize) const;
    void drawSorted(const gv::Camera& camera, float pointSize);

    // Points a draw of every point would show: in the frustum and in front of the voxels' depth
    // at their pixel (`windowDepth` as gvexample::readDepth gives it: row 0 at the top).
    uint64_t countVisible(const gv::Camera& camera, const std::vector<float>& windowDepth, int width, int height) const;

    uint32_t pointCount() const { return uint32_t(positions_.size()); }
    uint32_t chunkCount() const { return chunkCount_; }
    const std::vector<glm::vec4>& points() const { return positions_; }  // xyz, w: colour bits

private:
    void drawState(const gv::Camera& camera, float pointSize) const;
    PointCloudParams params_;
    std::vector<glm::vec4> positions_;
    uint32_t chunkCount_ = 0, pairCount_ = 0, kept_ = 0;  // kept_: chunks the last cull kept (draws)
    gv::gl::Buffer vertices_, chunks_, pairs_, commands_, counts_, sortedIndices_;
    gv::gl::Texture hiz_;
    int hizLevels_ = 0, hizWidth_ = 0, hizHeight_ = 0;
    gv::gl::Program hizProgram_, cullProgram_, sortProgram_, emitProgram_, drawProgram_;
    GLuint vao_ = 0, timer_ = 0;
};

} // namespace gvexample
