#include "common/volume_files.hpp"

#include <nifti/nifti1.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace gvtest {

std::vector<float> testVolume(const glm::uvec3& dims, bool fractional) {
    std::vector<float> v(size_t(dims.x) * dims.y * dims.z, 0.0f);
    const glm::vec3 c = glm::vec3(dims) * glm::vec3(0.45f, 0.5f, 0.55f), r = glm::vec3(dims) * 0.3f;
    for (uint32_t z = 0; z < dims.z; ++z)
        for (uint32_t y = 0; y < dims.y; ++y)
            for (uint32_t x = 0; x < dims.x; ++x) {
                const glm::vec3 d = (glm::vec3(float(x), float(y), float(z)) - c) / r;
                const float q = glm::dot(d, d);
                if (q >= 1.0f) continue;
                const float wave = std::sin(0.9f * float(x)) * std::cos(0.7f * float(y)) + std::sin(0.5f * float(z));
                float value = 100.0f * (1.0f - q) + 40.0f * wave + 60.0f;
                value = std::clamp(value, 1.0f, 200.0f);
                v[(size_t(z) * dims.y + y) * dims.x + x] = fractional ? value : std::round(value);
            }
    return v;
}

std::vector<uint8_t> encodeVoxels(const std::vector<float>& values, gv::ScalarType type, gv::Endian endian) {
    const uint32_t n = gv::scalarTypeBytes(type);
    std::vector<uint8_t> out(values.size() * n);
    for (size_t i = 0; i < values.size(); ++i) {
        uint8_t b[4] = {};
        switch (type) {
        case gv::ScalarType::U8: b[0] = uint8_t(values[i]); break;
        case gv::ScalarType::I16: { const int16_t x = int16_t(values[i]); std::memcpy(b, &x, 2); break; }
        case gv::ScalarType::U16: { const uint16_t x = uint16_t(values[i]); std::memcpy(b, &x, 2); break; }
        case gv::ScalarType::F32: std::memcpy(b, &values[i], 4); break;
        }
        if (endian == gv::Endian::Big) std::reverse(b, b + n);
        std::memcpy(out.data() + i * n, b, n);
    }
    return out;
}

void writeFile(const std::string& path, const std::vector<uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + path);
}

std::vector<uint8_t> readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::vector<uint8_t> gzipBytes(const std::vector<uint8_t>& bytes) {
    z_stream z{};
    deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);  // +16: gzip wrapper
    std::vector<uint8_t> out(deflateBound(&z, uLong(bytes.size())) + 64);
    z.next_in = const_cast<Bytef*>(bytes.data());
    z.avail_in = uInt(bytes.size());
    z.next_out = out.data();
    z.avail_out = uInt(out.size());
    deflate(&z, Z_FINISH);
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}

namespace {

template <typename T> void swapBytes(T& v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof(T));
}

int16_t niftiType(gv::ScalarType t) {
    switch (t) {
    case gv::ScalarType::U8: return DT_UINT8;
    case gv::ScalarType::I16: return DT_INT16;
    case gv::ScalarType::U16: return DT_UINT16;
    case gv::ScalarType::F32: return DT_FLOAT32;
    }
    return 0;
}

const char* nrrdType(gv::ScalarType t) {
    switch (t) {
    case gv::ScalarType::U8: return "uchar";
    case gv::ScalarType::I16: return "short";
    case gv::ScalarType::U16: return "ushort";
    case gv::ScalarType::F32: return "float";
    }
    return "?";
}

} // namespace

std::vector<uint8_t> niftiBytes(const NiftiDesc& d, const std::vector<float>& values) {
    nifti_1_header h{};
    h.sizeof_hdr = 348;
    h.dim[0] = 3;
    for (int a = 0; a < 3; ++a) h.dim[a + 1] = int16_t(d.dims[a]);
    for (int a = 4; a < 8; ++a) h.dim[a] = 1;
    h.datatype = niftiType(d.type);
    h.bitpix = int16_t(8 * gv::scalarTypeBytes(d.type));
    h.pixdim[0] = d.qfac;
    for (int a = 0; a < 3; ++a) h.pixdim[a + 1] = d.spacing[a];
    h.vox_offset = 352.0f;
    h.scl_slope = d.slope;
    h.scl_inter = d.intercept;
    std::memcpy(h.magic, "n+1\0", 4);
    h.qform_code = d.qformCode;
    h.sform_code = d.sformCode;
    h.quatern_b = d.quatern.x;
    h.quatern_c = d.quatern.y;
    h.quatern_d = d.quatern.z;
    for (int i = 0; i < 4; ++i) {
        h.srow_x[i] = d.srow[0][i];
        h.srow_y[i] = d.srow[1][i];
        h.srow_z[i] = d.srow[2][i];
    }
    if (d.endian == gv::Endian::Big) {
        swapBytes(h.sizeof_hdr);
        for (auto& x : h.dim) swapBytes(x);
        swapBytes(h.datatype);
        swapBytes(h.bitpix);
        for (auto& x : h.pixdim) swapBytes(x);
        swapBytes(h.vox_offset);
        swapBytes(h.scl_slope);
        swapBytes(h.scl_inter);
        swapBytes(h.qform_code);
        swapBytes(h.sform_code);
        for (float* f : {&h.quatern_b, &h.quatern_c, &h.quatern_d}) swapBytes(*f);
        for (float* row : {h.srow_x, h.srow_y, h.srow_z})
            for (int i = 0; i < 4; ++i) swapBytes(row[i]);
    }
    std::vector<uint8_t> out(352, 0);
    std::memcpy(out.data(), &h, sizeof h);
    const std::vector<uint8_t> voxels = encodeVoxels(values, d.type, d.endian);
    out.insert(out.end(), voxels.begin(), voxels.end());
    return out;
}

std::string nrrdHeader(const NrrdDesc& d) {
    std::ostringstream h;
    h << "NRRD0004\n# a test volume\ntype: " << nrrdType(d.type) << "\ndimension: 3\nsizes: " << d.dims.x << " " << d.dims.y
      << " " << d.dims.z << "\n";
    if (d.spaceDirections)
        h << "space: left-posterior-superior\nspace directions: (" << d.spacing.x << ",0,0) (0," << d.spacing.y << ",0) (0,0,"
          << d.spacing.z << ")\n";
    else
        h << "spacings: " << d.spacing.x << " " << d.spacing.y << " " << d.spacing.z << "\n";
    if (gv::scalarTypeBytes(d.type) > 1) h << "endian: " << (d.endian == gv::Endian::Big ? "big" : "little") << "\n";
    h << "encoding: " << (d.gzip ? "gzip" : "raw") << "\n";
    h << "comment:=key value pairs are ignored\n";
    if (!d.dataFile.empty()) h << "data file: " << d.dataFile << "\n";
    return h.str();
}

std::vector<uint8_t> nrrdBytes(const NrrdDesc& d, const std::vector<float>& values) {
    const std::string header = nrrdHeader(d) + "\n";
    std::vector<uint8_t> out(header.begin(), header.end());
    std::vector<uint8_t> voxels = encodeVoxels(values, d.type, d.endian);
    if (d.gzip) voxels = gzipBytes(voxels);
    out.insert(out.end(), voxels.begin(), voxels.end());
    return out;
}

std::vector<float> readAll(gv::VolumeSource& source) {
    std::vector<float> v(size_t(source.info().voxelCount()));
    source.readSlices(0, source.info().dims.z, v.data());
    return v;
}

} // namespace gvtest
