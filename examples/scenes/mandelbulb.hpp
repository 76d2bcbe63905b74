// The Mandelbulb (White & Nylander's triplex power P), produced on the GPU from its distance
// estimate (examples/03-mandelbulb, docs/tutorials/03-mandelbulb.md).
//
// What is computed where:
//   node oracle   DE at the node centre (in tree units) > emptySafety * (half-diagonal + voxel)
//                 -> EMPTY, else DATA. The estimate is approximate, hence the factor.
//   voxels        one RGBA8 channel: premultiplied orbit-trap colour, opacity from the DE relative
//                 to the voxel size (opaque inside, 0 one voxel outside).
//   normals       not stored: the tree renders with gv::NormalSource::Gradient (central
//                 differences of the opacity in the renderer).
// The C++ functions below are the twins of mandelbulb.glsl (same float arithmetic), used on the
// CPU to find the zoom target and by tests.
#pragma once

#include <gv/producer.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

namespace gvexample {

struct MandelbulbParams {
    float power = 8.0f;
    int iterations = 12;
    float bailout = 2.0f;
    // Fractal units per tree unit: tree p -> fractal (p - 0.5).xzy * fractalScale (tree y is the
    // bulb's pole axis). The power-8 bulb reaches |c| ~ 1.1 (bounding radius < 1.2), so 3 puts it
    // inside the sphere of radius 0.4 around the cube's centre: measured extent [0.14, 0.86].
    float fractalScale = 3.0f;
    // Node oracle: EMPTY when DE(centre) > emptySafety * (half-diagonal of the box grown by a voxel
    // + N voxels): no voxel of the node's brick, nor of the parent's brick around it, can reach
    // the one-voxel opacity ramp of its level if the estimate is a true lower bound of the
    // distance (the library's rule for empty nodes); the factor covers where it is not. Measured on
    // llvmpipe (tests/gl/test_mandelbulb.cpp, docs/tutorials/03-mandelbulb.md): 1 and 2 give the
    // same image (at most one 8-bit step in < 0.2 % of the pixels, orbit view and zoom end) while
    // 2 produces 20-40 % more bricks, all uniform; 0.5 already loses thin surface, 0.25 whole buds.
    float emptySafety = 1.0f;
    // Palette over the orbit trap (min |z| along the orbit, clamped to 1; on the surface it lies in
    // 0.2 .. 1, mostly 0.6 .. 0.9): near up to 0.45, far at 0.8, rim at 1.
    glm::vec3 colourNear{0.90f, 0.42f, 0.16f};  // deep creases
    glm::vec3 colourFar{0.95f, 0.85f, 0.62f};   // the bulbs' skin
    glm::vec3 colourRim{0.35f, 0.55f, 0.90f};   // the outermost tips
};

// Distance estimate at tree point p, in tree units (0 inside: no escape after `iterations`);
// `trap` (optional) receives the clamped orbit trap.
float mandelbulbEstimate(const MandelbulbParams& m, const glm::vec3& p, float* trap = nullptr);
// Straight colour of an orbit-trap value.
glm::vec3 mandelbulbColour(const MandelbulbParams& m, float trap);
// What gv_produce_voxel writes: premultiplied colour + opacity of a voxel of side `voxelSize`.
glm::vec4 mandelbulbVoxel(const MandelbulbParams& m, const glm::vec3& p, float voxelSize);
// What gv_produce_node answers: true for EMPTY.
bool mandelbulbNodeEmpty(const MandelbulbParams& m, const gv::NodeBox& box, uint32_t brickSize = 8, uint32_t branching = 2);

// Sphere tracing of the estimate from `origin` along unit `dir` (tree space) over [t0, t1]: the
// first t where DE < epsilon, or -1 for a miss.
float mandelbulbTrace(const MandelbulbParams& m, const glm::vec3& origin, const glm::vec3& dir, float t0, float t1,
                      float epsilon, int maxSteps = 2048);

class MandelbulbGpuProducer final : public gv::GpuProducer {
public:
    explicit MandelbulbGpuProducer(MandelbulbParams p = {}) : p_(p) {}
    std::string name() const override { return "mandelbulb (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;
    const MandelbulbParams& params() const { return p_; }
    // Parameters are uniforms: a new power or palette needs no recompilation, but the cached
    // bricks hold the old shape, so call Volume::clearCache() after changing them.
    void setParams(const MandelbulbParams& p) { p_ = p; }

private:
    MandelbulbParams p_;
};

// One RGBA8 channel, normals from the renderer's gradient (gv::NormalSource::Gradient).
void configureMandelbulbTree(gv::VolumeDesc& desc);

// A fly-in from an orbit camera to a surface point of the bulb: the eye moves along the straight
// line from the orbit eye to the point (free of surface, since the point is the first hit of a
// ray marched along it), its distance shrinking geometrically; the view turns from the volume's
// centre to the point over the first half. The near plane follows the distance.
struct ZoomPath {
    glm::mat4 model{1.0f};    // tree -> world (the orbit camera's)
    glm::vec3 startEye{0.0f}; // world
    glm::vec3 target{0.0f};   // world: the surface point
    float startDistance = 1.0f, endDistance = 1.0f;  // world
    float fovY = 0.6981317f;  // radians (the harness's 40 degrees)

    // Camera at s in [0, 1] (0 = the orbit camera's eye, 1 = endDistance from the target).
    gv::Camera camera(float s, float aspect) const;
};

// The surface point hit by the ray from the orbit eye towards `aimTree` (tree space), found by
// sphere tracing mandelbulbEstimate on the CPU; the path ends where the pixel footprint (image
// `height` rows) at the point asks for level `endLevel` (ceil of the continuous LOD). Throws
// gv::Error (BadArgument) when the ray misses the bulb.
ZoomPath makeZoomPath(const MandelbulbParams& m, float azimuthDeg, float elevationDeg, float distance,
                      const glm::vec3& aimTree, int height, uint32_t endLevel, uint32_t brickSize = 8);

// The example's aim point (tree space): the ray from the default orbit eye (azimuth 30, elevation
// 20, distance 3.2) towards it meets the bulb's front between two buds.
glm::vec3 defaultZoomAim();

// Deepest level of the nodes that own a brick slot in the cache (0 when only the root's).
uint32_t deepestBrickLevel(const gv::Volume& volume);

} // namespace gvexample
