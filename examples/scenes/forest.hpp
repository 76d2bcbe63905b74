// The scene of examples/09-instancing (docs/tutorials/09-instancing.md), shared with
// tests/gl/test_interop.cpp: two different objects, a tree and a rock, produced into one
// GigaVoxels tree (forest.glsl) and drawn as many instances of proxy boxes with per-instance
// shading (forest_shade.glsl) in one instanced draw (gvexample::ProxyVolumeProgram).
//
// One cache for everything: every instance of either object reads and feeds the same node and
// brick pools, and rays of each instance ask for the level their own footprint needs. So a
// hundred trees at one distance cost the bricks of one tree, and trees and rocks compete for
// one LRU cache (the most recently seen win).
#pragma once

#include "gl_scene.hpp"

#include <gv/producer.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace gvexample {

enum class ForestObject { Tree, Rock };

struct ForestParams {
    float crownAmplitude = 0.025f;  // fbm displacement of the crown, tree units
    float crownFrequency = 14.0f;   // octave 0 per tree unit
    float rockAmplitude = 0.035f;
    float rockFrequency = 8.0f;
    int octaves = 5;                // of the finest levels (band-limited per level, as 04)
    float ramp = 0.5f;              // coverage = clamp(ramp - d / voxel, 0, 1)
};

// The tree-space cell an object lives in, as a box model [0,1]^3 -> tree space.
glm::mat4 forestCell(ForestObject object);
// The tree-space point an object stands on (the middle of its base).
glm::vec3 forestBase(ForestObject object);

// Per-instance look (gvx_instance_params of forest_shade.glsl).
struct ForestLook {
    float season = 0.0f;      // 0 summer .. 1 autumn
    float brightness = 1.0f;
    float hue = 0.5f;         // autumn colour: 0 yellow .. 1 red
    glm::vec4 params() const { return {season, brightness, hue, 0.0f}; }
};

// An instance of `object` standing at world point `base`, turned by `yaw` radians about +y,
// one tree-space unit scaled to `height` world units (uniform scale: the shade hook's world-space
// normals need it). The proxy box is the object's cell, so the other object never shows.
ProxyInstance forestInstance(ForestObject object, const glm::vec3& base, float yaw, float height,
                             const ForestLook& look = {});
// The example's forest: `count` instances on a jittered grid over the world square
// [-extent, extent]^2 of the ground y = 0, one in four a rock, random turns, sizes and looks
// from `seed` (deterministic).
std::vector<ProxyInstance> forestLayout(int count, float extent, uint32_t seed = 1);
// A columns x rows grid of trees at the same `distance` from `eye`, spaced by `spacingDeg`
// around the direction `forward` (unit), each turned so that the eye sees it from the same side
// as the middle one: every instance needs the same bricks (the "100 instances cost one" check).
std::vector<ProxyInstance> forestFacingGrid(const glm::vec3& eye, const glm::vec3& forward, int columns, int rows,
                                            float spacingDeg, float distance, float height,
                                            const ForestLook& look = {});

// The tree the producer needs: RGBA8 premultiplied colour, renderer gradient normals.
gv::VolumeDesc forestTree(gv::VolumeDesc base);
// forest_shade.glsl, for ProxyProgramDesc::shadeHookGlsl.
std::string forestShadeHook();

class ForestProducer final : public gv::GpuProducer {
public:
    explicit ForestProducer(ForestParams p = {}) : p_(p) {}
    std::string name() const override { return "forest (tree + rock, GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;
    const ForestParams& params() const { return p_; }

private:
    ForestParams p_;
};

} // namespace gvexample
