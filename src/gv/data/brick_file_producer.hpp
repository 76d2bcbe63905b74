// A CPU producer that streams a brick file (gv/data/brick_file.hpp) on demand: the node oracle
// answers empty / constant from the index alone (no voxel read), and a brick is read with pread
// on the worker thread that fills it, so regions rays never reach, and empty ones, are never read.
//
// Tree <-> file: tree level t is file level (levels - 1 - t), node (i, j, k) of level t is brick
// (i, j, k); the tree's finest level is file level 0 (terminal). The tree's cube spans
// B * 2^(levels-1) level-0 voxels per axis, the volume sits in its low corner, the rest is
// background (empty). model() places the volume's physical extent (dims * spacing, so
// anisotropic voxels keep their shape) centred in world [-1, 1]^3.
//
// Voxels go to channel 0 (R16F) normalised: (value - valueMin) / (valueMax - valueMin), so a
// transfer function over [0, 1] spans the volume's range (domainFor maps source units).
#pragma once

#include "gv/data/brick_file.hpp"
#include "gv/producer.hpp"
#include "gv/volume.hpp"

#include <atomic>
#include <memory>
#include <vector>

namespace gv {

struct BrickFileProducerOptions {
    // Threshold at production time, in source units: voxels below it are produced as background
    // and subtrees whose maximum is below it are empty (never read, never stored). Changing it
    // needs a new producer (and cache); a render-time threshold is a transfer-function edit.
    float threshold = -INFINITY;
};

class BrickFileProducer final : public CpuProducer {
public:
    explicit BrickFileProducer(std::shared_ptr<const BrickFile> file, BrickFileProducerOptions options = {});
    std::string name() const override { return "brick file " + file_->path(); }
    NodeAnswer classify(const NodeBox& box) const override;
    BrickResult produceBrick(const NodeBox& box, BrickVoxels& voxels) const override;
    // From the parent's brick: its index entry where that settles it (empty, uniform), else its
    // voxels within one parent voxel of the box (a payload read, counted in parentReads()).
    std::optional<bool> parentEmptyNear(const NodeBox& box) const override;
    // Payload reads made by parentEmptyNear (classifying the children of a brick reads it once
    // more than loading it does).
    uint64_t parentReads() const { return parentReads_.load(); }

    const BrickFile& file() const { return *file_; }
    // The tree this producer fills: `base` (pools, workers) with the file's brick geometry, depth,
    // one R16F channel, transfer-function shading and gradient normals (`lit` false: none).
    VolumeDesc treeDesc(VolumeDesc base, bool lit = true) const;
    uint32_t maxDepth() const { return file_->pyramid().levels - 1; }
    // Tree space -> world: the volume's extent centred in [-1, 1]^3, voxel axes turned to the
    // file's world frame (BrickFile::axes(): x right, y anterior, z superior for NIfTI).
    glm::mat4 model() const;
    // Source value -> the channel's normalised value (what transfer functions see).
    float normalise(float value) const;
    // A transfer function whose domain [lo, hi] is given in source units.
    TransferFunction withSourceDomain(TransferFunction tf, float lo, float hi) const;

    // Bricks whose payload was read, and whether brick `index` was (statistics and tests).
    uint64_t bricksRead() const { return file_->payloadReads(); }
    bool wasRead(uint64_t index) const { return read_[size_t(index)].load(std::memory_order_relaxed) != 0; }

private:
    bool locate(const NodeBox& box, uint32_t& level, glm::uvec3& brick) const;
    mutable std::atomic<uint64_t> parentReads_{0};
    std::shared_ptr<const BrickFile> file_;
    BrickFileProducerOptions options_;
    float scale_ = 1.0f;
    std::unique_ptr<std::atomic<uint8_t>[]> read_;
};

} // namespace gv
