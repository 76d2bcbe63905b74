// The brick-file converter and reader (gv/data/brick_file.hpp): level 0 reads back bit-exact, coarser
// levels equal an independent box filter, the index bounds every subtree, the file does not
// depend on --max-memory, and damaged files are refused naming the field (or the brick).
#include "common/image_check.hpp"
#include "common/volume_files.hpp"

#include <gv/data/brick_file.hpp>
#include <gv/data/brick_file_producer.hpp>
#include <gv/error.hpp>
#include <gv/tree.hpp>

#include <doctest/doctest.h>
#include <glm/gtc/packing.hpp>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <filesystem>

namespace {

using namespace gv::brickfile;

std::string path(const std::string& name) { return gvtest::outputPath("brick_file_" + name); }

std::unique_ptr<gv::VolumeSource> memorySource(const glm::uvec3& dims, const std::vector<float>& values, glm::vec3 spacing = glm::vec3(1.0f)) {
    gv::VolumeInfo info;
    info.path = "test volume";
    info.dims = dims;
    info.spacing = spacing;
    return gv::makeGeneratedVolume(info, [dims, &values](uint32_t z, float* slice) {
        std::memcpy(slice, values.data() + size_t(z) * dims.x * dims.y, size_t(dims.x) * dims.y * 4);
    });
}

// Level k of the pyramid straight from level 0: the mean of each 2^k-sided block, voxels outside
// the volume counting as the background (not the converter's level-by-level recursion).
std::vector<float> boxFiltered(const std::vector<float>& level0, const glm::uvec3& dims, uint32_t k, float background,
                               glm::uvec3& outDims) {
    const uint32_t f = 1u << k;
    outDims = (dims + glm::uvec3(f - 1)) / f;
    std::vector<float> out(size_t(outDims.x) * outDims.y * outDims.z);
    for (uint32_t z = 0; z < outDims.z; ++z)
        for (uint32_t y = 0; y < outDims.y; ++y)
            for (uint32_t x = 0; x < outDims.x; ++x) {
                double sum = 0.0;
                for (uint32_t dz = 0; dz < f; ++dz)
                    for (uint32_t dy = 0; dy < f; ++dy)
                        for (uint32_t dx = 0; dx < f; ++dx) {
                            const glm::uvec3 p(x * f + dx, y * f + dy, z * f + dz);
                            sum += p.x < dims.x && p.y < dims.y && p.z < dims.z ? double(level0[(size_t(p.z) * dims.y + p.y) * dims.x + p.x])
                                                                                : double(background);
                        }
                out[(size_t(z) * outDims.y + y) * outDims.x + x] = float(sum / double(f * f * f));
            }
    return out;
}

template <typename F> void expectError(F f, gv::ErrorCode code, std::initializer_list<const char*> fragments) {
    bool threw = false;
    try {
        f();
    } catch (const gv::Error& e) {
        threw = true;
        const std::string m = e.what();
        INFO("message: " << m);
        CHECK(e.code() == code);
        for (const char* frag : fragments) CHECK_MESSAGE(m.find(frag) != std::string::npos, "missing \"" << frag << "\"");
    }
    CHECK_MESSAGE(threw, "no gv::Error thrown");
}

uint32_t crcOf(const void* p, size_t n) { return uint32_t(crc32(crc32(0L, Z_NULL, 0), static_cast<const Bytef*>(p), uInt(n))); }

} // namespace

