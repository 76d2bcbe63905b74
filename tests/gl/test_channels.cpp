// Channel formats at the data level (issue: brick channels). The image only shows channel 0 (and
// channel 1 as a normal), so it cannot tell whether R16F / R32F voxels are packed, placed and
// scattered right. Here one signed-distance sphere is produced by a GPU and a CPU producer with
// the same math, and the two brick pools are read back and compared voxel by voxel, for every
// slot that both caches gave to the same node.
//
// Channels of the main tree:
//   0 RGBA8  premultiplied sphere colour * coverage (as examples/scenes/sphere.*)
//   1 R16F   signed distance to the surface / voxel size, clamped to [-4, 4]
//   2 R32F   the same signed distance in tree units (unclamped)
// The producers below choose what to store from the channel's format, so the same pair also
// serves a tree whose only channel is R16F.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

namespace {

using gv::ChannelFormat;
using gvexample::SphereParams;

constexpr float kSdfClamp = 4.0f;  // R16F channel: voxels

const char* kChannelSphereGlsl = R"GLSL(
// GPU twin of ChannelSphereCpu (tests/gl/test_channels.cpp): keep the math in step.
uniform vec3 u_ch_centre;
uniform float u_ch_radius;
uniform vec3 u_ch_colour;
uniform float u_ch_ramp_offset;

vec2 ch_distance_range(vec3 boxMin, float boxSize, float grow) {
    vec3 lo = boxMin - grow, hi = boxMin + boxSize + grow;
    vec3 nearest = clamp(u_ch_centre, lo, hi);
    vec3 farthest = max(abs(lo - u_ch_centre), abs(hi - u_ch_centre));
    return vec2(length(nearest - u_ch_centre), length(farthest));
}

// What a voxel of a channel of this format holds.
vec4 ch_value(uint format, float sdf, float voxelSize) {
    if (format == GV_FORMAT_R16F) return vec4(clamp(sdf / voxelSize, -4.0, 4.0), 0.0, 0.0, 0.0);
    if (format == GV_FORMAT_R32F) return vec4(sdf, 0.0, 0.0, 0.0);
    float coverage = clamp(u_ch_ramp_offset - sdf / voxelSize, 0.0, 1.0);
    return vec4(u_ch_colour * coverage, coverage);  // premultiplied
}

// Channel 0 of the opaque interior, packed like a voxel of channel 0.
uint ch_inside_value(float voxelSize) {
    if (GV_CHANNEL0_FORMAT == GV_FORMAT_R16F) return packHalf2x16(vec2(-4.0, 0.0));
    if (GV_CHANNEL0_FORMAT == GV_FORMAT_R32F) return floatBitsToUint(-u_ch_radius);
    return packUnorm4x8(vec4(u_ch_colour, 1.0));
}

uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    float voxel = boxSize / float(GV_BRICK_SIZE);
    vec2 range = ch_distance_range(boxMin, boxSize, voxel);
    constantValue = 0u;
    if (range.x > u_ch_radius + voxel) return GV_ANSWER_EMPTY;
    if (range.y < u_ch_radius - voxel) {
        constantValue = ch_inside_value(voxel);
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    float sdf = length(p - u_ch_centre) - u_ch_radius;
    channels[0] = ch_value(GV_CHANNEL0_FORMAT, sdf, voxelSize);
    channels[1] = ch_value(GV_CHANNEL1_FORMAT, sdf, voxelSize);
    channels[2] = ch_value(GV_CHANNEL2_FORMAT, sdf, voxelSize);
    channels[3] = ch_value(GV_CHANNEL3_FORMAT, sdf, voxelSize);
}
)GLSL";

