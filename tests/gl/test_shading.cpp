// Render-time shading (issue: Procedural producers, item 4): transfer functions, gradient
// normals, Blinn-Phong and GLSL hooks are applied by the renderer, so changing them produces
// no brick; invalidation and parent-brick reads of producers.
#include "common/gl_fixture.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/error.hpp"
#include "gv/gl/shader.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <memory>

namespace {

gv::VolumeDesc smallTree(uint32_t maxDepth = 7) {
    gv::VolumeDesc d;
    d.tree.maxDepth = maxDepth;
    d.tree.brickPoolBytes = size_t(16) << 20;
    d.tree.nodePoolBytes = size_t(2) << 20;
    return d;
}

gv::Camera camera(float azimuth = 30.0f) { return gvexample::orbitCamera(azimuth, 20.0f, 3.2f, 1.0f); }

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    return o;
}

// A fuzzy ball as a scalar field: R16F density 1 at the centre falling linearly to 0 at r = 0.4.
class DensityBall final : public gv::GpuProducer {
public:
    std::string name() const override { return "density ball (test)"; }
    std::string glsl() const override {
        return R"(
float ball_density(vec3 p) { return clamp(1.0 - length(p - 0.5) / 0.4, 0.0, 1.0); }
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    vec3 nearest = clamp(vec3(0.5), boxMin - boxSize / 8.0, boxMin + boxSize * 1.125);
    return length(nearest - 0.5) > 0.4 ? GV_ANSWER_EMPTY : GV_ANSWER_DATA;
}
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    channels[0] = vec4(ball_density(p));
    channels[1] = channels[2] = channels[3] = vec4(0.0);
}
)";
    }
};

gv::VolumeDesc densityTree() {
    gv::VolumeDesc d = smallTree(6);
    d.tree.channels = {{gv::ChannelFormat::R16F, "density"}};
    d.shading.transferFunction = true;
    return d;
}

double meanAbsDiff(const gv::Image& a, const gv::Image& b) { return gv::compareImages(a, b).meanAbs; }

} // namespace

TEST_CASE("shading: editing the transfer function between frames produces no brick and changes the image") {
    GV_REQUIRE_CONTEXT();
    // Both LUTs are thin enough that no ray terminates early: a LUT that made the ball more
    // transparent would let rays see data they never reached before, which is then produced
    // (visibility changed, not the data).
    const gv::TransferFunction thinGrey = gv::TransferFunction::fromPoints({{0.0f, {0, 0, 0, 0}}, {1.0f, {1, 1, 1, 0.03f}}});
    const gv::TransferFunction thinFire = gv::TransferFunction::fromPoints(
        {{0.0f, {0, 0, 1, 0}}, {0.5f, {1, 0.2f, 0, 0.02f}}, {1.0f, {1, 1, 0, 0.03f}}});
    gv::Volume volume(densityTree(), std::make_shared<DensityBall>());
    volume.setTransferFunction(thinGrey);
    gv::RenderTarget target(64, 64);
    gv::FrameStats s = volume.renderFrame(camera(), target, quality());
    REQUIRE(s.converged);
    REQUIRE(s.bricksProduced > 0);
    const gv::Image grey = gv::readTexture(target.color);

    volume.setTransferFunction(thinFire);
    s = volume.renderFrame(camera(), target, quality());
    const gv::Image fire = gv::readTexture(target.color);
    CHECK(s.converged);
    CHECK(s.bricksProduced == 0);
    CHECK(s.subdivisions == 0);
    CHECK(s.requests == 0);
    const double changed = meanAbsDiff(grey, fire);
    MESSAGE("grey -> fire: mean |difference| " << changed << " steps, " << s.bricksProduced << " bricks produced");
    CHECK(changed > 5.0);

    // A fully transparent LUT leaves nothing on screen.
    gv::TransferFunction clear = gv::TransferFunction::fromPoints({{0.0f, {1, 1, 1, 0}}, {1.0f, {1, 1, 1, 0}}});
    volume.setTransferFunction(clear);
    volume.renderFrame(camera(), target, quality());
    const gv::Image none = gv::readTexture(target.color);
    uint32_t maxAlpha = 0;
    for (size_t i = 3; i < none.rgba.size(); i += 4) maxAlpha = std::max<uint32_t>(maxAlpha, none.rgba[i]);
    CHECK(maxAlpha == 0);
}

