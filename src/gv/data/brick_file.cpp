#include "gv/data/brick_file.hpp"
#include "gv/data/brick_file_checksum.hpp"

#include <zlib.h>
#include <zstd.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>

namespace gv {

namespace brickfile {

Pyramid makePyramid(const glm::uvec3& dims, uint32_t brickSize, uint32_t border) {
    Pyramid p;
    p.brickSize = brickSize;
    p.border = border;
    glm::uvec3 d = dims;
    for (;;) {
        const glm::uvec3 n = (d + glm::uvec3(brickSize - 1)) / brickSize;
        p.dims.push_back(d);
        p.bricks.push_back(n);
        p.firstBrick.push_back(p.brickCount);
        p.brickCount += uint64_t(n.x) * n.y * n.z;
        if (n == glm::uvec3(1)) break;
        d = (d + glm::uvec3(1)) / 2u;
    }
    p.levels = uint32_t(p.dims.size());
    return p;
}

uint32_t crc(const void* data, size_t bytes) {
    uLong c = crc32(0L, Z_NULL, 0);
    const uint8_t* p = static_cast<const uint8_t*>(data);
    while (bytes > 0) {  // crc32 takes a uInt length
        const uInt n = uInt(std::min<size_t>(bytes, 1u << 30));
        c = crc32(c, p, n);
        p += n;
        bytes -= n;
    }
    return uint32_t(c);
}

uint32_t headerCrc(Header h) {
    h.headerCrc = 0;
    return crc(&h, sizeof h);
}

} // namespace brickfile

using namespace brickfile;

namespace {

[[noreturn]] void badFile(const std::string& path, const std::string& what) {
    throw Error(ErrorCode::BadFile, path + ": " + what);
}

bool littleEndianHost() {
    const uint16_t one = 1;
    uint8_t first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

void checkGeometry(const std::string& where, uint32_t brickSize, uint32_t border) {
    if (brickSize < 2 || brickSize > 64)
        throw Error(ErrorCode::BadArgument, where + ": brick size " + std::to_string(brickSize) + " must be 2..64 (the tree's B)");
    if (border < 1 || border > 4 || border >= brickSize)
        throw Error(ErrorCode::BadArgument, where + ": brick border " + std::to_string(border) + " must be 1..4 and below the brick size");
}

// Writes `bytes` at `offset` of the output, all or an error naming the file.
void writeAt(int fd, const std::string& path, const void* data, size_t bytes, uint64_t offset) {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    while (bytes > 0) {
        const ssize_t n = ::pwrite(fd, p, bytes, off_t(offset));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw Error(ErrorCode::Io, path + ": write failed (" + std::strerror(errno) + "); check the disk space");
        p += n;
        bytes -= size_t(n);
        offset += uint64_t(n);
    }
}

// The streaming pyramid builder. Each level keeps the few z-slices its next brick row needs;
// every second slice of level k makes one slice of level k+1. Index entries go straight to
// their place in the file (the index size is known from the dims), so the converter holds no
// index: a parent's subtree range is its own range widened by its children's entries, read
// back from the file, which are always written first (a row of level k is emitted before the
// slice that completes it is passed on to level k+1, and a level-k+1 row needs level-k slices
// past the end of its children's rows).
class PyramidWriter {
public:
    PyramidWriter(const Pyramid& pyramid, const ConvertOptions& options, int fd, const std::string& outPath)
        : p_(pyramid), options_(options), fd_(fd), outPath_(outPath), levels_(pyramid.levels) {
        const uint32_t s = p_.side();
        voxels_.resize(size_t(s) * s * s);
        if (options.compress) {
            compressed_.resize(ZSTD_compressBound(voxels_.size() * 4));
            cctx_ = ZSTD_createCCtx();
            if (!cctx_) throw Error(ErrorCode::OutOfMemory, "gv-convert: zstd could not allocate a compression context");
        }
        offset_ = payloadStart(p_);
        held_ = voxels_.size() * 4 + compressed_.size();
        peak_ = held_;
    }
    ~PyramidWriter() {
        if (cctx_) ZSTD_freeCCtx(cctx_);
    }
    PyramidWriter(const PyramidWriter&) = delete;
    PyramidWriter& operator=(const PyramidWriter&) = delete;

    static uint64_t payloadStart(const Pyramid& p) { return sizeof(Header) + p.brickCount * sizeof(IndexEntry); }

    void pushSlice(uint32_t level, uint32_t z, std::vector<float> slice) {
        Level& L = levels_[level];
        hold(int64_t(slice.size() * 4));
        std::vector<float> next;
        const bool makesNext = level + 1 < p_.levels && z % 2 == 1;
        if (level + 1 < p_.levels) {
            if (z % 2 == 0) {
                L.pending = slice;
                hold(int64_t(L.pending.size() * 4));
            } else {
                next = downsample(level, L.pending, &slice);
                hold(-int64_t(L.pending.size() * 4));
                L.pending.clear();
                L.pending.shrink_to_fit();
            }
        }
        if (L.slices.empty()) L.firstZ = z;
        L.slices.push_back(std::move(slice));
        ++L.received;
        emitReadyRows(level, false);
        if (makesNext) pushSlice(level + 1, z / 2, std::move(next));
    }

    // The source has no more slices: finish every level from the finest up.
    void finish() {
        for (uint32_t level = 0; level < p_.levels; ++level) {
            Level& L = levels_[level];
            emitReadyRows(level, true);
            if (level + 1 < p_.levels && !L.pending.empty()) {
                std::vector<float> next = downsample(level, L.pending, nullptr);
                hold(-int64_t(L.pending.size() * 4));
                L.pending.clear();
                pushSlice(level + 1, L.received / 2, std::move(next));
            }
        }
    }

    uint64_t payloadBytes() const { return payloadBytes_; }
    uint64_t peak() const { return peak_; }
    uint64_t fileEnd() const { return offset_; }
    uint64_t uniform() const { return uniform_; }
    uint64_t empty() const { return empty_; }

private:
    struct Level {
        std::deque<std::vector<float>> slices;  // consecutive z from firstZ
        uint32_t firstZ = 0, received = 0, nextRow = 0;
        std::vector<float> pending;             // even slice waiting for its odd partner
    };

    void hold(int64_t bytes) {
        held_ = uint64_t(int64_t(held_) + bytes);
        peak_ = std::max(peak_, held_);
    }

    // Level+1 slice from slices 2z and 2z+1 of `level` (b null: past the end, background).
    std::vector<float> downsample(uint32_t level, const std::vector<float>& a, const std::vector<float>* b) const {
        const glm::uvec3 d = p_.dims[level], n = p_.dims[level + 1];
        const float bg = options_.background;
        std::vector<float> out(size_t(n.x) * n.y);
        auto at = [&](const std::vector<float>* s, uint32_t x, uint32_t y) {
            return s && x < d.x && y < d.y ? (*s)[size_t(y) * d.x + x] : bg;
        };
        for (uint32_t y = 0; y < n.y; ++y)
            for (uint32_t x = 0; x < n.x; ++x) {
                // Summed in a fixed order in double: the reference in the tests does the same.
                double sum = 0.0;
                for (const std::vector<float>* s : {&a, b})
                    for (uint32_t dy = 0; dy < 2; ++dy)
                        for (uint32_t dx = 0; dx < 2; ++dx) sum += double(at(s, 2 * x + dx, 2 * y + dy));
                out[size_t(y) * n.x + x] = float(sum / 8.0);
            }
        return out;
    }

    void emitReadyRows(uint32_t level, bool final) {
        Level& L = levels_[level];
        const uint32_t B = p_.brickSize, b = p_.border;
        const glm::uvec3 d = p_.dims[level];
        while (L.nextRow < p_.bricks[level].z) {
            const uint32_t needed = std::min(d.z, (L.nextRow + 1) * B + b);
            if (!final && L.received < needed) break;
            emitRow(level, L.nextRow);
            ++L.nextRow;
            // Slices below the next row's lower border are done with.
            const int64_t keepFrom = int64_t(L.nextRow) * B - b;
            while (!L.slices.empty() && int64_t(L.firstZ) < keepFrom) {
                hold(-int64_t(L.slices.front().size() * 4));
                L.slices.pop_front();
                ++L.firstZ;
            }
        }
    }

    uint64_t entryOffset(uint32_t level, const glm::uvec3& brick) const {
        return sizeof(Header) + p_.index(level, brick) * sizeof(IndexEntry);
    }

    // Subtree range: the brick's own range widened by its children's subtree ranges (children
    // outside the finer level's grid lie outside the volume: background).
    void subtreeRange(uint32_t level, const glm::uvec3& brick, IndexEntry& e) const {
        e.subtreeMin = e.min;
        e.subtreeMax = e.max;
        if (level == 0) return;
        const glm::uvec3 fine = p_.bricks[level - 1];
        for (uint32_t c = 0; c < 8; ++c) {
            const glm::uvec3 child(2 * brick.x + (c & 1), 2 * brick.y + ((c >> 1) & 1), 2 * brick.z + (c >> 2));
            float lo = options_.background, hi = options_.background;
            if (child.x < fine.x && child.y < fine.y && child.z < fine.z) {
                IndexEntry ce{};
                if (::pread(fd_, &ce, sizeof ce, off_t(entryOffset(level - 1, child))) != ssize_t(sizeof ce))
                    throw Error(ErrorCode::Io, outPath_ + ": reading back an index entry failed (" + std::strerror(errno) + ")");
                // Written entries have a payload offset or a flag; a hole of zeros would mean the
                // child came after its parent, which the emission order rules out.
                if (ce.offset == 0 && ce.flags == 0)
                    throw Error(ErrorCode::BadArgument, outPath_ + ": internal error, a brick was written before its children");
                lo = ce.subtreeMin;
                hi = ce.subtreeMax;
            }
            e.subtreeMin = std::min(e.subtreeMin, lo);
            e.subtreeMax = std::max(e.subtreeMax, hi);
        }
    }

    void emitRow(uint32_t level, uint32_t bz) {
        const Level& L = levels_[level];
        const uint32_t B = p_.brickSize, b = p_.border, s = p_.side();
        const glm::uvec3 d = p_.dims[level];
        const float bg = options_.background;
        for (uint32_t by = 0; by < p_.bricks[level].y; ++by)
            for (uint32_t bx = 0; bx < p_.bricks[level].x; ++bx) {
                const glm::ivec3 origin = glm::ivec3(int(bx * B), int(by * B), int(bz * B)) - int(b);
                float lo = INFINITY, hi = -INFINITY;
                for (uint32_t lz = 0; lz < s; ++lz) {
                    const int z = origin.z + int(lz);
                    const bool zIn = z >= 0 && uint32_t(z) < d.z;
                    const std::vector<float>* slice = zIn ? &L.slices[size_t(uint32_t(z) - L.firstZ)] : nullptr;
                    for (uint32_t ly = 0; ly < s; ++ly) {
                        const int y = origin.y + int(ly);
                        const bool yIn = zIn && y >= 0 && uint32_t(y) < d.y;
                        for (uint32_t lx = 0; lx < s; ++lx) {
                            const int x = origin.x + int(lx);
                            const float v = yIn && x >= 0 && uint32_t(x) < d.x ? (*slice)[size_t(y) * d.x + size_t(x)] : bg;
                            voxels_[(size_t(lz) * s + ly) * s + lx] = v;
                            lo = std::min(lo, v);
                            hi = std::max(hi, v);
                        }
                    }
                }
                const glm::uvec3 brick(bx, by, bz);
                IndexEntry e{};
                e.min = lo;
                e.max = hi;
                subtreeRange(level, brick, e);
                if (e.subtreeMin == e.subtreeMax) {
                    e.flags |= SubtreeConstant;
                    if (e.subtreeMin == bg) e.flags |= SubtreeEmpty;
                }
                empty_ += (e.flags & SubtreeEmpty) != 0;
                // Bit equality, not ==: -0 and +0 differ in the payload.
                bool uniform = true;
                for (size_t i = 1; i < voxels_.size() && uniform; ++i) uniform = std::memcmp(&voxels_[i], &voxels_[0], 4) == 0;
                if (uniform) {
                    e.flags |= Uniform;
                    ++uniform_;
                } else {
                    const size_t rawBytes = voxels_.size() * 4;
                    const void* payload = voxels_.data();
                    size_t bytes = rawBytes;
                    if (cctx_) {
                        const size_t n = ZSTD_compressCCtx(cctx_, compressed_.data(), compressed_.size(), voxels_.data(), rawBytes, 3);
                        if (!ZSTD_isError(n) && n < rawBytes) {
                            payload = compressed_.data();
                            bytes = n;
                            e.flags |= Compressed;
                        }
                    }
                    e.offset = offset_;
                    e.storedBytes = uint32_t(bytes);
                    e.crc = crc(payload, bytes);
                    writeAt(fd_, outPath_, payload, bytes, offset_);
                    offset_ += bytes;
                    payloadBytes_ += bytes;
                }
                writeAt(fd_, outPath_, &e, sizeof e, entryOffset(level, brick));
            }
    }

    const Pyramid& p_;
    const ConvertOptions& options_;
    int fd_;
    const std::string& outPath_;
    std::vector<Level> levels_;
    std::vector<float> voxels_;
    std::vector<uint8_t> compressed_;
    ZSTD_CCtx* cctx_ = nullptr;
    uint64_t offset_ = 0, payloadBytes_ = 0, held_ = 0, peak_ = 0, uniform_ = 0, empty_ = 0;
};

constexpr uint64_t kCrcChunk = uint64_t(1) << 16;  // bytes of index read back at a time

} // namespace

uint64_t minimumConvertMemory(const glm::uvec3& dims, uint32_t brickSize, uint32_t border) {
    const Pyramid p = makePyramid(dims, brickSize, border);
    uint64_t bytes = std::min<uint64_t>(kCrcChunk, p.brickCount * sizeof(IndexEntry));  // the index read back for its checksum
    for (uint32_t level = 0; level < p.levels; ++level)
        bytes += uint64_t(p.dims[level].x) * p.dims[level].y * 4 * (p.side() + 1);  // a row's slabs + the pending slice
    const uint64_t brickBytes = uint64_t(p.side()) * p.side() * p.side() * 4;
    return bytes + uint64_t(dims.x) * dims.y * 4 + brickBytes + ZSTD_compressBound(size_t(brickBytes));
}

namespace {

// Partial files of the conversions in progress, for the signal handler: fixed storage. A slot
// is claimed (free -> writing), its path written, then published (ready, a release store); the
// handler reads only ready slots, after an acquire load, and calls only unlink
// (async-signal-safe), so it needs no lock.
enum : int { kSlotFree = 0, kSlotWriting = 1, kSlotReady = 2 };
struct PartialSlot {
    std::atomic<int> state{kSlotFree};
    char path[4096] = {};
};
std::array<PartialSlot, 8> g_partials;

// Registers a partial file for the signal handler (not when all slots are taken: the removal on
// destruction still covers exceptions) and removes it on destruction unless kept.
class PartialFile {
public:
    explicit PartialFile(std::string path) : path_(std::move(path)) {
        if (path_.size() >= sizeof(PartialSlot::path)) return;
        for (PartialSlot& s : g_partials) {
            int expected = kSlotFree;
            if (!s.state.compare_exchange_strong(expected, kSlotWriting, std::memory_order_acquire)) continue;
            std::memcpy(s.path, path_.c_str(), path_.size() + 1);
            s.state.store(kSlotReady, std::memory_order_release);
            slot_ = &s;
            break;
        }
    }
    ~PartialFile() {
        if (!kept_) ::unlink(path_.c_str());
        if (slot_) slot_->state.store(kSlotFree, std::memory_order_release);
    }
    PartialFile(const PartialFile&) = delete;
    PartialFile& operator=(const PartialFile&) = delete;
    void keep() { kept_ = true; }  // renamed into place: nothing to remove

private:
    std::string path_;
    PartialSlot* slot_ = nullptr;
    bool kept_ = false;
};

extern "C" void gvRemovePartialFiles(int signal) {
    for (PartialSlot& s : g_partials)
        if (s.state.load(std::memory_order_acquire) == kSlotReady) ::unlink(s.path);
    // Then end as the signal would have: its default action, raised again. Reset here, not by
    // SA_RESETHAND: timeout(1) and shells send the signal twice (to the process and its group),
    // and with SA_RESETHAND the second, taken by another thread, killed the process before the
    // first handler had removed anything (2 runs in 5 left the partial file).
    ::signal(signal, SIG_DFL);
    ::raise(signal);
}

} // namespace

void removePartialFilesOnSignals() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction action {};
        action.sa_handler = gvRemovePartialFiles;
        sigemptyset(&action.sa_mask);
        for (int other : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&action.sa_mask, other);
        ::sigaction(sig, &action, nullptr);
    }
}