TEST_CASE("brick file: level 0 reads back bit-exact and coarser levels equal a box filter, compressed or not") {
    const glm::uvec3 dims(37, 20, 29);  // neither powers of two nor multiples of B
    const std::vector<float> values = gvtest::testVolume(dims, true);
    for (bool compress : {true, false})
        for (float background : {0.0f, 3.5f}) {
            CAPTURE(compress);
            CAPTURE(background);
            auto source = memorySource(dims, values, {0.8f, 1.0f, 2.2f});
            gv::ConvertOptions o;
            o.compress = compress;
            o.background = background;
            const std::string file = path(compress ? "roundtrip_zstd.gvb" : "roundtrip_raw.gvb");
            const gv::ConvertStats stats = gv::convertVolume(*source, file, o);
            const gv::BrickFile f(file);
            CHECK(f.dims() == dims);
            CHECK(f.spacing() == glm::vec3(0.8f, 1.0f, 2.2f));
            CHECK(f.header().valueMin == 0.0f);
            CHECK(f.header().valueMax == *std::max_element(values.begin(), values.end()));
            const Pyramid& p = f.pyramid();
            CHECK(p.levels == 4);  // 37 -> 19 -> 10 -> 5 voxels: 5, 3, 2, 1 bricks
            CHECK(p.bricks[0] == glm::uvec3(5, 3, 4));
            CHECK(stats.bricks == p.brickCount);
            if (compress) CHECK(stats.payloadBytes < (p.brickCount - stats.bricksUniform) * 4000);
            const uint32_t S = p.side(), B = p.brickSize;
            std::vector<float> brick;
            for (uint32_t level = 0; level < p.levels; ++level) {
                glm::uvec3 d;
                const std::vector<float> ref = level == 0 ? values : boxFiltered(values, dims, level, background, d);
                if (level == 0) d = dims;
                REQUIRE(d == p.dims[level]);
                size_t mismatches = 0;
                double worst = 0.0;
                for (uint32_t bz = 0; bz < p.bricks[level].z; ++bz)
                    for (uint32_t by = 0; by < p.bricks[level].y; ++by)
                        for (uint32_t bx = 0; bx < p.bricks[level].x; ++bx) {
                            f.readBrick(level, {bx, by, bz}, brick);
                            for (uint32_t z = 0; z < S; ++z)
                                for (uint32_t y = 0; y < S; ++y)
                                    for (uint32_t x = 0; x < S; ++x) {
                                        const glm::ivec3 g = glm::ivec3(int(bx * B + x), int(by * B + y), int(bz * B + z)) - 1;
                                        const bool in = g.x >= 0 && g.y >= 0 && g.z >= 0 && uint32_t(g.x) < d.x && uint32_t(g.y) < d.y &&
                                                        uint32_t(g.z) < d.z;
                                        const float want = in ? ref[(size_t(g.z) * d.y + size_t(g.y)) * d.x + size_t(g.x)] : background;
                                        const float got = brick[(size_t(z) * S + y) * S + x];
                                        if (level == 0) mismatches += std::memcmp(&want, &got, 4) != 0;
                                        else worst = std::max(worst, double(std::fabs(want - got)));
                                    }
                        }
                CAPTURE(level);
                CHECK(mismatches == 0);
                // Recursion in float vs one block mean in double: rounding of values <= 200.
                CHECK(worst < 1e-4);
            }
        }
}

TEST_CASE("brick file: the index bounds every subtree and flags empty and constant ones") {
    const glm::uvec3 dims(40, 33, 24);
    const std::vector<float> values = gvtest::testVolume(dims);
    auto source = memorySource(dims, values);
    gv::convertVolume(*source, path("index.gvb"));
    const gv::BrickFile f(path("index.gvb"));
    const Pyramid& p = f.pyramid();
    uint64_t empty = 0, data = 0;
    std::vector<float> brick;
    for (uint32_t level = 0; level < p.levels; ++level)
        for (uint32_t bz = 0; bz < p.bricks[level].z; ++bz)
            for (uint32_t by = 0; by < p.bricks[level].y; ++by)
                for (uint32_t bx = 0; bx < p.bricks[level].x; ++bx) {
                    const IndexEntry& e = f.entry(p.index(level, {bx, by, bz}));
                    f.readBrick(level, {bx, by, bz}, brick);
                    CHECK(*std::min_element(brick.begin(), brick.end()) == e.min);
                    CHECK(*std::max_element(brick.begin(), brick.end()) == e.max);
                    CHECK(((e.flags & Uniform) != 0) == (e.min == e.max));
                    CHECK(((e.flags & SubtreeEmpty) != 0) == (e.subtreeMin == 0.0f && e.subtreeMax == 0.0f));
                    empty += (e.flags & SubtreeEmpty) != 0;
                    data += (e.flags & SubtreeEmpty) == 0;
                    if (level == 0) continue;
                    for (uint32_t c = 0; c < 8; ++c) {
                        const glm::uvec3 child(2 * bx + (c & 1), 2 * by + ((c >> 1) & 1), 2 * bz + (c >> 2));
                        if (child.x >= p.bricks[level - 1].x || child.y >= p.bricks[level - 1].y || child.z >= p.bricks[level - 1].z) continue;
                        const IndexEntry& ce = f.entry(p.index(level - 1, child));
                        CHECK(ce.subtreeMin >= e.subtreeMin);
                        CHECK(ce.subtreeMax <= e.subtreeMax);
                    }
                }
    CHECK(empty > 0);  // the blob leaves corners of background
    CHECK(data > 0);
}

