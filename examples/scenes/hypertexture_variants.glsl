// Hypertexture variants of examples/04-hypertexture (docs/tutorials/04-hypertexture.md): a sphere
// displaced or modulated by gv_fbm, produced five ways. C++ twins: hypertexture_variants.cpp
// (same arithmetic; gv::noise is the twin of gv/noise.glsl). The GLSL also stops summing octaves
// early where the rest cannot change the result (htv_fbm_between); the C++ twins do not need to.
//
// The C++ side prepends
//   #define HTV_VARIANT n      0 density, 1 skin, 2 lazy, 3 inherit, 4 dynamic
//   #define HTV_HOOK 1         only for the renderer hook of `dynamic` (gv::ShadingDesc::hookGlsl)
//   #define HTV_STORED_NORMALS 1   skin, lazy, inherit: channel 1 holds the normal (else the
//                          renderer differentiates channel 0's opacity, gv::NormalSource::Gradient)
// Without HTV_HOOK this text is the GpuProducer's (gv_produce_node / gv_produce_voxel).
//
// The field of skin, lazy, inherit and dynamic (tree space, c = centre, s = amplitude > 0):
//   D_n(p) = R - |p - c| + s * gv_fbm(p * f + offset, n)            (> 0 inside)
// Band limit: a level whose voxels have side v uses the n = htv_octaves_at(v) first octaves, those
// whose wavelength 1 / (f * lacunarity^o) is at least 2 voxels, so coarse levels hold a
// pre-filtered surface; every variant follows the same rule.
// Surface: coverage = clamp(rampOffset + D / v, 0, 1), a one-voxel soft edge (in D units) a
// quarter voxel inside D = 0 with the default offset -0.25 (the simple sphere's choice).
#include "gv/noise.glsl"

uniform vec3 u_htv_centre;
uniform float u_htv_radius;
uniform float u_htv_amplitude;     // s: skin thickness (density: width of the rim ramp)
uniform float u_htv_frequency;     // f: octave 0 per tree unit
uniform int u_htv_octaves;         // O: octaves of the finest levels
uniform float u_htv_lacunarity;
uniform float u_htv_gain;
uniform vec3 u_htv_offset;         // noise-space translation (dynamic --animate moves it)
uniform float u_htv_ramp_offset;
uniform vec3 u_htv_colour;         // straight albedo
uniform float u_htv_extinction;    // density: opacity per tree unit at density 1
uniform float u_htv_max_amplitude; // dynamic: the stored skin holds every amplitude up to this
uniform int u_htv_lazy_depth;      // lazy oracle: bisections of the bordered box (0: interval only)
uniform float u_htv_inherit_band;  // inherit: keep the sum within this many voxels (in D) of the edge (< 0: everywhere)
uniform bool u_htv_count_sums;     // inherit: count inherited / fresh sums (one atomic each)

// Octaves of a level with voxels of side `voxelSize`: wavelength >= 2 voxels.
int htv_octaves_at(float voxelSize) {
    int n = 0;
    float frequency = u_htv_frequency;
    for (int o = 0; o < u_htv_octaves; ++o) {
        if (2.0 * voxelSize * frequency > 1.0) break;
        ++n;
        frequency *= u_htv_lacunarity;
    }
    return n;
}

vec3 htv_noise_point(vec3 p) { return p * u_htv_frequency + u_htv_offset; }
float htv_fbm(vec3 p, int n) { return gv_fbm(htv_noise_point(p), n, u_htv_lacunarity, u_htv_gain); }
float htv_sphere(vec3 p) { return u_htv_radius - length(p - u_htv_centre); }
float htv_field(vec3 p, int n) { return htv_sphere(p) + u_htv_amplitude * htv_fbm(p, n); }
float htv_coverage(float d, float voxelSize) { return clamp(u_htv_ramp_offset + d / voxelSize, 0.0, 1.0); }

