// The GigaVoxels brick file (.gvb): a pre-filtered mip pyramid of bricks with borders, written
// by gv-convert, read on demand by BrickFileProducer. This header is the one definition of the
// layout; docs/volume-file-format.md explains it.
//
//   offset 0          Header (128 bytes)
//   offset 128        IndexEntry[brickCount] (40 bytes each), level 0 first, then z, y, x
//                     (header.indexOffset = 128: its size follows from dims and B, so the
//                     converter writes each entry in place as soon as its brick is done)
//   after the index   brick payloads, in the order the converter finished them
//
// Level k's grid has ceil(dims / 2^k) voxels per axis: voxel i of level k is the mean of the
// 2x2x2 voxels 2i, 2i+1 of level k-1, where voxels outside the volume count as `background`.
// Level k has ceil(dimsK / B) bricks per axis; the last level has one brick (the tree's root).
// Brick (bx, by, bz) of level k holds level-k voxels [bx*B - b, bx*B + B + b) per axis (S = B + 2b
// per side, x fastest), outside the volume = background: the border a trilinear sample needs.
// Payload: S^3 little-endian float32, zstd-compressed when that is smaller (flag Compressed).
// Bricks whose S^3 voxels are all equal (flag Uniform) have no payload; their value is `min`.
// subtreeMin / subtreeMax cover the brick and every finer brick below it, so a node oracle
// answers "empty" (all background) or "constant" without reading a voxel.
// Checksums: CRC-32 (zlib) of each stored payload, of the index, and of the header.
#pragma once

#include "gv/error.hpp"
#include "gv/data/volume_source.hpp"

#include <glm/glm.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace gv {

namespace brickfile {

constexpr char kMagic[8] = {'G', 'V', 'B', 'R', 'I', 'C', 'K', 'S'};
constexpr uint32_t kVersion = 2;  // 2: the index right after the header (1: at the end)

enum Codec : uint32_t { CodecNone = 0, CodecZstd = 1 };

enum BrickFlags : uint32_t {
    Uniform = 1u << 0,        // all S^3 stored voxels equal `min`: no payload
    Compressed = 1u << 1,     // payload is a zstd frame
    SubtreeEmpty = 1u << 2,   // this brick and all below are `background`
    SubtreeConstant = 1u << 3,  // this brick and all below equal subtreeMin (== subtreeMax)
};

// Little-endian on disk (the converter and reader refuse big-endian hosts).
struct Header {                // 128 bytes
    char magic[8];             // offset 0: "GVBRICKS"
    uint32_t version;          // 8: kVersion
    uint32_t headerBytes;      // 12: sizeof(Header)
    uint32_t dims[3];          // 16: level-0 voxels per axis
    float spacing[3];          // 28: voxel side per axis (source units)
    uint32_t brickSize;        // 40: B, interior voxels per brick side
    uint32_t border;           // 44: b
    uint32_t levels;           // 48: mip levels, 0 = full resolution
    uint32_t codec;            // 52: Codec the converter was asked for
    float valueMin, valueMax;  // 56, 60: over level-0 voxels
    float background;          // 64: value outside the volume
    uint32_t sourceType;       // 68: ScalarType of the source
    uint64_t indexOffset;      // 72: 128 (sizeof(Header))
    uint64_t brickCount;       // 80: index entries
    uint32_t indexCrc;         // 88: CRC-32 of the index bytes
    uint32_t headerCrc;        // 92: CRC-32 of the header with this field 0
    int8_t axes[3];            // 96: VolumeInfo::axes of the source; 0 0 0 (older files): voxel order
    uint8_t reserved[29];      // 99: zero
};
static_assert(sizeof(Header) == 128, "brick file header is 128 bytes");

struct IndexEntry {            // 40 bytes
    uint64_t offset;           // 0: payload position in the file, after the index (0: no payload)
    uint32_t storedBytes;      // 8: payload bytes as stored
    uint32_t flags;            // 12: BrickFlags
    float min, max;            // 16, 20: over the S^3 stored voxels
    float subtreeMin, subtreeMax;  // 24, 28: over this brick and every brick below it
    uint32_t crc;              // 32: CRC-32 of the stored payload
    uint32_t reserved;         // 36: zero
};
static_assert(sizeof(IndexEntry) == 40, "brick index entry is 40 bytes");

// Level geometry, derived from dims and B (the same for writer and reader).
struct Pyramid {
    uint32_t brickSize = 8, border = 1, levels = 0;
    std::vector<glm::uvec3> dims;        // voxels per level
    std::vector<glm::uvec3> bricks;      // bricks per axis per level
    std::vector<uint64_t> firstBrick;    // index of the level's first entry
    uint64_t brickCount = 0;
    uint32_t side() const { return brickSize + 2 * border; }
    uint64_t index(uint32_t level, const glm::uvec3& b) const {
        const glm::uvec3& n = bricks[level];
        return firstBrick[level] + (uint64_t(b.z) * n.y + b.y) * n.x + b.x;
    }
};
Pyramid makePyramid(const glm::uvec3& dims, uint32_t brickSize, uint32_t border);

} // namespace brickfile

