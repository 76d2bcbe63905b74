// GigaSpace (gv::Space): node and brick types that are not voxels in an octree.
//   - The Menger sponge (examples/scenes/menger.*): one tile linked to itself and one voxel brick,
//     against an independent CPU ray test of the sponge at the rendered level, in doubles, from
//     the whole sponge down to zooms 24 levels deep; memory one tile and one brick throughout.
//   - A brick type defined entirely here (axis-aligned boxes, with its GPU producer): the
//     extension proof; against a brute-force CPU ray test of every box.
//   - Two brick types (the boxes and gv::sphereBrickType) in one cache and one frame.
//   - Spheres in bricks (19) against a brute-force CPU ray-sphere test of every sphere.
//   - Triangles in a BVH (18, node type Bvh, a CPU producer) against an independent CPU tracer
//     (Moller-Trumbore in doubles over every triangle); the leaves loaded against the leaves
//     rays reach before their hit.
#include <doctest/doctest.h>

#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"

#include "menger.hpp"
#include "sphere_field.hpp"
#include "triangle_meshes.hpp"

#include <gv/error.hpp>
#include <gv/hash.hpp>
#include <gv/layout.hpp>
#include <gv/space.hpp>
#include <gv/space_frame.hpp>
#include <gv/space_triangles.hpp>

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

constexpr int kSize = 256;

// The hits the renderer wrote: (t, id bits, level, 1) or (-1, 0, 0, 0) per pixel.
std::vector<glm::vec4> readHits(const gv::SpaceTarget& target) {
    std::vector<glm::vec4> hits(size_t(target.width()) * size_t(target.height()));
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    glGetTextureImage(target.hit.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(hits.size() * sizeof(glm::vec4)), hits.data());
    return hits;
}

// The ray of pixel (x, y), as render.comp makes it (its float frame, then doubles).
struct PixelRays {
    glm::dvec3 eye, forward, right, up;
    double tanX, tanY;
    PixelRays(const gv::SpaceCamera& c, int width, int height) : eye(c.eye) {
        const glm::dvec3 f = glm::normalize(c.target - c.eye);
        const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
        forward = glm::dvec3(glm::vec3(f));
        right = glm::dvec3(glm::vec3(r));
        up = glm::dvec3(glm::vec3(glm::cross(r, f)));
        tanY = double(float(std::tan(glm::radians(c.fovYDegrees) * 0.5)));
        tanX = double(float(std::tan(glm::radians(c.fovYDegrees) * 0.5) * double(width) / double(height)));
        w = width;
        h = height;
    }
    glm::dvec3 dir(int x, int y) const {
        const double nx = (x + 0.5) / w * 2.0 - 1.0, ny = (y + 0.5) / h * 2.0 - 1.0;
        return glm::normalize(forward + nx * tanX * right + ny * tanY * up);
    }
    int w, h;
};

// Entry and exit of a ray with a box (exit < entry: missed).
glm::dvec2 boxSpan(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi) {
    double t0 = -1e300, t1 = 1e300;
    for (int i = 0; i < 3; ++i) {
        if (d[i] == 0.0) {
            if (o[i] < lo[i] || o[i] > hi[i]) return {1.0, -1.0};
            continue;
        }
        double a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
    }
    return {t0, t1};
}

// The independent reference: the first t where the ray enters the Menger sponge of `level`
// (cubes of side 3^-level), -1 for none. Children are disjoint boxes, so visiting them in order
// of entry and returning the first hit gives the nearest.
double mengerHit(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& boxMin, double side, uint32_t depth,
                 uint32_t level) {
    const glm::dvec2 span = boxSpan(o, d, boxMin, boxMin + glm::dvec3(side));
    if (span.x > span.y || span.y < 0.0) return -1.0;
    if (depth == level) return std::max(span.x, 0.0);
    std::array<std::pair<double, int>, 20> order;
    int n = 0;
    const double s = side / 3.0;
    for (int c = 0; c < 27; ++c) {
        const int x = c % 3, y = (c / 3) % 3, z = c / 9;
        if (!gvexample::mengerChildSolid(uint32_t(x), uint32_t(y), uint32_t(z))) continue;
        const glm::dvec3 m = boxMin + glm::dvec3(x, y, z) * s;
        const glm::dvec2 cs = boxSpan(o, d, m, m + glm::dvec3(s));
        if (cs.x <= cs.y && cs.y >= 0.0) order[size_t(n++)] = {cs.x, c};
    }
    std::sort(order.begin(), order.begin() + n);
    for (int i = 0; i < n; ++i) {
        const int c = order[size_t(i)].second;
        const double t = mengerHit(o, d, boxMin + glm::dvec3(c % 3, (c / 3) % 3, c / 9) * s, s, depth + 1, level);
        if (t >= 0.0) return t;
    }
    return -1.0;
}

struct Agreement {
    size_t pixels = 0, silhouette = 0, depth = 0, hits = 0;
    double silhouetteShare() const { return double(silhouette) / double(pixels); }
    double depthShare() const { return hits ? double(depth) / double(hits) : 1.0; }
};

// The sponge rendered with every node at `maxDepth` (a large LOD bias: the rendered set is the
// sponge of level maxDepth + 2, what the bricks hold two levels below their node).
Agreement mengerAgreement(uint32_t zoom, uint32_t maxDepth, gv::SpaceFrameStats& stats, const std::string& name) {
    gv::Space space(gvexample::mengerSpaceDesc(maxDepth), nullptr);
    gvexample::buildMenger(space);
    gv::SpaceTarget target(kSize, kSize);
    const gv::SpaceCamera camera = gvexample::mengerCornerCamera(zoom);
    gv::SpaceRenderOptions options;
    options.lodBias = 64.0f;
    stats = space.renderFrame(camera, target, options);
    const std::vector<glm::vec4> hits = readHits(target);
    const PixelRays rays(camera, kSize, kSize);
    const double scale = std::pow(3.0, -double(zoom));
    Agreement a;
    gv::Image diff(kSize, kSize);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const glm::vec4 h = hits[size_t(y) * kSize + size_t(x)];
            const double ref = mengerHit(rays.eye, rays.dir(x, y), glm::dvec3(0.0), 1.0, 0, maxDepth + 2);
            const bool gpuHit = h.x >= 0.0f, refHit = ref >= 0.0;
            ++a.pixels;
            bool same = gpuHit == refHit;
            if (same) ++a.silhouette;
            if (gpuHit && refHit) {
                ++a.hits;
                // Depth within a hundredth of the view's scale (the sponge's cubes at the
                // rendered level are 3^-(zoom + 2) times the view, a tenth of it).
                if (std::abs(double(h.x) - ref) <= 0.01 * scale) ++a.depth;
                else same = false;
            }
            uint8_t* px = diff.pixel(x, kSize - 1 - y);  // GL rows bottom up, PNG rows top down
            px[0] = same ? (gpuHit ? 90 : 0) : 255;
            px[1] = px[2] = same ? (gpuHit ? 90 : 0) : 40;
            px[3] = 255;
        }
    if (a.silhouette != a.pixels || a.depth != a.hits) gv::writePng(gvtest::outputPath(name + ".disagreement.png"), diff);
    return a;
}

} // namespace

