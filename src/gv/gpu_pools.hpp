// The GPU memory of one tree: the node pool, the usage stamps, the request buffer and its
// per-node stamps, the bricks (one buffer, or one 3D texture per channel), the frame block, and
// for device-local pools the mapped copies the CPU reads feedback from. GpuPools allocates them
// for a TreeLayout, binds them at gv/layout.glsl's binding points and reads them back; it knows
// nothing of frames, plans or producers (gv::Volume drives it). Layout: docs/architecture.md,
// "Data layout".
#pragma once

#include "gv/frame_uniforms.hpp"
#include "gv/gl/objects.hpp"
#include "gv/layout.hpp"
#include "gv/tree.hpp"

#include <cstdint>
#include <vector>

namespace gv {

// The sizes GpuPools allocates for, whatever the node and brick types: a voxel tree's come from
// its TreeLayout, a gv::Space's (GigaSpace node and brick types, gv/space.hpp) from its SpaceDesc.
struct PoolSizes {
    uint32_t tileCount = 0;       // node tiles, the null tile included
    uint32_t nodesPerTile = 0;    // nodes of a tile
    uint32_t brickCount = 0;      // brick slots, the null slot included
    uint64_t brickPoolWords = 0;  // words of the brick SSBO (0: the bricks live elsewhere, an atlas)
    uint32_t requestCapacity = 0; // request entries per pass
    size_t frameBlockBytes = 0;   // the uniform block the shaders read the frame from
    const char* owner = "Volume"; // who the errors name
    const char* fixNodes = "lower TreeDesc::nodePoolBytes / tileCount";
    const char* fixBricks = "lower TreeDesc::brickPoolBytes or use BrickStorage::Atlas";
    uint32_t nodeCount() const { return tileCount * nodesPerTile; }
};

class GpuPools {
public:
    // Throws gv::Error (OutOfMemory) naming the pool and the option to lower when one exceeds
    // the driver's GL_MAX_SHADER_STORAGE_BLOCK_SIZE. Mapped pools are host memory the CPU writes
    // node words and (buffer storage) bricks into; device-local ones are written by kernels only
    // (and by the CPU through uploads).
    GpuPools(const TreeLayout& layout, bool mapped);
    // Pools of any node and brick type: one brick SSBO of sizes.brickPoolWords words.
    GpuPools(const PoolSizes& sizes, bool mapped);

    // Shader storage bindings GV_BINDING_NODES ... GV_BINDING_BRICKS, the atlas texture units
    // and the frame block's uniform binding.
    void bind() const;
    // Atlas storage: each channel's texture on image unit GV_IMAGE_ATLAS + c (producers write).
    void bindAtlasImages() const;

    // After a pass, before the fence the CPU waits on: device-local pools copy the used stamp
    // ranges and the request buffer to their mapped readbacks (nothing to do when mapped).
    void copyFeedbackForCpu(uint32_t tileEnd, uint32_t slotEnd) const;
    // What the CPU reads the feedback from (valid after the fence that follows the copy).
    const uint32_t* usageCpu() const { return (usageReadback_.id() ? usageReadback_ : usage_).mappedAs<const uint32_t>(); }
    // The same words, for the volume's partial rounds, which carry older stamps forward before plan().
    uint32_t* usageCpuWritable() { return (usageReadback_.id() ? usageReadback_ : usage_).mappedAs<uint32_t>(); }
    const uint32_t* requestsCpu() const {
        return (requestsReadback_.id() ? requestsReadback_ : requests_).mappedAs<const uint32_t>();
    }

    // The frame block (persistently mapped, write-only for the CPU: never read through it).
    // Slot 0 is the one bind() binds. Slots 1 and 2 are a ring for renders that overlap the
    // next frame's CPU work (RenderOptions::overlapProduction): a slot is written only once the
    // render that read it two frames ago has finished, and bound with bindFrameBlock.
    static constexpr uint32_t kFrameBlockSlots = 3;
    FrameUniforms* frameBlock(uint32_t slot = 0) {
        return reinterpret_cast<FrameUniforms*>(static_cast<uint8_t*>(frameUbo_.mapped()) + slot * frameBlockStride_);
    }
    void* frameBlockBytes() { return frameUbo_.mapped(); }
    void bindFrameBlock(uint32_t slot) const;

    bool mapped() const { return mapped_; }
    // CPU producers write bricks straight into the pool (mapped buffer storage).
    bool bricksMapped() const { return mapped_ && layout_.storage == BrickStorage::Buffer; }

    const PoolSizes& sizes() const { return sizes_; }
    gl::Buffer& nodes() { return nodes_; }
    const gl::Buffer& nodes() const { return nodes_; }
    gl::Buffer& requests() { return requests_; }
    const gl::Buffer& bricks() const { return bricks_; }                    // Buffer storage only
    gl::Buffer& bricks() { return bricks_; }
    const gl::Texture& atlas(uint32_t channel) const { return atlas_[channel]; }  // Atlas storage only

    // Copies for tests and tools (each stalls): one brick of one channel as packed words (the
    // layout of buffer storage, R16F two voxels a word) whatever the storage; the node pool;
    // the request stamps.
    std::vector<uint32_t> readBrick(uint32_t slot, uint32_t channel) const;
    std::vector<uint32_t> readNodes() const;
    std::vector<uint32_t> readRequestStamps() const;
    // Zeroes the request stamps (before a subdivision stamp's 30 frame bits wrap: gv/layout.glsl).
    void clearRequestStamps() { requestStamps_.clearToZero(); }

private:
    void allocate(bool atlas);
    TreeLayout layout_;           // voxel trees only (default-constructed for other types)
    PoolSizes sizes_;
    bool mapped_ = false;
    gl::Buffer nodes_, usage_, requests_, requestStamps_, bricks_;
    gl::Buffer occupancy_;  // TreeLayout::occupancy: GV_OCCUPANCY_WORDS per brick slot
    // Device-local only: rays write usage and requests into GPU memory (a mapped buffer lives in
    // host memory, where every stamp would cross the bus); one copy per pass brings the used
    // ranges to these mapped buffers for the CPU.
    gl::Buffer usageReadback_, requestsReadback_;
    gl::Texture atlas_[layout::GV_MAX_CHANNELS];
    gl::Buffer frameUbo_;
    size_t frameBlockStride_ = 0;  // frameBlockBytes rounded up to GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT
};

// A buffer mapped persistently and coherently (CPU-written; `cpuReads` adds read access).
gl::Buffer makeMappedBuffer(size_t bytes, bool cpuReads, const char* label);

} // namespace gv
