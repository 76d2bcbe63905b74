// Animation at rendering time (seed §9.1.4-5; examples/25-time-series): bricks that stay while
// what the renderer makes of them changes with time, so nothing is produced while they play.
//   FanProducer        the seed's animated fan: indexed voxels coloured through a transfer
//                      function that fanColours rotates every frame (colour-map cycling)
//   FlipBookProducer   a moving ball stored at three moments, one per colour component of an
//                      RGBA8 voxel (alpha: their union); the renderer hook blends the two
//                      moments around the time
#pragma once

#include <gv/producer.hpp>
#include <gv/shading.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <memory>

namespace gvexample {

struct FanParams {
    glm::vec3 centre{0.5f};
    float radius = 0.42f, thickness = 0.05f;
    float blades = 5.0f;
};

class FanProducer final : public gv::GpuProducer {
public:
    explicit FanProducer(FanParams p = {}) : p_(p) {}
    std::string name() const override { return "animated fan (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;

private:
    FanParams p_;
};

// The fan's tree: one RGBA8 channel (index in red, coverage in alpha) and the hook that colours
// the index through the transfer function.
gv::VolumeDesc fanTree(gv::VolumeDesc desc);
// The colour map at `phase` (one period = 1): a hue wheel over the index, turned by `phase`.
// Uploaded every frame (Volume::setTransferFunction): the colours flow round the fan.
gv::TransferFunction fanColours(float phase);

struct FlipBookParams {
    glm::vec3 centre{0.3f, 0.5f, 0.5f};      // the ball at moment 0
    glm::vec3 step{0.2f, 0.0f, 0.0f};        // its displacement per moment
    float radius = 0.14f;
    glm::vec3 colour{0.95f, 0.7f, 0.3f};
    int only = -1;                           // >= 0: a still of that moment in every component (tests)
};

class FlipBookProducer final : public gv::GpuProducer {
public:
    explicit FlipBookProducer(FlipBookParams p = {}) : p_(p) {}
    std::string name() const override { return "flip-book ball (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;

private:
    FlipBookParams p_;
};

// The flip-book's tree (one RGBA8 channel: three moments and their union) and its renderer
// hook; `time` (in moments, 0..2) is read by the hook at every frame.
gv::VolumeDesc flipBookTree(gv::VolumeDesc desc, const FlipBookParams& params, std::shared_ptr<float> time);

} // namespace gvexample