// gv_fbm(q, n) summed in the same order, but returning as soon as the octaves left (|gv_noise| <= 1)
// cannot bring the sum back inside (lo, hi): the result is then <= lo or >= hi, and exact otherwise.
float htv_fbm_between(vec3 q, int n, float lo, float hi) {
    float left = gv_fbm_bound(n, u_htv_gain) * 1.00001;  // slack for the running subtraction
    float sum = 0.0, frequency = 1.0, amplitude = 1.0;
    for (int o = 0; o < n; ++o) {
        if (sum + left <= lo || sum - left >= hi) return sum + (sum + left <= lo ? left : -left);
        sum += amplitude * gv_noise(q * frequency);
        left -= abs(amplitude);
        frequency *= u_htv_lacunarity;
        amplitude *= u_htv_gain;
    }
    return sum;
}

// D_n(p), exact inside (lo, hi); otherwise some value beyond the bound it is known to pass.
float htv_field_between(vec3 p, int n, float lo, float hi) {
    float base = htv_sphere(p);
    return base + u_htv_amplitude * htv_fbm_between(htv_noise_point(p), n, (lo - base) / u_htv_amplitude,
                                                    (hi - base) / u_htv_amplitude);
}

// D at or below this: coverage 0 at this level and at every finer one (finer voxels only move
// the threshold towards 0).
float htv_empty_below(float voxelSize) { return -max(u_htv_ramp_offset, 0.0) * voxelSize; }
// D at or above this: coverage 1 here and at every finer level.
float htv_full_above(float voxelSize) { return (1.0 - u_htv_ramp_offset) * voxelSize; }

// sum_{n <= o < O} |gain|^o: what the octaves a level leaves out can add.
float htv_remaining_bound(int n) {
    float sum = 0.0, amplitude = 1.0;
    for (int o = 0; o < u_htv_octaves; ++o) {
        if (o >= n) sum += abs(amplitude);
        amplitude *= u_htv_gain;
    }
    return sum;
}

// Range of |p - c| over the box grown by one voxel (the brick border): (nearest, farthest).
vec2 htv_distance_range(vec3 boxMin, float boxSize, float voxelSize) {
    vec3 lo = boxMin - voxelSize, hi = boxMin + boxSize + voxelSize;
    vec3 nearest = clamp(u_htv_centre, lo, hi);
    vec3 farthest = max(abs(lo - u_htv_centre), abs(hi - u_htv_centre));
    return vec2(length(nearest - u_htv_centre), length(farthest));
}

// Skin interval of D over the bordered box, every level: only the full amplitude bound.
vec2 htv_skin_interval(vec3 boxMin, float boxSize, float voxelSize, float amplitude) {
    vec2 r = htv_distance_range(boxMin, boxSize, voxelSize);
    float b = amplitude * gv_fbm_bound(u_htv_octaves, u_htv_gain);
    return vec2(u_htv_radius - r.y - b, u_htv_radius - r.x + b);
}

// Tetrahedral differences for normals: four evaluations at p + h k_i, gradient ~ sum_i k_i D_i
// (central-difference accuracy).
const vec3 HTV_TETRA_0 = vec3(1.0, -1.0, -1.0), HTV_TETRA_1 = vec3(-1.0, -1.0, 1.0);
const vec3 HTV_TETRA_2 = vec3(-1.0, 1.0, -1.0), HTV_TETRA_3 = vec3(1.0, 1.0, 1.0);

#ifndef HTV_HOOK
// ---------------------------------------------------------------------------------------------
// Producers.