TEST_CASE("space: the Menger sponge agrees with a CPU ray test of the sponge at the rendered level, from level 2 to 24") {
    GV_REQUIRE_CONTEXT();
    // (zoom, maxDepth): the whole sponge at level 2 (the sponge of level 4), then the corner
    // 3^-zoom times closer with nodes at that level.
    for (const auto& [zoom, depth] : {std::pair<uint32_t, uint32_t>{0, 2}, {5, 5}, {12, 12}, {20, 20}, {24, 24}}) {
        CAPTURE(zoom);
        gv::SpaceFrameStats stats;
        const Agreement a = mengerAgreement(zoom, depth, stats, "space-menger-" + std::to_string(zoom));
        MESSAGE("zoom " << zoom << ": silhouette " << a.silhouetteShare() * 100.0 << " %, depth " << a.depthShare() * 100.0
                        << " % of " << a.hits << " hits");
        CHECK(a.silhouetteShare() >= 0.99);
        CHECK(a.depthShare() >= 0.99);
        CHECK(a.hits > size_t(kSize * kSize / 8));  // the view shows the sponge
        // One tile and one brick, pinned, at every depth; nothing requested or produced.
        CHECK(stats.tilesUsed == 1);
        CHECK(stats.slotsUsed == 1);
        CHECK(stats.tilesPinned == 1);
        CHECK(stats.slotsPinned == 1);
        CHECK(stats.requests == 0);
        CHECK(stats.converged);
    }
}

TEST_CASE("space: the deepest Menger level that renders correctly is 26 (double precision ends it)") {
    GV_REQUIRE_CONTEXT();
    // Why it ends: a double's spacing near the corner (1, 1, 1) is 2^-52 = 2.2e-16, 3^-32.8. At
    // zoom 27 the view is 3^-27 = 1.3e-13 wide, some 600 spacings over 256 pixels: the eye, the
    // node boxes and the hit points round to about two spacings a pixel, and the depths of hits
    // stop agreeing with the reference to a hundredth of the view (silhouettes still do).
    uint32_t deepestCorrect = 24;  // the case above
    for (uint32_t zoom = 25; zoom <= 28; ++zoom) {
        gv::SpaceFrameStats stats;
        const Agreement a = mengerAgreement(zoom, zoom, stats, "space-menger-" + std::to_string(zoom));
        const bool correct = a.silhouetteShare() >= 0.99 && a.depthShare() >= 0.99;
        MESSAGE("zoom " << zoom << ": silhouette " << a.silhouetteShare() * 100.0 << " %, depth " << a.depthShare() * 100.0
                        << " %" << std::string(correct ? "" : " (below 99 %)"));
        if (correct && deepestCorrect + 1 == zoom) deepestCorrect = zoom;
    }
    MESSAGE("deepest correct level: " << deepestCorrect);
    CHECK(deepestCorrect == 26);
}

// ---- the extension proof: a brick type of axis-aligned boxes, defined here alone ------------------

namespace {

// Each leaf (level 3 of an octree) holds one box at most; the CPU computes the same boxes for the
// reference with this function, the GPU with its GLSL twin below.
constexpr uint32_t kBoxLeafLevel = 3, kBoxGrid = 8;

// Box of cell c (leaf index), in the cell's own frame [0,1]^3: present when the hash says so.
bool cellBox(const glm::uvec3& c, glm::vec3& lo, glm::vec3& hi) {
    const uint32_t h = gv::gv_hash(c.x + kBoxGrid * (c.y + kBoxGrid * c.z));
    if ((h & 3u) == 0u) return false;  // a quarter of the cells are empty
    const float a = 0.1f + 0.3f * float((h >> 8) & 0xFFu) / 255.0f, b = 0.6f + 0.3f * float((h >> 16) & 0xFFu) / 255.0f;
    lo = glm::vec3(a, 0.15f, 1.0f - b);
    hi = glm::vec3(b, 0.85f, 1.0f - a);
    return true;
}

const char* kBoxBrickGlsl = R"(
// Brick type "boxes": word 0 = 1 when a box is there, words 1..6 its min and max corners in the
// node's own frame.
bool gv_brick_march_boxes(GvBrickRay ray, uint base, inout GvSpaceHit hit) {
    if (gv_space_bricks[base] == 0u) return false;
    vec3 lo = vec3(gv_space_brick_float(base + 1u), gv_space_brick_float(base + 2u), gv_space_brick_float(base + 3u));
    vec3 hi = vec3(gv_space_brick_float(base + 4u), gv_space_brick_float(base + 5u), gv_space_brick_float(base + 6u));
    vec3 inv = 1.0 / mix(ray.dir, vec3(1e-30), equal(ray.dir, vec3(0.0)));
    vec3 t1 = (lo - ray.origin) * inv, t2 = (hi - ray.origin) * inv;
    vec3 tn = min(t1, t2), tf = max(t1, t2);
    float s0 = max(max(tn.x, tn.y), tn.z), s1 = min(min(tf.x, tf.y), tf.z);
    if (s0 > s1 || s1 < 0.0 || s0 > ray.tExit - ray.tEnter) return false;
    s0 = max(s0, 0.0);
    hit.t = ray.tEnter + s0;
    int axis = tn.x > tn.y ? (tn.x > tn.z ? 0 : 2) : (tn.y > tn.z ? 1 : 2);
    vec3 n = vec3(0.0);
    n[axis] = ray.dir[axis] > 0.0 ? -1.0 : 1.0;
    hit.normal = n;
    hit.color = vec3(0.3, 0.6, 0.9);
    hit.id = gv_space_bricks[base + 7u];
    return true;
}
)";

// The box of a leaf's brick, written by both test producers below.
const char* kBoxWriterGlsl = R"(
#include "gv/hash.glsl"  // gv_hash, the CPU reference's too (gv/hash.hpp)
uint gv_test_cell_id(vec3 boxMin) {
    uvec3 c = uvec3(round(boxMin * 8.0));
    return c.x + 8u * (c.y + 8u * c.z);
}
void gv_test_write_box(uint base, uint id) {
    uint h = gv_hash(id);
    float a = 0.1 + 0.3 * float((h >> 8) & 0xFFu) / 255.0, b = 0.6 + 0.3 * float((h >> 16) & 0xFFu) / 255.0;
    gv_space_bricks[base] = 1u;
    gv_space_bricks[base + 1u] = floatBitsToUint(a);
    gv_space_bricks[base + 2u] = floatBitsToUint(0.15);
    gv_space_bricks[base + 3u] = floatBitsToUint(1.0 - b);
    gv_space_bricks[base + 4u] = floatBitsToUint(b);
    gv_space_bricks[base + 5u] = floatBitsToUint(0.85);
    gv_space_bricks[base + 6u] = floatBitsToUint(1.0 - a);
    gv_space_bricks[base + 7u] = id;
}
)";

