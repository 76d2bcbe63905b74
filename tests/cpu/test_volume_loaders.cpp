// Loaders of real volume data (gv/data/volume_source.hpp): every format path reads back the values
// written by the independent writers of tests/common/volume_files.*, and every kind of bad input
// is refused with gv::Error naming the file, the field and the fix.
#include "common/image_check.hpp"
#include "common/volume_files.hpp"

#include <gv/error.hpp>
#include <gv/shading.hpp>
#include <gv/data/volume_source.hpp>

#include <doctest/doctest.h>

#include <nifti/nifti1.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

namespace {

using gv::Endian;
using gv::ScalarType;

const ScalarType kTypes[] = {ScalarType::U8, ScalarType::I16, ScalarType::U16, ScalarType::F32};

std::string path(const std::string& name) { return gvtest::outputPath("volume_loaders_" + name); }

// Expects openVolume (or `open`) to throw `code` with every fragment in the message.
template <typename Open>
void expectError(Open open, gv::ErrorCode code, std::initializer_list<const char*> fragments) {
    bool threw = false;
    try {
        open();
    } catch (const gv::Error& e) {
        threw = true;
        const std::string m = e.what();
        INFO("message: " << m);
        CHECK(e.code() == code);
        for (const char* f : fragments) CHECK_MESSAGE(m.find(f) != std::string::npos, "missing \"" << f << "\"");
    }
    CHECK_MESSAGE(threw, "no gv::Error thrown");
}

void expectOpenError(const std::string& file, gv::ErrorCode code, std::initializer_list<const char*> fragments) {
    expectError([&] { auto s = gv::openVolume(file); gvtest::readAll(*s); }, code, fragments);
}

} // namespace

TEST_CASE("volume loaders: NIfTI-1 .nii and .nii.gz read every type in both byte orders exactly, with spacing") {
    const glm::uvec3 dims(7, 5, 6);
    for (ScalarType type : kTypes)
        for (Endian endian : {Endian::Little, Endian::Big})
            for (bool gz : {false, true}) {
                const std::vector<float> values = gvtest::testVolume(dims, type == ScalarType::F32);
                gvtest::NiftiDesc d;
                d.dims = dims;
                d.type = type;
                d.endian = endian;
                d.spacing = {0.5f, 1.0f, 2.5f};
                const std::string file = path(std::string("nifti_") + gv::scalarTypeName(type) + (endian == Endian::Big ? "_be" : "_le") +
                                              (gz ? ".nii.gz" : ".nii"));
                const auto bytes = gvtest::niftiBytes(d, values);
                gvtest::writeFile(file, gz ? gvtest::gzipBytes(bytes) : bytes);
                auto source = gv::openVolume(file);
                CAPTURE(file);
                CHECK(source->info().dims == dims);
                CHECK(source->info().type == type);
                CHECK(source->info().spacing == glm::vec3(0.5f, 1.0f, 2.5f));
                CHECK(gvtest::readAll(*source) == values);
            }
}

TEST_CASE("volume loaders: NIfTI .hdr/.img pairs, plain and gzip") {
    const glm::uvec3 dims(5, 6, 4);
    const std::vector<float> values = gvtest::testVolume(dims);
    for (bool gz : {false, true}) {
        gvtest::NiftiDesc d;
        d.dims = dims;
        d.type = ScalarType::I16;
        std::vector<uint8_t> single = gvtest::niftiBytes(d, values);
        nifti_1_header h;
        std::memcpy(&h, single.data(), sizeof h);
        std::memcpy(h.magic, "ni1\0", 4);
        h.vox_offset = 0.0f;  // voxels start the image file
        std::vector<uint8_t> header(sizeof h);
        std::memcpy(header.data(), &h, sizeof h);
        const std::vector<uint8_t> image(single.begin() + 352, single.end());
        const std::string stem = path(gz ? "pair_gz" : "pair");
        gvtest::writeFile(stem + (gz ? ".hdr.gz" : ".hdr"), gz ? gvtest::gzipBytes(header) : header);
        gvtest::writeFile(stem + (gz ? ".img.gz" : ".img"), gz ? gvtest::gzipBytes(image) : image);
        auto source = gv::openVolume(stem + (gz ? ".hdr.gz" : ".hdr"));
        CHECK(source->info().path == stem + (gz ? ".img.gz" : ".img"));
        CHECK(gvtest::readAll(*source) == values);
    }
    // A header without its image: the message names the image file.
    gvtest::writeFile(path("orphan.hdr"), gvtest::readFile(path("pair.hdr")));
    expectOpenError(path("orphan.hdr"), gv::ErrorCode::Io, {"volume_loaders_orphan.img", "cannot open"});
}