TEST_CASE("brick file: converting under a memory bound far below the volume gives the same file") {
    // A tall volume read through the raw loader: slabs are a few slices, the volume hundreds.
    const glm::uvec3 dims(40, 36, 300);
    const std::vector<float> values = gvtest::testVolume(dims);
    gvtest::writeFile(path("tall.raw"), gvtest::encodeVoxels(values, gv::ScalarType::U8, gv::Endian::Little));
    gv::RawVolumeDesc raw;
    raw.dims = dims;
    auto convert = [&](uint64_t maxMemory, const std::string& out) {
        auto source = gv::openRawVolume(path("tall.raw"), raw);
        gv::ConvertOptions o;
        o.maxMemory = maxMemory;
        return gv::convertVolume(*source, out, o);
    };
    const gv::ConvertStats unlimited = convert(0, path("tall_unlimited.gvb"));
    const uint64_t minimum = gv::minimumConvertMemory(dims, 8, 1);
    const uint64_t volumeBytes = uint64_t(values.size()) * 4;
    MESSAGE("minimum converter memory " << minimum << " bytes for a " << volumeBytes << "-byte (float) volume");
    CHECK(minimum * 8 < volumeBytes);
    const gv::ConvertStats bounded = convert(minimum, path("tall_bounded.gvb"));
    CHECK(unlimited.sliceBatch == dims.z);
    CHECK(bounded.sliceBatch == 1);
    CHECK(bounded.peakBytes <= minimum);
    CHECK(unlimited.peakBytes > volumeBytes);  // it read the whole volume at once
    CHECK(gvtest::readFile(path("tall_unlimited.gvb")) == gvtest::readFile(path("tall_bounded.gvb")));
    expectError([&] { convert(minimum - 1, path("tall_small.gvb")); }, gv::ErrorCode::BadArgument, {"--max-memory", "raise --max-memory"});
    // Consistent but absurd: 65536^2 slices need hundreds of GiB of slabs. Refused before any
    // buffer is allocated (and before the source is read), with or without a memory bound.
    gv::VolumeInfo huge;
    huge.path = "huge generated volume";
    huge.dims = glm::uvec3(65536, 65536, 2);
    bool read = false;
    auto source = gv::makeGeneratedVolume(huge, [&read](uint32_t, float*) { read = true; });
    expectError([&] { gv::convertVolume(*source, path("huge.gvb")); }, gv::ErrorCode::OutOfMemory,
                {"huge generated volume", "needs at least", "larger brick size"});
    CHECK_FALSE(read);
}

