// Scalar volumes on disk (or generated): what gv-convert reads (docs/volume-file-format.md).
//
//   openVolume         NIfTI-1 (.nii, .nii.gz, .hdr/.img pairs) and NRRD (.nrrd, .nhdr;
//                      encodings raw and gzip, attached or detached data), chosen by extension
//   openRawVolume      headerless raw data with explicit dims, type, endianness and spacing
//   makeGeneratedVolume a source computed slice by slice (benchmarks, tests)
//
// Every source is read as float z-slices in increasing z, so a converter streams a volume
// larger than memory slab by slab: readSlices never holds more than the slices asked for.
// Values are converted exactly (u8, i16, u16 and f32 are all exact in float), then NIfTI's
// scl_slope / scl_inter applied when the header sets them.
//
// Bad input throws gv::Error (BadFile, Io) whose message names the file, the field and the fix:
// truncated data, wrong magic, inconsistent or absurd dims, unsupported types or encodings,
// NaN / Inf voxels, missing files.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace gv {

enum class ScalarType : uint32_t { U8 = 1, I16 = 2, U16 = 3, F32 = 4 };
enum class Endian : uint32_t { Little = 0, Big = 1 };

const char* scalarTypeName(ScalarType type);  // "u8", "i16", "u16", "f32"
uint32_t scalarTypeBytes(ScalarType type);
// Parses "u8" / "uint8", "i16" / "int16", "u16" / "uint16", "f32" / "float"; throws BadArgument.
ScalarType parseScalarType(const std::string& name);

// Bounds that turn absurd headers into errors before anything is allocated.
constexpr uint32_t kMaxVolumeSide = 1u << 16;         // voxels per axis
constexpr uint64_t kMaxVolumeVoxels = uint64_t(1) << 42;

struct VolumeInfo {
    std::string path;                 // the file named in messages (generated: a description)
    glm::uvec3 dims{0};               // voxels per axis, x fastest in memory
    glm::vec3 spacing{1.0f};          // voxel side per axis (any unit, NIfTI: mm); > 0
    ScalarType type = ScalarType::F32;  // as stored
    float slope = 1.0f, intercept = 0.0f;  // value = stored * slope + intercept
    // Which way each voxel axis runs in the world frame the file records (NIfTI: the sform, else the
    // qform, reduced to the nearest axes; x = right, y = anterior, z = superior): voxel axis a runs
    // along world axis |axes[a]| - 1, towards the negative side when axes[a] < 0. {1, 2, 3}: voxel
    // order is already that frame, or the file records none (NRRD's space directions and raw data).
    glm::ivec3 axes{1, 2, 3};
    uint64_t voxelCount() const { return uint64_t(dims.x) * dims.y * dims.z; }
    uint64_t sliceVoxels() const { return uint64_t(dims.x) * dims.y; }
};

class VolumeSource {
public:
    virtual ~VolumeSource() = default;
    virtual const VolumeInfo& info() const = 0;
    // Reads slices [z0, z0 + count) as floats (x fastest, then y, then z) into `out`, which
    // holds count * dims.x * dims.y values. Increasing z0 between calls is the fast path
    // (compressed sources restart from the beginning when z goes back). Throws gv::Error.
    virtual void readSlices(uint32_t z0, uint32_t count, float* out) = 0;
};

std::unique_ptr<VolumeSource> openVolume(const std::string& path);

// The signed axis permutation nearest to the direction matrix whose column a is voxel axis a's
// direction in the world frame (VolumeInfo::axes): the largest |entry| first, each voxel and
// world axis used once, so an oblique scan maps to the axes it is closest to. The columns must
// be finite and non-zero (the caller checks).
glm::ivec3 nearestAxes(const glm::mat3& directions);
// Whether `axes` is a signed permutation of {1, 2, 3}.
bool validAxes(const glm::ivec3& axes);
// The radiological three-letter code of `axes`: the direction each voxel axis runs towards, R/L,
// A/P, S/I ("RAS" for {1, 2, 3}, "LAS" for {-1, 2, 3}).
std::string orientationName(const glm::ivec3& axes);

struct RawVolumeDesc {
    glm::uvec3 dims{0};
    ScalarType type = ScalarType::U8;
    Endian endian = Endian::Little;
    glm::vec3 spacing{1.0f};
    uint64_t headerBytes = 0;  // bytes to skip before the voxels
};
// The file must hold exactly headerBytes + voxels * typeBytes bytes.
std::unique_ptr<VolumeSource> openRawVolume(const std::string& path, const RawVolumeDesc& desc);

// `fillSlice(z, out)` writes slice z (dims.x * dims.y floats); called from one thread.
std::unique_ptr<VolumeSource> makeGeneratedVolume(const VolumeInfo& info,
                                                  std::function<void(uint32_t z, float* slice)> fillSlice);

} // namespace gv
