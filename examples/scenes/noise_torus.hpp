// The noise torus of the seed's collision demo (examples/20-collision): a GPU producer whose
// field has a C++ twin, so that what the particles collide with can be checked on the CPU.
#pragma once

#include <gv/producer.hpp>

#include <glm/glm.hpp>

namespace gvexample {

struct NoiseTorusParams {
    glm::vec3 centre{0.5f};       // tree space; the ring lies in the xz plane
    float ring = 0.28f;           // ring (major) radius
    float tube = 0.10f;           // tube (minor) radius of the undisplaced torus
    float amplitude = 0.035f;     // noise displacement of the surface, tree units
    float frequency = 7.0f;       // octave 0 per tree unit
    int octaves = 5;              // of the finest levels (noise_torus.glsl: band limit)
    glm::vec3 colour{0.72f, 0.58f, 0.42f};
};

// Octaves a level with voxels of side `voxelSize` uses (wavelength >= two voxels).
int noiseTorusOctavesAt(const NoiseTorusParams& t, float voxelSize);
// The field D(p) (> 0 inside the solid; about a distance near the surface) with `octaves`.
float noiseTorusField(const NoiseTorusParams& t, const glm::vec3& p, int octaves);

class NoiseTorusGpuProducer final : public gv::GpuProducer {
public:
    explicit NoiseTorusGpuProducer(NoiseTorusParams p = {}) : p_(p) {}
    std::string name() const override { return "noise torus (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;
    const NoiseTorusParams& params() const { return p_; }

private:
    NoiseTorusParams p_;
};

} // namespace gvexample
