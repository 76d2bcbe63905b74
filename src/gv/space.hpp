// GigaSpace: node and brick types of your own (docs/adding-a-node-or-brick-type.md; seed
// sections 1.2.2 and 8.1-8.2: "you can define your own space partitioning hierarchy, as long as
// you know how to create and march it"; "the brick is basically a data chunk of fixed size").
//
// A Space is a tree of tiles of N^3 nodes, like a gv::Volume's, whose bricks are fixed-size
// chunks of words that the space's brick types give a meaning to: each brick type is a name, a
// size and a GLSL marcher that finds the nearest hit of a ray inside one node. Several types
// share one cache; each node's data word says which type its brick is. The frame protocol is a
// Volume's: render (rays stamp what they use and ask for what is missing) -> feedback -> the
// CacheManager's plan -> the producer's GPU passes. The tree may also link tiles the producer
// pinned (CacheManager::pinTile / linkTile): shared children, and loops such as a Menger sponge's
// tile that is its own child, which no eviction can cut.
//
// Coordinates: the space is the unit cube; the camera and the node boxes are doubles, and every
// marcher works in its node's own frame, so trees 24 levels deep and more render without cracks.
#pragma once

#include "gv/cache_manager.hpp"
#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/layout.hpp"

#include <glm/glm.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gv {

class GpuPools;

// A brick type: a fixed-size data chunk and the GLSL that marches it. `glsl` defines
//   bool gv_brick_march_NAME(GvBrickRay ray, uint base, inout GvSpaceHit hit)
// which reads the brick's words gv_space_bricks[base .. base + words) and, when the ray meets
// something opaque in [ray.tEnter, ray.tExit], sets hit.t (space ray parameter), hit.color,
// hit.normal (unit, space), hit.id and returns true (gv/space/space.glsl declares both structs).
struct BrickType {
    std::string name;   // a GLSL identifier: letters, digits, '_'
    uint32_t words = 0; // words one brick of this type fills (<= SpaceDesc::brickWords)
    std::string glsl;
};

// The library's brick types. voxelBrickType: side^3 RGBA8 voxels (x fastest), opaque where
// alpha >= 0.5, marched voxel by voxel (gv/space/bricks/voxels.glsl). sphereBrickType: up to
// maxSpheres spheres, word 0 the count, then 6 words each: centre and radius in the node's own
// frame (floats), RGBA8 colour, id (gv/space/bricks/spheres.glsl).
BrickType voxelBrickType(uint32_t side);
BrickType sphereBrickType(uint32_t maxSpheres);
// fogBrickType: side^3 RGBA8 voxels of translucent matter, a the opacity of one voxel side of
// it; marched voxel by voxel and composited front to back (gv/space/bricks/fog.glsl): rays go
// on behind it until they are opaque.
BrickType fogBrickType(uint32_t side);
inline constexpr uint32_t kSphereBrickStride = 6;

// How rays walk the node pool (the node type's GLSL defines gv_space_march):
//   Tree: N^3 nodes per tile, each the N^3 subdivision of its parent's box (regular trees, and
//         linked ones: shared tiles, loops; gv/space/tree.glsl);
//   Bvh:  N^3 nodes per tile as the children of one interior node, each with a box of its own
//         that the producer gives (SpaceChild::boxMin/boxMax; gv/space/bvh.glsl). Needs a
//         SpaceCpuProducer.
enum class SpaceNodeType { Tree, Bvh };

// Default configuration: an octree, 4096 tiles, 4096 slots of 64 words, depth 10.
struct SpaceDesc {
    SpaceNodeType nodeType = SpaceNodeType::Tree;
    uint32_t branching = 2;           // N per axis: tiles of N^3 nodes (a BVH's: 2, up to 8 children)
    uint32_t maxDepth = 10;           // deepest level rays descend to, <= 40 (double coordinates)
    uint32_t tileCount = 4096;        // node tiles, the null tile included
    uint32_t brickCount = 4096;       // brick slots, the null slot included
    uint32_t brickWords = 64;         // words of one slot: the largest brick type's size or more
    uint32_t requestCapacity = 1u << 16;
    uint32_t maxLoadsPerFrame = 0, maxSubdivisionsPerFrame = 0;  // 0 = unlimited
    PriorityPolicy policy = PriorityPolicy::CoarseFirst;
    // A node is fine enough for a cone once its side / lodResolution is at most the cone's
    // diameter: a voxel brick's side in voxels (nodes without a brick of their own are always
    // descended through).
    float lodResolution = 8.0f;
    std::vector<BrickType> brickTypes;  // 1 .. GV_SPACE_MAX_BRICK_TYPES; index = the type's number
};