TEST_CASE("volume loaders: NIfTI scl_slope and scl_inter scale the stored values") {
    gvtest::NiftiDesc d;
    d.dims = {3, 3, 3};
    d.type = ScalarType::I16;
    d.slope = 0.5f;
    d.intercept = -10.0f;
    const std::vector<float> stored = gvtest::testVolume(d.dims);
    gvtest::writeFile(path("scaled.nii"), gvtest::niftiBytes(d, stored));
    auto source = gv::openVolume(path("scaled.nii"));
    const std::vector<float> got = gvtest::readAll(*source);
    for (size_t i = 0; i < got.size(); ++i) CHECK(got[i] == stored[i] * 0.5f - 10.0f);
}

TEST_CASE("volume loaders: NIfTI orientation, the sform before the qform, reduced to the nearest axes") {
    gvtest::NiftiDesc d;
    d.dims = {3, 3, 3};
    const std::vector<float> values = gvtest::testVolume(d.dims);
    const auto axesOf = [&](const gvtest::NiftiDesc& desc, const std::string& name) {
        gvtest::writeFile(path(name), gvtest::niftiBytes(desc, values));
        return gv::openVolume(path(name))->info().axes;
    };
    SUBCASE("none recorded: voxel order") { CHECK(axesOf(d, "orient_none.nii") == glm::ivec3(1, 2, 3)); }
    SUBCASE("sform: x reversed (radiological LAS), in both byte orders, scaled by the spacing") {
        gvtest::NiftiDesc f = d;
        f.sformCode = 4;  // MNI
        f.srow[0] = glm::vec4(-2.0f, 0.0f, 0.0f, 90.0f);
        f.srow[1] = glm::vec4(0.0f, 2.0f, 0.0f, -126.0f);
        f.srow[2] = glm::vec4(0.0f, 0.0f, 2.0f, -72.0f);
        CHECK(axesOf(f, "orient_las.nii") == glm::ivec3(-1, 2, 3));
        f.endian = Endian::Big;
        CHECK(axesOf(f, "orient_las_big.nii") == glm::ivec3(-1, 2, 3));
        CHECK(gv::orientationName(glm::ivec3(-1, 2, 3)) == "LAS");
    }
    SUBCASE("sform: a permutation (voxel x runs anterior, y superior, z right)") {
        gvtest::NiftiDesc f = d;
        f.sformCode = 1;
        f.srow[0] = glm::vec4(0.0f, 0.0f, 1.0f, 0.0f);
        f.srow[1] = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
        f.srow[2] = glm::vec4(0.0f, 1.0f, 0.0f, 0.0f);
        CHECK(axesOf(f, "orient_perm.nii") == glm::ivec3(2, 3, 1));
        CHECK(gv::orientationName(glm::ivec3(2, 3, 1)) == "ASR");
    }
    SUBCASE("qform: 180 degrees about z, then qfac -1 reverses z; the sform wins when both are set") {
        gvtest::NiftiDesc q = d;
        q.qformCode = 1;
        q.quatern = glm::vec3(0.0f, 0.0f, 1.0f);
        CHECK(axesOf(q, "orient_q.nii") == glm::ivec3(-1, -2, 3));
        q.qfac = -1.0f;
        CHECK(axesOf(q, "orient_qfac.nii") == glm::ivec3(-1, -2, -3));
        q.sformCode = 2;  // identity srow
        CHECK(axesOf(q, "orient_both.nii") == glm::ivec3(1, 2, 3));
    }
    SUBCASE("oblique matrices map to the axes they are closest to") {
        const auto rotatedZ = [](float degrees) {
            const float r = glm::radians(degrees);
            glm::mat3 m(1.0f);
            m[0] = glm::vec3(std::cos(r), std::sin(r), 0.0f);
            m[1] = glm::vec3(-std::sin(r), std::cos(r), 0.0f);
            return m;
        };
        CHECK(gv::nearestAxes(rotatedZ(20.0f)) == glm::ivec3(1, 2, 3));
        CHECK(gv::nearestAxes(rotatedZ(70.0f)) == glm::ivec3(2, -1, 3));
        CHECK(gv::nearestAxes(rotatedZ(-160.0f)) == glm::ivec3(-1, -2, 3));
    }
    SUBCASE("a degenerate sform or a quaternion longer than 1 is refused naming the field") {
        gvtest::NiftiDesc f = d;
        f.sformCode = 1;
        f.srow[0] = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
        f.srow[1] = glm::vec4(0.0f, 1.0f, 0.0f, 0.0f);
        f.srow[2] = glm::vec4(0.0f, 0.0f, 1.0f, 0.0f);
        gvtest::writeFile(path("orient_bad_sform.nii"), gvtest::niftiBytes(f, values));
        expectOpenError(path("orient_bad_sform.nii"), gv::ErrorCode::BadFile,
                        {"orient_bad_sform.nii", "srow_x/y/z[0]", "sform_code to 0"});
        gvtest::NiftiDesc q = d;
        q.qformCode = 1;
        q.quatern = glm::vec3(1.0f, 1.0f, 0.0f);
        gvtest::writeFile(path("orient_bad_q.nii"), gvtest::niftiBytes(q, values));
        expectOpenError(path("orient_bad_q.nii"), gv::ErrorCode::BadFile, {"orient_bad_q.nii", "quatern_b/c/d", "qform_code to 0"});
    }
}

