// A signed-distance CSG scene produced on the GPU (examples/05-csg-scene,
// docs/tutorials/05-csg-scene.md).
//
// The scene is data: primitives (sphere, box, torus, cylinder, plane; each with a colour) and a
// flat list of operations (union, intersection, subtraction, smooth union with radius k) whose
// operands are primitives or earlier operations; the last operation is the root. It reaches the
// GLSL producer (csg.glsl) as uniform arrays set in setUniforms, so editing a parameter never
// recompiles a shader (16 primitives and 16 operations: 342 uniform components, inside the 512
// of GL_MAX_COMPUTE_UNIFORM_COMPONENTS that every GL 4.5 driver has).
//
// What is computed where:
//   node oracle   the field at the node centre against the half-diagonal of the node grown by one
//                 voxel (the field is 1-Lipschitz, smooth unions included): EMPTY / CONSTANT
//                 (inside) / DATA. See csgClassify.
//   voxels        channel 0: premultiplied colour with a one-voxel coverage ramp (like the simple
//                 sphere's); channel 1: the unit normal, the analytic gradient of the field,
//                 carried through every operation (forward mode), stored as n * 0.5 + 0.5.
//                 Colours blend across smooth unions with the same weight as the distances.
//                 The normal is stored rather than left to the renderer's gradient of coverage
//                 (gv::NormalSource::Gradient), which exists only inside the one-voxel ramp and
//                 blurs creases: against the sphere-traced reference at 96^2, 3.5 instead of 7.6
//                 steps of mean error over opaque pixels, for twice the brick memory.
// The C++ functions below are the twins of csg.glsl (same float arithmetic, same order): the
// reference of the tests, the bounds of primitives and of edits.
#pragma once

#include <gv/producer.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gvexample {

enum class CsgShape : uint32_t { Sphere = 0, Box = 1, Torus = 2, Cylinder = 3, Plane = 4 };
enum class CsgOp : uint32_t { Union = 0, Intersection = 1, Subtraction = 2, SmoothUnion = 3 };

// One primitive, tree space. Shapes are defined in a local frame (centre at the origin), which
// `orientation` turns into tree space.
struct CsgPrimitive {
    CsgShape shape = CsgShape::Sphere;
    glm::vec3 centre{0.5f};
    // Sphere   x = radius
    // Box      xyz = half extents, w = edge rounding radius (<= the smallest half extent)
    // Torus    x = ring radius, y = tube radius; the ring lies in the local xz plane
    // Cylinder x = radius, y = half height along local y, w = edge rounding radius
    // Plane    the half-space below the plane through `centre` with local normal +y (unused)
    glm::vec4 size{0.1f, 0.1f, 0.1f, 0.0f};
    glm::quat orientation{1.0f, 0.0f, 0.0f, 0.0f};  // local -> tree
    glm::vec3 colour{0.8f};                          // straight RGB

    static CsgPrimitive sphere(const glm::vec3& centre, float radius, const glm::vec3& colour);
    static CsgPrimitive box(const glm::vec3& centre, const glm::vec3& halfExtents, float rounding,
                            const glm::vec3& colour, const glm::quat& orientation = glm::quat(1, 0, 0, 0));
    static CsgPrimitive torus(const glm::vec3& centre, float ringRadius, float tubeRadius, const glm::vec3& colour,
                              const glm::quat& orientation = glm::quat(1, 0, 0, 0));
    static CsgPrimitive cylinder(const glm::vec3& centre, float radius, float halfHeight, float rounding,
                                 const glm::vec3& colour, const glm::quat& orientation = glm::quat(1, 0, 0, 0));
    static CsgPrimitive plane(const glm::vec3& point, const glm::vec3& normal, const glm::vec3& colour);
};

// An operand: a primitive or an earlier operation.
struct CsgRef {
    uint32_t index = 0;
    bool operation = false;
};

