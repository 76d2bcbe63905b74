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
    const int k = std::max(1, h.lazySplit);
    // The bordered box cut into k^3 cells; the bound is the union of the cells' bounds.
    const float outer = box.size + 2.0f * voxelSize;
    const float cell = outer / float(k);
    const float halfDiagonal = 1.7320508f * (0.5f * cell);
    glm::vec2 total(1e30f, -1e30f);
    for (int z = 0; z < k; ++z)
        for (int y = 0; y < k; ++y)
            for (int x = 0; x < k; ++x) {
                const glm::vec3 centre = box.min - voxelSize + (glm::vec3(float(x), float(y), float(z)) + 0.5f) * cell;
                const float d = sphere(h, centre);
                glm::vec2 range(d - halfDiagonal, d + halfDiagonal);
                const glm::vec3 q = noisePoint(h, centre);
                float frequency = 1.0f, amplitude = 1.0f;
                for (int o = 0; o < n; ++o) {
                    const float value = amplitude * gv::noise::perlin(q * frequency);
                    const float a = std::abs(amplitude);
                    const float spread =
                        std::min(2.0f * a, a * (h.frequency * frequency) * gv::noise::kLipschitz * halfDiagonal);
                    range += h.amplitude * glm::vec2(std::max(-a, value - spread), std::min(a, value + spread));
                    frequency *= h.lacunarity;
                    amplitude *= h.gain;
                }
                total = glm::vec2(std::min(total.x, range.x), std::max(total.y, range.y));
            }
    total += h.amplitude * remainingBound(h, n) * glm::vec2(-1.0f, 1.0f);
    const glm::vec2 skin = hyperSkinInterval(h, box, brickSize);
    return {std::max(total.x, skin.x), std::min(total.y, skin.y)};
}

gv::NodeKind hyperClassify(const HyperParams& h, HyperVariant variant, const gv::NodeBox& box, uint32_t brickSize) {
    const float voxelSize = box.size / float(brickSize);
    if (variant == HyperVariant::Density)
        return distanceRange(h, box, voxelSize).x >= h.radius ? gv::NodeKind::Empty : gv::NodeKind::Data;
    glm::vec2 range;
    if (variant == HyperVariant::Skin || variant == HyperVariant::Inherit) range = hyperSkinInterval(h, box, brickSize);
    else if (variant == HyperVariant::Lazy) range = hyperLazyInterval(h, box, brickSize);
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
    glUniform1i(program.uniform("u_htv_lazy_split"), std::max(1, h.lazySplit));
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