const char* kBoxProducerGlsl = R"(
uint gv_space_produce_node(vec3 boxMin, float boxSize, uint level) {
    if (level < 3u) return GV_ANSWER_DATA | GV_SPACE_ANSWER_NO_BRICK;
    if ((gv_hash(gv_test_cell_id(boxMin)) & 3u) == 0u) return GV_ANSWER_EMPTY;
    return GV_ANSWER_DATA | GV_ANSWER_TERMINAL_FLAG;  // brick type 0
}
void gv_space_produce_brick(vec3 boxMin, float boxSize, uint level, uint type, uint base) {
    gv_test_write_box(base, gv_test_cell_id(boxMin));
}
)";

// A GPU producer of this file: its name and GLSL.
class TestGpuProducer : public gv::SpaceGpuProducer {
public:
    TestGpuProducer(std::string name, std::string glsl) : name_(std::move(name)), glsl_(std::move(glsl)) {}
    std::string name() const override { return name_; }
    std::string glsl() const override { return glsl_; }

private:
    std::string name_, glsl_;
};

// The boxes' space (an octree to their leaf level, bricks of 8 words) and the view of it.
gv::SpaceDesc boxSpaceDesc(std::vector<gv::BrickType> types) {
    gv::SpaceDesc desc;
    desc.maxDepth = kBoxLeafLevel;
    desc.brickWords = 8;
    desc.brickTypes = std::move(types);
    return desc;
}

gv::SpaceCamera boxCamera() {
    gv::SpaceCamera camera;
    camera.eye = glm::dvec3(1.7, 1.4, 2.1);
    camera.target = glm::dvec3(0.5);
    return camera;
}

} // namespace

TEST_CASE("space: a brick type defined in a test file alone (boxes) renders and agrees with a brute-force CPU ray test") {
    GV_REQUIRE_CONTEXT();
    gv::Space space(boxSpaceDesc({{"boxes", 8, kBoxBrickGlsl}}),
                    std::make_shared<TestGpuProducer>("test boxes", std::string(kBoxWriterGlsl) + kBoxProducerGlsl));
    gv::SpaceTarget target(kSize, kSize);
    const gv::SpaceCamera camera = boxCamera();
    const gv::SpaceFrameStats stats = space.renderFrame(camera, target);
    CHECK(stats.converged);
    const std::vector<glm::vec4> hits = readHits(target);
    const PixelRays rays(camera, kSize, kSize);
    size_t agree = 0, hitPixels = 0;
    std::vector<uint8_t> cellSeen(kBoxGrid * kBoxGrid * kBoxGrid, 0);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const glm::dvec3 d = rays.dir(x, y);
            double best = 1e300;
            uint32_t bestId = 0;
            for (uint32_t id = 0; id < kBoxGrid * kBoxGrid * kBoxGrid; ++id) {  // every box, brute force
                const glm::uvec3 c(id % kBoxGrid, (id / kBoxGrid) % kBoxGrid, id / (kBoxGrid * kBoxGrid));
                glm::vec3 lo, hi;
                if (!cellBox(c, lo, hi)) continue;
                const glm::dvec3 m = glm::dvec3(c) / double(kBoxGrid);
                const glm::dvec2 s = boxSpan(rays.eye, d, m + glm::dvec3(lo) / double(kBoxGrid), m + glm::dvec3(hi) / double(kBoxGrid));
                if (s.x <= s.y && s.y >= 0.0 && s.x < best) {
                    best = std::max(s.x, 0.0);
                    bestId = id;
                }
            }
            const glm::vec4 h = hits[size_t(y) * kSize + size_t(x)];
            const bool refHit = best < 1e300, gpuHit = h.x >= 0.0f;
            uint32_t gpuId;
            std::memcpy(&gpuId, &h.y, 4);
            if (gpuHit) {
                ++hitPixels;
                cellSeen[gpuId % cellSeen.size()] = 1;
            }
            if (refHit == gpuHit && (!refHit || (gpuId == bestId && std::abs(double(h.x) - best) < 1e-3))) ++agree;
        }
    const double share = double(agree) / double(kSize * kSize);
    MESSAGE("boxes: " << share * 100.0 << " % of pixels agree (hit, id and depth), " << hitPixels << " hit; "
                      << stats.rounds << " rounds, " << stats.loads << " bricks loaded");
    CHECK(share >= 0.995);
    CHECK(hitPixels > size_t(kSize * kSize / 8));
    // Only bricks of leaves rays reach are loaded: not more than the boxes seen (plus those
    // whose box a ray passed by within the leaf).
    size_t seen = 0;
    for (uint8_t s : cellSeen) seen += s;
    CHECK(stats.loads <= uint64_t(seen) * 2);
    CHECK(stats.loads < 384);  // of 512 cells, 384 hold a box on average; hidden ones cost nothing
}

namespace {

// Two brick types in one cache and one frame: the cells whose hash has bit 24 set hold a sphere
// brick (gv::sphereBrickType(1), node-local centre (0.5, 0.5, 0.5) and a radius from the hash),
// the others the boxes above. The producer answers each leaf with its type.
bool cellIsSphere(uint32_t h) { return ((h >> 24) & 1u) != 0u; }
float cellSphereRadius(uint32_t h) { return 0.2f + 0.25f * float((h >> 8) & 0xFFu) / 255.0f; }

const char* kMixedProducerGlsl = R"(
uint gv_space_produce_node(vec3 boxMin, float boxSize, uint level) {
    if (level < 3u) return GV_ANSWER_DATA | GV_SPACE_ANSWER_NO_BRICK;
    uint h = gv_hash(gv_test_cell_id(boxMin));
    if ((h & 3u) == 0u) return GV_ANSWER_EMPTY;
    uint type = ((h >> 24) & 1u) != 0u ? 1u : 0u;  // 1: spheres, 0: boxes
    return GV_ANSWER_DATA | GV_ANSWER_TERMINAL_FLAG | (type << GV_SPACE_ANSWER_TYPE_SHIFT);
}
void gv_space_produce_brick(vec3 boxMin, float boxSize, uint level, uint type, uint base) {
    uint id = gv_test_cell_id(boxMin);
    if (type == 0u) {
        gv_test_write_box(base, id);
        return;
    }
    gv_space_bricks[base] = 1u;  // gv::sphereBrickType(1): one sphere, node-local
    gv_space_bricks[base + 1u] = floatBitsToUint(0.5);
    gv_space_bricks[base + 2u] = floatBitsToUint(0.5);
    gv_space_bricks[base + 3u] = floatBitsToUint(0.5);
    gv_space_bricks[base + 4u] = floatBitsToUint(0.2 + 0.25 * float((gv_hash(id) >> 8) & 0xFFu) / 255.0);
    gv_space_bricks[base + 5u] = 0xFF3060E0u;
    gv_space_bricks[base + 6u] = id;
}
)";

} // namespace