TEST_CASE("shading: the transfer function's opacity is per unit length, whatever the level sampled") {
    GV_REQUIRE_CONTEXT();
    // The same ball seen from two distances samples different levels; the centre pixel's
    // opacity must follow the analytic integral of the LUT along the ray, not the level.
    gv::TransferFunction tf = gv::TransferFunction::fromPoints({{0.0f, {1, 1, 1, 0.0f}}, {1.0f, {1, 1, 1, 0.05f}}});
    tf.opacityLength = 1.0f / 128.0f;
    // Analytic: density 1 - r/0.4 along the central ray through the centre, opacity per
    // opacityLength = 0.05 * density (the LUT is linear from 0 to 0.05).
    double opticalDepth = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        const double x = -0.4 + 0.8 * (i + 0.5) / n;
        const double a = 0.05 * (1.0 - std::abs(x) / 0.4);
        opticalDepth += -std::log(1.0 - a) * (0.8 / n) / tf.opacityLength;
    }
    const double expected = 1.0 - std::exp(-opticalDepth);
    for (float distance : {2.2f, 6.0f}) {
        gv::Volume volume(densityTree(), std::make_shared<DensityBall>());
        volume.setTransferFunction(tf);
        gv::RenderTarget target(33, 33);
        volume.renderFrame(gvexample::orbitCamera(0.0f, 0.0f, distance, 1.0f), target, quality());
        const gv::Image img = gv::readTexture(target.color);
        const double alpha = img.rgba[(16 * 33 + 16) * 4 + 3] / 255.0;
        MESSAGE("distance " << distance << ": centre opacity " << alpha << ", analytic " << expected);
        CHECK(std::abs(alpha - expected) < 0.03);
    }
}

TEST_CASE("shading: gradient normals in the renderer light the sphere like stored normals") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(96, 96);
    gv::Volume stored(smallTree(), std::make_shared<gvexample::SphereGpuProducer>());
    stored.renderFrame(camera(), target, quality());
    const gv::Image a = gv::readTexture(target.color);

    gv::VolumeDesc d = smallTree();
    d.tree.channels = {{gv::ChannelFormat::RGBA8, "color"}};  // no normal channel: half the memory
    d.shading.normals = gv::NormalSource::Gradient;
    gv::Volume gradient(d, std::make_shared<gvexample::SphereGpuProducer>());
    gradient.renderFrame(camera(), target, quality());
    const gv::Image b = gv::readTexture(target.color);
    const gv::ImageDiff diff = gv::compareImages(b, a);
    MESSAGE("gradient vs stored normals: PSNR " << diff.psnr << " dB, mean " << diff.meanAbs << " steps");
    CHECK(diff.psnr > 30.0);
    CHECK(gradient.layout().bytesPerBrick() * 2 == stored.layout().bytesPerBrick());
}

TEST_CASE("shading: Blinn-Phong specular is computed in the renderer") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(smallTree(), std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(64, 64);
    gv::RenderOptions o = quality();
    volume.renderFrame(camera(), target, o);
    const gv::Image matte = gv::readTexture(target.color);
    o.specular = 0.6f;
    o.shininess = 24.0f;
    const gv::FrameStats s = volume.renderFrame(camera(), target, o);
    const gv::Image shiny = gv::readTexture(target.color);
    CHECK(s.bricksProduced == 0);
    // A highlight only adds light.
    long brighter = 0, darker = 0;
    for (size_t i = 0; i < matte.rgba.size(); i += 4)
        for (int c = 0; c < 3; ++c) {
            brighter += shiny.rgba[i + c] > matte.rgba[i + c] + 1;
            darker += shiny.rgba[i + c] + 1 < matte.rgba[i + c];
        }
    MESSAGE("specular 0.6: " << brighter << " channel values brighter, " << darker << " darker");
    CHECK(brighter > 100);
    CHECK(darker == 0);
}

