// Perlin gradient noise and fbm for CPU producers: the C++ twin of glsl/gv/noise.glsl.
//
// Same lattice hash, gradients, fade and arithmetic order as the GLSL (see the comments there for
// the construction, the range and the Lipschitz derivation), so a CPU producer and a GPU producer
// built on the two agree to float rounding; tests/gl/test_noise.cpp checks 1e-5. Keep the two
// files in step: a change to one is a change to both.
#pragma once

#include <glm/glm.hpp>

namespace gv::noise {

// Perlin gradient noise: in [-1, 1] (in fact within about +-0.85), exactly 0 at lattice points,
// |perlin(a) - perlin(b)| <= kLipschitz * |a - b|. Valid for |p| < 2^31 (fine detail to ~1e5).
float perlin(const glm::vec3& p);

// sum_{o < octaves} gain^o * perlin(p * lacunarity^o), the powers as repeated products.
float fbm(const glm::vec3& p, int octaves, float lacunarity = 2.0f, float gain = 0.5f);

// sum_{o < octaves} |gain|^o: the bound on |fbm|.
float fbmBound(int octaves, float gain = 0.5f);

// One term of fbm, amplitude included: gain^index * perlin(p * lacunarity^index). Summing it
// over octaves 0..n-1 in order gives fbm(p, n, lacunarity, gain), so a producer can add one
// octave to a sum inherited from a parent node.
float octave(const glm::vec3& p, int index, float lacunarity, float gain);

// Upper bound on |grad perlin|, GV_NOISE_LIPSCHITZ (derivation in glsl/gv/noise.glsl: 3.9017857
// rounded up; a numerical search puts the true sup near 3.06). fbm's constant is kLipschitz * sum_o |gain|^o lacunarity^o.
inline constexpr float kLipschitz = 3.902f;

// Upper bound on each pure second derivative |d2 perlin / dx_a^2|, GV_NOISE_CURVATURE (derivation in
// glsl/gv/noise.glsl): a trilinear interpolant of the noise on a lattice of spacing h misses it by at
// most h^2 / 8 * 3 * kCurvature.
inline constexpr float kCurvature = 12.0f;

} // namespace gv::noise