TEST_CASE("brick file: damaged files are refused naming the field, a corrupt payload naming the brick") {
    const glm::uvec3 dims(20, 18, 17);
    const std::vector<float> values = gvtest::testVolume(dims, true);
    auto source = memorySource(dims, values);
    gv::convertVolume(*source, path("good.gvb"));
    const std::vector<uint8_t> good = gvtest::readFile(path("good.gvb"));
    Header h;
    std::memcpy(&h, good.data(), sizeof h);
    auto variant = [&](const std::string& name, const std::function<void(std::vector<uint8_t>&)>& edit) {
        std::vector<uint8_t> b = good;
        edit(b);
        gvtest::writeFile(path(name), b);
        return path(name);
    };
    // Edits a header field and recomputes the header checksum, so the field's own check fires.
    auto header = [&](const std::string& name, const std::function<void(Header&)>& edit) {
        return variant(name, [&](std::vector<uint8_t>& b) {
            Header x = h;
            edit(x);
            x.headerCrc = 0;
            x.headerCrc = crcOf(&x, sizeof x);
            std::memcpy(b.data(), &x, sizeof x);
        });
    };
    auto open = [](const std::string& file) { return [file] { gv::BrickFile f(file); }; };
    expectError(open(path("missing.gvb")), gv::ErrorCode::Io, {"missing.gvb", "cannot open"});
    expectError(open(variant("short.gvb", [](std::vector<uint8_t>& b) { b.resize(60); })), gv::ErrorCode::BadFile,
                {"short.gvb", "128-byte header", "truncated"});
    expectError(open(variant("cut.gvb", [](std::vector<uint8_t>& b) { b.resize(200); })), gv::ErrorCode::BadFile,
                {"cut.gvb", "index", "truncated"});
    expectError(open(variant("cutpayload.gvb", [](std::vector<uint8_t>& b) { b.resize(b.size() - 100); })), gv::ErrorCode::BadFile,
                {"cutpayload.gvb", "index entry", "payload area", "truncated"});
    expectError(open(variant("magic.gvb", [](std::vector<uint8_t>& b) { b[0] = 'X'; })), gv::ErrorCode::BadFile, {"magic.gvb", "magic", "gv-convert"});
    expectError(open(header("version.gvb", [](Header& x) { x.version = 7; })), gv::ErrorCode::BadFile, {"version.gvb", "version is 7", "convert"});
    expectError(open(variant("headercrc.gvb", [](std::vector<uint8_t>& b) { b[30] ^= 1; })), gv::ErrorCode::BadFile,
                {"headercrc.gvb", "headerCrc"});
    expectError(open(header("dims.gvb", [](Header& x) { x.dims[1] = 300; })), gv::ErrorCode::BadFile,
                {"dims.gvb", "levels / brickCount", "inconsistent"});
    expectError(open(header("absurd.gvb", [](Header& x) { x.dims[0] = 4000000; })), gv::ErrorCode::BadFile, {"absurd.gvb", "dims[0]"});
    expectError(open(header("brick.gvb", [](Header& x) { x.brickSize = 1000; })), gv::ErrorCode::BadFile, {"brick.gvb", "brickSize"});
    expectError(open(variant("indexcrc.gvb", [&](std::vector<uint8_t>& b) { b[size_t(h.indexOffset) + 17] ^= 4; })), gv::ErrorCode::BadFile,
                {"indexcrc.gvb", "indexCrc"});
    // A flipped payload byte: the file opens (the index is intact), the brick read says which.
    const gv::BrickFile goodFile(path("good.gvb"));
    uint64_t victim = 0;
    while (goodFile.entry(victim).flags & Uniform) ++victim;
    const std::string corrupt = variant("payload.gvb", [&](std::vector<uint8_t>& b) { b[size_t(goodFile.entry(victim).offset) + 3] ^= 0x10; });
    const gv::BrickFile f(corrupt);
    std::vector<float> out;
    expectError([&] { f.readBrick(0, {uint32_t(victim % f.pyramid().bricks[0].x), uint32_t(victim / f.pyramid().bricks[0].x % f.pyramid().bricks[0].y),
                                     uint32_t(victim / (f.pyramid().bricks[0].x * f.pyramid().bricks[0].y))}, out); },
                gv::ErrorCode::BadFile, {"payload.gvb", ("brick " + std::to_string(victim)).c_str(), "checksum", "convert"});
}