TEST_CASE("space: two brick types share one cache in one frame (boxes and spheres) and agree with a brute-force CPU ray test") {
    GV_REQUIRE_CONTEXT();
    gv::Space space(boxSpaceDesc({{"boxes", 8, kBoxBrickGlsl}, gv::sphereBrickType(1)}),
                    std::make_shared<TestGpuProducer>("test boxes and spheres", std::string(kBoxWriterGlsl) + kMixedProducerGlsl));
    gv::SpaceTarget target(kSize, kSize);
    const gv::SpaceCamera camera = boxCamera();
    const gv::SpaceFrameStats stats = space.renderFrame(camera, target);
    CHECK(stats.converged);
    const std::vector<glm::vec4> hits = readHits(target);
    const PixelRays rays(camera, kSize, kSize);
    size_t agree = 0, boxPixels = 0, spherePixels = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const glm::dvec3 d = rays.dir(x, y);
            double best = 1e300;
            uint32_t bestId = 0;
            bool bestSphere = false;
            for (uint32_t id = 0; id < kBoxGrid * kBoxGrid * kBoxGrid; ++id) {  // every cell, brute force
                const glm::uvec3 c(id % kBoxGrid, (id / kBoxGrid) % kBoxGrid, id / (kBoxGrid * kBoxGrid));
                const uint32_t h = gv::gv_hash(id);
                if ((h & 3u) == 0u) continue;
                const glm::dvec3 m = glm::dvec3(c) / double(kBoxGrid);
                double t = -1.0;
                if (cellIsSphere(h)) {
                    const glm::dvec3 centre = m + glm::dvec3(0.5 / kBoxGrid);
                    const double r = double(cellSphereRadius(h)) / kBoxGrid;
                    const glm::dvec3 oc = rays.eye - centre;
                    const double b = glm::dot(d, oc), disc = b * b - (glm::dot(oc, oc) - r * r);
                    if (disc >= 0.0) t = -b - std::sqrt(disc);
                } else {
                    glm::vec3 lo(0.0f), hi(0.0f);
                    cellBox(c, lo, hi);
                    const glm::dvec2 sp = boxSpan(rays.eye, d, m + glm::dvec3(lo) / double(kBoxGrid), m + glm::dvec3(hi) / double(kBoxGrid));
                    if (sp.x <= sp.y && sp.y >= 0.0) t = std::max(sp.x, 0.0);
                }
                if (t >= 0.0 && t < best) {
                    best = t;
                    bestId = id;
                    bestSphere = cellIsSphere(h);
                }
            }
            const glm::vec4 h = hits[size_t(y) * kSize + size_t(x)];
            const bool refHit = best < 1e300, gpuHit = h.x >= 0.0f;
            uint32_t gpuId;
            std::memcpy(&gpuId, &h.y, 4);
            if (refHit == gpuHit && (!refHit || (gpuId == bestId && std::abs(double(h.x) - best) < 1e-3))) {
                ++agree;
                if (refHit) ++(bestSphere ? spherePixels : boxPixels);
            }
        }
    const double share = double(agree) / double(kSize * kSize);
    MESSAGE("boxes and spheres: " << share * 100.0 << " % of pixels agree; " << boxPixels << " box and " << spherePixels
                                  << " sphere pixels; " << stats.loads << " bricks loaded");
    CHECK(share >= 0.995);
    CHECK(boxPixels > size_t(kSize * kSize / 20));
    CHECK(spherePixels > size_t(kSize * kSize / 20));
}

namespace {

// Translucent matter: a fog ball of 64^3 voxels (an octree to level 3, 8^3 fog voxels a leaf),
// each voxel whose centre is inside the ball of radius 0.35 holding a colour of its position
// and an opacity of 0.15 a voxel side. The CPU reference walks the same 64^3 grid in doubles.
constexpr int kFogGrid = 64;

bool fogVoxel(const glm::ivec3& g, glm::vec4& v) {
    const glm::vec3 c = (glm::vec3(g) + 0.5f) / float(kFogGrid) - 0.5f;  // exact: multiples of 1/128
    if (glm::dot(c, c) > 0.1225f) return false;
    v = glm::vec4(float(g.x) / 63.0f, float(g.y) / 63.0f, 0.6f, 0.15f);
    // The GPU stores packUnorm4x8 of it: the same rounding here.
    for (int i = 0; i < 4; ++i) v[i] = std::round(glm::clamp(v[i], 0.0f, 1.0f) * 255.0f) / 255.0f;
    return true;
}

const char* kFogProducerGlsl = R"(
uint gv_space_produce_node(vec3 boxMin, float boxSize, uint level) {
    vec3 nearest = clamp(vec3(0.5), boxMin, boxMin + boxSize);
    if (distance(nearest, vec3(0.5)) > 0.36) return GV_ANSWER_EMPTY;
    if (level < 3u) return GV_ANSWER_DATA | GV_SPACE_ANSWER_NO_BRICK;
    return GV_ANSWER_DATA | GV_ANSWER_TERMINAL_FLAG;  // brick type 0: fog
}
void gv_space_produce_brick(vec3 boxMin, float boxSize, uint level, uint type, uint base) {
    ivec3 leaf = ivec3(round(boxMin * 8.0));
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                ivec3 g = leaf * 8 + ivec3(x, y, z);
                vec3 c = (vec3(g) + 0.5) / 64.0 - 0.5;
                uint word = 0u;
                if (dot(c, c) <= 0.1225) word = packUnorm4x8(vec4(float(g.x) / 63.0, float(g.y) / 63.0, 0.6, 0.15));
                gv_space_bricks[base + uint(x + 8 * (y + 8 * z))] = word;
            }
}
)";

// Front-to-back compositing along one ray through the 64^3 grid (Amanatides-Woo in doubles).
glm::dvec4 traceFog(const glm::dvec3& o, const glm::dvec3& d) {
    const glm::dvec2 span = boxSpan(o, d, glm::dvec3(0.0), glm::dvec3(1.0));
    glm::dvec4 accum(0.0);
    if (span.x > span.y || span.y < 0.0) return accum;
    double t = std::max(span.x, 0.0);
    const glm::dvec3 p = (o + t * d) * double(kFogGrid);
    glm::ivec3 cell = glm::clamp(glm::ivec3(glm::floor(p)), glm::ivec3(0), glm::ivec3(kFogGrid - 1));
    glm::ivec3 step;
    glm::dvec3 next, delta;
    for (int i = 0; i < 3; ++i) {
        step[i] = d[i] >= 0.0 ? 1 : -1;
        const double dd = d[i] == 0.0 ? 1e-300 : d[i];
        next[i] = ((double(cell[i] + (step[i] > 0 ? 1 : 0)) / kFogGrid) - o[i]) / dd;
        delta[i] = std::abs(1.0 / (dd * kFogGrid));
    }
    while (t < span.y) {
        const int axis = next.x < next.y ? (next.x < next.z ? 0 : 2) : (next.y < next.z ? 1 : 2);
        const double tOut = std::min(next[axis], span.y);
        glm::vec4 v;
        if (fogVoxel(cell, v)) {
            const double alpha = 1.0 - std::pow(1.0 - double(v.a), (tOut - t) * kFogGrid);
            accum += (1.0 - accum.a) * glm::dvec4(glm::dvec3(v) * alpha, alpha);
            if (accum.a >= 0.995) break;
        }
        t = tOut;
        cell[axis] += step[axis];
        if (cell[axis] < 0 || cell[axis] >= kFogGrid) break;
        next[axis] += delta[axis];
    }
    return accum;
}

} // namespace

