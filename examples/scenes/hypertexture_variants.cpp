#include "hypertexture_variants.hpp"

#include <gv/gl/shader.hpp>
#include <gv/noise.hpp>

#include <algorithm>
#include <cmath>

namespace gvexample {

namespace {

const char* kHyperGlsl =
#include "hypertexture_variants.glsl.inc"
    ;

constexpr const char* kNames[] = {"density", "skin", "lazy", "inherit", "dynamic"};

// Shader storage binding of the inherit counters (the library uses 0-9).
constexpr GLuint kInheritCountsBinding = 12;

glm::vec3 noisePoint(const HyperParams& h, const glm::vec3& p) { return p * h.frequency + h.offset; }
float sphere(const HyperParams& h, const glm::vec3& p) { return h.radius - glm::length(p - h.centre); }

float remainingBound(const HyperParams& h, int n) {
    float sum = 0.0f, amplitude = 1.0f;
    for (int o = 0; o < h.octaves; ++o) {
        if (o >= n) sum += std::abs(amplitude);
        amplitude *= h.gain;
    }
    return sum;
}

// (nearest, farthest) |p - c| over the box grown by one voxel.
glm::vec2 distanceRange(const HyperParams& h, const gv::NodeBox& box, float voxelSize) {
    const glm::vec3 lo = box.min - voxelSize, hi = box.min + box.size + voxelSize;
    const glm::vec3 nearest = glm::clamp(h.centre, lo, hi);
    const glm::vec3 farthest = glm::max(glm::abs(lo - h.centre), glm::abs(hi - h.centre));
    return {glm::length(nearest - h.centre), glm::length(farthest)};
}

float emptyBelow(const HyperParams& h, float voxelSize) { return -std::max(h.rampOffset, 0.0f) * voxelSize; }
float fullAbove(const HyperParams& h, float voxelSize) { return (1.0f - h.rampOffset) * voxelSize; }
// HTV_NORMAL_BAND: stored normals reach this many voxels (in D) inside the soft edge.
constexpr float kNormalBand = 4.0f;
float solidAbove(const HyperParams& h, float voxelSize) { return fullAbove(h, voxelSize) + kNormalBand * voxelSize; }

} // namespace

const char* hyperVariantName(HyperVariant v) { return kNames[int(v)]; }

bool parseHyperVariant(const std::string& name, HyperVariant& out) {
    for (int i = 0; i < 5; ++i)
        if (name == kNames[i]) {
            out = HyperVariant(i);
            return true;
        }
    return false;
}

std::vector<std::string> hyperVariantNames() { return {std::begin(kNames), std::end(kNames)}; }

int hyperOctavesAt(const HyperParams& h, float voxelSize) {
    int n = 0;
    float frequency = h.frequency;
    for (int o = 0; o < h.octaves; ++o) {
        if (2.0f * voxelSize * frequency > 1.0f) break;
        ++n;
        frequency *= h.lacunarity;
    }
    return n;
}

float hyperFbm(const HyperParams& h, const glm::vec3& p, int octaves) {
    return gv::noise::fbm(noisePoint(h, p), octaves, h.lacunarity, h.gain);
}

float hyperField(const HyperParams& h, const glm::vec3& p, int octaves) {
    return sphere(h, p) + h.amplitude * hyperFbm(h, p, octaves);
}

float hyperCoverage(const HyperParams& h, float d, float voxelSize) {
    return std::clamp(h.rampOffset + d / voxelSize, 0.0f, 1.0f);
}

float hyperDensity(const HyperParams& h, const glm::vec3& p, int octaves) {
    const float shape = std::clamp(sphere(h, p) / h.amplitude, 0.0f, 1.0f);
    return shape * std::clamp(0.35f + 2.0f * hyperFbm(h, p, octaves), 0.0f, 1.0f);
}

glm::vec2 hyperSkinInterval(const HyperParams& h, const gv::NodeBox& box, uint32_t brickSize) {
    const float voxelSize = box.size / float(brickSize);
    const glm::vec2 r = distanceRange(h, box, voxelSize);
    const float b = h.amplitude * gv::noise::fbmBound(h.octaves, h.gain);
    return {h.radius - r.y - b, h.radius - r.x + b};
}

glm::vec2 hyperLazyInterval(const HyperParams& h, const gv::NodeBox& box, uint32_t brickSize) {
    const float voxelSize = box.size / float(brickSize);
    const int n = hyperOctavesAt(h, voxelSize);
    const float halfDiagonal = 1.7320508f * (0.5f * (box.size + 2.0f * voxelSize));
    const glm::vec3 centre = box.min + 0.5f * box.size;
    const float d = sphere(h, centre);
    glm::vec2 range(d - halfDiagonal, d + halfDiagonal);
    const glm::vec3 q = noisePoint(h, centre);
    float frequency = 1.0f, amplitude = 1.0f;
    for (int o = 0; o < n; ++o) {
        const float value = amplitude * gv::noise::perlin(q * frequency);
        const float a = std::abs(amplitude);
        const float spread = std::min(2.0f * a, a * (h.frequency * frequency) * gv::noise::kLipschitz * halfDiagonal);
        range += h.amplitude * glm::vec2(std::max(-a, value - spread), std::min(a, value + spread));
        frequency *= h.lacunarity;
        amplitude *= h.gain;
    }
    range += h.amplitude * remainingBound(h, n) * glm::vec2(-1.0f, 1.0f);
    const glm::vec2 skin = hyperSkinInterval(h, box, brickSize);
    return {std::max(range.x, skin.x), std::min(range.y, skin.y)};
}

gv::NodeKind hyperLazyRefine(const HyperParams& h, const gv::NodeBox& box, uint32_t brickSize) {
    // Mirrors htv_lazy_refine in hypertexture_variants.glsl expression by expression.
    const float voxelSize = box.size / float(brickSize);
    const int n = hyperOctavesAt(h, voxelSize);
    const int depth = std::clamp(h.lazyDepth, 0, kHyperLazyMaxDepth);
    if (depth == 0 || n > kHyperMaxOctaves) return gv::NodeKind::Data;
    const glm::vec3 lo = box.min - voxelSize;
    const float extent = box.size + 2.0f * voxelSize;
    const float emptyLine = emptyBelow(h, voxelSize), solidLine = solidAbove(h, voxelSize);
    // The sphere term's pure second derivatives are at most 1 / |p - c|: no proof near the centre.
    const glm::vec3 nearest = glm::clamp(h.centre, lo, lo + extent);
    const float nearestDistance = glm::length(nearest - h.centre);
    if (nearestDistance < 0.25f * h.radius) return gv::NodeKind::Data;
    // Per octave prefix m: the interpolation error coefficient (times h^2 / 8) of D_m and what the
    // octaves from m on can add, at this level and every finer one.
    float curvature[kHyperMaxOctaves + 1], rest[kHyperMaxOctaves + 1];
    for (int m = 0; m <= n; ++m) {
        float c = 3.0f / nearestDistance, r = 0.0f, frequency = h.frequency, amplitude = 1.0f;
        for (int o = 0; o < h.octaves; ++o) {
            if (o < m) c += 3.0f * std::abs(h.amplitude * amplitude) * frequency * frequency * gv::noise::kCurvature;
            else r += std::abs(h.amplitude * amplitude);
            frequency *= h.lacunarity;
            amplitude *= h.gain;
        }
        curvature[m] = c;
        rest[m] = r;
    }
    const float step = extent / float(1 << depth);  // the finest lattice
    // D_0 .. D_n at a lattice point; the last is the level's field.
    const auto sums = [&](const glm::ivec3& at, float* out) {
        const glm::vec3 p = lo + glm::vec3(at) * step;
        const glm::vec3 q = noisePoint(h, p);
        float d = sphere(h, p), frequency = 1.0f, amplitude = 1.0f;
        out[0] = d;
        for (int o = 0; o < n; ++o) {
            d += h.amplitude * (amplitude * gv::noise::perlin(q * frequency));
            out[o + 1] = d;
            frequency *= h.lacunarity;
            amplitude *= h.gain;
        }
    };
    // What to prove follows the field at the centre: a box without the surface is on one side.
    float s[kHyperMaxOctaves + 1];
    sums(glm::ivec3(1 << (depth - 1)), s);
    const bool empty = s[n] <= emptyLine;
    if (!empty && s[n] < solidLine) return gv::NodeKind::Data;
    // Depth-first over cells; a cell is proven when its corners' extreme D_m, plus the
    // interpolation error over the cell, plus the octaves left, stays on the side (any m).
    struct Cell { glm::ivec3 at; int span; };
    Cell stack[kHyperLazyStack];
    int top = 0;
    stack[top++] = Cell{glm::ivec3(0), 1 << depth};
    while (top > 0) {
        const Cell cell = stack[--top];
        float extreme[kHyperMaxOctaves + 1];
        for (int m = 0; m <= n; ++m) extreme[m] = empty ? -1e30f : 1e30f;
        for (int corner = 0; corner < 8; ++corner) {
            sums(cell.at + cell.span * glm::ivec3(corner & 1, (corner >> 1) & 1, corner >> 2), s);
            // A corner on the other side: the surface is in the box at this level.
            if (empty ? s[n] > emptyLine : s[n] < solidLine) return gv::NodeKind::Data;
            for (int m = 0; m <= n; ++m) extreme[m] = empty ? std::max(extreme[m], s[m]) : std::min(extreme[m], s[m]);
        }
        const float side = step * float(cell.span);
        bool proven = false;
        for (int m = 0; m <= n && !proven; ++m) {
            const float slack = side * side * 0.125f * curvature[m] + rest[m];
            proven = empty ? extreme[m] + slack <= emptyLine : extreme[m] - slack >= solidLine;
        }
        if (proven) continue;
        if (cell.span == 1) return gv::NodeKind::Data;
        const int half = cell.span / 2;
        for (int child = 0; child < 8; ++child)
            stack[top++] = Cell{cell.at + half * glm::ivec3(child & 1, (child >> 1) & 1, child >> 2), half};
    }
    return empty ? gv::NodeKind::Empty : gv::NodeKind::Constant;
}

gv::NodeKind hyperClassify(const HyperParams& h, HyperVariant variant, const gv::NodeBox& box, uint32_t brickSize) {
    const float voxelSize = box.size / float(brickSize);
    if (variant == HyperVariant::Density)
        return distanceRange(h, box, voxelSize).x >= h.radius ? gv::NodeKind::Empty : gv::NodeKind::Data;
    glm::vec2 range;
    if (variant == HyperVariant::Skin || variant == HyperVariant::Inherit) range = hyperSkinInterval(h, box, brickSize);
    else if (variant == HyperVariant::Lazy) {
        range = hyperLazyInterval(h, box, brickSize);
        if (range.y > emptyBelow(h, voxelSize) && range.x < solidAbove(h, voxelSize)) return hyperLazyRefine(h, box, brickSize);
    }
    else {
        HyperParams wide = h;
        wide.amplitude = h.maxAmplitude > 0.0f ? h.maxAmplitude : h.amplitude;
        range = hyperSkinInterval(wide, box, brickSize);
        if (range.y <= emptyBelow(h, voxelSize)) return gv::NodeKind::Empty;
        return range.x >= fullAbove(h, voxelSize) ? gv::NodeKind::Constant : gv::NodeKind::Data;
    }
    if (range.y <= emptyBelow(h, voxelSize)) return gv::NodeKind::Empty;
    if (range.x >= solidAbove(h, voxelSize)) return gv::NodeKind::Constant;
    return gv::NodeKind::Data;
}

float hyperTrace(const HyperParams& h, int octaves, float threshold, const glm::vec3& origin, const glm::vec3& dir,
                 float t0, float t1, int maxSteps) {
    // Only the ball that can hold D >= threshold: R + s * bound.
    const float reach = h.radius + std::abs(h.amplitude) * gv::noise::fbmBound(octaves, h.gain) + std::max(0.0f, -threshold);
    const glm::vec3 oc = origin - h.centre;
    const float b = glm::dot(oc, dir), c = glm::dot(oc, oc) - reach * reach;
    const float disc = b * b - c;
    if (disc < 0.0f) return -1.0f;
    const float root = std::sqrt(disc);
    t0 = std::max(t0, -b - root);
    t1 = std::min(t1, -b + root);
    float lipschitz = 0.0f, frequency = h.frequency, amplitude = 1.0f;
    for (int o = 0; o < octaves; ++o) {
        lipschitz += std::abs(amplitude) * frequency;
        frequency *= h.lacunarity;
        amplitude *= h.gain;
    }
    lipschitz = 1.0f + std::abs(h.amplitude) * gv::noise::kLipschitz * lipschitz;
    float t = t0;
    for (int i = 0; i < maxSteps && t <= t1; ++i) {
        const float d = hyperField(h, origin + t * dir, octaves);
        if (d >= threshold) return t;
        t += std::max((threshold - d) / lipschitz, 1e-6f);
    }
    return -1.0f;
}

HyperProducer::HyperProducer(HyperVariant variant, HyperParams p) : variant_(variant) { setParams(p); }

void HyperProducer::setParams(const HyperParams& p) {
    p_ = p;
    if (p_.maxAmplitude <= 0.0f) p_.maxAmplitude = p_.amplitude;
}

std::string HyperProducer::name() const { return std::string("hypertexture ") + hyperVariantName(variant_) + " (GPU)"; }

std::string HyperProducer::glsl() const {
    return "#define HTV_VARIANT " + std::to_string(int(variant_)) + "\n" +
           (p_.storedNormals ? "#define HTV_STORED_NORMALS 1\n" : "") + kHyperGlsl;
}

void setHyperUniforms(const gv::gl::Program& program, const HyperParams& h) {
    glUniform3fv(program.uniform("u_htv_centre"), 1, &h.centre.x);
    glUniform1f(program.uniform("u_htv_radius"), h.radius);
    glUniform1f(program.uniform("u_htv_amplitude"), h.amplitude);
    glUniform1f(program.uniform("u_htv_frequency"), h.frequency);
    glUniform1i(program.uniform("u_htv_octaves"), h.octaves);
    glUniform1f(program.uniform("u_htv_lacunarity"), h.lacunarity);
    glUniform1f(program.uniform("u_htv_gain"), h.gain);
    glUniform3fv(program.uniform("u_htv_offset"), 1, &h.offset.x);
    glUniform1f(program.uniform("u_htv_ramp_offset"), h.rampOffset);
    glUniform3fv(program.uniform("u_htv_colour"), 1, &h.colour.x);
    glUniform1f(program.uniform("u_htv_extinction"), h.extinction);
    glUniform1f(program.uniform("u_htv_max_amplitude"), h.maxAmplitude > 0.0f ? h.maxAmplitude : h.amplitude);
    glUniform1i(program.uniform("u_htv_lazy_depth"), std::clamp(h.lazyDepth, 0, kHyperLazyMaxDepth));
    glUniform1f(program.uniform("u_htv_inherit_band"), h.inheritBand);
    glUniform1i(program.uniform("u_htv_count_sums"), h.countSums ? 1 : 0);
}

void HyperProducer::setUniforms(const gv::gl::Program& program) const {
    if (variant_ == HyperVariant::Density) {
        HyperParams cloud = p_;
        cloud.colour = p_.cloudColour;
        setHyperUniforms(program, cloud);
    } else {
        setHyperUniforms(program, p_);
    }
    if (variant_ == HyperVariant::Inherit) {
        if (!counts_.id()) {
            counts_ = gv::gl::Buffer({4 * sizeof(uint32_t), gv::gl::BufferMapping::None, false, nullptr, true,
                                      "htv-inherit-counts"});
            counts_.clearToZero();
        }
        counts_.bindBase(GL_SHADER_STORAGE_BUFFER, kInheritCountsBinding);
    }
}

HyperProducer::InheritCounts HyperProducer::inheritCounts() const {
    InheritCounts c;
    if (!counts_.id()) return c;
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    uint32_t words[4] = {0, 0, 0, 0};
    counts_.download(0, sizeof(words), words);
    c.inherited = words[0];
    c.afresh = words[1];
    c.voxelsInherited = words[2];
    c.voxelsAfresh = words[3];
    return c;
}

std::string hyperHookGlsl() { return "#define HTV_HOOK 1\n#define HTV_VARIANT 4\n" + std::string(kHyperGlsl); }

void configureHyperTree(gv::VolumeDesc& desc, HyperVariant variant, std::shared_ptr<const HyperParams> live) {
    const gv::ChannelDesc colour{gv::ChannelFormat::RGBA8, "color"}, normal{gv::ChannelFormat::RGBA8, "normal"};
    const gv::ChannelDesc sum{gv::ChannelFormat::R32F, "displacement sum"};
    const bool stored = live->storedNormals;
    switch (variant) {
    case HyperVariant::Density:
        desc.tree.channels = {colour};
        desc.shading.normals = gv::NormalSource::Gradient;
        desc.shading.gradientSign = -1.0f;  // opacity grows inwards
        break;
    case HyperVariant::Skin:
    case HyperVariant::Lazy:
    case HyperVariant::Inherit:
        desc.tree.channels = {colour};
        if (stored) desc.tree.channels.push_back(normal);
        if (variant == HyperVariant::Inherit) desc.tree.channels.push_back(sum);
        desc.shading.normals = stored ? gv::NormalSource::Stored : gv::NormalSource::Gradient;
        desc.shading.gradientSign = -1.0f;
        break;
    case HyperVariant::Dynamic:
        desc.tree.channels = {{gv::ChannelFormat::R16F, "base distance"}};
        desc.shading.normals = gv::NormalSource::None;  // the hook computes its own
        desc.shading.hookGlsl = hyperHookGlsl();
        desc.shading.hookStops = true;  // rays march the whole skin: what they ask for is the same for every noise
        desc.shading.setHookUniforms = [live](const gv::gl::Program& program) { setHyperUniforms(program, *live); };
        break;
    }
}

} // namespace gvexample