TEST_CASE("brick file producer: the oracle answers from the index and an empty brick's parent, bricks read once each, the model keeps the physical shape") {
    const glm::uvec3 dims(30, 21, 12);
    const std::vector<float> values = gvtest::testVolume(dims);
    auto source = memorySource(dims, values, {1.0f, 1.0f, 2.5f});
    gv::convertVolume(*source, path("producer.gvb"));
    auto file = std::make_shared<gv::BrickFile>(path("producer.gvb"));
    gv::BrickFileProducer producer(file);
    const Pyramid& p = file->pyramid();
    gv::VolumeDesc base;
    const gv::VolumeDesc desc = producer.treeDesc(base);
    CHECK(desc.tree.maxDepth == p.levels - 1);
    CHECK(desc.tree.brickSize == p.brickSize);
    const gv::TreeLayout layout = gv::TreeLayout::make(desc.tree);
    std::vector<uint32_t> words(layout.wordsPerBrick[0]);
    uint32_t* channels[gv::layout::GV_MAX_CHANNELS] = {words.data()};
    uint64_t data = 0, empty = 0, constant = 0, produced = 0;
    for (uint32_t t = 0; t < p.levels; ++t) {
        const uint32_t n = 1u << t;
        for (uint32_t z = 0; z < n; ++z)
            for (uint32_t y = 0; y < n; ++y)
                for (uint32_t x = 0; x < n; ++x) {
                    gv::NodeBox box;
                    box.level = t;
                    box.size = 1.0f / float(n);
                    box.min = glm::vec3(float(x), float(y), float(z)) * box.size;
                    box.voxelSize = box.size / float(p.brickSize);
                    const gv::NodeAnswer a = producer.classify(box);
                    const uint32_t level = p.levels - 1 - t;
                    const bool inside = x < p.bricks[level].x && y < p.bricks[level].y && z < p.bricks[level].z;
                    // Empty in the index (or beyond the volume, in the tree's cube) is an empty node
                    // only where the parent's voxels near it are background too; else a brick of
                    // background, which blends with the parent (docs/architecture.md, "Constant and
                    // empty nodes"). Finding out reads the parent's brick: producer.parentReads().
                    const bool parentEmpty = producer.parentEmptyNear(box).value_or(true);
                    if (!inside) {
                        CHECK(a.kind == (parentEmpty ? gv::NodeKind::Empty : gv::NodeKind::Data));
                        empty += parentEmpty;
                        continue;
                    }
                    const IndexEntry& e = file->entry(p.index(level, {x, y, z}));
                    const bool indexEmpty = (e.flags & SubtreeEmpty) != 0;
                    const gv::NodeKind want = indexEmpty ? (parentEmpty ? gv::NodeKind::Empty : gv::NodeKind::Data)
                                              : (e.flags & SubtreeConstant) ? gv::NodeKind::Constant : gv::NodeKind::Data;
                    CHECK(a.kind == want);
                    CHECK(a.terminal == (want == gv::NodeKind::Data && level == 0));
                    empty += want == gv::NodeKind::Empty;
                    constant += want == gv::NodeKind::Constant;
                    if (want != gv::NodeKind::Data || indexEmpty) continue;
                    ++data;
                    // classify read only parents of empty bricks (2: the test reads each brick too)
                    CHECK(file->payloadReads() == 2 * produced + producer.parentReads());
                    gv::BrickVoxels voxels(layout, box, channels);
                    const gv::BrickResult r = producer.produceBrick(box, voxels);
                    CHECK(r.answer == gv::BrickAnswer::Data);
                    produced += (e.flags & Uniform) == 0;
                    // Voxel (1, 1, 1) is the brick's first interior voxel: level voxel (x*B, y*B, z*B).
                    std::vector<float> brick;
                    file->readBrick(level, {x, y, z}, brick);
                    const uint32_t S = p.side();
                    const float stored = glm::unpackHalf2x16(voxels.word(0, (1 * S + 1) * S + 1) & 0xffffu).x;
                    CHECK(stored == doctest::Approx(producer.normalise(brick[(1 * S + 1) * S + 1])).epsilon(1e-3));
                }
    }
    CHECK(data > 0);
    CHECK(empty > 0);
    MESSAGE(data << " data, " << empty << " empty, " << constant << " constant nodes; " << file->payloadReads() << " payload reads");
    // The test's own readBrick read each data brick once more: two reads per non-uniform one,
    // and the parents of empty bricks were read to classify them.
    CHECK(file->payloadReads() == 2 * produced + producer.parentReads());
    CHECK(producer.parentReads() > 0);

    // World extent of the volume: dims * spacing, largest side 2, centred.
    const glm::mat4 m = producer.model();
    const float cube = float(p.brickSize) * float(1u << (p.levels - 1));
    const glm::vec3 lo = glm::vec3(m * glm::vec4(0, 0, 0, 1)), hi = glm::vec3(m * glm::vec4(glm::vec3(dims) / cube, 1));
    const glm::vec3 extent = hi - lo;
    CHECK(extent.x == doctest::Approx(2.0f));
    CHECK(extent.y == doctest::Approx(2.0f * 21.0f / 30.0f));
    CHECK(extent.z == doctest::Approx(2.0f * 12.0f * 2.5f / 30.0f));
    CHECK(glm::length(lo + hi) == doctest::Approx(0.0f).epsilon(1e-5));
}

