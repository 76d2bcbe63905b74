// The GPU voxelizing producer of triangle meshes (issue 23; seed §5.2.5 "simple bunny", §5.2.6
// a producer with an oracle over a scene graph). Each instance is a MeshBvh (built on the CPU)
// placed in tree space by a rigid + uniform-scale transform; all instances' packed BVHs live in
// one SSBO (binding GV_BINDING_MESH, layout glsl/gv/mesh/mesh_layout.glsl) read by
// glsl/gv/mesh/mesh_producer.glsl through glsl/gv/mesh/mesh_query.glsl.
//
// Node oracle, per node box B at voxel size v (cheapest test first):
//   1. B grown by the reach does not meet any instance's tree-space box        -> EMPTY
//   2. some instance has a triangle within kDataReach voxels of B               -> DATA, unless
//      the surface is beyond the box the node's voxels surely see, the centre is outside and the
//      empty rule's voxels (the node's, the parent's near it) would all store nothing -> EMPTY
//   3. the node's centre is inside an instance (winding number >= 1/2)           -> CONSTANT
//   4. some instance has a triangle within emptyReachVoxels() of B              -> DATA, unless
//      the rule's voxels would all store nothing                                -> EMPTY
//   5.                                                                          -> EMPTY
// The "unless" evaluates the rule without filling the brick: a bounded nearest-point search from
// each of its voxel centres that a surface may be near (glsl/gv/mesh/mesh_producer.glsl,
// gv_mesh_rule_needs_data_), so no DATA answer's brick comes out empty where EMPTY was allowed
// (ProducerTotals::bricksFoundEmpty stays 0; not for an unsharpened ramp starting within
// sqrt(3)/2 voxel of the surface, whose voxels do not cover their brick's box).
// kDataReachVoxels covers the voxel function's search band from the brick's border;
// emptyReachVoxels() also the parent's voxels that samples inside B read, the rule of docs/architecture.md "Constant
// and empty nodes" (VolumeDesc::validateProducers checks it: tests/gl/test_mesh_producer.cpp).
// Voxels: the union of the instances' signed distances, each from one nearest-point search,
// signed by the pseudonormal of the feature the nearest point lies on (gv::MeshBvh: a winding
// number only on a hole's rim). Within the band the nearest point also gives the colour
// (interpolated vertex colour x base colour factor) and the normal; beyond it a voxel is the
// instance's interior colour or empty, with no normal, so the bricks inside and outside are
// uniform and turn constant or empty.
#pragma once

