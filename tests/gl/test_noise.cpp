// glsl/gv/noise.glsl against its C++ twin gv::noise (issue: procedural producers, "one noise"):
// a GPU and a CPU producer of the same procedural scene must see the same field. A compute shader
// evaluates gv_noise, gv_fbm, gv_noise_octave and gv_fbm_bound on random points of every scale
// and the results are compared with the C++ values.
#include "common/gl_fixture.hpp"

#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/noise.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

const char* kNoiseProbe = R"GLSL(
#include "gv/noise.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 6) readonly buffer Points { vec4 points[]; };  // xyz, w = octave index
layout(std430, binding = 7) writeonly buffer Values { vec4 values[]; };
// Uniforms, not literals, so the compiler cannot fold the octave loop into other arithmetic.
uniform int u_octaves;
uniform float u_lacunarity;
uniform float u_gain;
void main() {
    uint i = gl_GlobalInvocationID.x;
    vec3 p = points[i].xyz;
    values[i] = vec4(gv_noise(p), gv_fbm(p, u_octaves, u_lacunarity, u_gain),
                     gv_noise_octave(p, int(points[i].w), u_lacunarity, u_gain),
                     gv_fbm_bound(u_octaves, u_gain));
}
)GLSL";

} // namespace

TEST_CASE("noise: GLSL gv_noise / gv_fbm / gv_noise_octave equal gv::noise to 1e-5") {
    GV_REQUIRE_CONTEXT();
    constexpr int kOctaveIndices = 8;
    constexpr size_t kPoints = 8192;  // a multiple of the local size

    // The unit cube at frequencies 1..512 of either sign, small signed and large coordinates.
    std::mt19937 rng(11);
    auto uniform = [&](float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); };
    std::vector<glm::vec4> points(kPoints);
    for (size_t i = 0; i < kPoints; ++i) {
        glm::vec3 p(uniform(0.0f, 1.0f), uniform(0.0f, 1.0f), uniform(0.0f, 1.0f));
        const float frequency = float(1 + std::uniform_int_distribution<int>(0, 511)(rng));
        switch (i % 4) {
        case 0: p *= frequency; break;
        case 1: p *= -frequency; break;
        case 2: p = p * 32.0f - 16.0f; break;
        default: p = p * 2.0e4f - 1.0e4f; break;
        }
        points[i] = glm::vec4(p, float(i % kOctaveIndices));
    }

    gv::gl::ProgramCache cache(gvtest::assembler());
    const gv::gl::Program& program = cache.computeFromText("noise_probe.comp", kNoiseProbe);
    gv::gl::Buffer in({kPoints * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, points.data(), false,
                       "noise-points"});
    gv::gl::Buffer out({kPoints * sizeof(glm::vec4), gv::gl::BufferMapping::Coherent, true, nullptr, true,
                        "noise-values"});

    struct Params { int octaves; float lacunarity, gain; };
    const Params params[] = {{6, 2.0f, 0.5f}, {5, 2.37f, -0.6f}};
    for (const Params& pr : params) {
        INFO("octaves " << pr.octaves << ", lacunarity " << pr.lacunarity << ", gain " << pr.gain);
        program.use();
        glProgramUniform1i(program.id(), program.uniform("u_octaves"), pr.octaves);
        glProgramUniform1f(program.id(), program.uniform("u_lacunarity"), pr.lacunarity);
        glProgramUniform1f(program.id(), program.uniform("u_gain"), pr.gain);
        in.bindBase(GL_SHADER_STORAGE_BUFFER, 6);
        out.bindBase(GL_SHADER_STORAGE_BUFFER, 7);
        glDispatchCompute(GLuint(kPoints / 64), 1, 1);
        glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
        gv::gl::Fence fence;
        fence.insert();
        REQUIRE(fence.wait());
        gv::gl::checkGlError("noise probe");

        const glm::vec4* got = out.mappedAs<const glm::vec4>();
        float errNoise = 0.0f, errFbm = 0.0f, errOctave = 0.0f, maxNoise = 0.0f;
        size_t exactNoise = 0;
        for (size_t i = 0; i < kPoints; ++i) {
            const glm::vec3 p(points[i]);
            const float n = gv::noise::perlin(p);
            errNoise = std::max(errNoise, std::abs(got[i].x - n));
            exactNoise += got[i].x == n;
            maxNoise = std::max(maxNoise, std::abs(got[i].x));
            errFbm = std::max(errFbm, std::abs(got[i].y - gv::noise::fbm(p, pr.octaves, pr.lacunarity, pr.gain)));
            errOctave = std::max(errOctave, std::abs(got[i].z - gv::noise::octave(p, int(points[i].w), pr.lacunarity,
                                                                                 pr.gain)));
        }
        MESSAGE("octaves " << pr.octaves << " lacunarity " << pr.lacunarity << " gain " << pr.gain
                << ": max |GLSL - C++| noise " << errNoise << " (" << exactNoise << "/" << kPoints
                << " bit-equal), fbm " << errFbm << ", octave " << errOctave << "; max |gv_noise| " << maxNoise);
        CHECK(errNoise <= 1e-5f);
        CHECK(errFbm <= 1e-5f);
        CHECK(errOctave <= 1e-5f);
        CHECK(got[0].w == gv::noise::fbmBound(pr.octaves, pr.gain));
        CHECK(maxNoise <= 1.0f);
    }
}