TEST_CASE("space: translucent bricks (fog) composite front to back and agree with a CPU walk of the same voxels") {
    GV_REQUIRE_CONTEXT();
    gv::SpaceDesc desc;
    desc.maxDepth = 3;
    desc.brickWords = 512;
    desc.brickTypes = {gv::fogBrickType(8)};
    gv::Space space(desc, std::make_shared<TestGpuProducer>("test fog ball", kFogProducerGlsl));
    gv::SpaceTarget target(kSize, kSize);
    gv::SpaceCamera camera;
    camera.eye = glm::dvec3(1.5, 1.2, 2.2);
    camera.target = glm::dvec3(0.5);
    camera.fovYDegrees = 35.0;
    const gv::SpaceFrameStats stats = space.renderFrame(camera, target);
    CHECK(stats.converged);
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    const gv::Image image = gv::readTexture(target.color);
    const PixelRays rays(camera, kSize, kSize);
    size_t close = 0, covered = 0, opaque = 0;
    int worst = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const glm::dvec4 ref = traceFog(rays.eye, rays.dir(x, y));
            const uint8_t* px = image.pixel(x, kSize - 1 - y);  // readTexture: rows top down
            int diff = 0;
            for (int c = 0; c < 4; ++c) diff = std::max(diff, std::abs(int(px[c]) - int(std::lround(ref[c] * 255.0))));
            worst = std::max(worst, diff);
            close += diff <= 2 ? 1 : 0;
            covered += ref.a > 0.01 ? 1 : 0;
            opaque += ref.a >= 0.995 ? 1 : 0;
        }
    const double share = double(close) / double(kSize * kSize);
    MESSAGE("fog: " << share * 100.0 << " % of pixels within 2/255 of the CPU walk (worst " << worst << "/255); " << covered
                    << " pixels see fog, " << opaque << " through to opacity; " << stats.loads << " bricks");
    CHECK(share >= 0.999);
    CHECK(worst <= 8);
    CHECK(covered > size_t(kSize * kSize / 8));
    CHECK(opaque > 0);  // some rays saturate and stop early
}

TEST_CASE("space: 1 M spheres in bricks agree with a brute-force CPU ray-sphere test of every sphere at 256^2") {
    GV_REQUIRE_CONTEXT();
    gvexample::SphereField field;
    field.grid = 256;
    field.probability = 0.6f;
    gv::Space space(gvexample::sphereFieldSpaceDesc(field, kSize, kSize), std::make_shared<gvexample::SphereFieldProducer>(field));
    gv::SpaceTarget target(kSize, kSize);
    const gv::SpaceCamera camera = gvexample::sphereFieldCamera();
    const gv::SpaceFrameStats stats = space.renderFrame(camera, target);
    CHECK(stats.converged);
    CHECK(stats.starved == 0);
    const std::vector<glm::vec4> hits = readHits(target);

    // Every sphere of the field, splatted over the pixels of its screen bounds and tested there.
    const PixelRays rays(camera, kSize, kSize);
    std::vector<double> refT(size_t(kSize) * kSize, 1e300);
    std::vector<uint32_t> refId(refT.size(), 0);
    uint64_t spheres = 0;
    for (uint32_t z = 0; z < field.grid; ++z)
        for (uint32_t y = uint32_t(0.35 * field.grid); y < uint32_t(0.65 * field.grid); ++y)
            for (uint32_t x = 0; x < field.grid; ++x) {
                glm::vec3 c;
                float r;
                uint32_t color;
                if (!gvexample::fieldSphere(field, glm::uvec3(x, y, z), c, r, color)) continue;
                ++spheres;
                const glm::dvec3 v = glm::dvec3(c) - rays.eye;
                const double depth = glm::dot(v, rays.forward);
                if (depth <= double(r)) continue;
                const double px = (glm::dot(v, rays.right) / (depth * rays.tanX) + 1.0) * 0.5 * kSize;
                const double py = (glm::dot(v, rays.up) / (depth * rays.tanY) + 1.0) * 0.5 * kSize;
                const double pr = 1.5 * double(r) / (depth * rays.tanY) * 0.5 * kSize + 2.0;
                for (int j = std::max(0, int(py - pr)); j <= std::min(kSize - 1, int(py + pr)); ++j)
                    for (int i = std::max(0, int(px - pr)); i <= std::min(kSize - 1, int(px + pr)); ++i) {
                        const glm::dvec3 d = rays.dir(i, j);
                        const double b = glm::dot(d, -v), disc = b * b - (glm::dot(v, v) - double(r) * r);
                        if (disc < 0.0) continue;
                        const double t = -b - std::sqrt(disc);
                        const size_t at = size_t(j) * kSize + size_t(i);
                        if (t > 0.0 && t < refT[at]) {
                            refT[at] = t;
                            refId[at] = x + field.grid * (y + field.grid * z);
                        }
                    }
            }
    size_t agree = 0, hitPixels = 0;
    for (size_t at = 0; at < refT.size(); ++at) {
        const glm::vec4 h = hits[at];
        uint32_t gpuId;
        std::memcpy(&gpuId, &h.y, 4);
        const bool refHit = refT[at] < 1e300, gpuHit = h.x >= 0.0f;
        hitPixels += gpuHit ? 1 : 0;
        if (refHit == gpuHit && (!refHit || gpuId == refId[at])) ++agree;
    }
    const double share = double(agree) / double(refT.size());
    MESSAGE("spheres: " << spheres << " in the field, " << share * 100.0 << " % of pixels agree (hit and sphere id), "
                        << hitPixels << " hit; " << stats.rounds << " rounds, " << stats.loads << " bricks, "
                        << stats.subdivisions << " subdivisions");
    CHECK(spheres >= 1000000);
    CHECK(share >= 0.995);
    CHECK(hitPixels > size_t(kSize * kSize / 4));
    // Only the leaves rays reach are produced: far fewer bricks than leaves holding spheres.
    CHECK(stats.loads < spheres / 8);
}

namespace {

// A TriangleBvhProducer that writes down which leaves it was asked for, and fails on demand:
// with failChildren, produceChildren of the root answers a box outside the unit cube; with
// failBricks, the fifth produceBrick call throws.
class TestBvhProducer final : public gv::SpaceCpuProducer {
public:
    explicit TestBvhProducer(std::shared_ptr<const gv::TriangleBvh> bvh) : inner_(std::move(bvh)) {}
    std::string name() const override { return "test triangle BVH"; }
    gv::SpaceChild root() const override { return inner_.root(); }
    void produceChildren(const gv::SpaceNodeInfo& parent, gv::SpaceChild* children) const override {
        inner_.produceChildren(parent, children);
        if (failChildren && parent.key == 0) children[0].boxMax.x = 1.5f;
    }
    void produceBrick(const gv::SpaceNodeInfo& node, uint32_t type, uint32_t* words) const override {
        if (failBricks && ++bricksAsked == 5) throw std::runtime_error("the disk is gone");
        loaded.insert(uint32_t(node.key));
        inner_.produceBrick(node, type, words);
    }
    mutable std::set<uint32_t> loaded;
    bool failChildren = false, failBricks = false;
    mutable int bricksAsked = 0;

private:
    gv::TriangleBvhProducer inner_;
};

// The independent reference: Moller-Trumbore in doubles, two-sided; t of the hit or -1.
double triangleHit(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (det == 0.0) return -1.0;
    const double inv = 1.0 / det;
    const glm::dvec3 s = o - a;
    const double u = glm::dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) return -1.0;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) * inv;
    if (v < 0.0 || u + v > 1.0) return -1.0;
    const double t = glm::dot(e2, q) * inv;
    return t > 0.0 ? t : -1.0;
}

