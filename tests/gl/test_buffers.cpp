#include "common/gl_fixture.hpp"
#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"

#include <doctest/doctest.h>

#include <vector>

namespace {

// CPU writes `in`, compute computes out[i] = in[i]*3+i, CPU reads `out` through its mapping.
void roundTrip(gv::gl::BufferMapping inMapping) {
    const uint32_t n = 1000;
    gv::gl::Buffer in({n * 4, inMapping, false, nullptr, true, "roundtrip-in"});
    gv::gl::Buffer out({n * 4, gv::gl::BufferMapping::Coherent, true, nullptr, true, "roundtrip-out"});
    REQUIRE(in.mapped() != nullptr);
    REQUIRE(out.mapped() != nullptr);
    uint32_t* src = in.mappedAs<uint32_t>();
    for (uint32_t i = 0; i < n; ++i) src[i] = i * 7 + 1;
    in.flush(0, n * 4);

    gv::gl::ProgramCache cache(gvtest::assembler());
    const gv::gl::Program& program = cache.compute("roundtrip.comp");
    program.use();
    glUniform1ui(program.uniform("u_count"), n);
    in.bindBase(GL_SHADER_STORAGE_BUFFER, 0);
    out.bindBase(GL_SHADER_STORAGE_BUFFER, 1);
    glDispatchCompute((n + 63) / 64, 1, 1);
    // Writes to a persistently mapped buffer become visible to the CPU after this barrier and a fence.
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    gv::gl::Fence fence;
    fence.insert();
    REQUIRE(fence.wait());
    gv::gl::checkGlError("roundtrip");

    const uint32_t* dst = out.mappedAs<const uint32_t>();
    uint32_t wrong = 0;
    for (uint32_t i = 0; i < n; ++i) wrong += dst[i] != (i * 7 + 1) * 3 + i ? 1u : 0u;
    CHECK(wrong == 0);

    // Second round: overwrite in place, proving the mapping stays live across frames.
    for (uint32_t i = 0; i < n; ++i) src[i] = 5;
    in.flush(0, n * 4);
    glDispatchCompute((n + 63) / 64, 1, 1);
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    fence.insert();
    REQUIRE(fence.wait());
    CHECK(dst[0] == 15);
    CHECK(dst[n - 1] == 15 + (n - 1));
}

} // namespace

TEST_CASE("buffers: coherent persistent mapping round trip CPU -> compute -> CPU") {
    GV_REQUIRE_CONTEXT();
    roundTrip(gv::gl::BufferMapping::Coherent);
}

TEST_CASE("buffers: explicit-flush persistent mapping round trip CPU -> compute -> CPU") {
    GV_REQUIRE_CONTEXT();
    roundTrip(gv::gl::BufferMapping::ExplicitFlush);
}

TEST_CASE("buffers: device-local upload/download and clear") {
    GV_REQUIRE_CONTEXT();
    std::vector<uint32_t> data(256);
    for (uint32_t i = 0; i < 256; ++i) data[i] = i * i;
    gv::gl::Buffer b({data.size() * 4, gv::gl::BufferMapping::None, false, data.data(), true, "device-local"});
    CHECK(b.mapped() == nullptr);
    std::vector<uint32_t> back(256, 0);
    b.download(0, back.size() * 4, back.data());
    CHECK(back == data);
    const uint32_t patch[2] = {11, 22};
    b.upload(8, 8, patch);
    b.download(0, back.size() * 4, back.data());
    CHECK(back[2] == 11);
    CHECK(back[3] == 22);
    b.clearToZero();
    b.download(0, back.size() * 4, back.data());
    CHECK(back[200] == 0);
}

TEST_CASE("buffers: a zero-size buffer is a clear error, not a GL error") {
    GV_REQUIRE_CONTEXT();
    CHECK_THROWS_WITH(gv::gl::Buffer({0, gv::gl::BufferMapping::None, false, nullptr, true, "x"}),
                      doctest::Contains("bytes"));
}
