#include "gv/data/mesh_sdf_source.hpp"

#include "gv/error.hpp"
#include "gv/worker_pool.hpp"

#include <algorithm>
#include <atomic>

namespace gv {

namespace {

using namespace brickfile;

bool isBrickSizeTimesPowerOfTwo(uint32_t resolution, uint32_t brickSize) {
    if (brickSize == 0 || resolution < brickSize || resolution % brickSize != 0) return false;
    const uint32_t ratio = resolution / brickSize;
    return (ratio & (ratio - 1)) == 0;
}

// The slices come in blocks of this many voxels a side: one closest-point search per voxel near
// the surface, one winding number for a whole block out of the band's reach.
constexpr uint32_t kBlock = 8;

class MeshSdfSource final : public VolumeSource {
public:
    MeshSdfSource(std::shared_ptr<const MeshBvh> bvh, const MeshSdfOptions& options)
        : bvh_(std::move(bvh)), options_(options), workers_(options.threads) {
        info_.path = bvh_->mesh().source + " (signed distance)";
        info_.dims = glm::uvec3(options.resolution);
        info_.spacing = glm::vec3(1.0f / float(options.resolution));
        info_.type = ScalarType::F32;
    }
    const VolumeInfo& info() const override { return info_; }

    void readSlices(uint32_t z0, uint32_t count, float* out) override {
        const uint32_t n = options_.resolution;
        if (uint64_t(z0) + count > n)
            throw Error(ErrorCode::BadArgument, info_.path + ": slices " + std::to_string(z0) + " + " + std::to_string(count) +
                                                    " run past the grid's " + std::to_string(n));
        const uint32_t blocksPerSide = (n + kBlock - 1) / kBlock;
        // Slab rows of blocks, in z order, so the progress is the slices finished.
        for (uint32_t zStart = z0; zStart < z0 + count; zStart += kBlock) {
            const uint32_t zEnd = std::min(zStart + kBlock, z0 + count);
            workers_.parallelFor(size_t(blocksPerSide) * blocksPerSide, [&](size_t b) {
                const glm::uvec3 lo(uint32_t(b % blocksPerSide) * kBlock, uint32_t(b / blocksPerSide) * kBlock, zStart);
                const glm::uvec3 hi(std::min(lo.x + kBlock, n), std::min(lo.y + kBlock, n), zEnd);
                fillBlock(lo, hi, z0, out);
                return true;
            });
            if (options_.progress) options_.progress(zEnd, n);
        }
    }

private:
    glm::vec3 centre(const glm::uvec3& v) const { return (glm::vec3(v) + 0.5f) / float(options_.resolution); }

    // Writes voxels [lo, hi) into `slab`, whose first slice is z0 (x fastest).
    void fillBlock(const glm::uvec3& lo, const glm::uvec3& hi, uint32_t z0, float* slab) const {
        const uint32_t n = options_.resolution;
        const float band = options_.bandTreeUnits();
        auto at = [&](uint32_t x, uint32_t y, uint32_t z) -> float& { return slab[(size_t(z - z0) * n + y) * n + x]; };
        const glm::vec3 first = centre(lo), last = centre(hi - 1u);
        if (!bvh_->anyWithin(first, last, band)) {
            // No triangle within the band of any centre: the block is on one side of the surface.
            const float depth = bvh_->inside(0.5f * (first + last)) ? band : -band;
            for (uint32_t z = lo.z; z < hi.z; ++z)
                for (uint32_t y = lo.y; y < hi.y; ++y)
                    for (uint32_t x = lo.x; x < hi.x; ++x) at(x, y, z) = depth;
            return;
        }
        for (uint32_t z = lo.z; z < hi.z; ++z)
            for (uint32_t y = lo.y; y < hi.y; ++y)
                for (uint32_t x = lo.x; x < hi.x; ++x) {
                    const glm::vec3 p = centre({x, y, z});
                    const float distance = std::min(bvh_->closest(p, band).distance, band);
                    at(x, y, z) = bvh_->inside(p) ? distance : -distance;
                }
    }