struct TriangleReference {
    std::vector<double> t;       // per pixel, 1e300 = no hit
    std::vector<uint32_t> id;
};

// Every triangle splatted over the pixels of its screen bounds (the whole mesh lies in front of
// the eye) and tested there.
TriangleReference traceTriangles(const gv::TriangleMesh& mesh, const PixelRays& rays) {
    TriangleReference ref;
    ref.t.assign(size_t(rays.w) * size_t(rays.h), 1e300);
    ref.id.assign(ref.t.size(), 0u);
    for (size_t tri = 0; tri < mesh.triangles.size(); ++tri) {
        glm::dvec3 v[3];
        double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
        for (int k = 0; k < 3; ++k) {
            v[k] = glm::dvec3(mesh.positions[mesh.triangles[tri][k]]);
            const glm::dvec3 r = v[k] - rays.eye;
            const double depth = glm::dot(r, rays.forward);
            REQUIRE(depth > 0.0);
            const double px = (glm::dot(r, rays.right) / (depth * rays.tanX) + 1.0) * 0.5 * rays.w;
            const double py = (glm::dot(r, rays.up) / (depth * rays.tanY) + 1.0) * 0.5 * rays.h;
            x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
        }
        for (int j = std::max(0, int(y0) - 1); j <= std::min(rays.h - 1, int(y1) + 1); ++j)
            for (int i = std::max(0, int(x0) - 1); i <= std::min(rays.w - 1, int(x1) + 1); ++i) {
                const double t = triangleHit(rays.eye, rays.dir(i, j), v[0], v[1], v[2]);
                const size_t at = size_t(j) * size_t(rays.w) + size_t(i);
                if (t > 0.0 && t < ref.t[at]) {
                    ref.t[at] = t;
                    ref.id[at] = uint32_t(tri);
                }
            }
    }
    return ref;
}

gvexample::TriangleScene smallTriangleScene() {
    gvexample::TriangleScene scene;
    scene.knotSegments = 192;
    scene.knotSides = 12;
    scene.terrainCells = 48;
    return scene;
}

} // namespace

TEST_CASE("space: triangles in a BVH agree with an independent CPU tracer and only leaves rays reach are loaded") {
    GV_REQUIRE_CONTEXT();
    auto bvh = std::make_shared<gv::TriangleBvh>(gvexample::triangleSceneMesh(smallTriangleScene()), 8, 8);
    auto producer = std::make_shared<TestBvhProducer>(bvh);
    gv::Space space(gv::triangleSpaceDesc(*bvh), producer);
    gv::SpaceTarget target(kSize, kSize);
    const gv::SpaceCamera camera = gvexample::triangleSceneCamera();
    const gv::SpaceFrameStats stats = space.renderFrame(camera, target);
    CHECK(stats.converged);
    CHECK(stats.starved == 0);
    const std::vector<glm::vec4> hits = readHits(target);
    const PixelRays rays(camera, kSize, kSize);
    const TriangleReference ref = traceTriangles(bvh->mesh(), rays);

    // Per pixel: the same hit or miss, the same triangle, the same depth.
    size_t agree = 0, hitPixels = 0, cracks = 0;
    auto gpuHitAt = [&](int x, int y) { return hits[size_t(y) * kSize + size_t(x)].x >= 0.0f; };
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t at = size_t(y) * kSize + size_t(x);
            const glm::vec4 h = hits[at];
            uint32_t gpuId;
            std::memcpy(&gpuId, &h.y, 4);
            const bool refHit = ref.t[at] < 1e300, gpuHit = h.x >= 0.0f;
            hitPixels += gpuHit ? 1 : 0;
            if (refHit == gpuHit && (!refHit || (gpuId == ref.id[at] && std::abs(double(h.x) - ref.t[at]) <= 1e-4 * ref.t[at])))
                ++agree;
            // A crack: a miss inside the surface (every neighbour hit).
            if (refHit && !gpuHit && x > 0 && y > 0 && x + 1 < kSize && y + 1 < kSize && gpuHitAt(x - 1, y) &&
                gpuHitAt(x + 1, y) && gpuHitAt(x, y - 1) && gpuHitAt(x, y + 1))
                ++cracks;
        }
    const double share = double(agree) / double(ref.t.size());

    // Leaves: those holding a triangle some pixel shows (V), and those whose box some pixel's ray
    // enters before its hit (U). Every loaded leaf must be in U; every leaf of V loaded.
    std::vector<uint32_t> leafOf(bvh->mesh().triangles.size(), 0u);
    std::vector<uint32_t> leaves;
    for (uint32_t n = 0; n < bvh->nodes().size(); ++n) {
        const gv::TriangleBvh::Node& node = bvh->nodes()[n];
        if (!node.leaf()) continue;
        leaves.push_back(n);
        for (uint32_t i = node.first; i < node.first + node.count; ++i) leafOf[bvh->order()[i]] = n;
    }
    std::set<uint32_t> shown, reached;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t at = size_t(y) * kSize + size_t(x);
            if (ref.t[at] < 1e300) shown.insert(leafOf[ref.id[at]]);
            const glm::dvec3 d = rays.dir(x, y);
            for (uint32_t n : leaves) {
                const gv::TriangleBvh::Node& node = bvh->nodes()[n];
                const glm::dvec2 span = boxSpan(rays.eye, d, glm::dvec3(node.boxMin), glm::dvec3(node.boxMax));
                if (span.x <= span.y * (1.0 + 1e-6) && span.y >= 0.0 && span.x <= ref.t[at] * (1.0 + 1e-4)) reached.insert(n);
            }
        }
    size_t loadedUnreached = 0, shownUnloaded = 0;
    for (uint32_t n : producer->loaded) loadedUnreached += reached.count(n) ? 0 : 1;
    for (uint32_t n : shown) shownUnloaded += producer->loaded.count(n) ? 0 : 1;
    MESSAGE("triangles: " << bvh->mesh().triangles.size() << " in " << bvh->leafCount() << " leaves, " << share * 100.0
                          << " % of pixels agree (hit, triangle id, depth), " << hitPixels << " hit, " << cracks
                          << " cracks; leaves shown " << shown.size() << ", loaded " << producer->loaded.size()
                          << ", reached before the hit " << reached.size() << "; " << stats.rounds << " rounds");
    CHECK(bvh->mesh().triangles.size() >= 8000);
    CHECK(share >= 0.995);
    CHECK(cracks == 0);
    CHECK(hitPixels > size_t(kSize * kSize / 2));
    CHECK(loadedUnreached == 0);
    CHECK(shownUnloaded == 0);
    CHECK(producer->loaded.size() == space.cpuBricksProduced());
    CHECK(producer->loaded.size() < size_t(bvh->leafCount()) * 3 / 4);  // hidden and out-of-view leaves cost nothing
}

