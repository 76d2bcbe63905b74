#include "gv/data/volume_source.hpp"

#include "gv/error.hpp"

#include <nifti/nifti1.h>
#include <zlib.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

namespace gv {

const char* scalarTypeName(ScalarType type) {
    switch (type) {
    case ScalarType::U8: return "u8";
    case ScalarType::I16: return "i16";
    case ScalarType::U16: return "u16";
    case ScalarType::F32: return "f32";
    }
    return "?";
}

uint32_t scalarTypeBytes(ScalarType type) {
    switch (type) {
    case ScalarType::U8: return 1;
    case ScalarType::I16:
    case ScalarType::U16: return 2;
    case ScalarType::F32: return 4;
    }
    return 0;
}

ScalarType parseScalarType(const std::string& name) {
    if (name == "u8" || name == "uint8") return ScalarType::U8;
    if (name == "i16" || name == "int16") return ScalarType::I16;
    if (name == "u16" || name == "uint16") return ScalarType::U16;
    if (name == "f32" || name == "float" || name == "float32") return ScalarType::F32;
    throw Error(ErrorCode::BadArgument, "scalar type '" + name + "' is not supported; use u8, i16, u16 or f32");
}

namespace {

[[noreturn]] void badFile(const std::string& path, const std::string& what) {
    throw Error(ErrorCode::BadFile, path + ": " + what);
}

// Refuses dims no volume can have before any buffer is sized from them. `fix` says what to change.
void checkDims(const std::string& path, const std::string& field, const glm::uvec3& dims,
               const std::string& fix = "fix the header's sizes") {
    for (int a = 0; a < 3; ++a)
        if (dims[a] == 0 || dims[a] > kMaxVolumeSide)
            badFile(path, field + " gives " + std::to_string(dims.x) + " x " + std::to_string(dims.y) + " x " +
                              std::to_string(dims.z) + " voxels; every side must be 1.." + std::to_string(kMaxVolumeSide) + ": " + fix);
    if (uint64_t(dims.x) * dims.y * dims.z > kMaxVolumeVoxels) badFile(path, field + " gives more than 2^42 voxels: " + fix);
}

// `firstIndex`: how the format numbers the first axis (NIfTI's pixdim[1] is x).
void checkSpacing(const std::string& path, const std::string& field, const glm::vec3& spacing, int firstIndex = 0) {
    for (int a = 0; a < 3; ++a)
        if (!(spacing[a] > 0.0f) || !std::isfinite(spacing[a]))
            badFile(path, field + "[" + std::to_string(a + firstIndex) + "] is " + std::to_string(spacing[a]) +
                              "; voxel spacing must be a finite number > 0: set it in the header");
}

std::string directoryOf(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

uint64_t fileSize(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw Error(ErrorCode::Io, path + ": cannot open (" + std::strerror(errno) + "); check the path");
    return uint64_t(st.st_size);
}

// The voxel bytes of a source: plain (pread at a file offset) or a gzip stream (starting at a
// file offset, voxels at an offset inside the decompressed stream). Sequential reads are the
// fast path; a gzip stream rewinds when asked to go back.
class DataStream {
public:
    DataStream(std::string path, bool gzip, uint64_t fileOffset, uint64_t streamOffset)
        : path_(std::move(path)), gzip_(gzip), fileOffset_(fileOffset), streamOffset_(streamOffset) {
        fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd_ < 0) throw Error(ErrorCode::Io, path_ + ": cannot open (" + std::strerror(errno) + "); check the path");
        if (gzip_) {
            if (::lseek(fd_, off_t(fileOffset_), SEEK_SET) < 0) {
                ::close(fd_);
                badFile(path_, "data offset " + std::to_string(fileOffset_) + " lies past the end of the file");
            }
            gz_ = gzdopen(fd_, "rb");
            if (!gz_) {
                ::close(fd_);
                throw Error(ErrorCode::OutOfMemory, path_ + ": zlib could not start decompressing");
            }
            fd_ = -1;  // owned by gz_
            gzbuffer(gz_, 1u << 17);
        }
    }
    ~DataStream() {
        if (gz_) gzclose(gz_);
        if (fd_ >= 0) ::close(fd_);
    }
    DataStream(const DataStream&) = delete;
    DataStream& operator=(const DataStream&) = delete;

    // Reads `bytes` voxel bytes starting `offset` bytes into the voxel data.
    void read(uint64_t offset, void* out, uint64_t bytes, uint64_t totalBytes) {
        if (!gzip_) {
            uint8_t* p = static_cast<uint8_t*>(out);
            uint64_t done = 0;
            while (done < bytes) {
                const ssize_t n = ::pread(fd_, p + done, size_t(std::min<uint64_t>(bytes - done, 1u << 30)),
                                          off_t(fileOffset_ + streamOffset_ + offset + done));
                if (n < 0 && errno == EINTR) continue;
                if (n < 0) throw Error(ErrorCode::Io, path_ + ": read failed (" + std::strerror(errno) + ")");
                if (n == 0) truncated(offset + done, totalBytes);
                done += uint64_t(n);
            }
            return;
        }
        const uint64_t want = streamOffset_ + offset;
        if (want < position_) {
            gzrewind(gz_);
            position_ = 0;
        }
        std::vector<uint8_t> skip;
        while (position_ < want) {  // gzseek would do the same: decompress and drop
            skip.resize(size_t(std::min<uint64_t>(want - position_, 1u << 20)));
            const int n = gzread(gz_, skip.data(), unsigned(skip.size()));
            if (n <= 0) gzFailed(n, position_ < streamOffset_ ? 0 : position_ - streamOffset_, totalBytes);
            position_ += uint64_t(n);
        }
        uint8_t* p = static_cast<uint8_t*>(out);
        uint64_t done = 0;
        while (done < bytes) {
            const int n = gzread(gz_, p + done, unsigned(std::min<uint64_t>(bytes - done, 1u << 30)));
            if (n <= 0) gzFailed(n, offset + done, totalBytes);
            done += uint64_t(n);
            position_ += uint64_t(n);
        }
        // zlib reads data that is not gzip at all "transparently", as it is: for a stream that
        // says it is gzip (a .gz name, an NRRD "encoding: gzip"), that is a wrong header.
        if (gzdirect(gz_))
            badFile(path_, "is read as gzip (its name or its header's \"encoding\" says so) but holds uncompressed data: "
                           "rename it without .gz, or set the NRRD field \"encoding\" to raw");
        if (offset + bytes == totalBytes) checkStreamEnd();
    }

private:
    [[noreturn]] void truncated(uint64_t have, uint64_t totalBytes) const {
        badFile(path_, "the voxel data ends after " + std::to_string(have) + " of the " + std::to_string(totalBytes) +
                           " bytes the header's dims and type call for: the file is truncated (copy or export it again) "
                           "or the header's sizes are wrong");
    }
    // After the last voxel: the gzip trailer (CRC-32 and length) must follow. zlib checks it
    // only when asked for more than the data, so ask for one more byte.
    void checkStreamEnd() {
        unsigned char probe = 0;
        const int n = gzread(gz_, &probe, 1);
        int code = Z_OK;
        gzerror(gz_, &code);
        if (n < 0 || (code != Z_OK && code != Z_STREAM_END))
            badFile(path_, "the gzip stream ends without its trailer, or its checksum differs from the data: the file is "
                           "truncated or corrupt (check it with gunzip -t) - export it again");
        if (n > 0) position_ += uint64_t(n);
    }
    [[noreturn]] void gzFailed(int n, uint64_t have, uint64_t totalBytes) {
        int code = Z_OK;
        const char* message = gzerror(gz_, &code);
        if (n == 0 || code == Z_BUF_ERROR) truncated(have, totalBytes);
        badFile(path_, std::string("the gzip data is corrupt (zlib: ") + (message ? message : "?") +
                           "): decompress it with gunzip -t to check, and export the volume again");
    }

    std::string path_;
    bool gzip_;
    uint64_t fileOffset_, streamOffset_;
    int fd_ = -1;
    gzFile gz_ = nullptr;
    uint64_t position_ = 0;  // gzip: bytes of the decompressed stream consumed
};

class FileVolume final : public VolumeSource {
public:
    FileVolume(VolumeInfo info, Endian endian, std::unique_ptr<DataStream> data)
        : info_(std::move(info)), endian_(endian), data_(std::move(data)) {}
    const VolumeInfo& info() const override { return info_; }

