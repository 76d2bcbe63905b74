// Perlin gradient noise and fbm for GPU producers and renderers (issue: procedural producers).
//
// C++ twin: src/gv/noise.hpp / noise.cpp (gv::noise). Both do the same arithmetic in the same
// order, so a GPU and a CPU producer built on them agree to float rounding (tests/gl/test_noise.cpp
// checks 1e-5): change the two together.
//
// The noise (Perlin 2002, "Improving noise"):
//   lattice   floor(p) as ivec3, wrapped to uint: negative coordinates hash like any other, and
//             every cell is an ordinary cell (no mirror at 0). Valid for |p| < 2^31; the fraction
//             p - floor(p) keeps 24 - log2|p| bits, so at |p| ~ 1e4 it is still 1e-3 fine, and from
//             2^24 on every float is a lattice point (the noise is 0 there).
//   gradients one of the 12 cube-edge directions (+-1, +-1, 0)/sqrt(2) (and permutations), chosen
//             by an integer hash of the lattice point. The hash is nested per axis like Perlin's
//             permutation table, h(x + h(y + h(z))), so it has no lattice period (a single
//             a*x + b*y + c*z would repeat along some vector ~2^11 long); h is Wellons' lowbias32
//             finaliser. The dot with (+-1, +-1, 0) is a signed sum of two components (exact
//             up to one rounding); the 1/sqrt(2) is folded into the final scale.
//   fade      6t^5 - 15t^4 + 10t^3: C2 across cell faces, so the noise is C1 and the gradient
//             bound below holds globally.
//
// Range. n(f) = sum_c w_c(f) g_c.(f - c) over the 8 corners c, weights w_c = product of fades
// (w_c >= 0, sum 1). With unit gradients |n| <= sum_c w_c |f - c| <= sqrt(sum_c w_c |f - c|^2)
// (Jensen) = sqrt(h(x) + h(y) + h(z)), h(x) = (1 - s(x)) x^2 + s(x)(1 - x)^2 = 1/4 + t^2 - 2t sigma(t)
// (t = x - 1/2, sigma(t) = s(1/2 + t) - 1/2, odd, and >= t for t >= 0 since s is concave on
// [1/2, 1] with s(1/2) = 1/2, s(1) = 1), so h <= 1/4 and |n| <= sqrt(3)/2: the known bound,
// reached only at a cell centre with every gradient pointing at it. The scale 2/sqrt(3) therefore
// keeps gv_noise in [-1, 1] for any unit gradients. The 12 edge directions cannot point along a
// diagonal, so the actual sup is lower: max over f of sum_c w_c max_g g.(f - c) = 0.7328 (unit
// gradients; a 201^3 grid), i.e. |gv_noise| <= ~0.846 (1e6 random points in tests/cpu/test_noise.cpp
// reach 0.80).
#ifndef GV_NOISE_GLSL
#define GV_NOISE_GLSL

#include "gv/hash.glsl"

// Internal: (1/sqrt(2)) * (2/sqrt(3)) = sqrt(2/3): unit edge gradients, then the range scale.
const float GV_NOISE_SCALE_ = 0.81649658;