struct ConvertOptions {
    uint32_t brickSize = 8;       // must equal the rendering tree's TreeDesc::brickSize
    uint32_t border = 1;
    bool compress = true;         // zstd (level 3) where it makes a payload smaller
    float background = 0.0f;      // the value outside the volume (and of "empty" bricks)
    uint64_t maxMemory = 0;       // bytes the converter may hold; 0 = half of the machine's memory
                                  // (the whole volume in one read when it fits)
    // Called after each source slab with (slices read, total slices); may print a progress bar.
    std::function<void(uint32_t, uint32_t)> progress;
};

struct ConvertStats {
    uint64_t bricks = 0, bricksUniform = 0, bricksEmpty = 0, payloadBytes = 0, fileBytes = 0;
    uint64_t peakBytes = 0;       // memory the converter's buffers reached
    uint32_t sliceBatch = 0;      // source slices per read
    uint64_t nonFiniteVoxels = 0; // source voxels that were NaN or infinite, stored as the background
};

// Streams `source` into a brick file at `outPath`, through `outPath.partial.<pid>` renamed into
// place when complete; on every failure the partial file is removed (an exception, and with
// removePartialFilesOnSignals() SIGINT, SIGTERM and SIGHUP), so failures never fill a disk or a
// cache folder. Throws gv::Error: BadArgument when maxMemory is below what one slab of every
// level needs (the message gives the minimum), OutOfMemory when that minimum exceeds half of the
// machine's memory, Io when writing fails (the disk is full, say).
ConvertStats convertVolume(VolumeSource& source, const std::string& outPath, const ConvertOptions& options = {});
// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the partial files of conversions
// in progress, then end the process as the signal would have. For programs that convert (the
// gv-convert tool, the viewers that convert a volume on start); call once, early.
void removePartialFilesOnSignals();
// The memory convertVolume needs at least for `dims`: brick-row slabs of every level and one
// source slice (the index goes straight to the file).
uint64_t minimumConvertMemory(const glm::uvec3& dims, uint32_t brickSize, uint32_t border);

// A brick file opened for reading: header in memory, index mapped (mmap), payloads read on demand
// with pread (thread-safe: any number of threads may call readBrick at once).
class BrickFile {
public:
    // Validates magic, version, header and index checksums, geometry and every index entry;
    // throws gv::Error (Io, BadFile) naming the file, the field and the fix.
    explicit BrickFile(const std::string& path);
    ~BrickFile();
    BrickFile(const BrickFile&) = delete;
    BrickFile& operator=(const BrickFile&) = delete;

    const std::string& path() const { return path_; }
    const brickfile::Header& header() const { return header_; }
    const brickfile::Pyramid& pyramid() const { return pyramid_; }
    const brickfile::IndexEntry& entry(uint64_t index) const { return index_[index]; }
    glm::uvec3 dims() const { return glm::uvec3(header_.dims[0], header_.dims[1], header_.dims[2]); }
    glm::vec3 spacing() const { return glm::vec3(header_.spacing[0], header_.spacing[1], header_.spacing[2]); }
    // VolumeInfo::axes of the source: how voxel axes run in its world frame ({1, 2, 3}: voxel order).
    glm::ivec3 axes() const;

    // The S^3 floats of a brick (uniform bricks are filled, nothing is read). Verifies the
    // payload's CRC; throws gv::Error (BadFile) naming the brick on a mismatch.
    void readBrick(uint32_t level, const glm::uvec3& brick, std::vector<float>& out) const;
    // Payload reads so far (uniform bricks and index answers are not reads).
    uint64_t payloadReads() const { return reads_.load(); }
    uint64_t payloadBytesRead() const { return bytesRead_.load(); }

private:
    std::string path_;
    int fd_ = -1;
    brickfile::Header header_{};
    brickfile::Pyramid pyramid_;
    void* map_ = nullptr;  // header + index, mapped read-only
    size_t mapBytes_ = 0;
    const brickfile::IndexEntry* index_ = nullptr;
    mutable std::atomic<uint64_t> reads_{0}, bytesRead_{0};
};

} // namespace gv