// Lazy interval of D over the bordered box, for this level and every finer one: D at the box
// centre, the sphere term's Lipschitz constant 1 times the half-diagonal, per included octave
// its value at the centre +- min(2 a, a F GV_NOISE_LIPSCHITZ r) clipped to [-a, a], plus the
// amplitude bound of the octaves this level leaves out; intersected with the skin interval.
vec2 htv_lazy_interval(vec3 boxMin, float boxSize, float voxelSize) {
    int n = htv_octaves_at(voxelSize);
    float halfDiagonal = 1.7320508 * (0.5 * (boxSize + 2.0 * voxelSize));
    vec3 centre = boxMin + 0.5 * boxSize;
    float d = htv_sphere(centre);
    vec2 range = vec2(d - halfDiagonal, d + halfDiagonal);
    vec3 q = htv_noise_point(centre);
    float frequency = 1.0, amplitude = 1.0;
    for (int o = 0; o < n; ++o) {
        float value = amplitude * gv_noise(q * frequency);
        float a = abs(amplitude);
        float spread = min(2.0 * a, a * (u_htv_frequency * frequency) * GV_NOISE_LIPSCHITZ * halfDiagonal);
        range += u_htv_amplitude * vec2(max(-a, value - spread), min(a, value + spread));
        frequency *= u_htv_lacunarity;
        amplitude *= u_htv_gain;
    }
    range += u_htv_amplitude * htv_remaining_bound(n) * vec2(-1.0, 1.0);
    vec2 skin = htv_skin_interval(boxMin, boxSize, voxelSize, u_htv_amplitude);
    return vec2(max(range.x, skin.x), min(range.y, skin.y));
}

// Stored normals (skin, lazy, inherit) are written where coverage > 0 and D is below this: the
// soft edge and HTV_NORMAL_BAND voxels (in D) inside it, what the trilinear taps of a sample
// that contributes reach. Elsewhere the normal is 0, so a brick of uniform coverage is uniform in
// every channel and turns constant (the library frees its slot). The oracles answer CONSTANT
// only above it too, where a produced brick would have been uniform: the same image either way.
const float HTV_NORMAL_BAND = 4.0;
float htv_solid_above(float voxelSize) { return htv_full_above(voxelSize) + HTV_NORMAL_BAND * voxelSize; }