TEST_CASE("volume loaders: slices can be read in any order, the compressed stream rewinds") {
    const glm::uvec3 dims(6, 4, 9);
    const std::vector<float> values = gvtest::testVolume(dims);
    gvtest::NiftiDesc d;
    d.dims = dims;
    gvtest::writeFile(path("order.nii.gz"), gvtest::gzipBytes(gvtest::niftiBytes(d, values)));
    auto source = gv::openVolume(path("order.nii.gz"));
    std::vector<float> slices(size_t(2) * 24);
    for (uint32_t z : {6u, 2u, 0u, 7u}) {
        source->readSlices(z, 2, slices.data());
        CHECK(std::equal(slices.begin(), slices.end(), values.begin() + z * 24));
    }
}

TEST_CASE("volume loaders: NRRD attached and detached, raw and gzip, spacings and space directions") {
    const glm::uvec3 dims(5, 8, 3);
    for (ScalarType type : kTypes)
        for (bool gz : {false, true})
            for (bool detached : {false, true}) {
                const std::vector<float> values = gvtest::testVolume(dims, type == ScalarType::F32);
                gvtest::NrrdDesc d;
                d.dims = dims;
                d.type = type;
                d.endian = type == ScalarType::I16 ? Endian::Big : Endian::Little;
                d.spacing = {1.0f, 0.75f, 3.0f};
                d.gzip = gz;
                d.spaceDirections = detached;
                const std::string stem = std::string("nrrd_") + gv::scalarTypeName(type) + (gz ? "_gz" : "_raw");
                std::string file;
                if (detached) {
                    const std::string data = stem + (gz ? ".raw.gz" : ".raw");
                    d.dataFile = "volume_loaders_" + data;  // relative to the header's directory
                    std::vector<uint8_t> voxels = gvtest::encodeVoxels(values, type, d.endian);
                    gvtest::writeFile(path(data), gz ? gvtest::gzipBytes(voxels) : voxels);
                    file = path(stem + ".nhdr");
                    const std::string header = gvtest::nrrdHeader(d);
                    gvtest::writeFile(file, std::vector<uint8_t>(header.begin(), header.end()));
                } else {
                    file = path(stem + ".nrrd");
                    gvtest::writeFile(file, gvtest::nrrdBytes(d, values));
                }
                CAPTURE(file);
                auto source = gv::openVolume(file);
                CHECK(source->info().dims == dims);
                CHECK(source->info().spacing.x == doctest::Approx(1.0f));
                CHECK(source->info().spacing.y == doctest::Approx(0.75f));
                CHECK(source->info().spacing.z == doctest::Approx(3.0f));
                CHECK(gvtest::readAll(*source) == values);
            }
}

