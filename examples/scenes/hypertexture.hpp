// A fuzzy hypertexture (Perlin & Hoffert's idea, seed §5): a sphere whose density is displaced by
// fractal value noise, semi-transparent, so rays cross many samples before they saturate.
// GPU producer (hypertexture.glsl) and the same density in C++ (for baselines built on the CPU).
#pragma once

#include <gv/producer.hpp>

#include <glm/glm.hpp>

namespace gvexample {

struct HypertextureParams {
    glm::vec3 centre{0.5f};
    float radius = 0.32f;        // where the undisplaced density falls to 0
    float shell = 0.12f;         // width of the density ramp and of the noise displacement
    float extinction = 60.0f;    // per tree unit at full density: alpha over L = 1 - exp(-k d L)
    glm::vec3 colour{0.55f, 0.75f, 0.95f};
};

// Density in [0,1] at tree-space point p; the same arithmetic as hypertexture.glsl.
float hypertextureDensity(const HypertextureParams& h, const glm::vec3& p);
// Opacity of one voxel of side `voxelSize` at p (what producers store in channel 0's alpha).
float hypertextureVoxelAlpha(const HypertextureParams& h, const glm::vec3& p, float voxelSize);

class HypertextureGpuProducer final : public gv::GpuProducer {
public:
    explicit HypertextureGpuProducer(HypertextureParams p = {}) : p_(p) {}
    std::string name() const override { return "fuzzy hypertexture (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;
    const HypertextureParams& params() const { return p_; }

private:
    HypertextureParams p_;
};

} // namespace gvexample
