// gv::noise on its own (issue: procedural producers, "one noise"): the properties producers rely
// on when they bound the noise over a node box. tests/gl/test_noise.cpp checks the GLSL twin.
#include "gv/noise.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

namespace {

// Points of every scale a producer meets: the unit cube at frequencies 1..512 (either sign),
// small signed coordinates and large ones up to 1e4.
class PointGen {
public:
    explicit PointGen(uint32_t seed) : rng_(seed) {}
    float uniform(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng_); }
    glm::vec3 uniform3(float lo, float hi) { return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)}; }
    glm::vec3 next() {
        switch (std::uniform_int_distribution<int>(0, 3)(rng_)) {
        case 0: return uniform3(0.0f, 1.0f) * float(std::uniform_int_distribution<int>(1, 512)(rng_));
        case 1: return uniform3(-1.0f, 0.0f) * float(std::uniform_int_distribution<int>(1, 512)(rng_));
        case 2: return uniform3(-16.0f, 16.0f);
        default: return uniform3(-1.0e4f, 1.0e4f);
        }
    }

private:
    std::mt19937 rng_;
};

} // namespace

TEST_CASE("noise: deterministic, pinned values") {
    PointGen gen(1);
    for (int i = 0; i < 1000; ++i) {
        const glm::vec3 p = gen.next();
        CHECK(gv::noise::perlin(p) == gv::noise::perlin(p));
        CHECK(gv::noise::fbm(p, 6) == gv::noise::fbm(p, 6));
    }
    // Every procedural scene depends on these: a change of hash or gradients must be deliberate
    // (and made in glsl/gv/noise.glsl too).
    CHECK(gv::noise::perlin({0.3f, 0.6f, 0.9f}) == doctest::Approx(0.165066153).epsilon(1e-6));
    CHECK(gv::noise::perlin({-12.25f, 7.5f, -0.125f}) == doctest::Approx(-0.315169364).epsilon(1e-6));
    CHECK(gv::noise::fbm({1234.5f, -321.75f, 0.1f}, 6) == doctest::Approx(0.227092132).epsilon(1e-6));
}

TEST_CASE("noise: zero at lattice points, including negative and large ones") {
    std::mt19937 rng(2);
    std::uniform_int_distribution<int> small(-64, 64), large(-10000, 10000);
    for (int i = 0; i < 100000; ++i) {
        std::uniform_int_distribution<int>& d = i % 2 ? large : small;
        const glm::vec3 p(float(d(rng)), float(d(rng)), float(d(rng)));
        REQUIRE(gv::noise::perlin(p) == 0.0f);
    }
}

TEST_CASE("noise: range within [-1, 1] and fbm within fbmBound over 1e6 random points") {
    CHECK(gv::noise::fbmBound(1) == 1.0f);
    CHECK(gv::noise::fbmBound(6) == 1.96875f);
    CHECK(gv::noise::fbmBound(3, -0.5f) == 1.75f);
    CHECK(gv::noise::fbmBound(0) == 0.0f);

    PointGen gen(3);
    float maxNoise = 0.0f, maxFbm = 0.0f, maxFbmOdd = 0.0f;
    double sum = 0.0, sumSq = 0.0;
    const int count = 1000000;
    for (int i = 0; i < count; ++i) {
        const glm::vec3 p = gen.next();
        const float n = gv::noise::perlin(p);
        maxNoise = std::max(maxNoise, std::abs(n));
        sum += n;
        sumSq += double(n) * n;
        maxFbm = std::max(maxFbm, std::abs(gv::noise::fbm(p, 6)));
        maxFbmOdd = std::max(maxFbmOdd, std::abs(gv::noise::fbm(p, 4, 2.37f, -0.7f)));
    }
    MESSAGE("max |perlin| " << maxNoise << ", mean " << sum / count << ", rms " << std::sqrt(sumSq / count)
            << "; max |fbm 6| " << maxFbm << " (bound " << gv::noise::fbmBound(6) << "), max |fbm 4, 2.37, -0.7| "
            << maxFbmOdd << " (bound " << gv::noise::fbmBound(4, -0.7f) << ")");
    CHECK(maxNoise <= 1.0f);
    CHECK(maxNoise > 0.7f);             // the scale is not accidentally tiny (sup is ~0.846)
    CHECK(std::abs(sum / count) < 0.01);  // no bias
    CHECK(maxFbm <= gv::noise::fbmBound(6));
    CHECK(maxFbmOdd <= gv::noise::fbmBound(4, -0.7f));
}