// Public: an upper bound on |grad gv_noise| (a Lipschitz constant): |gv_noise(a) - gv_noise(b)|
// <= GV_NOISE_LIPSCHITZ * |a - b|, so over a box of half-diagonal r around c the noise lies in
// gv_noise(c) +- GV_NOISE_LIPSCHITZ * r (gv_fbm: GV_NOISE_LIPSCHITZ * sum_o |gain|^o lacunarity^o).
// The noise is C1 (see fade), so the bound on the gradient inside a cell holds across cells.
// Derivation, unit gradients g_c, v_c = f - c, n = sum_c w_c g_c.v_c as above. For a unit u,
//   u.grad n = sum_c g_c.z_c,  z_c = w_c u + (u.grad w_c) v_c,   so  |u.grad n| <= sum_c |z_c|.
// grad w_c = w_c d_c with d_c,a = -s'/(1 - s) or s'/s (f_a's fade, c_a = 0 or 1), so by Jensen
// (weights w_c) sum_c |z_c| <= sqrt(sum_c w_c |u + (d_c.u) v_c|^2). Expanding, the weights factor
// per axis and every mixed term holds a factor sum_{c_a} dw_a/df_a = -s' + s' = 0, leaving
//   sum_c w_c |u + (d_c.u) v_c|^2 = 1 + sum_a u_a^2 phi_a,
//   phi_a = -2 s' + s'^2 (x^2/(1 - s) + (1 - x)^2/s + (h(f_b) + h(f_c)) / (s (1 - s))), x = f_a,
// and h <= 1/4 as above gives phi_a <= phi(x) = phi_a with h(f_b) + h(f_c) = 1/2, whose max on
// [0, 1] is 10.417949 (at x = 0.80664 and 1 - that; 1e6-point grid plus a ternary search), so |grad n| <= sqrt(1 + 10.417949) = 3.379046. With the 2/sqrt(3)
// range scale: 3.9017857, rounded up. Not tight (Jensen costs the rest): a numerical search finds
// the sup 2.792 * 2/sqrt(3) = 3.224 for any unit gradients and 3.062 for the 12 edge directions,
// both at a cell centre along an axis; random pairs in tests/cpu/test_noise.cpp see about 2.2.
const float GV_NOISE_LIPSCHITZ = 3.902;

// Public: an upper bound on each pure second derivative, |d2 gv_noise / dx_a^2| <= GV_NOISE_CURVATURE
// for a = x, y, z (the noise is C2: the fade's second derivative vanishes on cell faces). So the
// trilinear interpolant of the noise on a lattice of spacing h (any alignment) misses it by at
// most h^2 / 8 * 3 * GV_NOISE_CURVATURE: the 1D linear-interpolation error h^2 / 8 |f''| once per
// axis. Derivation, along x in one cell: pairing the corners (0, y, z) and (1, y, z) with weights
// W_yz (products of y and z fades, sum 1), n_xx = sum_yz W_yz [s''(x) (g1.v1 - g0.v0) + 2 s'(x)
// (g1x - g0x)], whose sup over the 12 edge gradients per corner is sum_yz W_yz max_{g0,g1} |...|;
// that is 12.034 on a 121^3 grid of the cell, and its gradient (|s'''| <= 60, |s''| <= 5.774,
// |s'| <= 1.875, |g.v| <= 2) is below 330, so between grid points it is at most 330 * sqrt(3) /
// 240 = 2.38 higher: 14.42, times the scale sqrt(2/3): 11.77, rounded up.
const float GV_NOISE_CURVATURE = 12.0;

// Internal: Wellons' lowbias32 integer finaliser (gv/hash.glsl).
uint gv_noise_hash_(uint h) { return gv_hash(h); }

// Internal: dot of the edge gradient selected by hash h with v, unnormalised: indices 0-3 are
// (+-1, +-1, 0), 4-7 (+-1, 0, +-1), 8-11 (0, +-1, +-1).
float gv_noise_grad_(uint h, vec3 v) {
    uint e = h % 12u;
    float a = e < 8u ? v.x : v.y;
    float b = e < 4u ? v.y : v.z;
    return ((e & 1u) == 0u ? a : -a) + ((e & 2u) == 0u ? b : -b);
}

// Internal: the quintic fade, Horner form (the C++ twin writes the same products).
vec3 gv_noise_fade_(vec3 t) {
    return ((t * t) * t) * (t * (t * 6.0 - 15.0) + 10.0);
}

