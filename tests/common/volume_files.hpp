// Writers of small volume files for the loader, converter and viewer tests (NIfTI-1, NRRD,
// raw, gzip), independent of the loaders they test: they follow the formats' specifications.
#pragma once

#include <gv/data/volume_source.hpp>

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gvtest {

// A deterministic test volume: a blob of varied values inside a background of zeros, so some
// bricks are empty, some constant, some dense. Values fit every type (0..200, integers unless
// `fractional`).
std::vector<float> testVolume(const glm::uvec3& dims, bool fractional = false);

// The bytes of `values` stored as `type` in `endian` order.
std::vector<uint8_t> encodeVoxels(const std::vector<float>& values, gv::ScalarType type, gv::Endian endian);

void writeFile(const std::string& path, const std::vector<uint8_t>& bytes);
std::vector<uint8_t> readFile(const std::string& path);
std::vector<uint8_t> gzipBytes(const std::vector<uint8_t>& bytes);

struct NiftiDesc {
    glm::uvec3 dims{4};
    gv::ScalarType type = gv::ScalarType::U8;
    gv::Endian endian = gv::Endian::Little;
    glm::vec3 spacing{1.0f};
    float slope = 0.0f, intercept = 0.0f;  // scl_slope 0: no scaling
    // Orientation (0: not recorded). srow[r] is the sform's row r (srow_x, srow_y, srow_z); quatern
    // is (quatern_b, c, d) and qfac goes to pixdim[0].
    int16_t qformCode = 0, sformCode = 0;
    glm::vec4 srow[3] = {glm::vec4(1, 0, 0, 0), glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, 1, 0)};
    glm::vec3 quatern{0.0f};
    float qfac = 1.0f;
};
// A single-file NIfTI-1 (.nii) image: 348-byte header, 4 extension bytes, voxels at 352.
std::vector<uint8_t> niftiBytes(const NiftiDesc& desc, const std::vector<float>& values);

struct NrrdDesc {
    glm::uvec3 dims{4};
    gv::ScalarType type = gv::ScalarType::U8;
    gv::Endian endian = gv::Endian::Little;
    glm::vec3 spacing{1.0f};
    bool gzip = false;
    bool spaceDirections = false;  // spacing as "space directions" instead of "spacings"
    std::string dataFile;          // detached: the header names this file (written separately)
};
std::string nrrdHeader(const NrrdDesc& desc);
// Attached NRRD: header, blank line, (gzipped) voxels.
std::vector<uint8_t> nrrdBytes(const NrrdDesc& desc, const std::vector<float>& values);

// All voxels of a source (test sizes only).
std::vector<float> readAll(gv::VolumeSource& source);

} // namespace gvtest