TEST_CASE("brick file: the source's orientation is kept, and the producer's model turns voxel axes to it") {
    const glm::uvec3 dims(20, 12, 8);
    const std::vector<float> values = gvtest::testVolume(dims);
    auto source = memorySource(dims, values, {1.0f, 1.0f, 2.0f});
    gv::convertVolume(*source, path("orient_ras.gvb"));
    CHECK(gv::BrickFile(path("orient_ras.gvb")).axes() == glm::ivec3(1, 2, 3));

    // NIfTI, radiological (x reversed) and the y and z voxel axes swapped: LSA.
    gvtest::NiftiDesc d;
    d.dims = dims;
    d.spacing = {1.0f, 1.0f, 2.0f};
    d.sformCode = 1;
    d.srow[0] = glm::vec4(-1.0f, 0.0f, 0.0f, 0.0f);
    d.srow[1] = glm::vec4(0.0f, 0.0f, 2.0f, 0.0f);
    d.srow[2] = glm::vec4(0.0f, 1.0f, 0.0f, 0.0f);
    gvtest::writeFile(path("orient_lsa.nii"), gvtest::niftiBytes(d, values));
    auto nifti = gv::openVolume(path("orient_lsa.nii"));
    CHECK(nifti->info().axes == glm::ivec3(-1, 3, 2));
    gv::convertVolume(*nifti, path("orient_lsa.gvb"));
    auto file = std::make_shared<gv::BrickFile>(path("orient_lsa.gvb"));
    CHECK(file->axes() == glm::ivec3(-1, 3, 2));

    // The model: voxel x runs to world -x, voxel y to +z, voxel z to +y; the physical extents
    // (20, 12, 16 voxel units) land on those world axes, centred.
    const gv::BrickFileProducer producer(file);
    const Pyramid& p = file->pyramid();
    const glm::mat4 m = producer.model();
    const float cube = float(p.brickSize) * float(1u << (p.levels - 1));
    const glm::vec3 lo = glm::vec3(m * glm::vec4(0, 0, 0, 1)), hi = glm::vec3(m * glm::vec4(glm::vec3(dims) / cube, 1));
    const glm::vec3 extent = hi - lo;
    CHECK(extent.x == doctest::Approx(-2.0f));
    CHECK(extent.y == doctest::Approx(2.0f * 16.0f / 20.0f));
    CHECK(extent.z == doctest::Approx(2.0f * 12.0f / 20.0f));
    CHECK(glm::length(lo + hi) == doctest::Approx(0.0f).epsilon(1e-5));

    // A damaged orientation field is refused (the header checksum is recomputed so only the
    // field is wrong).
    std::vector<uint8_t> bytes = gvtest::readFile(path("orient_lsa.gvb"));
    gv::brickfile::Header h;
    std::memcpy(&h, bytes.data(), sizeof h);
    h.axes[1] = 1;  // x twice
    h.headerCrc = 0;
    h.headerCrc = uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(&h), sizeof h));
    std::memcpy(bytes.data(), &h, sizeof h);
    gvtest::writeFile(path("orient_bad.gvb"), bytes);
    bool threw = false;
    try {
        gv::BrickFile bad(path("orient_bad.gvb"));
    } catch (const gv::Error& e) {
        threw = true;
        const std::string message = e.what();
        CHECK(message.find("axes") != std::string::npos);
        CHECK(message.find("orient_bad.gvb") != std::string::npos);
    }
    CHECK(threw);
}

TEST_CASE("brick file: a conversion that fails leaves no partial file behind") {
    // OUTPUT.partial.<pid> used to stay on every failure (a full disk stayed full; the viewer's
    // cache folder collected one per failed run). A source that fails half way stands for any
    // error after the partial file exists.
    namespace fs = std::filesystem;
    const fs::path dir = fs::path(gvtest::outputPath("brick_file_partial_dir"));
    fs::remove_all(dir);
    fs::create_directories(dir);
    gv::VolumeInfo info;
    info.path = "failing source";
    info.dims = {24, 24, 24};
    auto failing = gv::makeGeneratedVolume(info, [](uint32_t z, float* slice) {
        if (z == 12) throw gv::Error(gv::ErrorCode::Io, "failing source: slice 12 cannot be read");
        std::fill_n(slice, 24 * 24, float(z));
    });
    gv::ConvertOptions options;
    options.maxMemory = gv::minimumConvertMemory(info.dims, options.brickSize, options.border);  // slice by slice
    CHECK_THROWS_WITH(gv::convertVolume(*failing, (dir / "out.gvb").string(), options),
                      doctest::Contains("slice 12"));
    CHECK(fs::is_empty(dir));  // neither the partial file nor the output
    fs::remove_all(dir);
}