// The producer of a Space runs on the GPU. Its glsl() defines
//   uint gv_space_produce_node(vec3 boxMin, float boxSize, uint level)
//       GV_ANSWER_EMPTY, or GV_ANSWER_DATA with GV_ANSWER_TERMINAL_FLAG (a leaf), and either
//       GV_SPACE_ANSWER_NO_BRICK (an interior node without a brick) or the brick type
//       `type << GV_SPACE_ANSWER_TYPE_SHIFT`;
//   void gv_space_produce_brick(vec3 boxMin, float boxSize, uint level, uint type, uint base)
//       writes the brick's words gv_space_bricks[base ...].
// plus any uniforms they read (set in setUniforms). Node boxes reach it as floats: production
// below level 15 of a 27-tree (2^-23 boxes) needs a producer that builds its structure itself
// (pinned tiles, as the Menger sponge does).
class SpaceGpuProducer {
public:
    virtual ~SpaceGpuProducer() = default;
    virtual std::string name() const = 0;
    virtual std::string glsl() const = 0;
    virtual void setUniforms(const gl::Program& program) const { (void)program; }
};

// CPU producers (a mesh split into a BVH on the CPU, data read from files): what the producer
// says about a node when its parent is subdivided, and what it is told back when the node is
// subdivided or its brick loaded.
struct SpaceChild {
    uint32_t answer = layout::GV_ANSWER_EMPTY;  // as gv_space_produce_node's (GV_ANSWER_*, GV_SPACE_ANSWER_*)
    uint64_t key = 0;                   // the producer's own name for the node (a BVH node's index)
    glm::vec3 boxMin{0.0f}, boxMax{0.0f};  // SpaceNodeType::Bvh: the node's box; trees ignore it
};
struct SpaceNodeInfo {
    NodeId node;
    uint32_t level = 0;
    uint64_t key = 0;                   // SpaceChild::key the producer gave the node
    glm::dvec3 boxMin{0.0}, boxMax{1.0};
    uint32_t brickWords = 0;            // produceBrick: words the brick type holds (write no more)
};

// Runs on the CPU, in the frame's plan step (single-threaded: it should be quick, or keep what
// it hands out ready). Children come N^3 at a time, x fastest; bricks are brickWords words. A
// call that throws (or children whose brick type or box cannot be) fails that job only: the
// space gives it back to the cache, publishes the rest, and renderFrame throws gv::Error
// (ProducerFailed) naming the call, the node and the reason; the next frame asks again.
class SpaceCpuProducer {
public:
    virtual ~SpaceCpuProducer() = default;
    virtual std::string name() const = 0;
    // The root: its answer and key, and for a BVH its box (inside the unit cube).
    virtual SpaceChild root() const = 0;
    virtual void produceChildren(const SpaceNodeInfo& parent, SpaceChild* children) const = 0;
    virtual void produceBrick(const SpaceNodeInfo& node, uint32_t type, uint32_t* words) const = 0;
};

// A pinhole camera in space coordinates (the unit cube), in doubles: `eye` may sit 3^-24 from a
// corner and still be exact.
struct SpaceCamera {
    glm::dvec3 eye{0.5, 0.5, 2.5};
    glm::dvec3 target{0.5, 0.5, 0.5};  // a point looked at
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fovYDegrees = 40.0;
};

struct SpaceRenderOptions {
    uint32_t maxRounds = 256;           // render/produce rounds until rays ask for nothing (the frame stops early when
                                        // a round served nothing: a full cache does not spin)
    uint32_t maxDepth = 0;              // 0 = SpaceDesc::maxDepth
    float lodBias = 0.0f;               // +1 = one level finer than the cone asks for
    glm::vec3 lightDirection{0.4f, 0.7f, 0.6f};
    float ambient = 0.3f;
    bool freezeCache = false;           // render what is cached: no requests, no production
    bool useAnchor = true;              // start descents at the anchor's chain (off: from the root, for comparisons)
};

// RGBA8 premultiplied colour, and RGBA32F hits: (t, id as float bits, level, 1) or (-1, 0, 0, 0).
class SpaceTarget {
public:
    SpaceTarget(int width, int height);
    int width() const { return color.width(); }
    int height() const { return color.height(); }
    gl::Texture color, hit;
};

struct SpaceFrameStats {
    uint32_t frame = 0, rounds = 0;
    bool converged = false;             // the last render asked for nothing and no ray gave up
    uint64_t requests = 0, subdivisions = 0, loads = 0, starved = 0;
    uint32_t raysTruncated = 0;         // rays of the last render that hit the visit bound
    uint32_t nodeVisits = 0;            // nodes the last render's rays visited, all rays together (not with freezeCache)
    uint32_t tilesUsed = 0, slotsUsed = 0, tilesPinned = 0, slotsPinned = 0;
    uint32_t anchorLevel = 0;           // level of the last render's anchor (the deepest start of descents)
    double renderGpuMs = 0.0;           // GL_TIME_ELAPSED of the last render pass (0 if none)
    double renderMs = 0.0;              // wall clock of the last render pass, dispatch to fence
    double totalMs = 0.0;
};