class ChannelSphereGpu final : public gv::GpuProducer {
public:
    explicit ChannelSphereGpu(SphereParams p = {}) : p_(p) {}
    std::string name() const override { return "channel sphere (GPU)"; }
    std::string glsl() const override { return kChannelSphereGlsl; }
    void setUniforms(const gv::gl::Program& program) const override {
        glUniform3fv(program.uniform("u_ch_centre"), 1, &p_.centre.x);
        glUniform1f(program.uniform("u_ch_radius"), p_.radius);
        glUniform3fv(program.uniform("u_ch_colour"), 1, &p_.colour.x);
        glUniform1f(program.uniform("u_ch_ramp_offset"), p_.rampOffset);
    }

private:
    SphereParams p_;
};

glm::vec2 distanceRange(const SphereParams& p, const gv::NodeBox& box, float grow) {
    const glm::vec3 lo = box.min - grow, hi = box.min + box.size + grow;
    const glm::vec3 nearest = glm::clamp(p.centre, lo, hi);
    const glm::vec3 farthest = glm::max(glm::abs(lo - p.centre), glm::abs(hi - p.centre));
    return {glm::length(nearest - p.centre), glm::length(farthest)};
}

class ChannelSphereCpu final : public gv::CpuProducer {
public:
    ChannelSphereCpu(std::vector<ChannelFormat> formats, SphereParams p = {}) : formats_(std::move(formats)), p_(p) {}
    std::string name() const override { return "channel sphere (CPU)"; }

    gv::NodeAnswer classify(const gv::NodeBox& box) const override {
        const float voxel = box.voxelSize;
        const glm::vec2 range = distanceRange(p_, box, voxel);
        if (range.x > p_.radius + voxel) return gv::NodeAnswer::empty();
        if (range.y < p_.radius - voxel) return gv::NodeAnswer::constant(insideValue());
        return gv::NodeAnswer::data();
    }

    gv::BrickResult produceBrick(const gv::NodeBox&, gv::BrickVoxels& v) const override {
        const uint32_t s = v.side();
        for (uint32_t z = 0; z < s; ++z)
            for (uint32_t y = 0; y < s; ++y)
                for (uint32_t x = 0; x < s; ++x) {
                    const float sdf = glm::length(v.centre(x, y, z) - p_.centre) - p_.radius;
                    for (uint32_t c = 0; c < formats_.size(); ++c) v.set(c, x, y, z, value(formats_[c], sdf, v.voxelSize()));
                }
        return {};
    }

private:
    glm::vec4 value(ChannelFormat format, float sdf, float voxelSize) const {
        if (format == ChannelFormat::R16F) return glm::vec4(std::clamp(sdf / voxelSize, -kSdfClamp, kSdfClamp), 0, 0, 0);
        if (format == ChannelFormat::R32F) return glm::vec4(sdf, 0, 0, 0);
        const float coverage = gvexample::sphereCoverage(sdf, voxelSize, p_.rampOffset);
        return glm::vec4(p_.colour * coverage, coverage);
    }
    uint32_t insideValue() const {
        switch (formats_[0]) {
        case ChannelFormat::R16F: return gv::packVoxel(ChannelFormat::R16F, glm::vec4(-kSdfClamp));
        case ChannelFormat::R32F: return gv::packVoxel(ChannelFormat::R32F, glm::vec4(-p_.radius));
        case ChannelFormat::RGBA8: break;
        }
        return gv::packUnorm4x8(glm::vec4(p_.colour, 1.0f));
    }

    std::vector<ChannelFormat> formats_;
    SphereParams p_;
};

gv::VolumeDesc channelTree(const std::vector<ChannelFormat>& formats) {
    gv::VolumeDesc d;
    d.tree.maxDepth = 10;
    d.tree.channels.clear();
    for (size_t c = 0; c < formats.size(); ++c) d.tree.channels.push_back({formats[c], "c" + std::to_string(c)});
    // 10 KB a brick with all three channels: 1024 slots hold a 64^2 view several times over and
    // keep the two pool readbacks small.
    d.tree.brickCount = 1024;
    d.tree.nodePoolBytes = size_t(2) << 20;
    // Device-local pools: CPU bricks then travel through the staging ring and the scatter pass,
    // GPU bricks are written in place; the comparison covers both upload paths.
    d.tree.placement = gv::PoolPlacement::DeviceLocal;
    d.workerThreads = 2;
    return d;
}

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.maxQualityRounds = 128;
    return o;
}

