// Triangles in bricks (seed section 8.2, "simple triangles"): a mesh split on the CPU into a
// bounding volume hierarchy of up to 8 children a node, whose leaves hold at most `leafSize`
// triangles each in one fixed-size brick. A gv::Space of node type Bvh walks it on the GPU and
// loads a leaf's brick only when a ray reaches the leaf before anything nearer hides it; the
// brick type's marcher ray-traces the leaf's triangles with a watertight test
// (gv/space/bricks/triangles.glsl). docs/adding-a-node-or-brick-type.md walks through it.
#pragma once

#include "gv/space.hpp"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace gv {

// An indexed triangle mesh inside the unit cube (gv::Space's coordinates: fitToUnitCube puts
// any mesh there). colors: one RGBA8 per triangle (red in the low byte), or empty for white.
struct TriangleMesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::uvec3> triangles;
    std::vector<uint32_t> colors;
};

// Scales and moves the mesh uniformly so that its bounds are centred in the unit cube with
// `margin` to spare on the longest side.
void fitToUnitCube(TriangleMesh& mesh, float margin = 0.05f);

// Brick type "triangles": word 0 the count, then kTriangleBrickStride words per triangle:
// vertices a, b, c (floats, space coordinates), RGBA8 colour, id (the mesh's triangle index).
BrickType triangleBrickType(uint32_t maxTriangles);
inline constexpr uint32_t kTriangleBrickStride = 11;

// The hierarchy, built once on the CPU: each interior node's children are split at the median
// of their triangles' centroids along the longest axis, again and again, until there are
// `width` of them or every one is a leaf. Children of one node are consecutive in nodes().
class TriangleBvh {
public:
    struct Node {
        glm::vec3 boxMin, boxMax;
        uint32_t first = 0, count = 0;            // the node's triangles: order()[first .. first + count)
        uint32_t childFirst = 0, childCount = 0;  // interior nodes: nodes()[childFirst .. + childCount)
        uint32_t level = 0;
        bool leaf() const { return childCount == 0; }
    };
    // Throws gv::Error (BadArgument) naming the triangle or vertex at fault and the fix.
    TriangleBvh(const TriangleMesh& mesh, uint32_t width = 8, uint32_t leafSize = 8);
    const TriangleMesh& mesh() const { return mesh_; }
    const std::vector<Node>& nodes() const { return nodes_; }
    const std::vector<uint32_t>& order() const { return order_; }
    uint32_t width() const { return width_; }
    uint32_t leafSize() const { return leafSize_; }
    uint32_t depth() const { return depth_; }   // levels below the root
    uint32_t leafCount() const { return leafCount_; }
    uint32_t interiorCount() const { return uint32_t(nodes_.size()) - leafCount_; }

private:
    uint32_t build(uint32_t node, uint32_t first, uint32_t count, uint32_t level);
    TriangleMesh mesh_;
    std::vector<Node> nodes_;
    std::vector<uint32_t> order_;
    std::vector<glm::vec3> centroids_;
    uint32_t width_, leafSize_, depth_ = 0, leafCount_ = 0;
};

// The CPU producer of a TriangleBvh: a node's key is its index in nodes(); each leaf's brick is
// its triangles. With aggregateSide > 0, every interior node also gets a brick of brick type 1,
// aggregateSide^3 RGBA8 voxels of its box (gv::voxelBrickType): the voxels its triangles pass
// through, in their mean colour. Rays then stop at an interior node whose voxels are no larger
// than their cone (SpaceDesc::lodResolution = aggregateSide), so far meshes cost a few voxels,
// not their triangles (mixed brick types by level).
class TriangleBvhProducer final : public SpaceCpuProducer {
public:
    explicit TriangleBvhProducer(std::shared_ptr<const TriangleBvh> bvh, uint32_t aggregateSide = 0)
        : bvh_(std::move(bvh)), aggregateSide_(aggregateSide) {}
    std::string name() const override { return "triangle BVH"; }
    SpaceChild root() const override;
    void produceChildren(const SpaceNodeInfo& parent, SpaceChild* children) const override;
    void produceBrick(const SpaceNodeInfo& node, uint32_t type, uint32_t* words) const override;
    const TriangleBvh& bvh() const { return *bvh_; }

private:
    SpaceChild child(uint32_t index) const;
    void produceAggregate(const TriangleBvh::Node& node, uint32_t* words) const;
    std::shared_ptr<const TriangleBvh> bvh_;
    uint32_t aggregateSide_ = 0;
};

// A space for a TriangleBvh: node type Bvh, 8 children a tile, the triangle brick type (and the
// aggregates' voxel brick type when aggregateSide > 0, as the producer's), and by default room
// for the whole hierarchy (tiles and bricks: nothing is ever evicted); smaller caches
// (tileCount, brickCount) hold what the view needs, least recently used out first.
SpaceDesc triangleSpaceDesc(const TriangleBvh& bvh, uint32_t tileCount = 0, uint32_t brickCount = 0,
                            uint32_t aggregateSide = 0);

} // namespace gv