class Space {
public:
    // Needs a current GL context. A GPU producer, a CPU producer, or none (nullptr) for a space
    // whose structure the caller builds itself (pinned tiles and slots, writeNode / writeBrick). Throws gv::Error
    // (BadArgument) naming the SpaceDesc field and the fix.
    Space(const SpaceDesc& desc, std::shared_ptr<const SpaceGpuProducer> producer,
          const gl::ShaderAssembler* assembler = nullptr);
    Space(const SpaceDesc& desc, std::shared_ptr<const SpaceCpuProducer> producer,
          const gl::ShaderAssembler* assembler = nullptr);
    // No producer: a structure the caller builds (Space(desc, nullptr)).
    Space(const SpaceDesc& desc, std::nullptr_t, const gl::ShaderAssembler* assembler = nullptr)
        : Space(desc, std::shared_ptr<const SpaceGpuProducer>(), assembler) {}
    ~Space();
    Space(const Space&) = delete;
    Space& operator=(const Space&) = delete;

    // What the CPU producer made so far: tiles of children and bricks.
    uint64_t cpuTilesProduced() const { return cpuTilesProduced_; }
    uint64_t cpuBricksProduced() const { return cpuBricksProduced_; }

    SpaceFrameStats renderFrame(const SpaceCamera& camera, SpaceTarget& target, const SpaceRenderOptions& options = {});

    // Structure built by the caller: the cache's pinned tiles and slots (CacheManager::pinTile,
    // linkTile, pinSlot, linkSlot), then their words on the GPU.
    CacheManager& cache() { return *cache_; }
    const CacheManager& cache() const { return *cache_; }
    void writeNode(NodeId node, uint32_t childWord, uint32_t dataWord);
    void writeBrick(SlotId slot, const std::vector<uint32_t>& words);
    std::vector<uint32_t> readBrick(SlotId slot) const;   // stalls (tests, tools)
    std::vector<uint32_t> readNodes() const;              // stalls

    // GV_SPACE_* defines of this space, for shaders that include gv/space/space.glsl.
    gl::Defines glslDefines() const;
    const SpaceDesc& desc() const { return desc_; }
    uint32_t frame() const { return frame_; }

    // Node words of a data node whose brick (of type `type`) is in `slot`, and of a node whose
    // child is `tile` (and which has a brick of `type` when `slot` is not kNoSlot).
    static uint32_t dataWord(SlotId slot, uint32_t type);

private:
    struct Op { uint32_t node, op, a, b; };
    void render(const SpaceCamera& camera, SpaceTarget& target, const SpaceRenderOptions& options, SpaceFrameStats& stats);
    bool feedbackRound(const SpaceRenderOptions& options, SpaceFrameStats& stats);
    void init();
    void produce(const Plan& plan);
    void produceOnCpu(const Plan& plan);
    void checkChildren(const std::vector<SpaceChild>& children) const;
    SpaceNodeInfo nodeInfo(NodeId node, uint32_t level) const;
    void setNodeBox(uint32_t node, const glm::vec3& lo, const glm::vec3& hi);
    void setEmptyNodeBox(uint32_t node);
    void runOps(const std::vector<Op>& ops);
    void bindJobs(const void* data, size_t bytes);
    void chooseAnchor(const glm::dvec3& eye, bool enabled, uint32_t maxDepth);
    glm::dvec4 nodeBox(NodeId node) const;  // (min xyz, side) of a node reached by production

    SpaceDesc desc_;
    std::shared_ptr<const SpaceGpuProducer> producer_;
    std::shared_ptr<const SpaceCpuProducer> cpuProducer_;
    std::unique_ptr<CacheManager> cache_;
    std::unique_ptr<GpuPools> pools_;
    gl::ShaderAssembler assembler_;
    gl::ProgramCache programs_;
    const gl::Program* renderProgram_ = nullptr;
    const gl::Program* opsProgram_ = nullptr;
    const gl::Program* produceProgram_ = nullptr;
    gl::Buffer jobs_;
    gl::Buffer boxes_;                 // SpaceNodeType::Bvh: GV_SPACE_BOX_VEC4S vec4 per node
    std::vector<glm::vec4> boxesCpu_;  // their CPU copy (the producer's node info)
    std::vector<uint64_t> nodeKey_;    // CPU producers: SpaceChild::key per node
    std::vector<uint8_t> nodeBrickType_;  // CPU producers: the brick type of each data node
    uint64_t cpuTilesProduced_ = 0, cpuBricksProduced_ = 0;
    gl::Fence fence_;
    GLuint timerQuery_ = 0;
    uint32_t frame_ = 0;
    uint32_t nodesPerTile_ = 8;
    std::vector<glm::dvec4> tileBox_;  // per tile: min corner of its parent's box (xyz) and the child side (w)
    std::vector<Request> requestScratch_;
    // The anchor's chain (the deepest cached node holding the eye, and its ancestors; level l
    // at [l]: the node and its box), where descents start.
    std::vector<uint32_t> chainNode_;
    std::vector<glm::dvec4> chainBox_;
};

} // namespace gv
