// A scalar field for transfer functions (examples/08-proxy-geometry, tests/gl/test_interop.cpp):
// an R16F density that is 1 at the centre and falls linearly to 0 at `radius`, optionally
// displaced by Perlin fbm (gv/noise.glsl) so that rotations show. Colour comes only from the
// renderer's transfer function (gv::ShadingDesc::transferFunction), so one produced volume can be
// drawn with several LUTs (clip layers) without producing a brick again.
#pragma once

#include <gv/producer.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

namespace gvexample {

struct DensityBallParams {
    glm::vec3 centre{0.5f};   // tree space
    float radius = 0.4f;      // density 0 at this distance (without noise)
    float noise = 0.0f;       // fbm amplitude added to the density (0 = a plain linear ball)
    float frequency = 3.0f;   // fbm octave 0, per tree unit
    int octaves = 3;
};

// The density at tree-space point p (the GLSL's arithmetic, with gv::noise::fbm).
float densityBallDensity(const DensityBallParams& params, const glm::vec3& p);

// The tree this producer needs: one R16F channel, transfer-function shading, gradient normals
// (or none: `lit` false).
gv::VolumeDesc densityBallTree(gv::VolumeDesc base, bool lit = true);

class DensityBallGpuProducer final : public gv::GpuProducer {
public:
    explicit DensityBallGpuProducer(DensityBallParams p = {}) : p_(p) {}
    std::string name() const override { return "density ball (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;
    const DensityBallParams& params() const { return p_; }

private:
    DensityBallParams p_;
};

} // namespace gvexample