ConvertStats convertVolume(VolumeSource& source, const std::string& outPath, const ConvertOptions& options) {
    if (!littleEndianHost()) throw Error(ErrorCode::BadArgument, "gv-convert: brick files are little-endian; this host is not");
    checkGeometry("gv-convert", options.brickSize, options.border);
    if (!std::isfinite(options.background))
        throw Error(ErrorCode::BadArgument, "gv-convert: the background value must be finite");
    const VolumeInfo& info = source.info();
    const Pyramid p = makePyramid(info.dims, options.brickSize, options.border);
    const uint64_t sliceBytes = info.sliceVoxels() * 4;
    const uint64_t minimum = minimumConvertMemory(info.dims, options.brickSize, options.border);
    if (options.maxMemory != 0 && options.maxMemory < minimum)
        throw Error(ErrorCode::BadArgument, "gv-convert: --max-memory " + std::to_string(options.maxMemory >> 20) + " MiB is below the " +
                                                std::to_string((minimum + (1u << 20) - 1) >> 20) + " MiB that " + info.path +
                                                " needs (brick-row slabs of every level); raise --max-memory");
    // "Unlimited" still means this machine's memory: half of it, so that a volume larger than
    // memory streams instead of failing on one huge read.
    const uint64_t physical = uint64_t(std::max(0L, ::sysconf(_SC_PHYS_PAGES))) * uint64_t(std::max(0L, ::sysconf(_SC_PAGESIZE)));
    const uint64_t budget = options.maxMemory != 0 ? options.maxMemory : (physical > 0 ? physical / 2 : ~uint64_t(0));
    if (minimum > budget)
        throw Error(ErrorCode::OutOfMemory, "gv-convert: " + info.path + " needs at least " + std::to_string(minimum >> 20) +
                                                " MiB (brick-row slabs of every level for " + std::to_string(info.dims.x) + " x " +
                                                std::to_string(info.dims.y) + " slices), more than half of this machine's " +
                                                std::to_string(physical >> 20) + " MiB: convert on a larger machine or with a larger brick size");
    ConvertStats stats;
    // Unlimited: read the whole volume at once when it fits. Limited: as many slices per read as
    // the budget leaves after the slabs (the file is the same either way; only reads differ).
    stats.sliceBatch = uint32_t(std::clamp<uint64_t>((budget - minimum) / sliceBytes + 1, 1, info.dims.z));

    // Per process, so two conversions to one name never write into each other's partial file.
    const std::string partial = outPath + ".partial." + std::to_string(::getpid());
    const int fd = ::open(partial.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(ErrorCode::Io, partial + ": cannot create (" + std::strerror(errno) + "); check the directory");
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    // Destroyed before the closer: every way out but the rename below removes the partial file.
    PartialFile partialFile(partial);

    PyramidWriter writer(p, options, fd, partial);
    std::vector<float> batch;
    try {
        batch.resize(size_t(stats.sliceBatch) * info.sliceVoxels());
    } catch (const std::bad_alloc&) {
        throw Error(ErrorCode::OutOfMemory, "gv-convert: " + std::to_string(stats.sliceBatch) + " slices of " + info.path +
                                                " do not fit in memory: pass a smaller --max-memory");
    }
    float lo = INFINITY, hi = -INFINITY;
    for (uint32_t z0 = 0; z0 < info.dims.z; z0 += stats.sliceBatch) {
        const uint32_t count = std::min(stats.sliceBatch, info.dims.z - z0);
        source.readSlices(z0, count, batch.data());
        for (uint32_t s = 0; s < count; ++s) {
            const float* first = batch.data() + size_t(s) * info.sliceVoxels();
            std::vector<float> slice(first, first + info.sliceVoxels());
            // NaN and infinities (f32 sources often mark "no data" with NaN) would poison every
            // mip level that averages them: they are stored as the background value, counted in
            // ConvertStats::nonFiniteVoxels (gv-convert reports them).
            for (float& v : slice) {
                if (!std::isfinite(v)) {
                    v = options.background;
                    ++stats.nonFiniteVoxels;
                }
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
            writer.pushSlice(0, z0 + s, std::move(slice));
        }
        if (options.progress) options.progress(z0 + count, info.dims.z);
    }
    writer.finish();

    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.version = kVersion;
    h.headerBytes = sizeof(Header);
    for (int a = 0; a < 3; ++a) {
        h.dims[a] = info.dims[a];
        h.spacing[a] = info.spacing[a];
        h.axes[a] = int8_t(info.axes[a]);
    }
    h.brickSize = options.brickSize;
    h.border = options.border;
    h.levels = p.levels;
    h.codec = options.compress ? CodecZstd : CodecNone;
    h.valueMin = lo;
    h.valueMax = hi;
    h.background = options.background;
    h.sourceType = uint32_t(info.type);
    h.indexOffset = sizeof(Header);
    h.brickCount = p.brickCount;
    // The index's checksum, read back from the file a chunk at a time.
    uLong indexCrc = crc32(0L, Z_NULL, 0);
    std::vector<uint8_t> chunk(size_t(std::min<uint64_t>(kCrcChunk, p.brickCount * sizeof(IndexEntry))));
    for (uint64_t at = 0, total = p.brickCount * sizeof(IndexEntry); at < total;) {
        const size_t n = size_t(std::min<uint64_t>(chunk.size(), total - at));
        if (::pread(fd, chunk.data(), n, off_t(h.indexOffset + at)) != ssize_t(n))
            throw Error(ErrorCode::Io, partial + ": reading the index back failed (" + std::strerror(errno) + ")");
        indexCrc = crc32(indexCrc, chunk.data(), uInt(n));
        at += n;
    }
    h.indexCrc = uint32_t(indexCrc);
    h.headerCrc = headerCrc(h);
    writeAt(fd, partial, &h, sizeof h, 0);
    if (std::rename(partial.c_str(), outPath.c_str()) != 0)
        throw Error(ErrorCode::Io, outPath + ": cannot rename the finished " + partial + " (" + std::strerror(errno) +
                                       "); the partial file is removed");
    partialFile.keep();

    stats.bricks = p.brickCount;
    stats.bricksUniform = writer.uniform();
    stats.bricksEmpty = writer.empty();
    stats.payloadBytes = writer.payloadBytes();
    stats.fileBytes = writer.fileEnd();
    stats.peakBytes = writer.peak() + batch.size() * 4 + chunk.size();
    return stats;
}

BrickFile::BrickFile(const std::string& path) : path_(path) {
    if (!littleEndianHost()) throw Error(ErrorCode::BadArgument, path + ": brick files are little-endian; this host is not");
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw Error(ErrorCode::Io, path + ": cannot open (" + std::strerror(errno) + "); check the path or run gv-convert");
    try {
        struct stat st {};
        ::fstat(fd_, &st);
        const uint64_t size = uint64_t(st.st_size);
        if (size < sizeof(Header) || ::pread(fd_, &header_, sizeof header_, 0) != ssize_t(sizeof header_))
            badFile(path, "the file has " + std::to_string(size) + " bytes, less than the 128-byte header: it is truncated; convert again");
        const Header& h = header_;
        if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0)
            badFile(path, "magic is not \"GVBRICKS\": not a brick file; make one with gv-convert");
        if (h.version != kVersion)
            badFile(path, "version is " + std::to_string(h.version) + ", this reader reads version " + std::to_string(kVersion) +
                              ": convert the source again with this gv-convert");
        if (h.headerBytes != sizeof(Header))
            badFile(path, "headerBytes is " + std::to_string(h.headerBytes) + ", not 128: the header is corrupt; convert again");
        if (headerCrc(h) != h.headerCrc) badFile(path, "the header checksum (headerCrc) does not match: the header is corrupt; convert again");
        const glm::uvec3 dims(h.dims[0], h.dims[1], h.dims[2]);
        for (int a = 0; a < 3; ++a)
            if (dims[a] == 0 || dims[a] > kMaxVolumeSide)
                badFile(path, "dims[" + std::to_string(a) + "] is " + std::to_string(dims[a]) + ": must be 1.." +
                                  std::to_string(kMaxVolumeSide) + "; convert again");
        for (int a = 0; a < 3; ++a)
            if (!(h.spacing[a] > 0.0f) || !std::isfinite(h.spacing[a]))
                badFile(path, "spacing[" + std::to_string(a) + "] is not a finite number > 0; convert again");
        const glm::ivec3 axes(h.axes[0], h.axes[1], h.axes[2]);
        if (axes != glm::ivec3(0) && !validAxes(axes))
            badFile(path, "axes (" + std::to_string(axes.x) + ", " + std::to_string(axes.y) + ", " + std::to_string(axes.z) +
                              ") is not a signed permutation of 1, 2, 3: the header is corrupt; convert again");
        try {
            checkGeometry(path, h.brickSize, h.border);
        } catch (const Error& e) {
            badFile(path, std::string("brickSize / border: ") + e.what());
        }
        pyramid_ = makePyramid(dims, h.brickSize, h.border);
        if (h.levels != pyramid_.levels || h.brickCount != pyramid_.brickCount)
            badFile(path, "levels / brickCount (" + std::to_string(h.levels) + ", " + std::to_string(h.brickCount) +
                              ") disagree with dims and brickSize (" + std::to_string(pyramid_.levels) + ", " +
                              std::to_string(pyramid_.brickCount) + "): the header is inconsistent; convert again");
        if (!std::isfinite(h.valueMin) || !std::isfinite(h.valueMax) || h.valueMin > h.valueMax || !std::isfinite(h.background))
            badFile(path, "valueMin / valueMax / background are not a finite range; convert again");
        const uint64_t indexBytes = h.brickCount * sizeof(IndexEntry);
        if (h.indexOffset != sizeof(Header) || size - sizeof(Header) < indexBytes)
            badFile(path, "the index (indexOffset " + std::to_string(h.indexOffset) + ", " + std::to_string(indexBytes) +
                              " bytes) does not fit the " + std::to_string(size) + "-byte file: it is truncated; convert again");
        // Mapped, not copied: a 2048^3 volume's index is most of a gigabyte, and pages of it that
        // rays never need need not stay in memory.
        mapBytes_ = size_t(sizeof(Header) + indexBytes);
        void* map = ::mmap(nullptr, mapBytes_, PROT_READ, MAP_SHARED, fd_, 0);
        if (map == MAP_FAILED) throw Error(ErrorCode::OutOfMemory, path + ": cannot map the index (" + std::strerror(errno) + ")");
        map_ = map;
        index_ = reinterpret_cast<const IndexEntry*>(static_cast<const uint8_t*>(map) + sizeof(Header));
        if (crc(index_, size_t(indexBytes)) != h.indexCrc)
            badFile(path, "the index checksum (indexCrc) does not match: the index is corrupt; convert again");
        const uint64_t payloadStart = sizeof(Header) + indexBytes;
        const uint64_t rawBytes = uint64_t(pyramid_.side()) * pyramid_.side() * pyramid_.side() * 4;
        for (uint64_t i = 0; i < h.brickCount; ++i) {
            const IndexEntry& e = index_[size_t(i)];
            const std::string where = "index entry " + std::to_string(i);
            if (!std::isfinite(e.min) || !std::isfinite(e.max) || e.min > e.max || !(e.subtreeMin <= e.min) || !(e.subtreeMax >= e.max))
                badFile(path, where + ": min / max / subtreeMin / subtreeMax are not nested finite ranges; convert again");
            if (e.flags & Uniform) continue;
            const bool compressed = (e.flags & Compressed) != 0;
            if (e.offset < payloadStart || e.offset > size || size - e.offset < e.storedBytes || e.storedBytes == 0 ||
                (!compressed && e.storedBytes != rawBytes) || (compressed && e.storedBytes > ZSTD_compressBound(size_t(rawBytes))))
                badFile(path, where + ": offset / storedBytes (" + std::to_string(e.offset) + ", " + std::to_string(e.storedBytes) +
                                  ") do not fit the file's payload area: the file is truncated or its index corrupt; convert again");
        }
    } catch (...) {
        if (map_) ::munmap(map_, mapBytes_);
        ::close(fd_);
        throw;
    }
}

BrickFile::~BrickFile() {
    if (map_) ::munmap(map_, mapBytes_);
    ::close(fd_);
}

glm::ivec3 BrickFile::axes() const {
    const glm::ivec3 a(header_.axes[0], header_.axes[1], header_.axes[2]);
    return a == glm::ivec3(0) ? glm::ivec3(1, 2, 3) : a;
}

void BrickFile::readBrick(uint32_t level, const glm::uvec3& brick, std::vector<float>& out) const {
    const uint32_t s = pyramid_.side();
    const size_t voxels = size_t(s) * s * s;
    out.resize(voxels);
    const uint64_t i = pyramid_.index(level, brick);
    const IndexEntry& e = index_[size_t(i)];
    if (e.flags & Uniform) {
        std::fill(out.begin(), out.end(), e.min);
        return;
    }
    const std::string where = "brick " + std::to_string(i) + " (level " + std::to_string(level) + ", " + std::to_string(brick.x) +
                              ", " + std::to_string(brick.y) + ", " + std::to_string(brick.z) + ")";
    thread_local std::vector<uint8_t> stored;
    stored.resize(e.storedBytes);
    size_t done = 0;
    while (done < stored.size()) {
        const ssize_t n = ::pread(fd_, stored.data() + done, stored.size() - done, off_t(e.offset + done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) badFile(path_, where + ": the payload cannot be read (the file shrank?); convert again");
        done += size_t(n);
    }
    reads_.fetch_add(1);
    bytesRead_.fetch_add(e.storedBytes);
    if (crc(stored.data(), stored.size()) != e.crc)
        badFile(path_, where + ": the payload checksum does not match the index: the file is corrupt; convert the source again");
    if (e.flags & Compressed) {
        const size_t n = ZSTD_decompress(out.data(), voxels * 4, stored.data(), stored.size());
        if (ZSTD_isError(n) || n != voxels * 4)
            badFile(path_, where + ": the zstd payload does not decompress to " + std::to_string(voxels * 4) + " bytes; convert again");
    } else {
        std::memcpy(out.data(), stored.data(), voxels * 4);
    }
    // Checksums guard the bytes, not their meaning: a writer that stored NaN or infinity (a
    // hand-made or foreign file; gv-convert refuses them) would render as speckles.
    for (size_t v = 0; v < voxels; ++v)
        if (!std::isfinite(out[v]))
            badFile(path_, where + ": voxel " + std::to_string(v) + " is not a finite number; the file was not written by "
                                   "gv-convert, which stores such source voxels as the background: convert the source again");
}

} // namespace gv