TEST_CASE("space: a mesh on the unit cube's own faces renders without holes (the faces rays enter and leave by)") {
    GV_REQUIRE_CONTEXT();
    // A cube of 2 x 8 x 8 triangles a face, fitted with no margin: its faces are the space's.
    gv::TriangleMesh mesh;
    const int n = 8;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            const uint32_t base = uint32_t(mesh.positions.size());
            for (int j = 0; j <= n; ++j)
                for (int i = 0; i <= n; ++i) {
                    glm::vec3 p(0.0f);
                    p[axis] = float(side);
                    p[(axis + 1) % 3] = float(i) / n;
                    p[(axis + 2) % 3] = float(j) / n;
                    mesh.positions.push_back(p);
                }
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const uint32_t a = base + uint32_t(j * (n + 1) + i);
                    mesh.triangles.push_back({a, a + 1, a + n + 2});
                    mesh.triangles.push_back({a, a + n + 2, a + n + 1});
                }
        }
    gv::fitToUnitCube(mesh, 0.0f);
    auto bvh = std::make_shared<gv::TriangleBvh>(mesh, 8, 8);
    gv::Space space(gv::triangleSpaceDesc(*bvh), std::make_shared<gv::TriangleBvhProducer>(bvh));
    gv::SpaceTarget target(kSize, kSize);
    gv::SpaceCamera camera;
    camera.eye = glm::dvec3(1.9, 1.6, 2.3);
    camera.target = glm::dvec3(0.5);
    CHECK(space.renderFrame(camera, target).converged);
    const std::vector<glm::vec4> hits = readHits(target);
    const TriangleReference ref = traceTriangles(bvh->mesh(), PixelRays(camera, kSize, kSize));
    size_t refHits = 0, missed = 0;
    for (size_t i = 0; i < hits.size(); ++i) {
        if (ref.t[i] >= 1e300) continue;
        ++refHits;
        missed += hits[i].x < 0.0f ? 1 : 0;
    }
    MESSAGE("cube on the space's faces: " << missed << " of " << refHits << " pixels missed");
    CHECK(refHits > size_t(kSize * kSize / 4));
    CHECK(missed <= refHits / 2000);  // the silhouette's pixels at most, no speckled faces
}

TEST_CASE("space: a BVH cache smaller than the mesh evicts and reloads leaves and draws the same image") {
    GV_REQUIRE_CONTEXT();
    auto bvh = std::make_shared<gv::TriangleBvh>(gvexample::triangleSceneMesh(smallTriangleScene()), 8, 8);
    gv::SpaceCamera front = gvexample::triangleSceneCamera(), side = front;
    side.eye = {0.5, 0.95, -0.45};  // from behind
    auto render = [&](gv::Space& space, const gv::SpaceCamera& camera) {
        gv::SpaceTarget target(kSize, kSize);
        const gv::SpaceFrameStats stats = space.renderFrame(camera, target);
        CHECK(stats.converged);
        return readHits(target);
    };
    // All of it cached: how much each view needs.
    gv::Space whole(gv::triangleSpaceDesc(*bvh), std::make_shared<gv::TriangleBvhProducer>(bvh));
    const std::vector<glm::vec4> reference = render(whole, front);
    const uint64_t frontBricks = whole.cpuBricksProduced();
    gv::Space wholeSide(gv::triangleSpaceDesc(*bvh), std::make_shared<gv::TriangleBvhProducer>(bvh));
    render(wholeSide, side);
    // Room for either view and a tenth more, not both: the view from behind evicts much of the
    // front one's.
    const uint32_t bricks = uint32_t(std::max(frontBricks, wholeSide.cpuBricksProduced()) * 11 / 10);
    gv::Space small(gv::triangleSpaceDesc(*bvh, 0, bricks), std::make_shared<gv::TriangleBvhProducer>(bvh));
    render(small, front);
    render(small, side);
    const uint64_t beforeReturn = small.cpuBricksProduced();
    const std::vector<glm::vec4> back = render(small, front);
    MESSAGE("BVH cache: " << bricks << " slots; the front view needs " << frontBricks << ", the back view "
                          << wholeSide.cpuBricksProduced() << "; bricks made "
                          << small.cpuBricksProduced() << " (" << small.cpuBricksProduced() - beforeReturn << " on returning)");
    CHECK(small.cpuBricksProduced() - beforeReturn > frontBricks / 5);  // it did evict
    size_t same = 0;
    for (size_t i = 0; i < back.size(); ++i) same += back[i] == reference[i] ? 1 : 0;
    CHECK(same == back.size());
}

TEST_CASE("space: far away, BVH nodes drawn from their voxel aggregates cover what the triangles cover for far fewer bricks") {
    GV_REQUIRE_CONTEXT();
    auto bvh = std::make_shared<gv::TriangleBvh>(gvexample::triangleSceneMesh(smallTriangleScene()), 8, 8);
    const gv::SpaceCamera far = gvexample::triangleSceneCamera(8.0);  // the scene about 40 pixels across
    auto render = [&](uint32_t aggregate, uint64_t& bricks) {
        gv::Space space(gv::triangleSpaceDesc(*bvh, 0, 0, aggregate), std::make_shared<gv::TriangleBvhProducer>(bvh, aggregate));
        gv::SpaceTarget target(kSize, kSize);
        const gv::SpaceFrameStats stats = space.renderFrame(far, target);
        CHECK(stats.converged);
        bricks = space.cpuBricksProduced();
        return readHits(target);
    };
    uint64_t triangleBricks = 0, aggregateBricks = 0;
    const std::vector<glm::vec4> exact = render(0, triangleBricks);
    const std::vector<glm::vec4> coarse = render(4, aggregateBricks);
    size_t covered = 0, agree = 0, levels = 0, coarseHits = 0;
    for (size_t i = 0; i < exact.size(); ++i) {
        const bool a = exact[i].x >= 0.0f, b = coarse[i].x >= 0.0f;
        if (!a && !b) continue;
        ++covered;
        agree += a == b ? 1 : 0;
        if (b) {
            ++coarseHits;
            levels += size_t(coarse[i].z < float(bvh->depth())) ? 1 : 0;  // drawn above the leaves
        }
    }
    const double share = double(agree) / double(covered);
    MESSAGE("far view: " << covered << " pixels covered by either, " << share * 100.0 << " % by both; bricks "
                         << aggregateBricks << " with aggregates, " << triangleBricks << " triangles only; "
                         << levels << " of " << coarseHits << " pixels drawn from an aggregate");
    CHECK(share >= 0.9);  // they differ at the silhouette, where a voxel and the triangles cover a pixel partly
    CHECK(levels > coarseHits / 2);                    // mostly from the aggregates
    CHECK(aggregateBricks * 2 < triangleBricks);        // and far cheaper
}