    void readSlices(uint32_t z0, uint32_t count, float* out) override {
        if (count == 0) return;
        if (uint64_t(z0) + count > info_.dims.z)
            throw Error(ErrorCode::BadArgument, info_.path + ": slices " + std::to_string(z0) + ".." +
                                                    std::to_string(z0 + count - 1) + " asked of a volume with " +
                                                    std::to_string(info_.dims.z));
        const uint32_t bytesPer = scalarTypeBytes(info_.type);
        const uint64_t sliceVoxels = info_.sliceVoxels();
        const uint64_t total = info_.voxelCount() * bytesPer;
        // One slice at a time, so the raw bytes never cost more than one slice of memory.
        raw_.resize(size_t(sliceVoxels * bytesPer));
        const bool swap = endian_ != Endian::Little && bytesPer > 1;
        const bool scaled = info_.slope != 1.0f || info_.intercept != 0.0f;
        for (uint32_t s = 0; s < count; ++s) {
            const uint64_t z = uint64_t(z0) + s;
            data_->read(z * sliceVoxels * bytesPer, raw_.data(), raw_.size(), total);
            float* dst = out + s * sliceVoxels;
            const uint8_t* src = raw_.data();
            for (uint64_t i = 0; i < sliceVoxels; ++i) {
                uint8_t b[4];
                std::memcpy(b, src + i * bytesPer, bytesPer);
                if (swap) std::reverse(b, b + bytesPer);
                float v = 0.0f;
                switch (info_.type) {
                case ScalarType::U8: v = float(b[0]); break;
                case ScalarType::I16: { int16_t x; std::memcpy(&x, b, 2); v = float(x); break; }
                case ScalarType::U16: { uint16_t x; std::memcpy(&x, b, 2); v = float(x); break; }
                case ScalarType::F32: std::memcpy(&v, b, 4); break;
                }
                if (scaled) v = v * info_.slope + info_.intercept;
                if (!std::isfinite(v)) {
                    const uint64_t x = i % info_.dims.x, y = i / info_.dims.x;
                    badFile(info_.path, "voxel (" + std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) +
                                            ") is " + (std::isnan(v) ? "NaN" : "infinite") +
                                            ": replace non-finite voxels (e.g. by 0) before converting");
                }
                dst[i] = v;
            }
        }
    }

private:
    VolumeInfo info_;
    Endian endian_;
    std::unique_ptr<DataStream> data_;
    std::vector<uint8_t> raw_;
};

// Deflate cannot expand data by more than about 1032:1: a gzip file far smaller than the voxels
// its header claims is truncated or lying, and is refused before decompressing anything.
void checkCompressedSize(const std::string& path, uint64_t compressedBytes, uint64_t voxelBytes) {
    if (voxelBytes / 1032 > compressedBytes + 1024)
        badFile(path, "the header's dims call for " + std::to_string(voxelBytes) + " voxel bytes but the compressed file has only " +
                          std::to_string(compressedBytes) + ": the file is truncated or its sizes are wrong");
}

// ---- NIfTI-1 ---------------------------------------------------------------------------------
// The header layout is nifti1.h's (Debian libnifti2-dev); parsing and validation are ours because
// the library reads whole images into memory (no slab streaming) and reports problems on stderr
// instead of naming field and fix.

uint16_t swap16(uint16_t v) { return uint16_t((v >> 8) | (v << 8)); }
uint32_t swap32(uint32_t v) { return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24); }
void swapInPlace(int16_t& v) { v = int16_t(swap16(uint16_t(v))); }
void swapInPlace(int32_t& v) { v = int32_t(swap32(uint32_t(v))); }
void swapInPlace(float& v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    u = swap32(u);
    std::memcpy(&v, &u, 4);
}