#include "gv/mesh_bvh.hpp"
#include "gv/producer.hpp"
#include "gv/shading.hpp"
#include "gv/tree.hpp"

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gv {

class Volume;
struct InvalidationStats;

enum class MeshVoxelization {
    // channel 0 RGBA8 premultiplied colour x coverage, channel 1 RGBA8 normal: the library's
    // default shading.
    Coverage,
    // channel 0 R16F stored distance (see glsl/gv/mesh/sdf_shading.glsl), channel 1 RGBA8
    // normal, channel 2 RGBA8 straight colour; coverage made at render time by the hook.
    SignedDistance,
};

struct MeshInstance {
    std::shared_ptr<const MeshBvh> bvh;
    glm::mat4 transform{1.0f};  // mesh space -> tree space: a rotation, a uniform scale, a translation
};

struct MeshProducerDesc {
    MeshVoxelization mode = MeshVoxelization::Coverage;
    // Coverage: the stored ramp, coverage = clamp((rampOffset - sd / voxel) / rampWidth, 0, 1),
    // sd the signed distance (negative inside) and voxel the level's: 0 from rampOffset voxels
    // out, 1 from rampWidth voxels further in.
    //
    // sharpenCoverage (the default): a render hook (glsl/gv/mesh/coverage_shading.glsl) reads the
    // interpolated coverage back as a distance and remakes a steep ramp at the surface
    // (SdfRender::rampOffset, rampWidth), so the hit depth lies within a march step of the mesh
    // and silhouettes stay the mesh's; the stored ramp then defaults to (1, 2), linear over a
    // voxel each side of the surface, wide enough for the read-back.
    //
    // Not sharpened: the library's default shading composites the stored coverage as opacity
    // per voxel length, so a ray meets opacity 0.5 (its depth) about 0.91 rampWidth - rampOffset
    // voxels behind the surface, and rays grazing a silhouette gather the part of the ramp
    // outside the surface over a long path: moving the ramp out brings the depth to the surface
    // and fattens silhouettes (tests/gl/test_mesh_acceptance.cpp has the measured trade). The
    // stored ramp then defaults to (0.1, 1): the most outward offset whose silhouettes still agree
    // with the mesh's on 99 % (bunny and torus at 256^2), the surface about 0.9 finest voxels deep.
    // Use it where other shaders read the tree's coverage as opacity.
    bool sharpenCoverage = true;
    std::optional<float> rampOffset, rampWidth;  // unset: the defaults above
    // SignedDistance: how far (tree units) the render hook may move the surface outwards (iso
    // offset + noise amplitude); the oracle keeps nodes this near the mesh as DATA.
    float surfaceReach = 0.0f;
    float windingBeta = 2.0f;  // MeshBvh::windingNumber's accuracy / speed trade
    // Near the shell the oracle evaluates the empty rule's voxels itself (bounded nearest-point
    // searches from the parent's voxel centres near the node), so that no data answer's brick
    // comes out empty; false: the reaches alone decide, and such bricks are filled, then dropped
    // (ProducerTotals::bricksFoundEmpty). docs/performance.md has the measured trade.
    bool exactEmptyRule = true;
};

// Node oracle answers of one level, counted on the GPU as nodes are produced.
struct MeshOracleCounts {
    uint64_t empty = 0, constant = 0, data = 0;
    uint64_t total() const { return empty + constant + data; }
};

class MeshProducer final : public GpuProducer {
public:
    // Throws gv::Error (BadArgument) for no instance, an instance without a BVH or with a
    // transform that is not rigid + uniform scale.
    MeshProducer(std::vector<MeshInstance> instances, MeshProducerDesc desc = {});
    ~MeshProducer() override;

    std::string name() const override { return "mesh voxelizer (GPU)"; }
    std::string glsl() const override;
    void setUniforms(const gl::Program& program) const override;

    // The description, its ramp resolved (rampOffset and rampWidth always set).
    const MeshProducerDesc& desc() const { return desc_; }
    const std::vector<MeshInstance>& instances() const { return instances_; }
    // The tree the mode needs: `base` with its channels, shading (the SDF hook) and maxDepth kept.
    TreeDesc treeDesc(TreeDesc base = {}) const;
    // SignedDistance: the hook (glsl/gv/mesh/sdf_shading.glsl) with its uniforms; Coverage:
    // stored normals, sharpened by glsl/gv/mesh/coverage_shading.glsl (sharpenCoverage) or the
    // default shading. Call treeDesc first (the band depends on its depth).
    ShadingDesc shadingDesc() const;
    // Render-time parameters of the SignedDistance hook, and for the Coverage mode's sharpening
    // its rampOffset and rampWidth (no brick is re-produced for them).
    struct SdfRender {
        float iso = 0.0f;         // tree units, > 0 grows the surface
        int amplify = 0;          // 0 none, 1 surface, 2 volume
        float amplitude = 0.0f, frequency = 32.0f;
        int octaves = 5;
        float volumeDepth = 0.02f;
        // The hook's coverage, made after the distance is interpolated: clamp((rampOffset -
        // (d - iso) / voxel) / rampWidth, 0, 1). A steep ramp starting at the surface puts the
        // depth within a march step of it and keeps silhouettes where the mesh's are (measured:
        // tests/gl/test_mesh_acceptance.cpp). rampOffset <= 0 (larger is taken as 0): the voxels
        // beyond the band store 0, read as R outside, which a ramp starting further out would show.
        float rampOffset = 0.0f;
        float rampWidth = 0.1f;
    };
    void setSdfRender(const SdfRender& r) { *sdfRender_ = r; }

    // Tree-space box of an instance (its mesh bounds transformed).
    MeshBounds instanceBox(size_t i) const;
    // Moves instance i; returns its tree-space boxes before and after, to pass to invalidate
    // (what they do not reach stays valid).
    std::array<MeshBounds, 2> setInstanceTransform(size_t i, const glm::mat4& transform);
    // Drops from `volume` every node whose answer or voxels the geometry inside `box` decides:
    // Volume::invalidate with the oracle's reach (invalidationReachVoxels of each node's own
    // voxels) around the box grown by invalidationMargin (tree units). Returns what it dropped.
    InvalidationStats invalidate(Volume& volume, const MeshBounds& box) const;

    // Reaches, in voxels of the node's own level, each tested as a triangle meeting the node's
    // box grown by that much along every axis (conservative: the box's corners reach sqrt(3)
    // times as far). A voxel's nearest surface within the band gives it distance, colour and
    // normal (the coverage ramp lies inside it). DATA: border voxel centres lie half a voxel
    // outside the box along each axis, and the band is 2 voxels: 3 keeps every voxel the band
    // reaches. EMPTY (emptyReachVoxels) needs the node's voxels and the parent's voxels that
    // samples inside the node read (centres within one parent voxel, N of the node's, of the box
    // along each axis) to store nothing, the rule of docs/architecture.md "Constant and empty
    // nodes": Coverage stores something where sd < rampOffset voxels of a level, so N (1 +
    // max(rampOffset, 0)) for branching N (octree: 4 sharpened, 2.2 not); SignedDistance stores
    // distances to sqrt(3) voxels outside (plus the hook's reach, added in tree units), so
    // N (1 + sqrt(3)). Each takes 0.05 more for rounding. Call treeDesc first (it sets N).
    static constexpr float kBandVoxels = 2.0f;
    static constexpr float kDataReachVoxels = 3.0f;
    float emptyReachVoxels() const;
    float invalidationReachVoxels() const { return std::max(emptyReachVoxels(), kDataReachVoxels); }
    // SignedDistance: the hook's surface reach plus the stored band (tree units); Coverage: 0.
    float invalidationMargin() const;

    // Oracle answers per level since the volume started (or resetOracleCounts); reads the GPU
    // counters (a GL context must be current; waits for the GPU).
    std::vector<MeshOracleCounts> oracleCountsByLevel() const;
    void resetOracleCounts() const;

    // The words uploaded (the scene header, the instance table, the meshes): for tests.
    const std::vector<uint32_t>& sceneWords() const { return words_; }

private:
    void writeInstance(size_t i);

    MeshProducerDesc desc_;
    std::vector<MeshInstance> instances_;
    std::vector<uint32_t> meshOffsets_;  // word offset of each instance's mesh block
    std::vector<uint32_t> words_;
    std::shared_ptr<SdfRender> sdfRender_;
    struct Gpu;
    mutable std::unique_ptr<Gpu> gpu_;  // made in the first setUniforms (a context is current there)
    mutable bool tableDirty_ = true;
    mutable float sdfBand_ = 0.0f;  // SignedDistance: the stored band R, set by treeDesc (its depth)
    mutable uint32_t branching_ = 2;  // the tree's, set by treeDesc (the empty reach depends on it)
};

} // namespace gv