// Every owned brick, laid out like buffer storage (channel regions, R16F two voxels a word),
// read through Volume::readBrick so atlas and buffer storage are compared the same way.
std::vector<uint32_t> readBrickPool(const gv::Volume& volume) {
    const gv::TreeLayout& l = volume.layout();
    std::vector<uint32_t> words(l.brickPoolWords, 0u);
    for (uint32_t slot = 1; slot < l.brickCount; ++slot) {
        if (volume.cache().slotOwner(gv::SlotId{slot}) == gv::kNoNode) continue;
        for (uint32_t c = 0; c < l.channelCount; ++c) {
            const std::vector<uint32_t> brick = volume.readBrick(gv::SlotId{slot}, c);
            std::copy(brick.begin(), brick.end(), words.begin() + std::ptrdiff_t(l.channelOffset[c] + uint64_t(slot) * l.wordsPerBrick[c]));
        }
    }
    gv::gl::checkGlError("brick pool readback");
    return words;
}

// Value of voxel `v` of channel `c` in slot `slot`, decoded like gv_fetch_voxel (gv/brick.glsl).
glm::vec4 decodeVoxel(const gv::TreeLayout& l, const std::vector<uint32_t>& pool, uint32_t c, uint32_t slot, uint32_t v) {
    const uint64_t base = l.channelOffset[c] + uint64_t(slot) * l.wordsPerBrick[c];
    switch (l.desc.channels[c].format) {
    case ChannelFormat::RGBA8: return gv::unpackUnorm4x8(pool[base + v]);
    case ChannelFormat::R32F: {
        float f;
        std::memcpy(&f, &pool[base + v], 4);
        return glm::vec4(f, 0, 0, 1);
    }
    case ChannelFormat::R16F: {
        const uint32_t w = pool[base + (v >> 1)];  // two voxels a word, the even one in the low half
        return glm::vec4(glm::unpackHalf1x16(uint16_t((v & 1u) ? w >> 16 : w & 0xFFFFu)), 0, 0, 1);
    }
    }
    return glm::vec4(0.0f);
}

struct PoolComparison {
    uint32_t slotsCompared = 0;
    uint32_t slotsOnlyOne = 0;     // owned in one cache only, or by different nodes
    uint64_t voxelsBad[gv::layout::GV_MAX_CHANNELS] = {};
    uint64_t voxelsDiffering[gv::layout::GV_MAX_CHANNELS] = {};  // any difference, within tolerance or not
    uint64_t voxelsCompared = 0;  // per channel
    double maxError[gv::layout::GV_MAX_CHANNELS] = {};  // RGBA8: in 1/255 steps
};