static_assert(sizeof(nifti_1_header) == 348, "nifti1.h's header is 348 bytes on disk");

// NIfTI-1's orientation (nifti1.h, "3D IMAGE (VOLUME) ORIENTATION AND LOCATION IN SPACE"): method 3
// (sform_code > 0, the srow_* affine) is preferred, then method 2 (qform_code > 0, the quaternion
// with qfac = pixdim[0]), else method 1 (voxel order, ANALYZE 7.5 compatibility).
glm::ivec3 niftiAxes(const std::string& path, const nifti_1_header& h) {
    glm::mat3 m(1.0f);
    if (h.sform_code > 0) {
        for (int a = 0; a < 3; ++a) m[a] = glm::vec3(h.srow_x[a], h.srow_y[a], h.srow_z[a]);
        for (int a = 0; a < 3; ++a)
            if (!std::isfinite(m[a].x) || !std::isfinite(m[a].y) || !std::isfinite(m[a].z) || glm::length(m[a]) == 0.0f)
                badFile(path, "srow_x/y/z[" + std::to_string(a) + "] (voxel axis " + std::to_string(a) +
                                  " of the sform) is zero or not finite: fix the header, or set sform_code to 0 to use the qform");
    } else if (h.qform_code > 0) {
        const float b = h.quatern_b, c = h.quatern_c, d = h.quatern_d;
        if (!std::isfinite(b) || !std::isfinite(c) || !std::isfinite(d) || b * b + c * c + d * d > 1.0001f)
            badFile(path, "quatern_b/c/d are not a unit quaternion's (b^2 + c^2 + d^2 must be <= 1): fix the header, "
                          "or set qform_code to 0 to draw the voxels in file order");
        const float a = std::sqrt(std::max(0.0f, 1.0f - (b * b + c * c + d * d)));
        const float qfac = h.pixdim[0] < 0.0f ? -1.0f : 1.0f;  // 0 is read as 1, as nifti1.h says
        m[0] = glm::vec3(a * a + b * b - c * c - d * d, 2 * (b * c + a * d), 2 * (b * d - a * c));
        m[1] = glm::vec3(2 * (b * c - a * d), a * a + c * c - b * b - d * d, 2 * (c * d + a * b));
        m[2] = qfac * glm::vec3(2 * (b * d + a * c), 2 * (c * d - a * b), a * a + d * d - c * c - b * b);
    }
    return nearestAxes(m);
}