uint htv_classify(vec2 range, float voxelSize, out uint constantValue) {
    constantValue = 0u;
    if (range.y <= htv_empty_below(voxelSize)) return GV_ANSWER_EMPTY;
    if (range.x >= htv_solid_above(voxelSize)) {
        constantValue = packUnorm4x8(vec4(u_htv_colour, 1.0));  // what an opaque brick holds
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}

// The lazy oracle's second stage, for boxes the interval leaves open: branch and bound. The
// bordered box is cut into a lattice of 2^depth cells per axis; a cell is settled when, for some
// octave prefix m, the extreme of D_m over its 8 corners (the extreme of D_m's trilinear
// interpolant over the cell), plus the interpolation error h^2 / 8 * sum of |second derivatives|
// (GV_NOISE_CURVATURE per octave, 1 / |p - c| for the sphere), plus what the octaves from m on can
// add at any finer level, stays on one side of the coverage ramp; else it is cut in 8. A corner
// on the other side ends it: the surface is in the box. Which side to prove follows the centre.
// The C++ twin is hyperLazyRefine (examples/scenes/hypertexture_variants.cpp).
const int HTV_LAZY_MAX_DEPTH = 5;
const int HTV_MAX_OCTAVES = 12;
const int HTV_LAZY_STACK = 7 * HTV_LAZY_MAX_DEPTH + 1;

vec3 htv_lazy_lo_ = vec3(0.0);
float htv_lazy_step_ = 0.0;
int htv_lazy_n_ = 0;
float htv_lazy_sums_[HTV_MAX_OCTAVES + 1];

void htv_lazy_sums_at_(ivec3 at) {
    vec3 p = htv_lazy_lo_ + vec3(at) * htv_lazy_step_;
    vec3 q = htv_noise_point(p);
    float d = htv_sphere(p), frequency = 1.0, amplitude = 1.0;
    htv_lazy_sums_[0] = d;
    for (int o = 0; o < htv_lazy_n_; ++o) {
        d += u_htv_amplitude * (amplitude * gv_noise(q * frequency));
        htv_lazy_sums_[o + 1] = d;
        frequency *= u_htv_lacunarity;
        amplitude *= u_htv_gain;
    }
}

uint htv_lazy_refine(vec3 boxMin, float boxSize, float voxelSize, out uint constantValue) {
    constantValue = 0u;
    int n = htv_octaves_at(voxelSize);
    int depth = clamp(u_htv_lazy_depth, 0, HTV_LAZY_MAX_DEPTH);
    if (depth == 0 || n > HTV_MAX_OCTAVES) return GV_ANSWER_DATA;
    htv_lazy_lo_ = boxMin - voxelSize;
    float extent = boxSize + 2.0 * voxelSize;
    float emptyLine = htv_empty_below(voxelSize), solidLine = htv_solid_above(voxelSize);
    vec3 nearest = clamp(u_htv_centre, htv_lazy_lo_, htv_lazy_lo_ + extent);
    float nearestDistance = length(nearest - u_htv_centre);
    if (nearestDistance < 0.25 * u_htv_radius) return GV_ANSWER_DATA;
    float curvature[HTV_MAX_OCTAVES + 1], rest[HTV_MAX_OCTAVES + 1];
    for (int m = 0; m <= n; ++m) {
        float c = 3.0 / nearestDistance, r = 0.0, frequency = u_htv_frequency, amplitude = 1.0;
        for (int o = 0; o < u_htv_octaves; ++o) {
            if (o < m) c += 3.0 * abs(u_htv_amplitude * amplitude) * frequency * frequency * GV_NOISE_CURVATURE;
            else r += abs(u_htv_amplitude * amplitude);
            frequency *= u_htv_lacunarity;
            amplitude *= u_htv_gain;
        }
        curvature[m] = c;
        rest[m] = r;
    }
    htv_lazy_step_ = extent / float(1 << depth);
    htv_lazy_n_ = n;
    htv_lazy_sums_at_(ivec3(1 << (depth - 1)));
    bool empty = htv_lazy_sums_[n] <= emptyLine;
    if (!empty && htv_lazy_sums_[n] < solidLine) return GV_ANSWER_DATA;
    ivec4 stack[HTV_LAZY_STACK];  // xyz: the cell's first corner on the lattice, w: its span
    int top = 0;
    stack[top++] = ivec4(0, 0, 0, 1 << depth);
    while (top > 0) {
        ivec4 cell = stack[--top];
        float extreme[HTV_MAX_OCTAVES + 1];
        for (int m = 0; m <= n; ++m) extreme[m] = empty ? -1e30 : 1e30;
        for (int corner = 0; corner < 8; ++corner) {
            htv_lazy_sums_at_(cell.xyz + cell.w * ivec3(corner & 1, (corner >> 1) & 1, corner >> 2));
            if (empty ? htv_lazy_sums_[n] > emptyLine : htv_lazy_sums_[n] < solidLine) return GV_ANSWER_DATA;
            for (int m = 0; m <= n; ++m)
                extreme[m] = empty ? max(extreme[m], htv_lazy_sums_[m]) : min(extreme[m], htv_lazy_sums_[m]);
        }
        float side = htv_lazy_step_ * float(cell.w);
        bool proven = false;
        for (int m = 0; m <= n && !proven; ++m) {
            float slack = side * side * 0.125 * curvature[m] + rest[m];
            proven = empty ? extreme[m] + slack <= emptyLine : extreme[m] - slack >= solidLine;
        }
        if (proven) continue;
        if (cell.w == 1) return GV_ANSWER_DATA;
        int halfSpan = cell.w / 2;
        for (int child = 0; child < 8; ++child)
            stack[top++] = ivec4(cell.xyz + halfSpan * ivec3(child & 1, (child >> 1) & 1, child >> 2), halfSpan);
    }
    if (empty) return GV_ANSWER_EMPTY;
    constantValue = packUnorm4x8(vec4(u_htv_colour, 1.0));  // what an opaque brick holds
    return GV_ANSWER_CONSTANT;
}

#ifdef HTV_STORED_NORMALS
#define HTV_SUM_CHANNEL 2u
#else
#define HTV_SUM_CHANNEL 1u
#endif

vec4 htv_pack_normal(vec3 g) {
    float len = length(g);
    vec3 n = len > 1e-12 ? -g / len : vec3(0.0);  // D grows inwards
    return vec4(n * 0.5 + 0.5, 1.0);
}

#if HTV_VARIANT == 3
#include "gv/parent.glsl"
// Statistics (HyperProducer::inheritCounts): [0] bricks whose parent's brick was resident, [1]
// bricks without one (the root, or a parent evicted or never loaded); with u_htv_count_sums, [2]
// sums that added octaves to the parent's, [3] sums computed over every octave (voxel
// evaluations and normal taps).
layout(std430, binding = 12) buffer HtvInheritCounts { uint htv_inherit_counts[]; };
bool htv_counted = false;

// Stored instead of the sum outside the kept band: "compute it yourself". A trilinear tap that
// touches it comes out above HTV_SENTINEL_SEEN (a weight is 0 or >= 2^-24), and the child falls
// back to the full sum there.
const float HTV_SENTINEL = 1.0e30;
const float HTV_SENTINEL_SEEN = 1.0e20;

// The level's sum at p: the parent's plus octaves [parentOctaves, n) when the parent has it, else
// all n octaves, stopping early (found = false) once D is known to leave (lo, hi).
float htv_inherited_sum(GvParentBrick parent, int parentOctaves, vec3 p, int n, float lo, float hi, out bool found) {
    vec3 q = htv_noise_point(p);
    float inherited = parent.slot != 0u ? gv_sample_parent(parent, HTV_SUM_CHANNEL, p).r : HTV_SENTINEL;
    found = true;
    if (inherited >= HTV_SENTINEL_SEEN) {
        if (u_htv_count_sums) atomicAdd(htv_inherit_counts[3], 1u);
        float base = htv_sphere(p);
        float sLo = (lo - base) / u_htv_amplitude, sHi = (hi - base) / u_htv_amplitude;
        float sum = htv_fbm_between(q, n, sLo, sHi);
        found = sum > sLo && sum < sHi;
        return sum;
    }
    if (u_htv_count_sums) atomicAdd(htv_inherit_counts[2], 1u);
    float sum = inherited;
    for (int o = parentOctaves; o < n; ++o) sum += gv_noise_octave(q, o, u_htv_lacunarity, u_htv_gain);
    return sum;
}
#endif

uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    float voxelSize = boxSize / float(GV_BRICK_SIZE);
    constantValue = 0u;
#if HTV_VARIANT == 0
    // Density: zero outside the sphere.
    vec2 r = htv_distance_range(boxMin, boxSize, voxelSize);
    return r.x >= u_htv_radius ? GV_ANSWER_EMPTY : GV_ANSWER_DATA;
#elif HTV_VARIANT == 1 || HTV_VARIANT == 3
    return htv_classify(htv_skin_interval(boxMin, boxSize, voxelSize, u_htv_amplitude), voxelSize, constantValue);
#elif HTV_VARIANT == 2
    uint answer = htv_classify(htv_lazy_interval(boxMin, boxSize, voxelSize), voxelSize, constantValue);
    return answer == GV_ANSWER_DATA ? htv_lazy_refine(boxMin, boxSize, voxelSize, constantValue) : answer;
#else
    // Dynamic: the skin must hold every displacement up to u_htv_max_amplitude.
    vec2 range = htv_skin_interval(boxMin, boxSize, voxelSize, u_htv_max_amplitude);
    if (range.y <= htv_empty_below(voxelSize)) return GV_ANSWER_EMPTY;
    if (range.x >= htv_full_above(voxelSize)) {
        // Deep inside: the smallest base distance of the box (> 0; the hook stays opaque there).
        constantValue = packHalf2x16(vec2(u_htv_radius - htv_distance_range(boxMin, boxSize, voxelSize).y, 0.0)) & 0xFFFFu;
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
#endif
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    int n = htv_octaves_at(voxelSize);
    channels[1] = vec4(0.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
    float h = 0.5 * voxelSize;
#if HTV_VARIANT == 0
    // Density: a ball whose rim ramps over `amplitude`, cut into puffs by the noise:
    // shape * clamp(0.35 + 2 fbm, 0, 1); fbm only matters inside (-0.175, 0.325).
    float shape = clamp(htv_sphere(p) / u_htv_amplitude, 0.0, 1.0);
    float density = 0.0;
    if (shape > 0.0) density = shape * clamp(0.35 + 2.0 * htv_fbm_between(htv_noise_point(p), n, -0.175, 0.325), 0.0, 1.0);
    float alpha = 1.0 - exp(-u_htv_extinction * density * voxelSize);
    channels[0] = vec4(u_htv_colour * alpha, alpha);
#elif HTV_VARIANT == 1 || HTV_VARIANT == 2
    float d = htv_field_between(p, n, htv_empty_below(voxelSize), htv_solid_above(voxelSize));
    float coverage = htv_coverage(d, voxelSize);
    channels[0] = vec4(u_htv_colour * coverage, coverage);
#ifdef HTV_STORED_NORMALS
    vec3 g = vec3(0.0);
    if (coverage > 0.0 && d < htv_solid_above(voxelSize))
        g = HTV_TETRA_0 * htv_field(p + h * HTV_TETRA_0, n) + HTV_TETRA_1 * htv_field(p + h * HTV_TETRA_1, n) +
            HTV_TETRA_2 * htv_field(p + h * HTV_TETRA_2, n) + HTV_TETRA_3 * htv_field(p + h * HTV_TETRA_3, n);
    channels[1] = htv_pack_normal(g);
#endif
#elif HTV_VARIANT == 3
    // The parent's sum plus this level's new octaves (gv_noise_octave); the whole sum where the
    // parent's brick is not resident or holds the sentinel.
    GvParentBrick parent = gv_find_parent_brick(gv_brick_box_min, gv_brick_box_size, level);
    int parentOctaves = htv_octaves_at(parent.boxSize / float(GV_BRICK_SIZE));
    if (gl_LocalInvocationID.x == 0u && !htv_counted) {
        htv_counted = true;
        // Two calls, not one with a selected index: an atomic on htv_inherit_counts[c ? 0 : 1]
        // made NVIDIA's GLSL compiler fail at link time (internal error C9999, driver 580).
        if (parent.slot != 0u) atomicAdd(htv_inherit_counts[0], 1u);
        else atomicAdd(htv_inherit_counts[1], 1u);
    }
    // Kept: the sum within u_htv_inherit_band voxels (in D) of the soft edge and the normal band
    // (< 0: everywhere), the sentinel beyond.
    bool everywhere = u_htv_inherit_band < 0.0;
    float keepLo = everywhere ? -1e30 : htv_empty_below(voxelSize) - u_htv_inherit_band * voxelSize;
    float keepHi = everywhere ? 1e30 : htv_solid_above(voxelSize) + u_htv_inherit_band * voxelSize;
    bool found;
    float sum = htv_inherited_sum(parent, parentOctaves, p, n, keepLo, keepHi, found);
    float d = htv_sphere(p) + u_htv_amplitude * sum;
    float coverage = htv_coverage(d, voxelSize);
    channels[0] = vec4(u_htv_colour * coverage, coverage);
#ifdef HTV_STORED_NORMALS
    vec3 g = vec3(0.0);
    if (coverage > 0.0 && d < htv_solid_above(voxelSize)) {
        // One tap per statement, each with its own `out` flag.
        const vec3 taps[4] = vec3[4](HTV_TETRA_0, HTV_TETRA_1, HTV_TETRA_2, HTV_TETRA_3);
        for (int i = 0; i < 4; ++i) {
            bool tapFound;  // the taps' sums are exact: (lo, hi) spans everything
            vec3 k = taps[i];
            g += (htv_sphere(p + h * k) +
                  u_htv_amplitude * htv_inherited_sum(parent, parentOctaves, p + h * k, n, -1e30, 1e30, tapFound)) * k;
        }
    }
    channels[1] = htv_pack_normal(g);
#endif
    channels[HTV_SUM_CHANNEL] = vec4(found && d > keepLo && d < keepHi ? sum : HTV_SENTINEL, 0.0, 0.0, 0.0);
#else
    // Dynamic: only the base shape, R16F signed distance (> 0 inside); the renderer adds noise.
    channels[0] = vec4(htv_sphere(p), 0.0, 0.0, 0.0);
#endif
}

#else
// ---------------------------------------------------------------------------------------------
// Renderer hook of `dynamic`: channel 0 holds R - |p - c|; the noise is added per sample, so
// u_htv_amplitude (up to u_htv_max_amplitude), u_htv_offset, the frequency and the colour change
// the image without producing a brick.

float htv_base_at(GvSample s, vec3 du) { return gv_sample_brick(0u, s.slot, s.brickCoord + du).r; }

// Where rays stop must not depend on the noise either, or a new setting would uncover nodes no
// ray asked for under the old one (and produce them). So a ray does not stop where its opacity
// saturates but where it has crossed the whole stored skin: at a base distance that every
// amplitude up to u_htv_max_amplitude makes opaque. Samples after saturation are skipped in
// gv_shade, so the image is the early-terminated one; the nodes asked for are the skin's along
// the ray, the same for every noise. The cost: rays march the rest of the skin, and the cache
// holds the skin's depth along each ray, not only its visible surface.
bool htv_past_skin = false;
float htv_ray_opacity = 0.0;

bool gv_stop(GvMarchResult r) {
    htv_ray_opacity = r.color.a;
    return htv_past_skin;
}

vec4 gv_shade(GvSample s) {
    float base = s.color.r;
    // Constant regions (slot 0): EMPTY nodes decode as the value 0 of an R16F channel (the
    // library's "empty = 0"); the producer's solid interior constants are > 0.
    if (s.slot == 0u && base <= 0.0) return vec4(0.0);
    if (base >= u_htv_max_amplitude * gv_fbm_bound(u_htv_octaves, u_htv_gain) + htv_full_above(s.voxelSize))
        htv_past_skin = true;
    if (htv_ray_opacity >= gv_opacity_threshold) return vec4(0.0);  // where the default stop ends the ray
    int n = htv_octaves_at(s.voxelSize);
    float empty = htv_empty_below(s.voxelSize);
    float d = base + u_htv_amplitude * htv_fbm_between(htv_noise_point(s.position), n,
                                                       (empty - base) / u_htv_amplitude, 1e30);
    float coverage = htv_coverage(d, s.voxelSize);
    if (coverage <= 0.0) return vec4(0.0);
    // Normal: tetrahedral differences of the full field, half a voxel each way (base taps from
    // the brick, in brick coordinates; noise at the offset points), as the producers store it.
    vec3 normal = vec3(0.0);
    if (s.slot != 0u) {
        float h = 0.5 * s.voxelSize;
#define HTV_D_AT_(k) ((htv_base_at(s, 0.5 * (k)) + u_htv_amplitude * htv_fbm(s.position + h * (k), n)) * (k))
        vec3 g = HTV_D_AT_(HTV_TETRA_0) + HTV_D_AT_(HTV_TETRA_1) + HTV_D_AT_(HTV_TETRA_2) + HTV_D_AT_(HTV_TETRA_3);
#undef HTV_D_AT_
        float len = length(g);
        normal = len > 1e-12 ? -g / len : vec3(0.0);  // D grows inwards
    }
    // The library's Lambert + Blinn-Phong (gv_shade_default lights only trees with GV_NORMALS).
    vec3 l = normalize(gv_light_dir.xyz);
    float ambient = gv_light_dir.w;
    float diffuse = max(dot(normal, l), 0.0);
    vec3 rgb = u_htv_colour * (ambient + (1.0 - ambient) * diffuse);
    if (gv_shading.x > 0.0 && diffuse > 0.0) {
        vec3 hv = normalize(l + s.viewDir);
        rgb += vec3(gv_shading.x * pow(max(dot(normal, hv), 0.0), gv_shading.y));
    }
    return vec4(rgb, coverage);
}
#endif