    std::shared_ptr<const MeshBvh> bvh_;
    MeshSdfOptions options_;
    VolumeInfo info_;
    WorkerPool workers_;
};

} // namespace

void checkMeshSdfOptions(const MeshSdfOptions& options, const std::string& resolutionName, const std::string& bandName) {
    if (!isBrickSizeTimesPowerOfTwo(options.resolution, options.brickSize) || options.resolution > 8192)
        throw Error(ErrorCode::BadArgument, resolutionName + " " + std::to_string(options.resolution) +
                                                ": give the brick size times a power of two, at most 8192 (e.g. " +
                                                std::to_string(options.brickSize * 16) + ", " +
                                                std::to_string(options.brickSize * 32) + "), so the bricks fill the tree's cube");
    // A quarter of the cube: beyond that the band would reach the cube's faces around a fitted
    // mesh, and the outside would no longer be the uniform background.
    if (!(options.band >= 1.0f) || !(options.bandTreeUnits() <= 0.25f))
        throw Error(ErrorCode::BadArgument, bandName + " " + std::to_string(options.band) +
                                                ": give a band of at least 1 finest voxel and at most a quarter of the cube (" +
                                                std::to_string(options.resolution / 4) + " voxels at this resolution)");
}

std::unique_ptr<VolumeSource> makeMeshSdfSource(std::shared_ptr<const MeshBvh> bvh, const MeshSdfOptions& options) {
    if (!bvh) throw Error(ErrorCode::BadArgument, "makeMeshSdfSource: no mesh given");
    checkMeshSdfOptions(options);
    return std::make_unique<MeshSdfSource>(std::move(bvh), options);
}

ConvertOptions meshSdfConvertOptions(const MeshSdfOptions& sdf, ConvertOptions convert) {
    convert.brickSize = sdf.brickSize;
    convert.background = -sdf.bandTreeUnits();
    return convert;
}

ConvertStats convertMeshSdf(std::shared_ptr<const MeshBvh> bvh, const std::string& outPath, const MeshSdfOptions& sdf,
                            ConvertOptions convert) {
    auto source = makeMeshSdfSource(std::move(bvh), sdf);
    return convertVolume(*source, outPath, meshSdfConvertOptions(sdf, convert));
}

MeshSdfProducer::MeshSdfProducer(std::shared_ptr<const BrickFile> file, SdfBand band)
    : stream_(std::move(file)), band_(band) {
    const Pyramid& p = this->file().pyramid();
    const uint32_t cube = p.brickSize << (p.levels - 1);
    const glm::uvec3 dims = this->file().dims();
    if (dims != glm::uvec3(cube))
        throw Error(ErrorCode::BadArgument, this->file().path() + ": dims " + std::to_string(dims.x) + "x" + std::to_string(dims.y) +
                                                "x" + std::to_string(dims.z) +
                                                " do not fill the tree's cube: convert the mesh with gv-convert --mesh (a resolution "
                                                "of brick size * 2^k)");
}

float MeshSdfProducer::depthScale() const {
    const Header& h = file().header();
    return h.valueMax > h.valueMin ? h.valueMax - h.valueMin : 1.0f;
}

MeshSdfProducer::BandKind MeshSdfProducer::bandKind(uint64_t index, float voxelSize, const SdfBand& band) const {
    const IndexEntry& e = file().entry(index);
    const float margin = kSdfBandMarginVoxels * voxelSize;
    if (e.subtreeMax + margin < band.low) return BandKind::Empty;
    if (e.subtreeMin - margin > band.high) return BandKind::Inside;
    return BandKind::Data;
}

NodeAnswer MeshSdfProducer::classify(const NodeBox& box) const {
    const NodeAnswer answer = stream_.classify(box);
    if (answer.kind != NodeKind::Data) return answer;
    // Data within the file: the node is inside the grid (the file answers outside it empty).
    const Pyramid& p = file().pyramid();
    const uint32_t level = p.levels - 1 - box.level;
    const glm::uvec3 brick(glm::floor(box.min / box.size + 0.5f));
    const uint64_t index = p.index(level, brick);
    switch (bandKind(index, box.voxelSize, band_)) {
    case BandKind::Empty: return NodeAnswer::empty();
    case BandKind::Inside: {
        // Solid for the hook, but a constant answer stands for the node's brick word for word
        // (docs/architecture.md, "Constant and empty nodes"): only a brick of one depth is one.
        // Near the band's saturation the mip means differ a little (0.995 against 1.0) and stay
        // bricks; deeper the file holds the subtree as constant already.
        const IndexEntry& e = file().entry(index);
        if (e.min == e.max) return NodeAnswer::constant(packVoxel(ChannelFormat::R16F, glm::vec4(e.min)));
        break;
    }
    case BandKind::Data: break;
    }
    return answer;
}

std::vector<std::pair<glm::vec3, glm::vec3>> MeshSdfProducer::nodesChangedBy(const SdfBand& before, const SdfBand& after) const {
    std::vector<std::pair<glm::vec3, glm::vec3>> boxes;
    if (before == after) return boxes;
    const Pyramid& p = file().pyramid();
    // Coarsest level first; `skip` marks the bricks whose subtree needs no further look.
    std::vector<uint8_t> skip(size_t(p.brickCount), 0);
    for (uint32_t treeLevel = 0; treeLevel < p.levels; ++treeLevel) {
        const uint32_t level = p.levels - 1 - treeLevel;
        const float size = std::ldexp(1.0f, -int(treeLevel));
        const float voxel = size / float(p.brickSize);
        const glm::uvec3 n = p.bricks[level];
        for (uint32_t z = 0; z < n.z; ++z)
            for (uint32_t y = 0; y < n.y; ++y)
                for (uint32_t x = 0; x < n.x; ++x) {
                    const glm::uvec3 b(x, y, z);
                    const uint64_t index = p.index(level, b);
                    if (treeLevel > 0 && skip[size_t(p.index(level + 1, b / 2u))]) {
                        skip[size_t(index)] = 1;
                        continue;
                    }
                    const IndexEntry& e = file().entry(index);
                    // The file's own answers (empty, constant) do not depend on the band.
                    if (e.flags & (SubtreeEmpty | SubtreeConstant)) {
                        skip[size_t(index)] = 1;
                        continue;
                    }
                    const BandKind was = bandKind(index, voxel, before), is = bandKind(index, voxel, after);
                    if (was != is) {
                        const glm::vec3 lo = glm::vec3(b) * size;
                        boxes.emplace_back(lo + 0.25f * voxel, lo + glm::vec3(size - 0.25f * voxel));
                    }
                    skip[size_t(index)] = was != is || (was != BandKind::Data && is != BandKind::Data);
                }
    }
    return boxes;
}

} // namespace gv