std::unique_ptr<VolumeSource> openNifti(const std::string& path) {
    const uint64_t size = fileSize(path);
    const bool gzip = endsWith(path, ".gz");
    nifti_1_header h{};
    {
        // gzopen reads uncompressed files as they are, so one path serves .nii and .nii.gz.
        gzFile gz = gzopen(path.c_str(), "rb");
        if (!gz) throw Error(ErrorCode::Io, path + ": cannot open (" + std::strerror(errno) + "); check the path");
        const int n = gzread(gz, &h, sizeof h);
        gzclose(gz);
        if (n != int(sizeof h))
            badFile(path, "the NIfTI-1 header needs 348 bytes, the file has " + std::to_string(std::max(n, 0)) +
                              ": the file is truncated or not NIfTI");
    }
    Endian endian = Endian::Little;
    if (h.sizeof_hdr != 348) {
        int32_t swapped = h.sizeof_hdr;
        swapInPlace(swapped);
        if (swapped == 540)
            badFile(path, "sizeof_hdr is 540 (NIfTI-2), which is not supported: save the volume as NIfTI-1 "
                          "(e.g. nifti_tool -copy_image -nifti_1) or as NRRD");
        if (swapped != 348)
            badFile(path, "sizeof_hdr is " + std::to_string(h.sizeof_hdr) + ", not 348: this is not a NIfTI-1 file "
                          "(check the file, or give raw data with explicit dims)");
        endian = Endian::Big;
        swapInPlace(h.sizeof_hdr);
        for (auto& d : h.dim) swapInPlace(d);
        swapInPlace(h.datatype);
        swapInPlace(h.bitpix);
        for (auto& p : h.pixdim) swapInPlace(p);
        swapInPlace(h.vox_offset);
        swapInPlace(h.scl_slope);
        swapInPlace(h.scl_inter);
        swapInPlace(h.qform_code);
        swapInPlace(h.sform_code);
        for (float* f : {&h.quatern_b, &h.quatern_c, &h.quatern_d}) swapInPlace(*f);
        for (float* row : {h.srow_x, h.srow_y, h.srow_z})
            for (int i = 0; i < 4; ++i) swapInPlace(row[i]);
    }
    const bool single = std::memcmp(h.magic, "n+1\0", 4) == 0;
    const bool pair = std::memcmp(h.magic, "ni1\0", 4) == 0;
    if (!single && !pair)
        badFile(path, "magic is not \"n+1\" or \"ni1\": not a NIfTI-1 file (an ANALYZE 7.5 header? convert it to NIfTI-1)");
    if (h.dim[0] < 3 || h.dim[0] > 7)
        badFile(path, "dim[0] is " + std::to_string(h.dim[0]) + ": a 3D volume needs dim[0] = 3 (or 4..7 with "
                          "dim[4..] = 1); fix the header or extract one volume (fslroi)");
    for (int i = 4; i <= h.dim[0]; ++i)
        if (h.dim[i] != 1)
            badFile(path, "dim[" + std::to_string(i) + "] is " + std::to_string(h.dim[i]) +
                              ": only 3D volumes are supported; extract one volume first (e.g. fslroi)");
    for (int i = 1; i <= 3; ++i)
        if (h.dim[i] <= 0)
            badFile(path, "dim[" + std::to_string(i) + "] is " + std::to_string(h.dim[i]) + ": sizes must be > 0; fix the header");
    VolumeInfo info;
    info.path = path;
    info.dims = glm::uvec3(uint32_t(h.dim[1]), uint32_t(h.dim[2]), uint32_t(h.dim[3]));
    checkDims(path, "dim[1..3]", info.dims);
    switch (h.datatype) {
    case DT_UINT8: info.type = ScalarType::U8; break;
    case DT_INT16: info.type = ScalarType::I16; break;
    case DT_UINT16: info.type = ScalarType::U16; break;
    case DT_FLOAT32: info.type = ScalarType::F32; break;
    default:
        badFile(path, "datatype " + std::to_string(h.datatype) + " is not supported; supported: 2 (uint8), 4 (int16), "
                          "512 (uint16), 16 (float32): convert the volume (e.g. fslmaths in out -odt float)");
    }
    if (h.bitpix != int16_t(8 * scalarTypeBytes(info.type)))
        badFile(path, "bitpix is " + std::to_string(h.bitpix) + " but datatype " + std::to_string(h.datatype) + " has " +
                          std::to_string(8 * scalarTypeBytes(info.type)) + " bits: the header is inconsistent; fix bitpix");
    info.spacing = glm::vec3(h.pixdim[1], h.pixdim[2], h.pixdim[3]);
    checkSpacing(path, "pixdim", info.spacing, 1);
    info.axes = niftiAxes(path, h);
    if (!std::isfinite(h.scl_slope) || !std::isfinite(h.scl_inter))
        badFile(path, "scl_slope / scl_inter are not finite: set scl_slope to 0 (no scaling) or a real factor");
    if (h.scl_slope != 0.0f) {
        info.slope = h.scl_slope;
        info.intercept = h.scl_inter;
    }
    const uint64_t voxelBytes = info.voxelCount() * scalarTypeBytes(info.type);
    if (single) {
        if (!(h.vox_offset >= 348.0f) || h.vox_offset > 1e12f || std::floor(h.vox_offset) != h.vox_offset)
            badFile(path, "vox_offset is " + std::to_string(h.vox_offset) + ": a single-file NIfTI needs a whole number >= 348 "
                          "(usually 352); fix the header");
        const uint64_t offset = uint64_t(h.vox_offset);
        if (gzip) checkCompressedSize(path, size, offset + voxelBytes);
        else if (size < offset + voxelBytes)
            badFile(path, "the voxel data ends after " + std::to_string(size > offset ? size - offset : 0) + " of the " +
                              std::to_string(voxelBytes) + " bytes dim[1..3] and datatype call for: the file is truncated "
                              "(copy or export it again) or its sizes are wrong");
        auto data = gzip ? std::make_unique<DataStream>(path, true, 0, offset) : std::make_unique<DataStream>(path, false, 0, offset);
        return std::make_unique<FileVolume>(info, endian, std::move(data));
    }
    // A .hdr/.img pair: the voxels start at vox_offset of the image file.
    std::string image = path;
    const std::string stem = gzip ? path.substr(0, path.size() - 3) : path;
    if (!endsWith(stem, ".hdr")) badFile(path, "magic \"ni1\" means a .hdr/.img pair, but the file is not named .hdr: rename it");
    image = stem.substr(0, stem.size() - 4) + ".img" + (gzip ? ".gz" : "");
    const uint64_t imageSize = fileSize(image);
    const uint64_t offset = h.vox_offset > 0.0f ? uint64_t(h.vox_offset) : 0;
    info.path = image;
    if (gzip) checkCompressedSize(image, imageSize, offset + voxelBytes);
    else if (imageSize < offset + voxelBytes)
        badFile(image, "holds " + std::to_string(imageSize) + " bytes but the header " + path + " calls for " +
                           std::to_string(offset + voxelBytes) + ": the image is truncated or the header's dims are wrong");
    return std::make_unique<FileVolume>(info, endian, std::make_unique<DataStream>(image, gzip, 0, offset));
}

