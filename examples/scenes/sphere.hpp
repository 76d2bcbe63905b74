// The "simple sphere" of the seed (§3.3, §4): a signed-distance sphere with anti-aliased
// coverage, colour and normal stored per voxel. One definition, two producers — on the GPU
// (examples/01) and on CPU threads (examples/02) — so they can be compared voxel for voxel.
#pragma once

#include <gv/producer.hpp>

#include <glm/glm.hpp>

namespace gvexample {

struct SphereParams {
    glm::vec3 centre{0.5f};          // tree space
    float radius = 0.4f;
    glm::vec3 colour{0.95f, 0.62f, 0.28f};
    // Coverage = clamp(rampOffset - sdf / voxel): a one-voxel ramp placed a quarter voxel inside the
    // surface. Grazing rays integrate the ramp over a long path, which moves a centred ramp's
    // silhouette outwards; measured against the analytic sphere (128^2, tests/gl/test_sphere.cpp)
    // the total coverage is +3.1 % with offset 0.5 and -0.5 % with -0.25 (PSNR 26 vs 41 dB).
    float rampOffset = -0.25f;
};

// Coverage of a voxel of side `voxelSize` centred at signed distance `sdf`: a one-voxel ramp.
float sphereCoverage(float sdf, float voxelSize, float rampOffset);

class SphereGpuProducer final : public gv::GpuProducer {
public:
    explicit SphereGpuProducer(SphereParams p = {}) : p_(p) {}
    std::string name() const override { return "sphere (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;

private:
    SphereParams p_;
};

class SphereCpuProducer final : public gv::CpuProducer {
public:
    explicit SphereCpuProducer(SphereParams p = {}) : p_(p) {}
    std::string name() const override { return "sphere (CPU)"; }
    gv::NodeAnswer classify(const gv::NodeBox& box) const override;
    gv::BrickResult produceBrick(const gv::NodeBox& box, gv::BrickVoxels& voxels) const override;

private:
    SphereParams p_;
};

} // namespace gvexample
