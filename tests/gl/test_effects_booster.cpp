// 23-effects-booster's claims (examples/23-effects-booster): the mirror's cone-traced reflection
// is the sphere seen from the mirrored camera; a rougher mirror blurs it more; the slab's
// refraction shifts the sphere's silhouette as Snell's law says, to within a pixel.
#include "common/gl_fixture.hpp"
#include "effects_booster.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace {

constexpr int kSize = 512;

struct Booster {
    gv::Volume volume;
    gvexample::EffectsBooster booster;
    gvexample::Framebuffer fb{kSize, kSize};
    gv::RenderTarget target{kSize, kSize};
    gvexample::BoosterParams params;
    gv::Camera camera = gvexample::orbitCamera(20.0f, 18.0f, 4.6f, 1.0f);

    static gv::VolumeDesc desc() {
        gv::VolumeDesc d;
        d.tree.maxDepth = 10;
        d.tree.brickPoolBytes = size_t(320) << 20;
        d.tree.nodePoolBytes = size_t(8) << 20;
        d.workerThreads = 2;
        return d;
    }
    Booster() : volume(desc(), std::make_shared<gvexample::SphereGpuProducer>()), booster(volume) {}

    gv::RenderOptions options() const {
        gv::RenderOptions o;
        o.mode = gv::RenderMode::Quality;
        o.maxQualityRounds = 64;
        o.lightDirection = gvexample::treeLightDirection(camera.model, glm::normalize(params.lightCentre));
        return o;
    }
    // One surface alone over the background, its cones' rounds until they ask for nothing.
    gv::Image surface(gvexample::BoosterSurface s, bool opacityOnly = false) {
        const gv::FrameStats st = gvexample::feedbackRounds(volume, camera, kSize, kSize, options(), [&] {
            fb.bind();
            fb.clear(glm::vec4(params.background, 1.0f));
            booster.draw(s, params, camera, kSize, opacityOnly);
        });
        REQUIRE(st.converged);
        return fb.readColor();
    }
};

// The pixel's ray (world): origin on the near plane and unit direction.
void pixelRay(const gv::Camera& c, int x, int y, glm::vec3& origin, glm::vec3& dir) {
    const glm::mat4 worldFromNdc = glm::inverse(c.projection * c.view);
    const glm::vec2 ndc((float(x) + 0.5f) / float(kSize) * 2.0f - 1.0f, (float(y) + 0.5f) / float(kSize) * 2.0f - 1.0f);
    const glm::vec4 a = worldFromNdc * glm::vec4(ndc, -1.0f, 1.0f), b = worldFromNdc * glm::vec4(ndc, 1.0f, 1.0f);
    origin = glm::vec3(a) / a.w;
    dir = glm::normalize(glm::vec3(b) / b.w - origin);
}

// Where the ray meets the quad (false: it misses it).
bool hitQuad(const gvexample::Quad& q, glm::vec3 o, glm::vec3 d, glm::vec3& p) {
    const glm::vec3 n = glm::normalize(glm::cross(q.u, q.v));
    const float denom = glm::dot(n, d);
    if (std::abs(denom) < 1e-6f) return false;
    const float t = glm::dot(n, q.centre - o) / denom;
    if (t <= 0.0f) return false;
    p = o + t * d;
    const glm::vec3 r = p - q.centre;
    return std::abs(glm::dot(r, q.u)) <= glm::dot(q.u, q.u) && std::abs(glm::dot(r, q.v)) <= glm::dot(q.v, q.v);
}

bool hitsSphere(glm::vec3 o, glm::vec3 d, float radius) {
    const float b = glm::dot(o, d), c = glm::dot(o, o) - radius * radius;
    return b * b - c >= 0.0f && (-b + std::sqrt(std::max(b * b - c, 0.0f))) > 0.0f;
}