TEST_CASE("shading: a GLSL hook replaces the sample shading, its uniforms change the image, not the cache") {
    GV_REQUIRE_CONTEXT();
    auto tint = std::make_shared<glm::vec3>(1.0f, 0.0f, 0.0f);
    gv::VolumeDesc d = smallTree();
    d.shading.hookGlsl = R"(
uniform vec3 u_tint;
vec4 gv_shade(GvSample s) {
    vec4 c = gv_shade_default(s);
    return vec4(c.rgb * u_tint, c.a);
}
)";
    d.shading.setHookUniforms = [tint](const gv::gl::Program& p) {
        glUniform3f(p.uniform("u_tint"), tint->x, tint->y, tint->z);
    };
    gv::Volume volume(d, std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(48, 48);
    volume.renderFrame(camera(), target, quality());
    const gv::Image red = gv::readTexture(target.color);
    *tint = glm::vec3(0.0f, 1.0f, 0.0f);
    const gv::FrameStats s = volume.renderFrame(camera(), target, quality());
    const gv::Image green = gv::readTexture(target.color);
    CHECK(s.bricksProduced == 0);
    uint32_t redG = 0, greenR = 0, redR = 0, greenG = 0;
    for (size_t i = 0; i < red.rgba.size(); i += 4) {
        redR = std::max<uint32_t>(redR, red.rgba[i]);
        redG = std::max<uint32_t>(redG, red.rgba[i + 1]);
        greenR = std::max<uint32_t>(greenR, green.rgba[i]);
        greenG = std::max<uint32_t>(greenG, green.rgba[i + 1]);
    }
    CHECK(redR > 100);
    CHECK(redG == 0);
    CHECK(greenG > 100);
    CHECK(greenR == 0);
}

TEST_CASE("shading: a GLSL aperture hook sets the cone, so wider cones sample and ask for coarser levels") {
    GV_REQUIRE_CONTEXT();
    // The hook alone (no gv_shade): the default footprint times u_widen.
    const auto render = [](float widen, bool hook, gv::FrameStats& stats) {
        gv::VolumeDesc d = smallTree();
        // Buffer bricks: in an atlas a brick's rounding depends on its slot, and the hook's shader
        // compiles the same cone to a float a rounding apart at some samples, enough to make
        // another level ahead wanted there and so another allocation order.
        d.tree.brickStorage = gv::BrickStorage::Buffer;
        if (hook) {
            d.shading.hookGlsl = R"(
uniform float u_widen;
float gv_cone_diameter(GvRay ray, float t) {
    return max((ray.coneNear + ray.coneSlope * t) * gv_aperture_scale * u_widen, 1e-7);
}
)";
            d.shading.hookShades = false;
            d.shading.hookAperture = true;
            d.shading.setHookUniforms = [widen](const gv::gl::Program& p) { glUniform1f(p.uniform("u_widen"), widen); };
        }
        gv::Volume volume(d, std::make_shared<gvexample::SphereGpuProducer>());
        gv::RenderTarget target(64, 64);
        // A hook's own cone goes without the coarse first image (RenderOptions::coarseFirst): so
        // does the plain render here, converging the same way.
        gv::RenderOptions options = quality();
        options.coarseFirst = false;
        stats = volume.renderFrame(camera(), target, options);
        CHECK(stats.converged);
        return gv::readTexture(target.color);
    };
    gv::FrameStats plain, same, wide;
    const gv::Image plainImage = render(1.0f, false, plain);
    const gv::Image sameImage = render(1.0f, true, same);
    const gv::Image wideImage = render(8.0f, true, wide);
    MESSAGE("bricks: no hook " << plain.slotsUsed << ", hook x1 " << same.slotsUsed << ", hook x8 " << wide.slotsUsed);
    // The hook giving the default cone changes nothing.
    CHECK(gv::compareImages(sameImage, plainImage).maxAbs == 0);
    CHECK(same.slotsUsed == plain.slotsUsed);
    // Cones 8x wider want voxels 8x larger: three levels coarser, far fewer bricks, a softer image.
    CHECK(wide.slotsUsed * 4 < plain.slotsUsed);
    CHECK(gv::compareImages(wideImage, plainImage).maxAbs > 8);

    gv::VolumeDesc noGlsl = smallTree();
    noGlsl.shading.hookAperture = true;
    CHECK_THROWS_WITH_AS(gv::Volume(noGlsl, std::make_shared<gvexample::SphereGpuProducer>()),
                         doctest::Contains("hookAperture"), gv::Error);
    gv::VolumeDesc nothing = smallTree();
    nothing.shading.hookGlsl = "// nothing";
    nothing.shading.hookShades = false;
    CHECK_THROWS_WITH_AS(gv::Volume(nothing, std::make_shared<gvexample::SphereGpuProducer>()),
                         doctest::Contains("hookGlsl"), gv::Error);
}