TEST_CASE("volume loaders: NRRD byte skip before detached raw data") {
    gvtest::NrrdDesc d;
    d.dims = {3, 4, 5};
    d.type = ScalarType::U16;
    d.dataFile = "volume_loaders_skip.raw";
    const std::vector<float> values = gvtest::testVolume(d.dims);
    std::vector<uint8_t> data(7, 0xEE);
    const auto voxels = gvtest::encodeVoxels(values, d.type, d.endian);
    data.insert(data.end(), voxels.begin(), voxels.end());
    gvtest::writeFile(path("skip.raw"), data);
    const std::string header = gvtest::nrrdHeader(d) + "byte skip: 7\n";
    gvtest::writeFile(path("skip.nhdr"), std::vector<uint8_t>(header.begin(), header.end()));
    auto source = gv::openVolume(path("skip.nhdr"));
    CHECK(gvtest::readAll(*source) == values);
}

TEST_CASE("volume loaders: NRRD orientation from space and space directions, reduced to the nearest axes") {
    const glm::uvec3 dims(3, 3, 3);
    const std::vector<float> values = gvtest::testVolume(dims);
    const auto axesOf = [&](const std::string& name, const std::string& orientation) {
        const std::string header = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 3 3 3\nencoding: raw\n" + orientation + "\n\n";
        std::vector<uint8_t> bytes(header.begin(), header.end());
        const auto voxels = gvtest::encodeVoxels(values, ScalarType::U8, Endian::Little);
        bytes.insert(bytes.end(), voxels.begin(), voxels.end());
        gvtest::writeFile(path(name), bytes);
        const auto source = gv::openVolume(path(name));
        CHECK(gvtest::readAll(*source) == values);
        return source->info();
    };
    SUBCASE("spacings only: voxel order") {
        CHECK(axesOf("orient_spacings.nrrd", "spacings: 1 1 1").axes == glm::ivec3(1, 2, 3));
    }
    SUBCASE("LPS with positive directions is left, posterior, superior in RAS terms") {
        const gv::VolumeInfo info = axesOf("orient_lps.nrrd", "space: left-posterior-superior\n"
                                                              "space directions: (0.5,0,0) (0,0.5,0) (0,0,2)");
        CHECK(info.axes == glm::ivec3(-1, -2, 3));
        CHECK(gv::orientationName(info.axes) == "LPS");
        CHECK(info.spacing.z == doctest::Approx(2.0f));
    }
    SUBCASE("LPS with negated x and y directions is RAS") {
        CHECK(axesOf("orient_lps_ras.nrrd", "space: LPS\nspace directions: (-1,0,0) (0,-1,0) (0,0,1)").axes == glm::ivec3(1, 2, 3));
    }
    SUBCASE("RAS, a permutation with a slight obliquity (voxel x runs anterior, y superior, z right)") {
        CHECK(axesOf("orient_ras_perm.nrrd", "space: right-anterior-superior\n"
                                             "space directions: (0.05,1,0) (0,0,1) (1,0,0.1)").axes == glm::ivec3(2, 3, 1));
    }
    SUBCASE("LAS mirrors x") {
        CHECK(axesOf("orient_las.nrrd", "space: left-anterior-superior\nspace directions: (1,0,0) (0,1,0) (0,0,1)").axes ==
              glm::ivec3(-1, 2, 3));
    }
    SUBCASE("a space without anatomy (scanner-xyz) keeps voxel order") {
        CHECK(axesOf("orient_scanner.nrrd", "space: scanner-xyz\nspace directions: (0,1,0) (1,0,0) (0,0,-1)").axes ==
              glm::ivec3(1, 2, 3));
    }
    SUBCASE("a zero direction is refused naming the field") {
        const std::string header = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 3 3 3\nencoding: raw\nspace: RAS\n"
                                   "space directions: (1,0,0) (0,0,0) (0,0,1)\n\n";
        std::vector<uint8_t> bytes(header.begin(), header.end());
        bytes.resize(bytes.size() + 27, 0);
        gvtest::writeFile(path("orient_zero.nrrd"), bytes);
        expectOpenError(path("orient_zero.nrrd"), gv::ErrorCode::BadFile, {"orient_zero.nrrd", "\"space directions\"", "zero"});
    }
}

