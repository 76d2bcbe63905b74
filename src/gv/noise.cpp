// C++ twin of glsl/gv/noise.glsl: every expression below mirrors one there, in the same order.
#include "gv/noise.hpp"

#include "gv/hash.hpp"

#include <cmath>
#include <cstdint>

namespace gv::noise {
namespace {

// (1/sqrt(2)) * (2/sqrt(3)) = sqrt(2/3), GV_NOISE_SCALE_.
constexpr float kScale = 0.81649658f;

// Wellons' lowbias32, gv_noise_hash_ (one text for both: gv/hash.glsl).
uint32_t hash(uint32_t h) { return gv_hash(h); }

// gv_noise_grad_: 0-3 (+-1, +-1, 0), 4-7 (+-1, 0, +-1), 8-11 (0, +-1, +-1), unnormalised.
float grad(uint32_t h, float x, float y, float z) {
    const uint32_t e = h % 12u;
    const float a = e < 8u ? x : y;
    const float b = e < 4u ? y : z;
    return ((e & 1u) == 0u ? a : -a) + ((e & 2u) == 0u ? b : -b);
}

// gv_noise_fade_, one component.
float fade(float t) { return ((t * t) * t) * (t * (t * 6.0f - 15.0f) + 10.0f); }

// GLSL's uint(int(x)) of a floored float: the bits of the int, so negative cells wrap.
uint32_t cell(float floored) { return static_cast<uint32_t>(static_cast<int32_t>(floored)); }

} // namespace

float perlin(const glm::vec3& p) {
    const float pix = std::floor(p.x), piy = std::floor(p.y), piz = std::floor(p.z);
    const float fx = p.x - pix, fy = p.y - piy, fz = p.z - piz;
    const float gx = fx - 1.0f, gy = fy - 1.0f, gz = fz - 1.0f;
    const uint32_t c0x = cell(pix), c0y = cell(piy), c0z = cell(piz);
    const uint32_t c1x = c0x + 1u, c1y = c0y + 1u, c1z = c0z + 1u;
    const float ux = fade(fx), uy = fade(fy), uz = fade(fz);

    const uint32_t hz0 = hash(c0z), hz1 = hash(c1z);
    const uint32_t h00 = hash(c0y + hz0), h10 = hash(c1y + hz0);
    const uint32_t h01 = hash(c0y + hz1), h11 = hash(c1y + hz1);
    const float n000 = grad(hash(c0x + h00), fx, fy, fz);
    const float n100 = grad(hash(c1x + h00), gx, fy, fz);
    const float n010 = grad(hash(c0x + h10), fx, gy, fz);
    const float n110 = grad(hash(c1x + h10), gx, gy, fz);
    const float n001 = grad(hash(c0x + h01), fx, fy, gz);
    const float n101 = grad(hash(c1x + h01), gx, fy, gz);
    const float n011 = grad(hash(c0x + h11), fx, gy, gz);
    const float n111 = grad(hash(c1x + h11), gx, gy, gz);

    const float x00 = n000 + ux * (n100 - n000), x10 = n010 + ux * (n110 - n010);
    const float x01 = n001 + ux * (n101 - n001), x11 = n011 + ux * (n111 - n011);
    const float y0 = x00 + uy * (x10 - x00), y1 = x01 + uy * (x11 - x01);
    return kScale * (y0 + uz * (y1 - y0));
}

float octave(const glm::vec3& p, int index, float lacunarity, float gain) {
    float frequency = 1.0f, amplitude = 1.0f;
    for (int o = 0; o < index; ++o) {
        frequency *= lacunarity;
        amplitude *= gain;
    }
    return amplitude * perlin(p * frequency);
}

float fbm(const glm::vec3& p, int octaves, float lacunarity, float gain) {
    float sum = 0.0f, frequency = 1.0f, amplitude = 1.0f;
    for (int o = 0; o < octaves; ++o) {
        sum += amplitude * perlin(p * frequency);
        frequency *= lacunarity;
        amplitude *= gain;
    }
    return sum;
}

float fbmBound(int octaves, float gain) {
    float sum = 0.0f, amplitude = 1.0f;
    for (int o = 0; o < octaves; ++o) {
        sum += std::abs(amplitude);
        amplitude *= gain;
    }
    return sum;
}

} // namespace gv::noise