// Public: Perlin gradient noise, in [-1, 1] (in fact within about +-0.85), exactly 0 at lattice
// points, continuous with |gradient| <= GV_NOISE_LIPSCHITZ.
float gv_noise(vec3 p) {
    vec3 pi = floor(p);
    vec3 f = p - pi;  // exact: no fract() so both languages agree on the rounding
    vec3 g = f - 1.0;
    uvec3 c0 = uvec3(ivec3(pi));  // int -> uint keeps the bits: negative cells wrap
    uvec3 c1 = c0 + 1u;
    vec3 u = gv_noise_fade_(f);

    uint hz0 = gv_noise_hash_(c0.z), hz1 = gv_noise_hash_(c1.z);
    uint h00 = gv_noise_hash_(c0.y + hz0), h10 = gv_noise_hash_(c1.y + hz0);
    uint h01 = gv_noise_hash_(c0.y + hz1), h11 = gv_noise_hash_(c1.y + hz1);
    float n000 = gv_noise_grad_(gv_noise_hash_(c0.x + h00), vec3(f.x, f.y, f.z));
    float n100 = gv_noise_grad_(gv_noise_hash_(c1.x + h00), vec3(g.x, f.y, f.z));
    float n010 = gv_noise_grad_(gv_noise_hash_(c0.x + h10), vec3(f.x, g.y, f.z));
    float n110 = gv_noise_grad_(gv_noise_hash_(c1.x + h10), vec3(g.x, g.y, f.z));
    float n001 = gv_noise_grad_(gv_noise_hash_(c0.x + h01), vec3(f.x, f.y, g.z));
    float n101 = gv_noise_grad_(gv_noise_hash_(c1.x + h01), vec3(g.x, f.y, g.z));
    float n011 = gv_noise_grad_(gv_noise_hash_(c0.x + h11), vec3(f.x, g.y, g.z));
    float n111 = gv_noise_grad_(gv_noise_hash_(c1.x + h11), vec3(g.x, g.y, g.z));

    // a + t (b - a) written out rather than mix(), whose expansion is the driver's choice.
    float x00 = n000 + u.x * (n100 - n000), x10 = n010 + u.x * (n110 - n010);
    float x01 = n001 + u.x * (n101 - n001), x11 = n011 + u.x * (n111 - n011);
    float y0 = x00 + u.y * (x10 - x00), y1 = x01 + u.y * (x11 - x01);
    return GV_NOISE_SCALE_ * (y0 + u.z * (y1 - y0));
}

// Public: one term of gv_fbm, amplitude included: gain^octave * gv_noise(p * lacunarity^octave).
// The powers are repeated products, as in gv_fbm (pow() is not exact), so summing this over
// octaves 0..n-1 in order gives gv_fbm(p, n, ...) (bit for bit unless the compiler fuses one
// multiply-add and not the other): a producer refining a node can add the next octave to the sum
// its parent stored.
float gv_noise_octave(vec3 p, int octave, float lacunarity, float gain) {
    float frequency = 1.0, amplitude = 1.0;
    for (int o = 0; o < octave; ++o) {
        frequency *= lacunarity;
        amplitude *= gain;
    }
    return amplitude * gv_noise(p * frequency);
}

// Public: fractal sum, sum_{o < octaves} gain^o * gv_noise(p * lacunarity^o).
float gv_fbm(vec3 p, int octaves, float lacunarity, float gain) {
    float sum = 0.0, frequency = 1.0, amplitude = 1.0;
    for (int o = 0; o < octaves; ++o) {
        sum += amplitude * gv_noise(p * frequency);
        frequency *= lacunarity;
        amplitude *= gain;
    }
    return sum;
}

// Public: sum_{o < octaves} |gain|^o, the bound on |gv_fbm| (from |gv_noise| <= 1).
float gv_fbm_bound(int octaves, float gain) {
    float sum = 0.0, amplitude = 1.0;
    for (int o = 0; o < octaves; ++o) {
        sum += abs(amplitude);
        amplitude *= gain;
    }
    return sum;
}

#endif // GV_NOISE_GLSL
