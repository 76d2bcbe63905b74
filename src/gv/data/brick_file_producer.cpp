#include "gv/data/brick_file_producer.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

namespace gv {

using namespace brickfile;

BrickFileProducer::BrickFileProducer(std::shared_ptr<const BrickFile> file, BrickFileProducerOptions options)
    : file_(std::move(file)), options_(options) {
    if (!file_) throw Error(ErrorCode::BadArgument, "BrickFileProducer: no brick file given");
    const Header& h = file_->header();
    scale_ = h.valueMax > h.valueMin ? 1.0f / (h.valueMax - h.valueMin) : 0.0f;
    read_.reset(new std::atomic<uint8_t>[size_t(file_->pyramid().brickCount)]());
}

float BrickFileProducer::normalise(float value) const { return (value - file_->header().valueMin) * scale_; }

TransferFunction BrickFileProducer::withSourceDomain(TransferFunction tf, float lo, float hi) const {
    tf.domainMin = normalise(lo);
    tf.domainMax = normalise(hi);
    return tf;
}

VolumeDesc BrickFileProducer::treeDesc(VolumeDesc base, bool lit) const {
    base.tree.branching = 2;
    base.tree.brickSize = file_->header().brickSize;
    base.tree.brickBorder = file_->header().border;
    base.tree.maxDepth = maxDepth();
    base.tree.channels = {{ChannelFormat::R16F, "density"}};
    base.shading.transferFunction = true;
    base.shading.normals = lit ? NormalSource::Gradient : NormalSource::None;
    base.shading.gradientSign = -1.0f;  // densities grow inwards
    return base;
}

glm::mat4 BrickFileProducer::model() const {
    const Pyramid& p = file_->pyramid();
    const float cube = float(p.brickSize) * std::ldexp(1.0f, int(p.levels) - 1);  // level-0 voxels per tree side
    const glm::vec3 extent = glm::vec3(file_->dims()) * file_->spacing();
    const float s = 2.0f / std::max(extent.x, std::max(extent.y, extent.z));
    const glm::mat4 I(1.0f);
    // The file's orientation last, about the volume's centre: voxel axis a becomes world axis
    // |axes[a]| - 1, reversed where negative (a rotation or a reflection).
    glm::mat4 orient(0.0f);
    const glm::ivec3 axes = file_->axes();
    for (int a = 0; a < 3; ++a) orient[a][std::abs(axes[a]) - 1] = axes[a] < 0 ? -1.0f : 1.0f;
    orient[3][3] = 1.0f;
    return orient * glm::translate(I, -0.5f * s * extent) * glm::scale(I, s * cube * file_->spacing());
}

bool BrickFileProducer::locate(const NodeBox& box, uint32_t& level, glm::uvec3& brick) const {
    const Pyramid& p = file_->pyramid();
    if (box.level >= p.levels) return false;
    level = p.levels - 1 - box.level;
    const glm::vec3 i = glm::floor(box.min / box.size + 0.5f);
    if (i.x < 0.0f || i.y < 0.0f || i.z < 0.0f) return false;
    brick = glm::uvec3(i);
    const glm::uvec3 n = p.bricks[level];
    return brick.x < n.x && brick.y < n.y && brick.z < n.z;
}

std::optional<bool> BrickFileProducer::parentEmptyNear(const NodeBox& box) const {
    const Pyramid& p = file_->pyramid();
    if (box.level == 0 || box.level >= p.levels) return std::nullopt;
    const float parentSize = box.size * 2.0f;  // the pyramid halves: an octree
    const glm::vec3 parentMin = glm::floor(box.min / parentSize + 1e-3f) * parentSize;
    const uint32_t level = p.levels - box.level;  // the parent's level in the file (0 = finest)
    const glm::vec3 i = glm::floor(parentMin / parentSize + 0.5f);
    const glm::uvec3 n = p.bricks[level];
    if (i.x < 0.0f || i.y < 0.0f || i.z < 0.0f || i.x >= float(n.x) || i.y >= float(n.y) || i.z >= float(n.z)) return true;
    const glm::uvec3 brick(i);
    const IndexEntry& e = file_->entry(p.index(level, brick));
    const float background = file_->header().background;
    if ((e.flags & SubtreeEmpty) || e.subtreeMax < options_.threshold) return true;
    if (e.flags & Uniform) return e.subtreeMin == background;
    // The children of one parent are classified together: keep its voxels for the next child.
    thread_local const BrickFile* cachedFile = nullptr;
    thread_local uint64_t cachedIndex = ~uint64_t(0);
    thread_local std::vector<float> values;
    const uint64_t index = p.index(level, brick);
    if (cachedFile != file_.get() || cachedIndex != index) {
        file_->readBrick(level, brick, values);
        ++parentReads_;
        cachedFile = file_.get();
        cachedIndex = index;
    }
    const uint32_t side = p.side(), border = p.border;
    const float voxel = parentSize / float(p.brickSize);
    for (uint32_t z = 0, k = 0; z < side; ++z)
        for (uint32_t y = 0; y < side; ++y)
            for (uint32_t x = 0; x < side; ++x, ++k) {
                const glm::vec3 c = parentMin + (glm::vec3(float(x), float(y), float(z)) - float(border) + 0.5f) * voxel;
                const glm::vec3 outside = glm::max(glm::max(box.min - c, c - (box.min + box.size)), glm::vec3(0.0f));
                if (outside.x >= voxel || outside.y >= voxel || outside.z >= voxel) continue;
                const float v = values[k] < options_.threshold ? background : values[k];
                if (v != background) return false;
            }
    return true;
}

NodeAnswer BrickFileProducer::classify(const NodeBox& box) const {
    uint32_t level = 0;
    glm::uvec3 brick;
    // Outside the volume: background, empty where the parent's brick is empty near it too.
    if (!locate(box, level, brick)) return parentEmptyNear(box).value_or(true) ? NodeAnswer::empty() : NodeAnswer::data(false);
    const IndexEntry& e = file_->entry(file_->pyramid().index(level, brick));
    // Empty only where the parent's brick is empty around the node too (the library's rule for
    // empty nodes, docs/architecture.md): else a brick of background, which blends with it.
    if ((e.flags & SubtreeEmpty) || e.subtreeMax < options_.threshold)
        return parentEmptyNear(box).value_or(true) ? NodeAnswer::empty() : NodeAnswer::data(level == 0);
    if (e.flags & SubtreeConstant) return NodeAnswer::constant(packVoxel(ChannelFormat::R16F, glm::vec4(normalise(e.subtreeMin))));
    return NodeAnswer::data(level == 0);
}

BrickResult BrickFileProducer::produceBrick(const NodeBox& box, BrickVoxels& voxels) const {
    const Pyramid& p = file_->pyramid();
    if (voxels.side() != p.side())
        throw Error(ErrorCode::BadArgument, file_->path() + ": bricks are " + std::to_string(p.side()) + " voxels a side but the tree's are " +
                                                std::to_string(voxels.side()) + ": make the tree with BrickFileProducer::treeDesc");
    uint32_t level = 0;
    glm::uvec3 brick;
    if (!locate(box, level, brick)) return {BrickAnswer::Empty, 0};
    const uint64_t index = p.index(level, brick);
    const IndexEntry& e = file_->entry(index);
    if ((e.flags & SubtreeEmpty) || e.subtreeMax < options_.threshold) return {BrickAnswer::Empty, 0};
    thread_local std::vector<float> values;
    file_->readBrick(level, brick, values);
    if (!(e.flags & Uniform)) read_[size_t(index)].store(1, std::memory_order_relaxed);
    const float background = file_->header().background;
    bool empty = true;
    const uint32_t s = p.side();
    for (uint32_t z = 0, i = 0; z < s; ++z)
        for (uint32_t y = 0; y < s; ++y)
            for (uint32_t x = 0; x < s; ++x, ++i) {
                const float v = values[i] < options_.threshold ? background : values[i];
                empty = empty && v == background;
                voxels.set(0, x, y, z, glm::vec4(normalise(v)));
            }
    return {empty ? BrickAnswer::Empty : BrickAnswer::Data, 0};
}

} // namespace gv
