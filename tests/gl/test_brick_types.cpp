// Brick types of a gv::Volume (issue: GigaSpace, must-have 1): the renderer marches each loaded
// brick through gv_march_brick, whose default is the voxel brick type (gv_march_voxel_brick,
// gv/bricks/voxels.glsl); a hook (ShadingDesc::hookMarchesBricks) brings brick types of its own,
// which share the cache and the frame with voxel bricks.
//
// The type defined here, in this file alone: a brick that holds one analytic sphere (centre and
// radius, as float words in the tree's RGBA8 channel), ray-traced exactly by its marcher. Nodes of
// level >= 1 in the half x >= 0.5 hold it; the others hold voxels of the same sphere. Checked
// against a CPU ray-sphere test pixel by pixel: the exact half agrees exactly (lighting within
// rounding), the voxel half covers the same pixels.
#include "common/field_reference.hpp"
#include "common/gl_fixture.hpp"
#include "common/sphere_scene.hpp"

#include "gv/error.hpp"
#include "gv/gl/shader.hpp"
#include "gv/image.hpp"
#include "gv/producer.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

namespace {

const glm::vec3 kCentre(0.5f, 0.5f, 0.5f);
constexpr float kRadius = 0.35f;
const glm::vec3 kExactColour(0.9f, 0.15f, 0.1f);  // the sphere brick type's colour
const glm::vec4 kVoxelColour(0.1f, 0.8f, 0.2f, 1.0f);

// Which brick type a node holds: a function of the node both the producer and the marcher can
// evaluate (the node's level and box), as a GigaSpace node's data word names its type.
const char* kBrickTypeRule = R"(
bool test_sphere_brick(vec3 boxMin, uint level) { return level >= 1u && boxMin.x >= 0.5; }
)";

// Writes either brick type into channel 0: voxels of the sphere (premultiplied green, alpha the
// coverage of the voxel), or the sphere brick: voxels 0..3 hold the centre and radius as float
// bits (each word through unpackUnorm4x8, which packUnorm4x8 turns back exactly, in buffer and
// atlas storage alike), the rest a filler that keeps the brick from being uniform.
class SplitSphereProducer final : public gv::GpuProducer {
public:
    std::string name() const override { return "sphere, half voxels and half exact (test)"; }
    std::string glsl() const override {
        return std::string(kBrickTypeRule) + R"(
const vec3 kCentre = vec3(0.5);
const float kRadius = 0.35;
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    // Empty only well clear of the ball, so the level above is empty there too.
    vec3 nearest = clamp(kCentre, boxMin - 0.25 * boxSize, boxMin + 1.25 * boxSize);
    return length(nearest - kCentre) > kRadius ? GV_ANSWER_EMPTY : GV_ANSWER_DATA;
}
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    channels[1] = channels[2] = channels[3] = vec4(0.0);
    if (test_sphere_brick(gv_brick_box_min, level)) {
        uvec3 v = uvec3(round((p - gv_brick_box_min) / voxelSize + float(GV_BRICK_BORDER) - 0.5));
        uint i = v.x + GV_BRICK_SIDE * (v.y + GV_BRICK_SIDE * v.z);
        uint word = i + 1u;
        if (i < 3u) word = floatBitsToUint(kCentre[i]);
        else if (i == 3u) word = floatBitsToUint(kRadius);
        channels[0] = unpackUnorm4x8(word);
    } else {
        float coverage = clamp(0.5 - (length(p - kCentre) - kRadius) / voxelSize, 0.0, 1.0);
        channels[0] = vec4(0.1, 0.8, 0.2, 1.0) * coverage;
    }
}
)";
    }
};

// The sphere brick type's marcher: one exact ray-sphere test per brick, lit by the frame's light
// (Lambert with its ambient), composited opaque; bricks of voxels go to the voxel brick type.
std::string sphereBrickMarcher() {
    return std::string(kBrickTypeRule) + R"(
float test_brick_float(uint slot, uint i) {
    uvec3 v = uvec3(i % GV_BRICK_SIDE, (i / GV_BRICK_SIDE) % GV_BRICK_SIDE, i / (GV_BRICK_SIDE * GV_BRICK_SIDE));
    return uintBitsToFloat(packUnorm4x8(gv_fetch_voxel(0u, slot, v)));
}
void gv_march_brick(inout GvMarchResult r, GvRay ray, inout float t, GvBrickSegment b, inout vec3 lastNormal) {
    if (!test_sphere_brick(b.boxMin, b.level)) {
        gv_march_voxel_brick(r, ray, t, b, lastNormal);
        return;
    }
    vec3 centre = vec3(test_brick_float(b.slot, 0u), test_brick_float(b.slot, 1u), test_brick_float(b.slot, 2u));
    float radius = test_brick_float(b.slot, 3u);
    vec3 oc = ray.origin - centre;
    float half_b = dot(oc, ray.dir);
    float disc = half_b * half_b - (dot(oc, oc) - radius * radius);
    r.steps += 1u;
    if (disc >= 0.0) {
        float hit = -half_b - sqrt(disc);
        // The renderer steps past each exit face by a nudge: a surface in that gap is this node's.
        if (hit >= t - 1e-3 * b.boxSize && hit < b.tExit) {
            vec3 n = normalize(ray.origin + hit * ray.dir - centre);
            float lambert = max(dot(n, normalize(gv_light_dir.xyz)), 0.0);
            vec3 rgb = vec3(0.9, 0.15, 0.1) * (gv_light_dir.w + (1.0 - gv_light_dir.w) * lambert);
            gv_composite(r, vec4(rgb, 1.0), 1.0, 1.0, hit);
            lastNormal = n;
        }
    }
    t = b.tExit;
}
)";
}