// ---- NRRD ------------------------------------------------------------------------------------
// Text header (http://teem.sourceforge.net/nrrd/format.html): "NRRD000N", then "field: value"
// lines up to a blank line (attached data follows) or the end of a detached header.

std::string trim(const std::string& s) {
    size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    return s.substr(a, b - a);
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::unique_ptr<VolumeSource> openNrrd(const std::string& path) {
    const uint64_t size = fileSize(path);
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error(ErrorCode::Io, path + ": cannot open (" + std::strerror(errno) + "); check the path");
    // The header is text; 1 MiB is far more than any real one and bounds a file of garbage.
    constexpr size_t kMaxHeader = 1u << 20;
    std::vector<std::string> lines;
    std::string line;
    uint64_t consumed = 0;
    bool blank = false;
    int c = 0;
    while (consumed < kMaxHeader && (c = std::fgetc(f)) != EOF) {
        ++consumed;
        if (c == '\n') {
            if (!line.empty() && line.back() == '\r') line.pop_back();
            if (line.empty() && !lines.empty()) {
                blank = true;
                break;
            }
            lines.push_back(line);
            line.clear();
        } else {
            line.push_back(char(c));
        }
    }
    std::fclose(f);
    if (!line.empty()) lines.push_back(line);
    if (lines.empty() || lines[0].size() != 8 || lines[0].compare(0, 7, "NRRD000") != 0 || lines[0][7] < '1' || lines[0][7] > '5')
        badFile(path, "the first line is not a NRRD magic (NRRD0001..NRRD0005): not a NRRD file");
    if (consumed >= kMaxHeader && !blank) badFile(path, "no end of the header in the first 1 MiB: not a NRRD header");

    std::string type, encoding = "raw", endianText, dataFile;
    int dimension = -1;
    std::vector<std::string> sizes, spacings;
    std::string directions, space;
    int64_t byteSkip = 0, lineSkip = 0;
    for (size_t i = 1; i < lines.size(); ++i) {
        const std::string& l = lines[i];
        if (l.empty() || l[0] == '#') continue;
        if (l.find(":=") != std::string::npos) continue;  // key/value pairs: not ours to read
        const size_t colon = l.find(": ");
        if (colon == std::string::npos)
            badFile(path, "header line " + std::to_string(i + 1) + " \"" + l.substr(0, 60) + "\" is not \"field: value\"; fix the header");
        const std::string field = lower(trim(l.substr(0, colon))), value = trim(l.substr(colon + 2));
        auto integer = [&](int64_t lo, int64_t hi) {
            char* end = nullptr;
            errno = 0;
            const long long v = std::strtoll(value.c_str(), &end, 10);
            if (errno || end == value.c_str() || *end || v < lo || v > hi)
                badFile(path, "field \"" + field + "\" is \"" + value + "\"; it must be a whole number in " + std::to_string(lo) +
                                  ".." + std::to_string(hi));
            return int64_t(v);
        };
        if (field == "type") type = lower(value);
        else if (field == "dimension") dimension = int(integer(1, 16));
        else if (field == "sizes") {
            std::istringstream in(value);
            for (std::string s; in >> s;) sizes.push_back(s);
        } else if (field == "spacings") {
            std::istringstream in(value);
            for (std::string s; in >> s;) spacings.push_back(s);
        } else if (field == "space directions") directions = value;
        else if (field == "space") space = lower(value);
        else if (field == "encoding") encoding = lower(value);
        else if (field == "endian") endianText = lower(value);
        else if (field == "data file" || field == "datafile") dataFile = value;
        else if (field == "byte skip" || field == "byteskip") byteSkip = integer(-1, int64_t(1) << 40);
        else if (field == "line skip" || field == "lineskip") lineSkip = integer(0, 1 << 20);
    }
    VolumeInfo info;
    info.path = path;
    if (type.empty()) badFile(path, "field \"type\" is missing: add e.g. \"type: uchar\"");
    if (type == "uchar" || type == "unsigned char" || type == "uint8" || type == "uint8_t") info.type = ScalarType::U8;
    else if (type == "short" || type == "short int" || type == "signed short" || type == "signed short int" || type == "int16" ||
             type == "int16_t")
        info.type = ScalarType::I16;
    else if (type == "ushort" || type == "unsigned short" || type == "unsigned short int" || type == "uint16" || type == "uint16_t")
        info.type = ScalarType::U16;
    else if (type == "float") info.type = ScalarType::F32;
    else
        badFile(path, "field \"type\" is \"" + type + "\", which is not supported; supported: uchar, short, ushort, float "
                      "(convert the data, e.g. with unu convert)");
    if (dimension != 3)
        badFile(path, "field \"dimension\" is " + (dimension < 0 ? std::string("missing") : std::to_string(dimension)) +
                          ": only 3D volumes (dimension: 3) are supported");
    if (sizes.size() != 3)
        badFile(path, "field \"sizes\" has " + std::to_string(sizes.size()) + " entries but dimension is 3: fix the header");
    for (int a = 0; a < 3; ++a) {
        char* end = nullptr;
        errno = 0;
        const unsigned long long v = std::strtoull(sizes[size_t(a)].c_str(), &end, 10);
        if (errno || *end || sizes[size_t(a)][0] == '-' || v == 0 || v > kMaxVolumeSide)
            badFile(path, "field \"sizes\" entry " + std::to_string(a) + " is \"" + sizes[size_t(a)] + "\"; every size must be 1.." +
                              std::to_string(kMaxVolumeSide) + ": fix the header");
        info.dims[a] = uint32_t(v);
    }
    checkDims(path, "field \"sizes\"", info.dims);
    // "(dx,dy,dz) (..) (..)": one vector per voxel axis, in the frame "space" names.
    std::vector<glm::vec3> dirs;
    if (!directions.empty()) {
        size_t at = 0;
        while ((at = directions.find('(', at)) != std::string::npos) {
            glm::vec3 v(0.0f);
            if (std::sscanf(directions.c_str() + at, "(%f,%f,%f)", &v.x, &v.y, &v.z) != 3)
                badFile(path, "field \"space directions\" is not three (x,y,z) vectors: fix the header");
            dirs.push_back(v);
            ++at;
        }
        if (dirs.size() != 3) badFile(path, "field \"space directions\" has " + std::to_string(dirs.size()) + " vectors, not 3");
        for (const glm::vec3& v : dirs)
            if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) || glm::length(v) == 0.0f)
                badFile(path, "field \"space directions\" has a zero or non-finite vector: fix the header");
    }
    if (!spacings.empty()) {
        if (spacings.size() != 3)
            badFile(path, "field \"spacings\" has " + std::to_string(spacings.size()) + " entries, not 3: fix the header");
        for (int a = 0; a < 3; ++a) info.spacing[a] = std::strtof(spacings[size_t(a)].c_str(), nullptr);
        checkSpacing(path, "field \"spacings\"", info.spacing);
    } else if (!dirs.empty()) {
        // The spacing of an axis is the length of its direction vector.
        for (int a = 0; a < 3; ++a) info.spacing[a] = glm::length(dirs[size_t(a)]);
        checkSpacing(path, "field \"space directions\"", info.spacing);
    }
    // Orientation: the directions turned into our frame (x right, y anterior, z superior) when
    // "space" names an anatomical one, then reduced to the nearest axes like a NIfTI sform. Other
    // spaces (scanner-xyz, 3D-right-handed, none) say nothing about anatomy: voxel order.
    if (!dirs.empty()) {
        glm::vec3 toRas(0.0f);
        if (space == "right-anterior-superior" || space == "ras" || space == "right-anterior-superior-time" || space == "rast")
            toRas = glm::vec3(1.0f, 1.0f, 1.0f);
        else if (space == "left-anterior-superior" || space == "las" || space == "left-anterior-superior-time" || space == "last")
            toRas = glm::vec3(-1.0f, 1.0f, 1.0f);
        else if (space == "left-posterior-superior" || space == "lps" || space == "left-posterior-superior-time" || space == "lpst")
            toRas = glm::vec3(-1.0f, -1.0f, 1.0f);
        if (toRas != glm::vec3(0.0f)) {
            glm::mat3 m;
            for (int a = 0; a < 3; ++a) m[a] = dirs[size_t(a)] * toRas;
            info.axes = nearestAxes(m);
        }
    }
    Endian endian = Endian::Little;
    if (endianText == "big") endian = Endian::Big;
    else if (!endianText.empty() && endianText != "little")
        badFile(path, "field \"endian\" is \"" + endianText + "\"; use little or big");
    else if (endianText.empty() && scalarTypeBytes(info.type) > 1)
        badFile(path, "field \"endian\" is missing for " + std::string(scalarTypeName(info.type)) + " data: add \"endian: little\" or \"big\"");
    bool gzip = false;
    if (encoding == "gzip" || encoding == "gz") gzip = true;
    else if (encoding != "raw")
        badFile(path, "field \"encoding\" is \"" + encoding + "\", which is not supported; use raw or gzip (unu save -e gzip)");
    if (lineSkip != 0) badFile(path, "field \"line skip\" is not supported: remove the lines or use \"byte skip\"");
    if (byteSkip < 0) badFile(path, "field \"byte skip: -1\" is not supported: give the exact byte count");
    if (gzip && byteSkip != 0) badFile(path, "field \"byte skip\" with gzip encoding is not supported: remove it");

    const uint64_t voxelBytes = info.voxelCount() * scalarTypeBytes(info.type);
    std::string dataPath = path;
    uint64_t offset = consumed;
    if (!dataFile.empty()) {
        if (dataFile.find(' ') != std::string::npos || lower(dataFile) == "list")
            badFile(path, "field \"data file\" is \"" + dataFile + "\": lists of data files are not supported; give one file");
        dataPath = dataFile[0] == '/' ? dataFile : directoryOf(path) + dataFile;
        offset = 0;
    } else if (!blank) {
        badFile(path, "the header has no \"data file\" field and no blank line before attached data: the file is truncated or "
                      "its data file is missing");
    }
    const uint64_t dataSize = dataPath == path ? size : fileSize(dataPath);
    if (!gzip && dataSize < offset + uint64_t(byteSkip) + voxelBytes)
        badFile(dataPath, "the voxel data ends after " + std::to_string(dataSize > offset ? dataSize - offset : 0) + " of the " +
                              std::to_string(voxelBytes) + " bytes that fields \"sizes\" and \"type\" call for: the file is truncated "
                              "(copy or export it again) or the sizes are wrong");
    if (gzip) checkCompressedSize(dataPath, dataSize - std::min(offset, dataSize), voxelBytes);
    info.path = dataPath;
    return std::make_unique<FileVolume>(info, endian,
                                        std::make_unique<DataStream>(dataPath, gzip, offset, gzip ? 0 : uint64_t(byteSkip)));
}

