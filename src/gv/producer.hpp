// Producers: what the cache calls when rays met missing data (docs/architecture.md, "Producers";
// the tutorial docs/tutorials/making-a-producer.md).
//
// A producer answers, for a node (tree-space box + level):
//   node oracle  per child: empty / constant(value) / has data / terminal. Empty stops all work
//                below it; constant costs one node and no brick.
//   brick fill   the voxels of the node's brick, border included; may answer "empty after all"
//                or "constant" so no slot is kept.
// Two flavours behind one interface:
//   CpuProducer  runs on worker threads; writes voxels through BrickVoxels into mapped memory
//                (the staging ring, or the pool itself when the pool is mapped).
//   GpuProducer  a GLSL text defining gv_produce_node and gv_produce_voxel, assembled into
//                glsl/gv/produce_nodes.comp and produce_brick.comp (one workgroup per brick).
#pragma once

#include "gv/layout.hpp"
#include "gv/tree.hpp"

#include <glm/glm.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace gv {

namespace gl { class Program; }

struct NodeBox {
    glm::vec3 min{0.0f};   // tree space
    float size = 1.0f;     // side: N^-level
    uint32_t level = 0;
    float voxelSize = 1.0f / 8.0f;  // size / B: the voxel side of this node's brick
    glm::vec3 centre() const { return min + glm::vec3(0.5f * size); }
};

enum class NodeKind : uint32_t {
    Empty = layout::GV_ANSWER_EMPTY,
    Constant = layout::GV_ANSWER_CONSTANT,
    Data = layout::GV_ANSWER_DATA,
};

struct NodeAnswer {
    NodeKind kind = NodeKind::Data;
    bool terminal = false;        // Data only: never subdivide below this node
    uint32_t constantValue = 0;   // Constant only: packed like a voxel of channel 0
    static NodeAnswer empty() { return {NodeKind::Empty, false, 0}; }
    static NodeAnswer constant(uint32_t packed) { return {NodeKind::Constant, false, packed}; }
    static NodeAnswer data(bool terminal = false) { return {NodeKind::Data, terminal, 0}; }
};

// Writable view of one brick's voxels, all channels. Coordinates include the border:
// x, y, z in [0, S) with S = B + 2b; voxel (b, b, b) is the first interior voxel.
class BrickVoxels {
public:
    BrickVoxels(const TreeLayout& layout, const NodeBox& box, uint32_t* const channelWords[]);

    uint32_t side() const { return side_; }
    // Tree-space centre of a voxel (border voxels lie outside the node box).
    glm::vec3 centre(uint32_t x, uint32_t y, uint32_t z) const {
        return box_.min + (glm::vec3(float(x), float(y), float(z)) - float(border_) + 0.5f) * voxelSize_;
    }
    float voxelSize() const { return voxelSize_; }
    const NodeBox& box() const { return box_; }

    // Writes channel `c` of a voxel: RGBA8 takes [0,1] components, R32F/R16F take v.x.
    void set(uint32_t c, uint32_t x, uint32_t y, uint32_t z, const glm::vec4& v);
    uint32_t word(uint32_t c, uint32_t voxel) const;  // packed storage (for uniformity checks)

private:
    const TreeLayout& layout_;
    NodeBox box_;
    uint32_t side_, border_;
    float voxelSize_;
    uint32_t* words_[layout::GV_MAX_CHANNELS];
};

enum class BrickAnswer { Data, Empty, Constant };

struct BrickResult {
    BrickAnswer answer = BrickAnswer::Data;
    uint32_t constantValue = 0;  // Constant only
};

class Producer {
public:
    virtual ~Producer() = default;
    virtual bool isGpu() const = 0;
    virtual std::string name() const = 0;
};

// Called from worker threads: implementations must be safe to call concurrently.
class CpuProducer : public Producer {
public:
    bool isGpu() const final { return false; }
    virtual NodeAnswer classify(const NodeBox& box) const = 0;
    virtual BrickResult produceBrick(const NodeBox& box, BrickVoxels& voxels) const = 0;
    // Whether the parent's brick is empty in channel 0 at every voxel that samples inside `box`
    // read (those within one parent voxel of it). The library asks before a brick that came out
    // empty becomes an empty node (the renderer skips those without the level blend; see
    // docs/architecture.md, "Constant and empty nodes"). Without an answer (the default) it fills
    // the parent's brick with produceBrick to find out; producers that know cheaply (an index of
    // empty bricks) answer here and save that fill.
    virtual std::optional<bool> parentEmptyNear(const NodeBox& box) const {
        (void)box;
        return std::nullopt;
    }
};

class GpuProducer : public Producer {
public:
    bool isGpu() const final { return true; }
    // GLSL defining:
    //   uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue);
    //   void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]);
    // plus any uniforms they read (set them in setUniforms). gv_produce_voxel may read
    // gv_brick_box_min / gv_brick_box_size, the node being produced.
    virtual std::string glsl() const = 0;
    virtual void setUniforms(const gl::Program& program) const { (void)program; }
    // True when gv_produce_voxel reads the parent's brick (gv/parent.glsl): bricks of one round
    // are then produced level by level so parents are complete before their children read them.
    virtual bool readsParentBrick() const { return false; }
};

// Packing helpers, identical to GLSL's packUnorm4x8 / packHalf2x16 / floatBitsToUint.
uint32_t packUnorm4x8(const glm::vec4& v);
glm::vec4 unpackUnorm4x8(uint32_t w);
uint32_t packVoxel(ChannelFormat format, const glm::vec4& v);

} // namespace gv