gv::VolumeDesc splitTree(gv::BrickStorage storage) {
    gv::VolumeDesc d = gvtest::treeDesc(5);
    d.tree.brickStorage = storage;
    d.tree.channels = {{gv::ChannelFormat::RGBA8, "colour or sphere words"}};
    d.shading.hookGlsl = sphereBrickMarcher();
    d.shading.hookShades = false;
    d.shading.hookMarchesBricks = true;
    return d;
}

// The CPU's ray-sphere test: the parameter of the front hit, or -1.
float sphereHit(const gvtest::PixelRay& ray) {
    if (ray.tMin >= ray.tMax) return -1.0f;
    const glm::vec3 oc = ray.origin - kCentre;
    const float halfB = glm::dot(oc, ray.dir);
    const float disc = halfB * halfB - (glm::dot(oc, oc) - kRadius * kRadius);
    return disc >= 0.0f ? -halfB - std::sqrt(disc) : -1.0f;
}

} // namespace

TEST_CASE("brick types: a brick type of the test's own shares the cache and the frame with voxel bricks") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 512;  // the size users see
    const gv::Camera cam = gvtest::camera(0.0f, 20.0f);  // the seam x = 0.5 faces the camera
    const gv::RenderOptions options = gvtest::quality();
    // Both storages: the sphere brick's words come back exactly from texels and from buffer words.
    for (const gv::BrickStorage storage : {gv::BrickStorage::Atlas, gv::BrickStorage::Buffer}) {
        CAPTURE(storage == gv::BrickStorage::Atlas ? "atlas" : "buffer");
        gv::Volume volume(splitTree(storage), std::make_shared<SplitSphereProducer>());
        gv::RenderTarget target(kSize, kSize);
        gv::FrameStats stats;
        const gv::Image image = gvtest::renderImage(volume, target, cam, options, &stats);
        REQUIRE(stats.converged);

        // Per pixel: what the CPU ray test says the pixel sees. Pixels within kBand of the
        // silhouette and hits within two leaf voxels of the seam x = 0.5 (where a ray may meet
        // either type) are not judged.
        const float seam = 2.0f / 256.0f;
        enum Seen { Miss, Voxels, Exact, Unjudged };
        std::vector<int> seen(size_t(kSize) * kSize);
        std::vector<glm::vec3> expected(seen.size());
        for (int row = 0; row < kSize; ++row)
            for (int x = 0; x < kSize; ++x) {
                const gvtest::PixelRay ray = gvtest::imagePixelRay(cam, kSize, kSize, x, row);
                const float t = sphereHit(ray);
                const size_t i = size_t(row) * kSize + x;
                if (t < 0.0f) {
                    seen[i] = Miss;
                    continue;
                }
                const glm::vec3 p = ray.origin + t * ray.dir;
                if (std::abs(p.x - 0.5f) < seam) {
                    seen[i] = Unjudged;
                    continue;
                }
                seen[i] = p.x >= 0.5f ? Exact : Voxels;
                const glm::vec3 n = glm::normalize(p - kCentre);
                const float lambert = std::max(glm::dot(n, glm::normalize(options.lightDirection)), 0.0f);
                expected[i] = kExactColour * (options.ambient + (1.0f - options.ambient) * lambert);
            }
        // The voxel type's silhouette is as soft as its level's trilinear filter: up to three pixels.
        constexpr int kBand = 3;
        int counts[4] = {0, 0, 0, 0}, wrong[4] = {0, 0, 0, 0}, worstExact = 0;
        for (int row = kBand; row + kBand < kSize; ++row)
            for (int x = kBand; x + kBand < kSize; ++x) {
                const size_t i = size_t(row) * kSize + x;
                bool interior = seen[i] != Unjudged;
                for (int dy = -kBand; dy <= kBand && interior; ++dy)
                    for (int dx = -kBand; dx <= kBand; ++dx)
                        interior = interior && (seen[i + dy * kSize + dx] == Miss) == (seen[i] == Miss);
                if (!interior) continue;
                const uint8_t* px = &image.rgba[i * 4];
                ++counts[seen[i]];
                if (seen[i] == Miss) {
                    wrong[Miss] += px[3] != 0;
                } else if (seen[i] == Voxels) {
                    // Opaque green: the voxel brick type, shaded by the default (unlit) shading.
                    wrong[Voxels] += !(px[3] >= 250 && px[1] > 150 && px[0] < 60);
                } else {
                    int d = std::abs(int(px[3]) - 255);
                    for (int c = 0; c < 3; ++c) {
                        const long want = std::lround(std::clamp(expected[i][c], 0.0f, 1.0f) * 255.0f);
                        d = std::max(d, std::abs(int(px[c]) - int(want)));
                    }
                    worstExact = std::max(worstExact, d);
                    wrong[Exact] += d > 2;
                }
            }
        MESSAGE("judged pixels: " << counts[Miss] << " misses, " << counts[Voxels] << " voxel, " << counts[Exact]
                << " exact; wrong: " << wrong[Miss] << ", " << wrong[Voxels] << ", " << wrong[Exact] << "; worst exact "
                << worstExact << "/255; " << stats.slotsUsed << " bricks in the cache");
        // Both types drew large parts of this one frame, from one cache.
        CHECK(counts[Voxels] > 3000);
        CHECK(counts[Exact] > 3000);
        CHECK(wrong[Miss] == 0);
        // The voxel half: its coverage is the sphere's (the silhouette band is not judged).
        CHECK(wrong[Voxels] * 100 <= counts[Voxels]);
        // The exact half: the CPU's ray test, pixel for pixel (lighting within float rounding).
        CHECK(wrong[Exact] * 1000 <= counts[Exact] * 5);
        CHECK(worstExact <= 8);
    }
}