// Row 0 of a read-back image is the top: pixel (x, y) from the bottom is row kSize - 1 - y.
const uint8_t* at(const gv::Image& im, int x, int y) { return &im.rgba[(size_t(kSize - 1 - y) * kSize + size_t(x)) * 4]; }

}  // namespace

TEST_CASE("effects booster: the mirror shows the sphere from the mirrored camera, and blurs it more as it roughens") {
    GV_REQUIRE_CONTEXT();
    Booster b;
    const gv::Image mirror = b.surface(gvexample::BoosterSurface::Mirror);
    // The reference: the sphere itself placed by its reflection about the mirror's plane, seen by
    // the same camera, composited over the environment and tinted like the mirror.
    gv::Camera mirrored = b.camera;
    mirrored.model = gvexample::reflectionAbout(b.params.mirror) * b.camera.model;
    REQUIRE(b.volume.renderFrame(mirrored, b.target, b.options()).converged);
    const gv::Image ref = gv::readTexture(b.target.color);
    double se = 0.0;
    size_t n = 0, covered = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            glm::vec3 o, d, p;
            pixelRay(b.camera, x, y, o, d);
            if (!hitQuad(b.params.mirror, o, d, p)) continue;
            const uint8_t* m = at(mirror, x, y);
            const uint8_t* r = at(ref, x, y);
            const float a = float(r[3]) / 255.0f;
            covered += r[3] > 128;
            for (int c = 0; c < 3; ++c) {
                const float expected = b.params.mirrorTint[c] * (float(r[c]) / 255.0f + (1.0f - a) * b.params.environment[c]);
                const double e = double(m[c]) / 255.0 - double(expected);
                se += e * e;
            }
            ++n;
        }
    const double psnr = 10.0 * std::log10(1.0 / (se / double(3 * n)));
    MESSAGE("mirror against the mirrored camera: " << n << " mirror pixels (" << covered << " of them the sphere), PSNR " << psnr
                                                    << " dB");
    CHECK(covered > 5000);
    CHECK(psnr >= 30.0);

    // Blur: the farther from the sharp mirror image, the rougher the mirror.
    double previous = 0.0;
    for (const float roughness : {0.1f, 0.2f, 0.3f, 0.4f}) {  // lobes of 4.5 to 18 degrees
        b.params.roughness = roughness;
        const gv::ImageDiff d = gv::compareImages(b.surface(gvexample::BoosterSurface::Mirror), mirror);
        MESSAGE("roughness " << roughness << ": mean difference to the sharp reflection " << d.meanAbs);
        CHECK(d.meanAbs > previous);
        previous = d.meanAbs;
    }
}