TEST_CASE("space: a CPU producer that fails gets its jobs given back, an error naming them, and a whole space") {
    GV_REQUIRE_CONTEXT();
    auto bvh = std::make_shared<gv::TriangleBvh>(gvexample::triangleSceneMesh(smallTriangleScene()), 8, 8);
    const gv::SpaceCamera camera = gvexample::triangleSceneCamera();
    gv::Space reference(gv::triangleSpaceDesc(*bvh), std::make_shared<gv::TriangleBvhProducer>(bvh));
    gv::SpaceTarget target(kSize, kSize);
    reference.renderFrame(camera, target);
    const std::vector<glm::vec4> expected = readHits(target);

    auto producer = std::make_shared<TestBvhProducer>(bvh);
    gv::Space space(gv::triangleSpaceDesc(*bvh), producer);
    // The message of what renderFrame throws (empty when it does not).
    auto failure = [&]() -> std::string {
        try {
            space.renderFrame(camera, target);
        } catch (const gv::Error& e) {
            CHECK(e.code() == gv::ErrorCode::ProducerFailed);
            return e.what();
        }
        return {};
    };
    producer->failChildren = true;
    const std::string children = failure();
    MESSAGE("failure: " << children);
    CHECK(children.find("\"test triangle BVH\" failed in produceChildren for node 0 (level 0, key 0): child 0's box (") !=
          std::string::npos);
    CHECK(children.find("outside the unit cube") != std::string::npos);
    producer->failChildren = false;
    producer->failBricks = true;
    const std::string bricks = failure();
    MESSAGE("failure: " << bricks);
    CHECK(bricks.find("failed in produceBrick") != std::string::npos);
    CHECK(bricks.find("the disk is gone") != std::string::npos);
    producer->failBricks = false;
    const gv::SpaceFrameStats stats = space.renderFrame(camera, target);
    CHECK(stats.converged);
    CHECK(space.cache().stats().tilesUsed == reference.cache().stats().tilesUsed);
    CHECK(space.cpuBricksProduced() == reference.cpuBricksProduced());
    CHECK(readHits(target) == expected);
}

TEST_CASE("space: bad meshes and BVH spaces without a CPU producer are refused with the fix") {
    gv::TriangleMesh mesh;
    mesh.positions = {{0.1f, 0.1f, 0.1f}, {0.9f, 0.1f, 0.1f}, {0.1f, 0.9f, 0.1f}};
    mesh.triangles = {{0, 1, 3}};
    CHECK_THROWS_WITH_AS(gv::TriangleBvh{mesh}, doctest::Contains("triangle 0 names vertex 3 of 3"), gv::Error);
    mesh.triangles = {{0, 1, 2}};
    mesh.positions[1].x = 1.5f;
    CHECK_THROWS_WITH_AS(gv::TriangleBvh{mesh}, doctest::Contains("gv::fitToUnitCube"), gv::Error);
    mesh.positions[1].x = 0.9f;
    mesh.colors = {1u, 2u};
    CHECK_THROWS_WITH_AS(gv::TriangleBvh{mesh}, doctest::Contains("2 colours for 1 triangles"), gv::Error);
    mesh.colors.clear();
    CHECK_THROWS_WITH_AS((gv::TriangleBvh{mesh, 9}), doctest::Contains("width 9"), gv::Error);
    const gv::TriangleBvh one(mesh);
    CHECK(one.leafCount() == 1);
    CHECK(one.nodes()[0].leaf());
    GV_REQUIRE_CONTEXT();
    CHECK_THROWS_WITH_AS(gv::Space(gv::triangleSpaceDesc(one), nullptr), doctest::Contains("needs a SpaceCpuProducer"), gv::Error);
    // A producer and a space that disagree about the aggregates: refused at once when the root
    // says so, else the brick fails with the fix (and never overflows the brick).
    auto small = std::make_shared<gv::TriangleBvh>(gvexample::triangleSceneMesh(smallTriangleScene()), 8, 8);
    CHECK_THROWS_WITH_AS(gv::Space(gv::triangleSpaceDesc(*small), std::make_shared<gv::TriangleBvhProducer>(small, 4)),
                         doctest::Contains("brick type 1, but the space has 1"), gv::Error);
    {
        gv::Space mismatched(gv::triangleSpaceDesc(*small, 0, 0, 4), std::make_shared<gv::TriangleBvhProducer>(small, 8));
        gv::SpaceTarget target(64, 64);
        CHECK_THROWS_WITH_AS(mismatched.renderFrame(gvexample::triangleSceneCamera(8.0), target),
                             doctest::Contains("brick type 1 holds 64 words, this aggregate needs 512"), gv::Error);
    }
    gv::SpaceDesc wide = gv::triangleSpaceDesc(*small);
    wide.branching = 3;
    CHECK_THROWS_WITH_AS(gv::Space(wide, std::make_shared<gv::TriangleBvhProducer>(small)), doctest::Contains("set branching to 2"),
                         gv::Error);
    // A brick type whose GLSL does not compile: the error points into the space's brick types.
    gv::SpaceDesc broken;
    broken.brickTypes = {{"broken", 1, "bool gv_brick_march_broken(GvBrickRay r, uint b, inout GvSpaceHit h) {\n"
                                          "    return no_such_name;\n}\n"}};
    try {
        gv::Space space(broken, nullptr);
        FAIL("a brick type that does not compile was accepted");
    } catch (const gv::Error& e) {
        MESSAGE("broken brick type: " << std::string(e.what()));
        CHECK(e.code() == gv::ErrorCode::ShaderCompile);
        CHECK(std::string(e.what()).find("brick types (SpaceDesc::brickTypes)") != std::string::npos);
    }
}

TEST_CASE("space: GvSpaceFrame uniform offsets equal the C++ SpaceFrameUniforms mirror") {
    GV_REQUIRE_CONTEXT();
    gv::SpaceDesc desc = gvexample::mengerSpaceDesc(4);
    gv::Space space(desc, nullptr);
    const std::string body = "#include \"gv/space/space.glsl\"\nlayout(local_size_x = 1) in;\n"
                             "void main() { gv_requests[0] = gv_space_frame; }\n";
    gv::gl::ShaderAssembler assembler = gvtest::assembler();
    gv::gl::ProgramCache cache(assembler);
    const gv::gl::Program& program = cache.computeFromText("space_frame_probe.comp", body, space.glslDefines());
    const std::vector<std::pair<const char*, size_t>> members = {
#define GV_FRAME_FIELD(type, glslName, cppName) {#glslName, offsetof(gv::SpaceFrameUniforms, cppName)},
#define GV_FRAME_ARRAY(type, glslName, cppName, count) {#glslName "[0]", offsetof(gv::SpaceFrameUniforms, cppName)},
#include "gv/space/frame_fields.glsl"
#undef GV_FRAME_FIELD
#undef GV_FRAME_ARRAY
    };
    gvtest::checkUniformBlockOffsets(program, "GvSpaceFrame", members, sizeof(gv::SpaceFrameUniforms));
}
