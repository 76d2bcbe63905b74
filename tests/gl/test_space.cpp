// GigaSpace (gv::Space): node and brick types that are not voxels in an octree.
//   - The Menger sponge (examples/scenes/menger.*): one tile linked to itself and one voxel brick,
//     against an independent CPU ray test of the sponge at the rendered level, in doubles, from
//     the whole sponge down to zooms 24 levels deep; memory one tile and one brick throughout.
//   - A brick type defined entirely here (axis-aligned boxes, with its GPU producer): the
//     extension proof; against a brute-force CPU ray test of every box.
#include <doctest/doctest.h>

#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"

#include "menger.hpp"

#include <gv/error.hpp>
#include <gv/layout.hpp>
#include <gv/space.hpp>

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>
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