TEST_CASE("volume loaders: raw data with explicit dims, type, endianness and header bytes") {
    const glm::uvec3 dims(9, 2, 4);
    for (ScalarType type : kTypes)
        for (Endian endian : {Endian::Little, Endian::Big}) {
            const std::vector<float> values = gvtest::testVolume(dims, type == ScalarType::F32);
            std::vector<uint8_t> bytes(13, 0xAB);  // a header to skip
            const auto voxels = gvtest::encodeVoxels(values, type, endian);
            bytes.insert(bytes.end(), voxels.begin(), voxels.end());
            const std::string file = path(std::string("raw_") + gv::scalarTypeName(type) + (endian == Endian::Big ? "_be" : "_le") + ".raw");
            gvtest::writeFile(file, bytes);
            gv::RawVolumeDesc d;
            d.dims = dims;
            d.type = type;
            d.endian = endian;
            d.spacing = {2, 2, 1};
            d.headerBytes = 13;
            auto source = gv::openRawVolume(file, d);
            CHECK(source->info().spacing == glm::vec3(2, 2, 1));
            CHECK(gvtest::readAll(*source) == values);
        }
}

TEST_CASE("volume loaders: bad NIfTI files are refused with file, field and fix") {
    gvtest::NiftiDesc d;
    d.dims = {4, 4, 4};
    const std::vector<float> values = gvtest::testVolume(d.dims);
    const std::vector<uint8_t> good = gvtest::niftiBytes(d, values);
    auto variant = [&](const std::string& name, const std::function<void(nifti_1_header&)>& edit) {
        std::vector<uint8_t> b = good;
        nifti_1_header h;
        std::memcpy(&h, b.data(), sizeof h);
        edit(h);
        std::memcpy(b.data(), &h, sizeof h);
        const std::string file = path(name);
        gvtest::writeFile(file, b);
        return file;
    };
    SUBCASE("missing file") { expectOpenError(path("no_such.nii"), gv::ErrorCode::Io, {"no_such.nii", "cannot open", "check the path"}); }
    SUBCASE("truncated data") {
        const std::string file = path("truncated.nii");
        gvtest::writeFile(file, std::vector<uint8_t>(good.begin(), good.end() - 10));
        expectOpenError(file, gv::ErrorCode::BadFile, {"truncated.nii", "truncated", "54 of the 64 bytes"});
    }
    SUBCASE("truncated gzip data") {
        const std::string file = path("truncated.nii.gz");
        gvtest::NiftiDesc big = d;
        big.dims = {64, 64, 64};
        auto gz = gvtest::gzipBytes(gvtest::niftiBytes(big, gvtest::testVolume(big.dims)));
        gz.resize(gz.size() / 2);
        gvtest::writeFile(file, gz);
        expectOpenError(file, gv::ErrorCode::BadFile, {"truncated.nii.gz", "truncated"});
    }
    SUBCASE("truncated header") {
        const std::string file = path("short_header.nii");
        gvtest::writeFile(file, std::vector<uint8_t>(good.begin(), good.begin() + 100));
        expectOpenError(file, gv::ErrorCode::BadFile, {"short_header.nii", "348 bytes", "truncated"});
    }
    SUBCASE("wrong magic") {
        expectOpenError(variant("magic.nii", [](nifti_1_header& h) { std::memcpy(h.magic, "xyz\0", 4); }), gv::ErrorCode::BadFile,
                        {"magic.nii", "magic", "not a NIfTI-1"});
    }
    SUBCASE("wrong sizeof_hdr") {
        expectOpenError(variant("sizeof.nii", [](nifti_1_header& h) { h.sizeof_hdr = 12; }), gv::ErrorCode::BadFile,
                        {"sizeof.nii", "sizeof_hdr"});
    }
    SUBCASE("NIfTI-2 (version)") {
        expectOpenError(variant("nifti2.nii", [](nifti_1_header& h) { h.sizeof_hdr = int32_t(0x1C020000); /* 540, byte-swapped */ }), gv::ErrorCode::BadFile,
                        {"nifti2.nii", "NIfTI-2", "NIfTI-1"});
    }
    SUBCASE("inconsistent dims") {
        expectOpenError(variant("dim0.nii", [](nifti_1_header& h) { h.dim[0] = 2; }), gv::ErrorCode::BadFile, {"dim0.nii", "dim[0]"});
        expectOpenError(variant("dimneg.nii", [](nifti_1_header& h) { h.dim[2] = -4; }), gv::ErrorCode::BadFile, {"dimneg.nii", "dim[2]"});
        expectOpenError(variant("dim4.nii", [](nifti_1_header& h) { h.dim[0] = 4; h.dim[4] = 3; }), gv::ErrorCode::BadFile,
                        {"dim4.nii", "dim[4]", "3D"});
        expectOpenError(variant("bitpix.nii", [](nifti_1_header& h) { h.bitpix = 16; }), gv::ErrorCode::BadFile, {"bitpix.nii", "bitpix"});
    }
    SUBCASE("absurd dims") {
        // 16000^3 voxels claimed by a 416-byte file: refused before any buffer is sized.
        expectOpenError(variant("absurd.nii", [](nifti_1_header& h) { h.dim[1] = h.dim[2] = h.dim[3] = 16000; }),
                        gv::ErrorCode::BadFile, {"absurd.nii", "truncated"});
        expectOpenError(variant("huge.nii", [](nifti_1_header& h) { h.dim[1] = h.dim[2] = h.dim[3] = 30000; }),
                        gv::ErrorCode::BadFile, {"huge.nii", "dim[1..3]", "2^42"});
        auto gz = gvtest::gzipBytes(gvtest::readFile(path("absurd.nii")));
        gvtest::writeFile(path("absurd.nii.gz"), gz);
        expectOpenError(path("absurd.nii.gz"), gv::ErrorCode::BadFile, {"absurd.nii.gz", "compressed file has only"});
    }
    SUBCASE("unsupported type") {
        expectOpenError(variant("double.nii", [](nifti_1_header& h) { h.datatype = DT_FLOAT64; h.bitpix = 64; }),
                        gv::ErrorCode::BadFile, {"double.nii", "datatype 64", "not supported", "convert"});
    }
    SUBCASE("bad spacing") {
        expectOpenError(variant("pixdim.nii", [](nifti_1_header& h) { h.pixdim[2] = 0.0f; }), gv::ErrorCode::BadFile,
                        {"pixdim.nii", "pixdim[2]", "spacing"});
    }
    SUBCASE("bad vox_offset") {
        expectOpenError(variant("offset.nii", [](nifti_1_header& h) { h.vox_offset = 10.0f; }), gv::ErrorCode::BadFile,
                        {"offset.nii", "vox_offset"});
    }
    SUBCASE("NaN and Inf voxels") {
        for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
            gvtest::NiftiDesc f = d;
            f.type = ScalarType::F32;
            std::vector<float> v = values;
            v[size_t((2 * 4 + 3) * 4 + 1)] = bad;  // voxel (1, 3, 2)
            gvtest::writeFile(path("nan.nii"), gvtest::niftiBytes(f, v));
            expectOpenError(path("nan.nii"), gv::ErrorCode::BadFile,
                            {"nan.nii", "voxel (1, 3, 2)", std::isnan(bad) ? "NaN" : "infinite", "replace non-finite"});
        }
    }
    SUBCASE("unknown extension") {
        gvtest::writeFile(path("volume.xyz"), good);
        expectOpenError(path("volume.xyz"), gv::ErrorCode::BadArgument, {"volume.xyz", "unknown volume format", "raw"});
    }
}