TEST_CASE("noise: continuity, |n(p) - n(q)| <= kLipschitz |p - q| over random pairs") {
    PointGen gen(4);
    // Float evaluation error of one value is a few 1e-7; the bound must hold up to that.
    const double tiny = 4e-6;
    double worstSlack = 1e30, maxRatio = 0.0;
    for (int i = 0; i < 1000000; ++i) {
        const glm::vec3 p = i % 2 ? gen.next() : gen.uniform3(-8.0f, 8.0f);
        const glm::vec3 dir = glm::normalize(gen.uniform3(-1.0f, 1.0f) + glm::vec3(1e-3f));
        const float len = std::pow(10.0f, gen.uniform(-3.0f, 0.0f));
        const glm::vec3 q = p + dir * len;
        // The distance between the points actually evaluated (q is rounded at large |p|).
        const double d = glm::length(glm::dvec3(q) - glm::dvec3(p));
        if (d == 0.0) continue;
        const double dn = std::abs(double(gv::noise::perlin(q)) - double(gv::noise::perlin(p)));
        worstSlack = std::min(worstSlack, double(gv::noise::kLipschitz) * d + tiny - dn);
        if (d > 1e-3 && d < 1e-2) maxRatio = std::max(maxRatio, dn / d);
        REQUIRE(dn <= double(gv::noise::kLipschitz) * d + tiny);
    }
    MESSAGE("kLipschitz " << gv::noise::kLipschitz << ", largest |dn|/|dp| seen (|dp| in 1e-3..1e-2) " << maxRatio
            << ", smallest slack " << worstSlack);
    CHECK(maxRatio > 0.5 * gv::noise::kLipschitz);  // the bound is not absurdly loose
}

TEST_CASE("noise: curvature, second differences along an axis stay within kCurvature") {
    // (n(p + h e) - 2 n(p) + n(p - h e)) / h^2 is n_aa at a point between p - h e and p + h e,
    // so it is bounded by kCurvature; h = 1e-2 keeps float rounding (~1e-7 / h^2 = 1e-3) small.
    PointGen gen(11);
    const float h = 1e-2f;
    double maxSecond = 0.0;
    for (int i = 0; i < 300000; ++i) {
        const glm::vec3 p = i % 2 ? gen.next() : gen.uniform3(-8.0f, 8.0f);
        glm::vec3 e(0.0f);
        e[i % 3] = h;
        const double second = (double(gv::noise::perlin(p + e)) - 2.0 * double(gv::noise::perlin(p)) +
                               double(gv::noise::perlin(p - e))) / (double(h) * h);
        maxSecond = std::max(maxSecond, std::abs(second));
        REQUIRE(std::abs(second) <= double(gv::noise::kCurvature) + 0.01);
    }
    MESSAGE("kCurvature " << gv::noise::kCurvature << ", largest |second difference| seen " << maxSecond);
    CHECK(maxSecond > 0.5 * gv::noise::kCurvature);  // the bound is not absurdly loose
}

TEST_CASE("noise: octave terms summed in order equal fbm") {
    struct Params { int octaves; float lacunarity, gain; };
    const Params params[] = {{6, 2.0f, 0.5f}, {5, 1.9f, 0.6f}, {8, 2.37f, -0.45f}, {1, 3.0f, 0.5f}};
    PointGen gen(5);
    for (const Params& pr : params) {
        for (int i = 0; i < 20000; ++i) {
            const glm::vec3 p = gen.next();
            float sum = 0.0f;
            for (int o = 0; o < pr.octaves; ++o) sum += gv::noise::octave(p, o, pr.lacunarity, pr.gain);
            // The same operations in the same order: bit-equal on x86-64; the tolerance only
            // covers a compiler that fuses one multiply-add and not the other.
            REQUIRE(std::abs(sum - gv::noise::fbm(p, pr.octaves, pr.lacunarity, pr.gain)) <= 1e-6f);
        }
        CHECK(gv::noise::octave({0.3f, 0.4f, 0.5f}, 0, pr.lacunarity, pr.gain) == gv::noise::perlin({0.3f, 0.4f, 0.5f}));
    }
}