TEST_CASE("brick file: NaN and infinite source voxels are stored as the background and counted, a payload holding one is refused naming the brick") {
    // A .gvb with NaN voxels and valid checksums used to render speckles and exit 0.
    gv::VolumeInfo info;
    info.path = "volume with NaN";
    info.dims = {20, 20, 20};
    auto source = gv::makeGeneratedVolume(info, [](uint32_t z, float* slice) {
        for (uint32_t i = 0; i < 400; ++i) slice[i] = float(i % 7 + z);
        if (z == 3) slice[5] = std::numeric_limits<float>::quiet_NaN();
        if (z == 9) slice[17] = -std::numeric_limits<float>::infinity();
    });
    gv::ConvertOptions options;
    options.background = 0.0f;
    const gv::ConvertStats stats = gv::convertVolume(*source, path("nonfinite.gvb"), options);
    CHECK(stats.nonFiniteVoxels == 2);
    gv::BrickFile file(path("nonfinite.gvb"));
    CHECK(std::isfinite(file.header().valueMin));
    CHECK(std::isfinite(file.header().valueMax));
    const Pyramid& p = file.pyramid();
    std::vector<float> values;
    for (uint32_t level = 0; level < p.levels; ++level)
        for (uint32_t z = 0; z < p.bricks[level].z; ++z)
            for (uint32_t y = 0; y < p.bricks[level].y; ++y)
                for (uint32_t x = 0; x < p.bricks[level].x; ++x) {
                    file.readBrick(level, {x, y, z}, values);
                    for (float v : values) CHECK(std::isfinite(v));
                }
    // A file that holds one anyway (written by something else, every checksum recomputed):
    // refused when the brick is read, naming it.
    const std::string bad = path("nonfinite_payload.gvb");
    gv::ConvertOptions raw;
    raw.compress = false;  // payloads are the floats themselves
    auto plain = gv::makeGeneratedVolume(info, [](uint32_t z, float* slice) {
        for (uint32_t i = 0; i < 400; ++i) slice[i] = float(i % 7 + z + 1);
    });
    gv::convertVolume(*plain, bad, raw);
    uint64_t victim = 0;
    glm::uvec3 at(0);
    {
        const gv::BrickFile f(bad);
        while (f.entry(victim).flags & Uniform) ++victim;
        const glm::uvec3 n = f.pyramid().bricks[0];
        at = {uint32_t(victim % n.x), uint32_t(victim / n.x % n.y), uint32_t(victim / (n.x * n.y))};
    }
    std::vector<uint8_t> bytes = gvtest::readFile(bad);
    Header h;
    std::memcpy(&h, bytes.data(), sizeof h);
    IndexEntry e;
    const size_t entryAt = size_t(h.indexOffset) + size_t(victim) * sizeof(IndexEntry);
    std::memcpy(&e, &bytes[entryAt], sizeof e);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&bytes[size_t(e.offset) + 4 * 7], &nan, 4);
    e.crc = crcOf(&bytes[size_t(e.offset)], size_t(e.storedBytes));
    std::memcpy(&bytes[entryAt], &e, sizeof e);
    h.indexCrc = crcOf(&bytes[size_t(h.indexOffset)], size_t(h.brickCount) * sizeof(IndexEntry));
    h.headerCrc = 0;
    h.headerCrc = crcOf(&h, sizeof h);
    std::memcpy(bytes.data(), &h, sizeof h);
    gvtest::writeFile(bad, bytes);
    const gv::BrickFile f(bad);
    expectError([&] { f.readBrick(0, at, values); }, gv::ErrorCode::BadFile,
                {"nonfinite_payload.gvb", ("brick " + std::to_string(victim)).c_str(), "not a finite number"});
}