TEST_CASE("volume loaders: bad NRRD files are refused with file, field and fix") {
    gvtest::NrrdDesc d;
    d.dims = {4, 4, 4};
    d.type = ScalarType::U16;
    const std::vector<float> values = gvtest::testVolume(d.dims);
    auto write = [&](const std::string& name, std::string header, size_t dropBytes = 0) {
        std::vector<uint8_t> b(header.begin(), header.end());
        b.push_back('\n');
        auto voxels = gvtest::encodeVoxels(values, d.type, d.endian);
        voxels.resize(voxels.size() - dropBytes);
        b.insert(b.end(), voxels.begin(), voxels.end());
        gvtest::writeFile(path(name), b);
        return path(name);
    };
    auto replace = [](std::string s, const std::string& from, const std::string& to) {
        const size_t at = s.find(from);
        REQUIRE(at != std::string::npos);
        return s.replace(at, from.size(), to);
    };
    const std::string h = gvtest::nrrdHeader(d);
    expectOpenError(write("magic.nrrd", replace(h, "NRRD0004", "NRRX0004")), gv::ErrorCode::BadFile, {"magic.nrrd", "magic"});
    expectOpenError(write("version.nrrd", replace(h, "NRRD0004", "NRRD0009")), gv::ErrorCode::BadFile, {"version.nrrd", "NRRD0001..NRRD0005"});
    expectOpenError(write("notype.nrrd", replace(h, "type: ushort\n", "")), gv::ErrorCode::BadFile, {"notype.nrrd", "\"type\"", "missing"});
    expectOpenError(write("double.nrrd", replace(h, "type: ushort", "type: double")), gv::ErrorCode::BadFile,
                    {"double.nrrd", "\"type\"", "double", "not supported"});
    expectOpenError(write("bzip.nrrd", replace(h, "encoding: raw", "encoding: bzip2")), gv::ErrorCode::BadFile,
                    {"bzip.nrrd", "\"encoding\"", "bzip2"});
    expectOpenError(write("sizes.nrrd", replace(h, "sizes: 4 4 4", "sizes: 4 4")), gv::ErrorCode::BadFile, {"sizes.nrrd", "\"sizes\"", "2 entries"});
    expectOpenError(write("dimension.nrrd", replace(h, "dimension: 3", "dimension: 4")), gv::ErrorCode::BadFile, {"dimension.nrrd", "\"dimension\""});
    expectOpenError(write("zero.nrrd", replace(h, "sizes: 4 4 4", "sizes: 4 0 4")), gv::ErrorCode::BadFile, {"zero.nrrd", "\"sizes\" entry 1"});
    expectOpenError(write("absurd.nrrd", replace(h, "sizes: 4 4 4", "sizes: 60000 60000 60000")), gv::ErrorCode::BadFile,
                    {"absurd.nrrd", "\"sizes\"", "2^42"});
    expectOpenError(write("noendian.nrrd", replace(h, "endian: little\n", "")), gv::ErrorCode::BadFile, {"noendian.nrrd", "\"endian\""});
    expectOpenError(write("spacing.nrrd", replace(h, "spacings: 1 1 1", "spacings: 1 -2 1")), gv::ErrorCode::BadFile,
                    {"spacing.nrrd", "spacings", "> 0"});
    expectOpenError(write("truncated.nrrd", h, 7), gv::ErrorCode::BadFile, {"truncated.nrrd", "truncated", "121 of the 128 bytes"});
    expectOpenError(write("garbage.nrrd", replace(h, "dimension: 3", "dimension 3")), gv::ErrorCode::BadFile,
                    {"garbage.nrrd", "not \"field: value\""});
    const std::string detached = replace(h, "comment:=", "data file: volume_loaders_missing.raw\ncomment:=");
    gvtest::writeFile(path("detached.nhdr"), std::vector<uint8_t>(detached.begin(), detached.end()));
    expectOpenError(path("detached.nhdr"), gv::ErrorCode::Io, {"volume_loaders_missing.raw", "cannot open"});
}