TEST_CASE("brick types: a user's fragment shader marches the test's brick type like the library's renderer") {
    GV_REQUIRE_CONTEXT();
    // The embedding path: GV_CUSTOM_BRICK_MARCH before the include, the marcher after it.
    constexpr int kSize = 96;
    const gv::Camera cam = gvtest::camera(0.0f, 20.0f);
    gv::Volume volume(splitTree(gv::BrickStorage::Auto), std::make_shared<SplitSphereProducer>());
    gv::RenderTarget target(kSize, kSize);
    REQUIRE(volume.renderFrame(cam, target, gvtest::quality()).converged);
    gv::RenderOptions frozen;
    frozen.freezeCache = true;  // leaves the frame block holding this camera, feedback off
    volume.renderFrame(cam, target, frozen);
    const gv::Image compute = gv::readTexture(target.color);

    const std::string fragment = "#define GV_CUSTOM_BRICK_MARCH\n#include \"gv/camera.glsl\"\n" + sphereBrickMarcher() + R"(
layout(location = 0) out vec4 o_colour;
void main() {
    GvRay ray = gv_pixel_ray(gl_FragCoord.xy);
    o_colour = ray.tMin < ray.tMax ? gv_cone_march(ray).color : vec4(0.0);
}
)";
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    const gv::gl::Program program = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"), assembler.assembleText("split_sphere.frag", fragment, volume.glslDefines()));
    gvtest::FullScreenPass pass(kSize, kSize);
    volume.bindPools();
    pass.draw(program);
    const gv::Image drawn = pass.image();
    int red = 0;
    for (size_t i = 0; i < drawn.rgba.size(); i += 4) red += drawn.rgba[i] > 120 && drawn.rgba[i + 1] < 80;
    MESSAGE(red << " pixels of the exact type drawn by the fragment shader");
    CHECK(red > 500);
    CHECK(gv::compareImages(drawn, compute).maxAbs <= 2);
}

TEST_CASE("brick types: a hook that marches every brick as voxels draws what the default brick type draws") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 96;
    const gv::Camera cam = gvtest::camera(30.0f, 20.0f);
    const auto render = [&](bool hook) {
        gv::VolumeDesc d = gvtest::treeDesc(6);
        // Buffer bricks: in an atlas a brick's rounding depends on its slot, and which slot it
        // gets on which ray's request wins the race (1/255 at one pixel now and then).
        d.tree.brickStorage = gv::BrickStorage::Buffer;
        if (hook) {
            d.shading.hookGlsl = R"(
void gv_march_brick(inout GvMarchResult r, GvRay ray, inout float t, GvBrickSegment b, inout vec3 lastNormal) {
    gv_march_voxel_brick(r, ray, t, b, lastNormal);
}
)";
            d.shading.hookShades = false;
            d.shading.hookMarchesBricks = true;
        }
        gv::Volume volume(d, gvtest::gpuSphere());
        gv::RenderTarget target(kSize, kSize);
        gv::FrameStats stats;
        const gv::Image image = gvtest::renderImage(volume, target, cam, gvtest::quality(), &stats);
        CHECK(stats.converged);
        return image;
    };
    CHECK(gv::compareImages(render(true), render(false)).maxAbs == 0);

    gv::VolumeDesc noGlsl = gvtest::treeDesc(4);
    noGlsl.shading.hookMarchesBricks = true;
    noGlsl.shading.hookShades = false;
    CHECK_THROWS_WITH_AS(gv::Volume(noGlsl, gvtest::gpuSphere()), doctest::Contains("hookMarchesBricks"), gv::Error);
}