struct CsgOperation {
    CsgOp op = CsgOp::Union;
    CsgRef a, b;     // Subtraction: a minus b
    float k = 0.0f;  // SmoothUnion: blend radius (tree units, > 0)
};

struct CsgScene {
    static constexpr uint32_t kMaxPrimitives = 16, kMaxOperations = 16;

    std::vector<CsgPrimitive> primitives;
    std::vector<CsgOperation> operations;  // evaluated in order; the last one is the root

    CsgRef add(const CsgPrimitive& p);
    CsgRef unite(CsgRef a, CsgRef b) { return combine(CsgOp::Union, a, b, 0.0f); }
    CsgRef intersect(CsgRef a, CsgRef b) { return combine(CsgOp::Intersection, a, b, 0.0f); }
    CsgRef subtract(CsgRef a, CsgRef b) { return combine(CsgOp::Subtraction, a, b, 0.0f); }
    CsgRef smoothUnite(CsgRef a, CsgRef b, float k) { return combine(CsgOp::SmoothUnion, a, b, k); }
    CsgRef combine(CsgOp op, CsgRef a, CsgRef b, float k);
    // The root: the last operation, or primitive 0 when there is none.
    CsgRef root() const;

    // Throws gv::Error (BadArgument) naming the entry and the fix: counts over the limits, an
    // operand that is not an existing primitive or an earlier operation, k <= 0 on a smooth union,
    // non-positive or non-finite sizes, a rounding larger than the shape, a zero quaternion.
    void validate() const;
};

// The default scene of examples/05-csg-scene: a rounded box with a spherical bite taken out of it,
// smooth-blended with a tilted torus, a cylinder pillar, all standing on a round plinth (a
// cylinder cut by a plane). The primitive indices are named for edits.
struct CsgDefaultScene {
    static constexpr uint32_t kPlane = 0, kPlinth = 1, kBox = 2, kBite = 3, kTorus = 4, kPillar = 5;
};
CsgScene defaultCsgScene();

// Result of evaluating the field at a point.
struct CsgValue {
    float distance = 0.0f;      // signed distance (tree units), negative inside
    glm::vec3 gradient{0.0f};   // of the distance (unit length where the field is an exact SDF)
    glm::vec3 colour{0.0f};     // straight colour of the surface nearest here
};

// Producer constants (uploaded as uniforms).
struct CsgShadingParams {
    // Coverage = clamp(rampOffset - distance / voxel, 0, 1): the simple sphere's one-voxel ramp a
    // quarter voxel inside the surface (examples/scenes/sphere.hpp measured why).
    float rampOffset = -0.25f;
    // Normals are stored only where distance / voxel lies in (-bandInside, bandOutside); elsewhere
    // the voxel stores the zero normal, so bricks that are all outside (or all deep inside) are
    // uniform and free their slot. Why these bounds are enough: csg.cpp, csgVoxel.
    float bandInside = 5.0f, bandOutside = 2.0f;
};

// Field at tree point p. With clampVoxel > 0, the distance of every primitive is first clamped
// to +-(max(bandInside, bandOutside) * clampVoxel + its csgBlendReach): the voxels evaluate it so,
// which keeps what they store a function of the primitives within that reach (edits stay local)
// and changes nothing within the band. The oracle and csgTrace evaluate unclamped (clampVoxel <= 0).
CsgValue csgEvaluate(const CsgScene& scene, const glm::vec3& p, float clampVoxel = 0.0f,
                     const CsgShadingParams& params = {});
// What gv_produce_voxel writes: channel 0 premultiplied colour + coverage, channel 1 the
// normal encoded as n * 0.5 + 0.5 (alpha 1).
void csgVoxel(const CsgScene& scene, const glm::vec3& p, float voxelSize, glm::vec4& colour, glm::vec4& normal,
              const CsgShadingParams& params = {});
// What gv_produce_node answers for a node (box.voxelSize: its brick's voxel side).
gv::NodeAnswer csgClassify(const CsgScene& scene, const gv::NodeBox& box, const CsgShadingParams& params = {});