TEST_CASE("volume loaders: raw data whose size disagrees with the dims is refused") {
    gvtest::writeFile(path("short.raw"), std::vector<uint8_t>(100));
    gv::RawVolumeDesc d;
    d.dims = {10, 10, 1};
    d.type = ScalarType::U16;
    expectError([&] { gv::openRawVolume(path("short.raw"), d); }, gv::ErrorCode::BadFile, {"short.raw", "100 bytes", "need 200", "check the dims"});
    d.dims = {0, 10, 1};
    expectError([&] { gv::openRawVolume(path("short.raw"), d); }, gv::ErrorCode::BadFile, {"short.raw", "raw dims"});
    expectError([] { gv::parseScalarType("f64"); }, gv::ErrorCode::BadArgument, {"f64", "u8, i16, u16 or f32"});
}

TEST_CASE("transfer functions: save and load round trip, bad files name the line") {
    gv::TransferFunction tf = gv::TransferFunction::preset("fire");
    tf.domainMin = -3.0f;
    tf.domainMax = 7.5f;
    tf.opacityLength = 0.01f;
    tf.save(path("fire.tf"));
    const gv::TransferFunction back = gv::TransferFunction::load(path("fire.tf"));
    CHECK(back.domainMin == -3.0f);
    CHECK(back.domainMax == 7.5f);
    CHECK(back.opacityLength == doctest::Approx(0.01f));
    REQUIRE(back.table.size() == tf.table.size());
    for (size_t i = 0; i < tf.table.size(); ++i)
        for (int c = 0; c < 4; ++c) CHECK(back.table[i][c] == doctest::Approx(tf.table[i][c]).epsilon(1e-6));
    const std::string bad = "domain 0 1\n0 0 0 0 0\n0.5 1 1 2 1\n";
    gvtest::writeFile(path("bad.tf"), std::vector<uint8_t>(bad.begin(), bad.end()));
    expectError([&] { gv::TransferFunction::load(path("bad.tf")); }, gv::ErrorCode::BadFile, {"bad.tf:3", "[0, 1]"});
    expectError([&] { gv::TransferFunction::load(path("none.tf")); }, gv::ErrorCode::Io, {"none.tf", "cannot open"});
}