class GeneratedVolume final : public VolumeSource {
public:
    GeneratedVolume(VolumeInfo info, std::function<void(uint32_t, float*)> fill) : info_(std::move(info)), fill_(std::move(fill)) {}
    const VolumeInfo& info() const override { return info_; }
    void readSlices(uint32_t z0, uint32_t count, float* out) override {
        for (uint32_t s = 0; s < count; ++s) fill_(z0 + s, out + s * info_.sliceVoxels());
    }

private:
    VolumeInfo info_;
    std::function<void(uint32_t, float*)> fill_;
};

} // namespace

glm::ivec3 nearestAxes(const glm::mat3& directions) {
    glm::ivec3 axes(0);
    bool voxelUsed[3] = {false, false, false}, worldUsed[3] = {false, false, false};
    for (int pick = 0; pick < 3; ++pick) {
        int bestVoxel = 0, bestWorld = 0;
        float best = -1.0f;
        for (int v = 0; v < 3; ++v) {
            if (voxelUsed[v]) continue;
            const glm::vec3 column = directions[v] / glm::length(directions[v]);
            for (int w = 0; w < 3; ++w)
                if (!worldUsed[w] && std::abs(column[w]) > best) {
                    best = std::abs(column[w]);
                    bestVoxel = v;
                    bestWorld = w;
                }
        }
        voxelUsed[bestVoxel] = worldUsed[bestWorld] = true;
        axes[bestVoxel] = (directions[bestVoxel][bestWorld] < 0.0f ? -1 : 1) * (bestWorld + 1);
    }
    return axes;
}