PoolComparison comparePools(const gv::Volume& gpu, const gv::Volume& cpu) {
    const gv::TreeLayout& l = gpu.layout();
    REQUIRE(l.brickCount == cpu.layout().brickCount);
    REQUIRE(l.brickPoolWords == cpu.layout().brickPoolWords);
    const std::vector<uint32_t> a = readBrickPool(gpu), b = readBrickPool(cpu);
    PoolComparison r;
    for (uint32_t slot = 1; slot < l.brickCount; ++slot) {
        const gv::NodeId owner = gpu.cache().slotOwner(gv::SlotId{slot});
        const gv::NodeId other = cpu.cache().slotOwner(gv::SlotId{slot});
        if (owner == gv::kNoNode && other == gv::kNoNode) continue;
        // Same node index is not enough: a tile allocated in another order would give the index
        // another box. Owner, the owner's slot and its box must all agree.
        bool same = owner == other && owner != gv::kNoNode && gpu.cache().brickSlot(owner) == gv::SlotId{slot} &&
                    cpu.cache().brickSlot(owner) == gv::SlotId{slot};
        if (same) {
            const gv::NodeBox ba = gpu.nodeBox(owner), bb = cpu.nodeBox(owner);
            same = ba.level == bb.level && ba.min == bb.min && ba.size == bb.size;
        }
        if (!same) {
            ++r.slotsOnlyOne;
            continue;
        }
        ++r.slotsCompared;
        r.voxelsCompared += l.voxelsPerBrick;
        for (uint32_t c = 0; c < l.channelCount; ++c) {
            const ChannelFormat format = l.desc.channels[c].format;
            for (uint32_t v = 0; v < l.voxelsPerBrick; ++v) {
                const glm::vec4 x = decodeVoxel(l, a, c, slot, v), y = decodeVoxel(l, b, c, slot, v);
                double error = 0.0;
                bool ok = true;
                if (format == ChannelFormat::RGBA8) {
                    const glm::vec4 steps = glm::abs(x - y) * 255.0f;
                    error = double(std::max(std::max(steps.x, steps.y), std::max(steps.z, steps.w)));
                    ok = error <= 1.0 + 1e-3;  // one 8-bit step: float rounding at a .5 boundary
                } else if (format == ChannelFormat::R16F) {
                    // Relative or absolute: half floats hold ~11 bits, so one rounding step of
                    // GLSL packHalf2x16 vs glm::packHalf1x16 is < 1e-3 relative.
                    error = std::abs(double(x.x) - double(y.x));
                    ok = error <= 2e-3 * std::max(1.0, double(std::max(std::abs(x.x), std::abs(y.x))));
                } else {
                    error = std::abs(double(x.x) - double(y.x));
                    ok = error <= 1e-5;
                }
                if (!(error == error)) ok = false;  // NaN
                r.maxError[c] = std::max(r.maxError[c], error);
                r.voxelsDiffering[c] += error != 0.0;
                if (!ok) {
                    if (r.voxelsBad[c] < 4)
                        MESSAGE("slot " << slot << " node " << owner.index << " channel " << c << " voxel " << v << ": GPU "
                                        << x.x << "," << x.y << "," << x.z << "," << x.w << " CPU " << y.x << "," << y.y
                                        << "," << y.z << "," << y.w);
                    ++r.voxelsBad[c];
                }
            }
        }
    }
    return r;
}

gv::Camera orbit() { return gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f); }

} // namespace

TEST_CASE("channels: GPU = CPU at the data level for every channel format (RGBA8, R16F, R32F)") {
    GV_REQUIRE_CONTEXT();
    const std::vector<ChannelFormat> formats = {ChannelFormat::RGBA8, ChannelFormat::R16F, ChannelFormat::R32F};
    gv::Volume gpu(channelTree(formats), std::make_shared<ChannelSphereGpu>());
    gv::Volume cpu(channelTree(formats), std::make_shared<ChannelSphereCpu>(formats));
    REQUIRE(gpu.placement() == gv::PoolPlacement::DeviceLocal);
    REQUIRE(cpu.placement() == gv::PoolPlacement::DeviceLocal);
    const gv::TreeLayout& l = gpu.layout();
    // The layout the decoder relies on: R16F packs two voxels a word.
    CHECK(l.wordsPerBrick[0] == l.voxelsPerBrick);
    CHECK(l.wordsPerBrick[1] == (l.voxelsPerBrick + 1) / 2);
    CHECK(l.wordsPerBrick[2] == l.voxelsPerBrick);

    // Channel 1 is R16F, which the default shading reads as a normal: the image looks odd, and
    // only convergence matters here; the data is compared below.
    gv::RenderTarget target(64, 64);
    const gv::FrameStats sg = gpu.renderFrame(orbit(), target, quality());
    gv::gl::checkGlError("GPU render");
    const gv::FrameStats sc = cpu.renderFrame(orbit(), target, quality());
    gv::gl::checkGlError("CPU render");
    CHECK(sg.converged);
    CHECK(sc.converged);
    CHECK(sg.starved == 0);
    CHECK(sc.starved == 0);
    MESSAGE("GPU: " << sg.rounds << " rounds, " << sg.bricksProduced << " bricks, " << sg.slotsUsed << " slots; CPU: "
                    << sc.rounds << " rounds, " << sc.bricksProduced << " bricks (" << sc.bricksConstant << " uniform), "
                    << sc.slotsUsed << " slots");

    const PoolComparison r = comparePools(gpu, cpu);
    MESSAGE(r.slotsCompared << " slots compared, " << r.slotsOnlyOne << " owned differently; max error RGBA8 "
                            << r.maxError[0] << " steps, R16F " << r.maxError[1] << ", R32F " << r.maxError[2]
                            << "; voxels differing of " << r.voxelsCompared << ": " << r.voxelsDiffering[0] << " / "
                            << r.voxelsDiffering[1] << " / " << r.voxelsDiffering[2]);
    CHECK(r.slotsCompared > 50);
    CHECK(r.voxelsBad[0] == 0);
    CHECK(r.voxelsBad[1] == 0);
    CHECK(r.voxelsBad[2] == 0);
}