TEST_CASE("volume loaders: a gzip stream without its trailer, and gzip declared over raw data, are refused naming the file") {
    // Both used to be read silently: zlib checks the trailer only when asked for more than the
    // data, and reads non-gzip data "transparently".
    gvtest::NiftiDesc d;
    d.dims = {8, 8, 8};
    const std::vector<float> values = gvtest::testVolume(d.dims);
    auto gz = gvtest::gzipBytes(gvtest::niftiBytes(d, values));
    gz.resize(gz.size() - 8);  // the CRC-32 and length
    const std::string cut = path("no_trailer.nii.gz");
    gvtest::writeFile(cut, gz);
    expectError([&] { auto source = gv::openVolume(cut); gvtest::readAll(*source); }, gv::ErrorCode::BadFile,
                {"no_trailer.nii.gz", "trailer", "gunzip -t"});
    // The same data with its trailer reads back (the probe past the end is harmless).
    const std::string whole = path("with_trailer.nii.gz");
    gvtest::writeFile(whole, gvtest::gzipBytes(gvtest::niftiBytes(d, values)));
    auto good = gv::openVolume(whole);
    CHECK(gvtest::readAll(*good).size() == values.size());
    // An NRRD whose header says gzip over raw voxels.
    gvtest::NrrdDesc n;
    n.dims = d.dims;
    std::vector<uint8_t> nrrd = gvtest::nrrdBytes(n, values);
    const std::string text(nrrd.begin(), nrrd.end());
    const size_t at = text.find("encoding: raw");
    REQUIRE(at != std::string::npos);
    std::string patched = text.substr(0, at) + "encoding: gzip" + text.substr(at + 13);
    const std::string raw = path("gzip_over_raw.nrrd");
    gvtest::writeFile(raw, std::vector<uint8_t>(patched.begin(), patched.end()));
    expectError([&] { auto source = gv::openVolume(raw); gvtest::readAll(*source); }, gv::ErrorCode::BadFile,
                {"gzip_over_raw.nrrd", "uncompressed data", "encoding"});
}