TEST_CASE("shading: bad shading descriptions are refused with the field named") {
    GV_REQUIRE_CONTEXT();
    gv::VolumeDesc d = smallTree();
    d.tree.channels = {{gv::ChannelFormat::RGBA8, "color"}};
    d.shading.normals = gv::NormalSource::Stored;
    CHECK_THROWS_WITH_AS(gv::Volume(d, std::make_shared<gvexample::SphereGpuProducer>()),
                         doctest::Contains("shading.normals"), gv::Error);
    gv::Volume plain(smallTree(), std::make_shared<gvexample::SphereGpuProducer>());
    CHECK_THROWS_WITH_AS(plain.setTransferFunction(gv::TransferFunction::preset("grey")),
                         doctest::Contains("shading.transferFunction"), gv::Error);
    gv::Volume tf(densityTree(), std::make_shared<DensityBall>());
    gv::TransferFunction bad = gv::TransferFunction::preset("grey");
    bad.domainMax = bad.domainMin;
    CHECK_THROWS_WITH_AS(tf.setTransferFunction(bad), doctest::Contains("domain"), gv::Error);
    CHECK_THROWS_WITH_AS(gv::TransferFunction::preset("nope"), doctest::Contains("grey"), gv::Error);
    // A linear level blend of channel 0's alpha is only right where a hook turns it into opacity.
    gv::VolumeDesc linear = smallTree();
    linear.shading.linearLevelBlend = true;
    CHECK_THROWS_WITH_AS(gv::Volume(linear, std::make_shared<gvexample::SphereGpuProducer>()),
                         doctest::Contains("shading.linearLevelBlend"), gv::Error);
}

TEST_CASE("producers: a GPU producer reads its parent's brick, complete, when the parent is resident") {
    GV_REQUIRE_CONTEXT();
    // Channel 1 of each level stores its parent's value + 1: a brick at level L holds L + 1 when every
    // ancestor was resident when it was produced, and a smaller integer when the chain was cut.
    // A read of a parent still being written would give a non-integer or a stale value.
    class Counting final : public gv::GpuProducer {
    public:
        std::string name() const override { return "level counter (test)"; }
        bool readsParentBrick() const override { return true; }
        std::string glsl() const override {
            return R"(
#include "gv/parent.glsl"
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    vec3 nearest = clamp(vec3(0.5), boxMin, boxMin + boxSize);
    return length(nearest - 0.5) > 0.3 ? GV_ANSWER_EMPTY : GV_ANSWER_DATA;
}
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    GvParentBrick parent = gv_find_parent_brick(gv_brick_box_min, gv_brick_box_size, level);
    float inherited = parent.slot != 0u ? gv_sample_parent(parent, 1u, p).r : 0.0;
    float alpha = clamp((0.3 - length(p - 0.5)) / voxelSize + 0.5, 0.0, 1.0);
    channels[0] = vec4(alpha);
    channels[1] = vec4(inherited + 1.0, 0.0, 0.0, 0.0);
    channels[2] = channels[3] = vec4(0.0);
}
)";
        }
    };
    gv::VolumeDesc d = smallTree(5);
    d.tree.channels = {{gv::ChannelFormat::RGBA8, "color"}, {gv::ChannelFormat::R32F, "count"}};
    d.shading.normals = gv::NormalSource::None;
    gv::Volume volume(d, std::make_shared<Counting>());
    gv::RenderTarget target(64, 64);
    gv::RenderOptions o = quality();
    o.lodBias = 2.0f;  // finer than the pixels: reach the deepest levels at a small image size
    const gv::FrameStats s = volume.renderFrame(camera(), target, o);
    CHECK(s.converged);
    const gv::CacheManager& cache = volume.cache();
    uint32_t bricks = 0, full = 0, bad = 0, deepestFull = 0;
    for (uint32_t slot = 1; slot < cache.slotEnd(); ++slot) {
        const gv::NodeId owner = cache.slotOwner(gv::SlotId{slot});
        if (owner == gv::kNoNode) continue;
        const uint32_t level = cache.nodeLevel(owner);
        const std::vector<uint32_t> words = volume.readBrick(gv::SlotId{slot}, 1);
        float v = 0.0f;
        std::memcpy(&v, &words[555], 4);  // voxel (5, 5, 5) of the 10^3 brick
        ++bricks;
        // A whole brick holds one integer: every voxel samples the same uniform parent.
        if (v != std::floor(v) || v < 1.0f || v > float(level + 1)) ++bad;
        if (v == float(level + 1)) {
            ++full;
            deepestFull = std::max(deepestFull, level);
        }
    }
    MESSAGE(bricks << " bricks: " << full << " inherited through their whole chain (deepest level " << deepestFull
                   << "), " << bad << " inconsistent");
    CHECK(bad == 0);
    CHECK(deepestFull >= 3);
}