TEST_CASE("channels: a tree whose only channel is R16F: constant nodes, bricks and rendering work") {
    GV_REQUIRE_CONTEXT();
    const std::vector<ChannelFormat> formats = {ChannelFormat::R16F};
    gv::Volume gpu(channelTree(formats), std::make_shared<ChannelSphereGpu>());
    gv::Volume cpu(channelTree(formats), std::make_shared<ChannelSphereCpu>(formats));
    const uint32_t inside = gv::packVoxel(ChannelFormat::R16F, glm::vec4(-kSdfClamp));

    gv::RenderTarget target(64, 64);
    // Outside view: bricks. Every R16F voxel decodes with alpha 1, so rays stop at the first
    // data brick; the image is a blocky shell and is not checked, only the data.
    const gv::FrameStats sg = gpu.renderFrame(orbit(), target, quality());
    gv::gl::checkGlError("GPU render, R16F only");
    const gv::FrameStats sc = cpu.renderFrame(orbit(), target, quality());
    gv::gl::checkGlError("CPU render, R16F only");
    CHECK(sg.converged);
    CHECK(sc.converged);
    const PoolComparison r = comparePools(gpu, cpu);
    MESSAGE("R16F only: " << sg.rounds << "/" << sc.rounds << " rounds, " << r.slotsCompared << " slots compared, max error "
                          << r.maxError[0]);
    CHECK(r.slotsCompared > 10);
    CHECK(r.voxelsBad[0] == 0);

    // Inside view: the eye at the sphere centre sits in CONSTANT interior nodes, so every ray
    // starts by compositing a constant value decoded as R16F (gv_constant_value), which is
    // opaque: the converged image is opaque everywhere.
    gv::Camera centre;
    centre.model = orbit().model;
    centre.view = glm::lookAt(glm::vec3(0.0f), glm::vec3(0.3f, 0.2f, 1.0f), glm::vec3(0.0f, 1.0f, 0.0f));
    centre.projection = glm::perspective(glm::radians(60.0f), 1.0f, 0.01f, 10.0f);
    for (gv::Volume* v : {&gpu, &cpu}) {
        const gv::FrameStats s = v->renderFrame(centre, target, quality());
        gv::gl::checkGlError("inside render, R16F only");
        CHECK(s.converged);
        const gv::Image image = gv::readTexture(target.color);
        size_t opaque = 0;
        for (size_t i = 3; i < image.rgba.size(); i += 4) opaque += image.rgba[i] == 255;
        CHECK(opaque == size_t(64 * 64));
        // The node pool holds interior nodes with the R16F constant in the low half.
        const std::vector<uint32_t> nodes = v->readNodes();
        size_t constants = 0;
        for (size_t n = 0; n < nodes.size(); n += 2)
            constants += (nodes[n] & gv::layout::GV_NODE_CONSTANT_BIT) != 0 && nodes[n + 1] == inside;
        MESSAGE((v == &gpu ? "GPU" : "CPU") << " inside view: " << s.rounds << " rounds, " << constants
                                            << " interior constant nodes");
        CHECK(constants > 0);
    }
}