std::string orientationName(const glm::ivec3& axes) {
    static const char positive[] = "RAS", negative[] = "LPI";
    std::string name;
    for (int a = 0; a < 3; ++a) {
        const int w = std::abs(axes[a]) - 1;
        name += w < 0 || w > 2 ? '?' : (axes[a] < 0 ? negative[w] : positive[w]);
    }
    return name;
}

bool validAxes(const glm::ivec3& axes) {
    bool seen[3] = {false, false, false};
    for (int a = 0; a < 3; ++a) {
        const int w = std::abs(axes[a]) - 1;
        if (w < 0 || w > 2 || seen[w]) return false;
        seen[w] = true;
    }
    return true;
}

std::unique_ptr<VolumeSource> openVolume(const std::string& path) {
    const std::string l = lower(path);
    if (endsWith(l, ".nii") || endsWith(l, ".nii.gz") || endsWith(l, ".hdr") || endsWith(l, ".hdr.gz")) return openNifti(path);
    if (endsWith(l, ".nrrd") || endsWith(l, ".nhdr")) return openNrrd(path);
    fileSize(path);  // a missing file says so first
    throw Error(ErrorCode::BadArgument, path + ": unknown volume format; name it .nii, .nii.gz, .hdr (with its .img), "
                                               ".nrrd or .nhdr (a converted .gvb brick file opens with gv::BrickFile), or "
                                               "read it as raw data with explicit dims, type and endianness");
}