// Axis-aligned box in tree space; empty when min > max on some axis.
struct CsgBox {
    glm::vec3 min{1.0f}, max{0.0f};
    bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
    CsgBox grown(float by) const { return empty() ? *this : CsgBox{min - by, max + by}; }
    CsgBox united(const CsgBox& o) const;
    CsgBox intersected(const CsgBox& o) const;
};

// Box holding the primitive's inside, clipped to the unit cube (a plane: the part of its
// half-space inside the cube).
CsgBox csgPrimitiveBounds(const CsgPrimitive& p);
// Box holding the scene's surface, clipped to the unit cube: unions unite, intersections
// intersect, a subtraction keeps its first operand's box, and a smooth union unites its operands'
// boxes grown by k/4 (smin(a, b) >= min(a, b) - k/4, so the blended surface lies where
// min(a, b) <= k/4).
CsgBox csgSceneBounds(const CsgScene& scene);
// How far (tree units) beyond the primitive its changes can reach through smooth unions: 1.25 k
// summed over the smooth unions on its way to the root (the largest sum over all ways).
float csgBlendReach(const CsgScene& scene, uint32_t primitive);

// Volume::invalidate for an edit of primitive `primitive` from `before` to `after` (the same
// scene otherwise). What a voxel of level L stores depends on the primitives within
// max(bandInside, bandOutside) voxels of L plus their blend reach (csgBlendReach), and a brick's
// border sits half a voxel outside its node, so a node of level L is stale when it meets the
// primitive's old and new bounds grown by (band + 0.5) voxels of L + reach (csg.cpp argues it).
// Volume::invalidate takes one box for every level:
//   Finest     one call with the finest level's margin. Coarser nodes that only their own, wider
//              margin reaches keep their bricks: at most band + 0.5 of their voxels of stale
//              fringe, measured invisible (tests/gl/test_csg.cpp, docs/tutorials/05-csg-scene.md).
//   AllLevels  Finest, plus one call per such coarser node at a point inside it chosen to meet no
//              empty or constant node but itself: every level is exact, at the price of more
//              calls (each stalls on the GPU once) and more bricks.
enum class CsgInvalidation { Finest, AllLevels };
// Returns the number of Volume::invalidate calls made.
uint32_t invalidateCsgEdit(gv::Volume& volume, const CsgScene& before, const CsgScene& after, uint32_t primitive,
                           CsgInvalidation mode = CsgInvalidation::Finest, const CsgShadingParams& params = {});
// The tree-space box of the first call: the old and new bounds grown by the margin of voxels of
// side `voxel` (the finest level's for invalidateCsgEdit).
CsgBox csgEditBox(const CsgScene& before, const CsgScene& after, uint32_t primitive, float voxel,
                  const CsgShadingParams& params = {});

class CsgGpuProducer final : public gv::GpuProducer {
public:
    explicit CsgGpuProducer(CsgScene scene = defaultCsgScene(), CsgShadingParams params = {});
    std::string name() const override { return "csg scene (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;
    const CsgScene& scene() const { return scene_; }
    const CsgShadingParams& params() const { return params_; }
    // The scene lives in uniforms: an edit needs no recompilation and takes effect in the next
    // production pass, but cached bricks hold the old scene: invalidate what changed
    // (invalidateCsgEdit) or clear the cache. Validates the scene (throws like CsgScene::validate).
    void setScene(CsgScene scene);

private:
    CsgScene scene_;
    CsgShadingParams params_;
};

// Sphere tracing of the field from `origin` along unit `dir` over [t0, t1] (tree space): the first
// t where the distance falls below epsilon, or -1 for a miss.
float csgTrace(const CsgScene& scene, const glm::vec3& origin, const glm::vec3& dir, float t0, float t1, float epsilon,
               int maxSteps = 512);

} // namespace gvexample