TEST_CASE("effects booster: the slab shifts the silhouette as Snell's law does, to within a pixel") {
    GV_REQUIRE_CONTEXT();
    Booster b;
    const gv::Image traced = b.surface(gvexample::BoosterSurface::Slab, true);  // the cones' opacity
    const gvexample::Quad& slab = b.params.slab;
    const glm::vec3 n0 = glm::normalize(glm::cross(slab.u, slab.v));
    // -1: not on the slab; 0/1: the analytic sphere missed / hit through the slab (index `ior`).
    const auto analytic = [&](float ior) {
        std::vector<int> mask(size_t(kSize) * kSize, -1);
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                glm::vec3 o, d, p;
                pixelRay(b.camera, x, y, o, d);
                if (!hitQuad(slab, o, d, p)) continue;
                const glm::vec3 n = glm::dot(n0, d) > 0.0f ? -n0 : n0;
                const glm::vec3 inside = glm::refract(d, n, 1.0f / ior);
                const glm::vec3 exit = p + inside * (b.params.thickness / std::max(glm::dot(inside, -n), 1e-4f));
                mask[size_t(y) * kSize + size_t(x)] = hitsSphere(exit, d, 0.8f) ? 1 : 0;
            }
        return mask;
    };
    const std::vector<int> expected = analytic(b.params.ior), straight = analytic(1.0f);
    // A pixel's answer must be the analytic one at the pixel or at one of its neighbours: the
    // silhouette within one pixel.
    const auto nearValue = [&](const std::vector<int>& mask, int x, int y, int value) {
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int xx = x + dx, yy = y + dy;
                if (xx >= 0 && yy >= 0 && xx < kSize && yy < kSize && mask[size_t(yy) * kSize + size_t(xx)] == value) return true;
            }
        return false;
    };
    size_t slabPixels = 0, hits = 0, wrong = 0, straightWrong = 0, bent = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const int e = expected[size_t(y) * kSize + size_t(x)];
            if (e < 0) continue;
            ++slabPixels;
            const int got = at(traced, x, y)[0] > 128 ? 1 : 0;
            hits += got;
            if (!nearValue(expected, x, y, got)) ++wrong;
            const int s = straight[size_t(y) * kSize + size_t(x)];
            bent += s != e;
            if (!nearValue(expected, x, y, s)) ++straightWrong;
        }
    MESSAGE(slabPixels << " slab pixels, " << hits << " see the sphere; more than a pixel off Snell's silhouette: " << wrong
                       << "; the unbent silhouette would be off at " << straightWrong << " (" << bent << " pixels change)");
    CHECK(hits > 1000);
    CHECK(wrong == 0);
    CHECK(straightWrong > 50);  // the shift is several pixels: the check can fail
}

TEST_CASE("effects booster: GL meshes voxelized for the cones, and moving one voxelizes again only its region") {
    GV_REQUIRE_CONTEXT();
    const int size = 128;
    auto meshes = std::make_shared<gvexample::BoosterMeshScene>();
    gv::VolumeDesc d;
    d.tree = meshes->producer()->treeDesc(d.tree);
    d.tree.maxDepth = 6;
    d.tree.brickPoolBytes = size_t(64) << 20;
    d.tree.nodePoolBytes = size_t(4) << 20;
    d.shading = meshes->producer()->shadingDesc();
    d.workerThreads = 2;
    gv::Volume volume(d, meshes->producer());
    gvexample::EffectsBooster booster(volume);
    gvexample::SceneRenderer renderer;
    gvexample::Framebuffer fb(size, size);
    const gvexample::BoosterParams params;
    const gv::Camera camera = gvexample::orbitCamera(20.0f, 18.0f, 4.6f, 1.0f);
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.maxQualityRounds = 64;
    const glm::vec3 light = glm::normalize(params.lightCentre);
    o.lightDirection = gvexample::treeLightDirection(camera.model, light);
    const auto frame = [&] {
        const gv::FrameStats s = gvexample::feedbackRounds(volume, camera, size, size, o, [&] {
            fb.bind();
            fb.clear(glm::vec4(params.background, 1.0f));
            meshes->draw(renderer, camera, light);
            booster.drawAll(params, camera, size);
        });
        REQUIRE(s.converged);
        return s;
    };
    const gv::FrameStats first = frame();
    const gv::Image before = fb.readColor();
    REQUIRE(meshes->moveTorus(volume, 120.0f));
    const gv::FrameStats moved = frame();
    const gv::Image after = fb.readColor();
    const gv::FrameStats still = frame();
    MESSAGE("bricks: " << first.bricksProduced << " for the first frame, " << moved.bricksProduced << " after the torus moved, "
                       << still.bricksProduced << " for the same view again");
    CHECK(first.bricksProduced > 0);
    CHECK(moved.bricksProduced > 0);                                 // its region voxelized again
    // The rest stayed cached: measured 157 of 283 at this size (the torus is a large part of the scene).
    CHECK(double(moved.bricksProduced) < 0.75 * double(first.bricksProduced));
    CHECK(still.bricksProduced == 0);
    CHECK(gv::compareImages(after, before).differingPixels > 100);   // its shadow and reflection moved
}