std::unique_ptr<VolumeSource> openRawVolume(const std::string& path, const RawVolumeDesc& desc) {
    checkDims(path, "the raw dims", desc.dims, "give the volume's real dims");
    checkSpacing(path, "the raw spacing", desc.spacing);
    if (scalarTypeBytes(desc.type) == 0) throw Error(ErrorCode::BadArgument, path + ": unknown scalar type; use u8, i16, u16 or f32");
    const uint64_t size = fileSize(path);
    VolumeInfo info;
    info.path = path;
    info.dims = desc.dims;
    info.spacing = desc.spacing;
    info.type = desc.type;
    const uint64_t want = desc.headerBytes + info.voxelCount() * scalarTypeBytes(desc.type);
    if (size != want)
        badFile(path, "holds " + std::to_string(size) + " bytes but dims " + std::to_string(desc.dims.x) + " x " +
                          std::to_string(desc.dims.y) + " x " + std::to_string(desc.dims.z) + " of " + scalarTypeName(desc.type) +
                          (desc.headerBytes ? " after a " + std::to_string(desc.headerBytes) + "-byte header" : std::string()) +
                          " need " + std::to_string(want) + ": check the dims, the type and the header size");
    return std::make_unique<FileVolume>(info, desc.endian, std::make_unique<DataStream>(path, false, 0, desc.headerBytes));
}

std::unique_ptr<VolumeSource> makeGeneratedVolume(const VolumeInfo& info, std::function<void(uint32_t, float*)> fillSlice) {
    checkDims(info.path, "the generated dims", info.dims, "generate a smaller volume");
    return std::make_unique<GeneratedVolume>(info, std::move(fillSlice));
}

} // namespace gv
