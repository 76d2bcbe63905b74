// OpenGL interop (issue "GLSL embedding and OpenGL interop", items 2, 3, 5): GL geometry and
// voxels composited by depth both ways, proxy boxes drawn by fragment shaders, depth-peeled
// mesh proxies and clip layers, against analytic CPU references (ray-sphere, ray-box, ray-plane
// with the same camera). The scenes are the examples' own (examples/07-opengl-scene,
// examples/08-proxy-geometry), built on examples/scenes/gl_scene.hpp. Images are 96^2 so each
// case takes a few seconds on a 2-core llvmpipe.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "07-opengl-scene/opengl_scene.hpp"
#include "08-proxy-geometry/proxy_scene.hpp"
#include "density_ball.hpp"
#include "gl_scene.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/error.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kSize = 96;

gv::VolumeDesc treeDesc(uint32_t maxDepth = 7, size_t brickMiB = 24) {
    gv::VolumeDesc d;
    d.tree.maxDepth = maxDepth;
    d.tree.brickPoolBytes = brickMiB << 20;
    d.tree.nodePoolBytes = size_t(2) << 20;
    d.workerThreads = 2;
    return d;
}

// The default sphere in a ProxyScene, seen from the tests' orbit view: what most proxy cases
// start from (built after GV_REQUIRE_CONTEXT, it makes GL objects).
struct SphereBehindProxy {
    gv::VolumeDesc desc = treeDesc();
    gv::Volume volume{desc, std::make_shared<gvexample::SphereGpuProducer>()};
    gvexample::ProxyScene scene{volume, kSize, kSize};
    gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
};

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    return o;
}

double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// The world-space ray through the centre of pixel (x, yTop) (row 0 at the top, as in gv::Image).
struct Ray {
    glm::vec3 origin, dir;  // dir unit length; t is world distance from the eye
};

Ray pixelRay(const gv::Camera& camera, int width, int height, int x, int yTop) {
    const glm::mat4 worldFromNdc = glm::inverse(camera.projection * camera.view);
    const glm::vec2 ndc((float(x) + 0.5f) / float(width) * 2.0f - 1.0f,
                        (float(height - 1 - yTop) + 0.5f) / float(height) * 2.0f - 1.0f);
    const glm::vec4 n = worldFromNdc * glm::vec4(ndc, -1.0f, 1.0f), f = worldFromNdc * glm::vec4(ndc, 1.0f, 1.0f);
    const glm::vec3 eye = glm::vec3(glm::inverse(camera.view) * glm::vec4(0, 0, 0, 1));
    return {eye, glm::normalize(glm::vec3(f) / f.w - glm::vec3(n) / n.w)};
}

// [t0, t1] of a ray in a sphere; t0 = +inf when it misses.
glm::vec2 raySphere(const Ray& r, const glm::vec3& centre, float radius) {
    const glm::vec3 oc = r.origin - centre;
    const float b = glm::dot(oc, r.dir), c = glm::dot(oc, oc) - radius * radius, disc = b * b - c;
    if (disc < 0.0f) return {kInf, kInf};
    const float s = std::sqrt(disc);
    if (-b + s < 0.0f) return {kInf, kInf};
    return {std::max(-b - s, 0.0f), -b + s};
}

// [t0, t1] of a ray in the box [-0.5, 0.5]^3 placed by `model`; t0 = +inf when it misses. The
// box-space ray keeps the world ray's t (the map is affine).
glm::vec2 rayBox(const Ray& r, const glm::mat4& model) {
    const glm::mat4 inv = glm::inverse(model);
    const glm::vec3 o = glm::vec3(inv * glm::vec4(r.origin, 1.0f)), d = glm::mat3(inv) * r.dir;
    float t0 = 0.0f, t1 = kInf;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12f) {
            if (std::abs(o[a]) > 0.5f) return {kInf, kInf};
            continue;
        }
        float lo = (-0.5f - o[a]) / d[a], hi = (0.5f - o[a]) / d[a];
        if (lo > hi) std::swap(lo, hi);
        t0 = std::max(t0, lo);
        t1 = std::min(t1, hi);
    }
    return t0 <= t1 ? glm::vec2(t0, t1) : glm::vec2(kInf, kInf);
}

// Pixels whose 3x3 neighbourhood in a class map holds more than one class: silhouettes and
// intersection curves.
std::vector<uint8_t> edgeMask(const std::vector<int>& classes, int w, int h) {
    std::vector<uint8_t> edge(classes.size(), 0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int c = classes[size_t(y * w + x)];
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
                    if (classes[size_t(yy * w + xx)] != c) edge[size_t(y * w + x)] = 1;
                }
        }
    return edge;
}

struct Agreement {
    size_t pixels = 0, agree = 0, disagreeAtEdges = 0, disagreeInside = 0;
    double share() const { return double(agree) / double(pixels); }
};

Agreement agreement(const std::vector<int>& actual, const std::vector<int>& expected, int w, int h) {
    const std::vector<uint8_t> edge = edgeMask(expected, w, h);
    Agreement a;
    a.pixels = actual.size();
    for (size_t i = 0; i < actual.size(); ++i) {
        if (actual[i] == expected[i]) ++a.agree;
        else if (edge[i]) ++a.disagreeAtEdges;
        else ++a.disagreeInside;
    }
    return a;
}

enum Cls { kBackground = 0, kRed = 1, kGreen = 2 };

// Pixel classes by the dominant colour: red (r > g, bright), green (g > r, bright), background.
std::vector<int> classifyRedGreen(const gv::Image& image) {
    std::vector<int> c(size_t(image.width) * size_t(image.height));
    for (size_t i = 0; i < c.size(); ++i) {
        const int r = image.rgba[i * 4], g = image.rgba[i * 4 + 1];
        c[i] = std::max(r, g) < 96 ? kBackground : r > g ? kRed : kGreen;
    }
    return c;
}

} // namespace

TEST_CASE("interop: a GL cube and the voxel sphere hide each other per pixel like the analytic scene in both orders") {
    GV_REQUIRE_CONTEXT();
    // The voxel sphere unlit red, the GL cube unlit green, a black background: each pixel's
    // class says which surface is in front. The cube's centre is inside the sphere and its
    // corners outside it, so each hides the other somewhere, along a curve of intersection.
    gvexample::SphereParams sphere;
    sphere.colour = glm::vec3(1.0f, 0.0f, 0.0f);
    gv::VolumeDesc desc = treeDesc();
    desc.shading.normals = gv::NormalSource::None;
    gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>(sphere));
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);

    gvexample::OpenGlScene scene(kSize, kSize);
    const gvexample::Mesh cube(gvexample::cubeMesh());
    const glm::mat4 I(1.0f);
    const glm::mat4 cubeModel = glm::translate(I, glm::vec3(0.55f, 0.25f, 0.45f)) *
                                glm::rotate(I, glm::radians(30.0f), glm::normalize(glm::vec3(0.2f, 1.0f, 0.3f))) *
                                glm::scale(I, glm::vec3(0.8f));
    scene.objects = {{&cube, cubeModel, {glm::vec3(0.0f, 1.0f, 0.0f), 0.0f, true}}};
    scene.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);

    // Reference: the nearest of the analytic sphere (tree radius 0.4 -> world 0.8 at the origin)
    // and the box along each pixel's centre ray.
    std::vector<int> expected(size_t(kSize) * kSize);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const Ray r = pixelRay(camera, kSize, kSize, x, y);
            const float ts = raySphere(r, glm::vec3(0.0f), 2.0f * sphere.radius).x, tb = rayBox(r, cubeModel).x;
            expected[size_t(y * kSize + x)] = ts == kInf && tb == kInf ? kBackground : ts < tb ? kRed : kGreen;
        }

    gv::Image images[2];
    for (int k = 0; k < 2; ++k) {
        const auto order = k == 0 ? gvexample::CompositeOrder::GlFirst : gvexample::CompositeOrder::VoxelsFirst;
        const gv::FrameStats s = scene.render(volume, camera, order, quality());
        CHECK(s.converged);
        images[k] = scene.framebuffer.readColor();
        const Agreement a = agreement(classifyRedGreen(images[k]), expected, kSize, kSize);
        MESSAGE(std::string(gvexample::compositeOrderName(order)) << ": " << a.agree << " of " << a.pixels << " pixels agree ("
                                                     << 100.0 * a.share() << " %), " << a.disagreeAtEdges
                                                     << " disagree next to an edge of the reference, " << a.disagreeInside
                                                     << " elsewhere; " << s.bricksProduced << " bricks produced");
        // Acceptance: >= 98 % agree; disagreements only at silhouettes and the intersection curve.
        CHECK(a.share() >= 0.98);
        CHECK(a.disagreeInside == 0);
    }
    // The orders differ only where a fringe pixel (opacity < 0.5) lies over the cube.
    const gv::ImageDiff d = gv::compareImages(images[1], images[0]);
    MESSAGE("voxels-first vs gl-first: mean " << d.meanAbs << " steps, " << d.differingPixels << " pixels differ");
    CHECK(d.meanAbs <= 1.0);
}

TEST_CASE("interop: rotating a proxy clip box after convergence produces no brick and rotating the volume evicts nothing") {
    GV_REQUIRE_CONTEXT();
    // Interpretation of "rotating the proxy after convergence produces zero new bricks at the
    // same distance": the proxy box decides where rays run, not what the volume is. Here it is a
    // clip box rotated about the volume's centre while the volume's model matrix stays fixed, and
    // it contains the object: the sphere (tree radius 0.3, world 0.6) and every brick rays can ask
    // for at this distance (the level-4 data nodes reach at most 0.3 + one voxel + one node
    // diagonal = 0.42 tree = 0.83 world from the centre) lie inside the box's inscribed ball (half
    // side 0.9 world). Rotating the box then only moves where rays enter and leave empty space, so
    // they ask for exactly the same bricks: no production, no eviction, the same image.
    // Rotating the volume's own model matrix does change what rays need (the grid turns against
    // the pixels), so that produces bricks — but it never clears the cache: nothing is evicted
    // and the occupancy only grows.
    gvexample::SphereParams sphere;
    sphere.radius = 0.3f;
    const gv::VolumeDesc desc = treeDesc(7, 48);
    gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>(sphere));
    gvexample::ProxyScene scene(volume, kSize, kSize);
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
    const glm::vec3 axis = glm::normalize(glm::vec3(0.3f, 1.0f, 0.2f));
    auto clipBox = [&](float degrees) {
        const glm::mat4 I(1.0f);
        return glm::rotate(I, glm::radians(degrees), axis) * camera.model * glm::translate(I, glm::vec3(0.5f)) *
               glm::scale(I, glm::vec3(0.9f)) * glm::translate(I, glm::vec3(-0.5f));
    };

    gv::FrameStats s = scene.drawBox(volume, camera, clipBox(20.0f), quality());
    REQUIRE(s.converged);
    const gv::Image converged = scene.framebuffer.readColor();
    const uint32_t slots = s.slotsUsed, tiles = s.tilesUsed;
    MESSAGE("clip box at 20 degrees: converged in " << s.rounds << " rounds, " << s.bricksProduced << " bricks, cache "
                                                    << tiles << " tiles / " << slots << " bricks");
    for (float degrees : {23.0f, 26.0f, 35.0f, 60.0f}) {
        s = scene.drawBox(volume, camera, clipBox(degrees), quality());
        const gv::ImageDiff d = gv::compareImages(scene.framebuffer.readColor(), converged);
        MESSAGE("clip box at " << degrees << " degrees: " << s.rounds << " rounds, " << s.lastRequests << " requests, "
                               << s.bricksProduced << " bricks, " << s.subdivisions << " subdivisions, evicted "
                               << s.slotsEvicted << " bricks / " << s.tilesEvicted << " tiles; image vs 20 degrees: mean "
                               << d.meanAbs << ", max " << d.maxAbs);
        CHECK(s.converged);
        CHECK(s.rounds == 1);
        CHECK(s.bricksProduced == 0);
        CHECK(s.bricksConstant == 0);
        CHECK(s.subdivisions == 0);
        CHECK(s.slotsEvicted == 0);
        CHECK(s.tilesEvicted == 0);
        CHECK(s.slotsUsed == slots);
        CHECK(d.meanAbs <= 0.05);
    }

    // The volume itself turns (the proxy is its own box): new bricks, never an eviction.
    uint32_t occupancy = slots;
    uint64_t produced = 0;
    for (float degrees : {5.0f, 10.0f, 20.0f}) {
        const glm::mat4 model = glm::rotate(glm::mat4(1.0f), glm::radians(degrees), axis) * camera.model;
        const gv::Camera turned = gvexample::withModel(camera, model);
        s = scene.drawBox(volume, turned, model, quality());
        produced += s.bricksProduced;
        MESSAGE("volume turned " << degrees << " degrees: " << s.rounds << " rounds, " << s.bricksProduced
                                 << " bricks produced, evicted " << s.slotsEvicted << " / " << s.tilesEvicted
                                 << ", cache " << s.slotsUsed << " bricks");
        CHECK(s.converged);
        CHECK(s.slotsEvicted == 0);
        CHECK(s.tilesEvicted == 0);
        CHECK(s.slotsUsed >= occupancy);
        occupancy = s.slotsUsed;
    }
    CHECK(produced > 0);
}

TEST_CASE("interop: the proxy box's fragment path equals the compute renderer") {
    GV_REQUIRE_CONTEXT();
    SphereBehindProxy setup;
    auto& [desc, volume, scene, camera] = setup;

    // Fragment path, feeding its own cache: the proxy is the volume's own box (identity: box
    // model = volume model).
    gv::FrameStats s = scene.drawBox(volume, camera, camera.model, quality());
    REQUIRE(s.converged);
    const gv::Image fragment = scene.framebuffer.readColor();
    const std::vector<float> fragmentDepth = scene.framebuffer.readDepth();
    MESSAGE("fragment path: converged in " << s.rounds << " rounds, " << s.bricksProduced << " bricks");

    // Compute path on the same cache (frozen: it reads exactly the same bricks) ...
    gv::RenderOptions frozen;
    frozen.freezeCache = true;
    gv::RenderTarget target(kSize, kSize);
    volume.renderFrame(camera, target, frozen);
    const gv::Image compute = gv::readTexture(target.color);
    const std::vector<float> computeDepth = gvexample::readDepth(target.depth);
    const gv::ImageDiff same = gvtest::checkImage(fragment, compute, "interop_fragment_vs_compute", {4, 1.0, 0.0});
    MESSAGE("fragment vs compute, same cache: mean " << same.meanAbs << " steps, max " << same.maxAbs << ", "
                                                     << same.differingPixels << " pixels differ");
    float depthDiff = 0.0f;
    for (size_t i = 0; i < fragmentDepth.size(); ++i) depthDiff = std::max(depthDiff, std::abs(fragmentDepth[i] - computeDepth[i]));
    MESSAGE("max |window depth difference| " << depthDiff);
    CHECK(depthDiff <= 1e-5f);

    // ... and against a volume converged by the compute renderer alone.
    gv::Volume reference(desc, std::make_shared<gvexample::SphereGpuProducer>());
    REQUIRE(reference.renderFrame(camera, target, quality()).converged);
    const gv::ImageDiff other = gv::compareImages(fragment, gv::readTexture(target.color));
    MESSAGE("fragment vs compute, own caches: mean " << other.meanAbs << " steps, max " << other.maxAbs);
    CHECK(other.meanAbs <= 1.0);  // acceptance: mean <= 1/255 of full scale

    // Cost of one frozen frame of each path (llvmpipe: CPU time of the whole pass).
    const int repeats = 3;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < repeats; ++i) {
        scene.drawBox(volume, camera, camera.model, frozen);
        glFinish();
    }
    const double fragmentMs = msSince(t0) / repeats;
    t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < repeats; ++i) volume.renderFrame(camera, target, frozen);
    const double computeMs = msSince(t0) / repeats;
    MESSAGE("frozen frame at " << kSize << "^2: fragment path " << fragmentMs << " ms, compute path " << computeMs << " ms");
}

TEST_CASE("interop: a depth-peeled mesh proxy carves the volume into the mesh") {
    GV_REQUIRE_CONTEXT();
    SphereBehindProxy setup;
    auto& [desc, volume, scene, camera] = setup;
    const gvexample::Mesh cube(gvexample::cubeMesh());
    const glm::mat4 I(1.0f);
    const glm::mat4 meshModel = glm::translate(I, glm::vec3(0.35f, 0.3f, 0.3f)) *
                                glm::rotate(I, glm::radians(40.0f), glm::normalize(glm::vec3(1.0f, 1.0f, 0.0f))) *
                                glm::scale(I, glm::vec3(1.0f));
    const gv::FrameStats s = scene.drawCarved(volume, camera, cube, meshModel, quality());
    CHECK(s.converged);
    const gv::Image image = gv::readTexture(scene.target.color);
    const std::vector<float> voxel = gvexample::readDepth(scene.target.depth);
    const std::vector<float> front = scene.front.readDepth(), back = scene.back.readDepth();

    size_t outside = 0, outsideDrawn = 0, inside = 0, insideDrawn = 0, beforeFront = 0, behindBack = 0;
    std::vector<int> actual(voxel.size()), expected(voxel.size());
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t i = size_t(y * kSize + x);
            const uint8_t alpha = image.rgba[i * 4 + 3];
            if (front[i] >= 1.0f) {
                ++outside;
                outsideDrawn += alpha != 0 || voxel[i] < 1.0f;
            } else {
                ++inside;
                insideDrawn += alpha > 0;
                if (voxel[i] < 1.0f) {
                    beforeFront += voxel[i] < front[i] - 1e-6f;
                    behindBack += voxel[i] > back[i] + 1e-6f;
                }
            }
            // Reference: the pixel's ray meets the volume's sphere inside the box.
            const Ray r = pixelRay(camera, kSize, kSize, x, y);
            const glm::vec2 b = rayBox(r, meshModel), sp = raySphere(r, glm::vec3(0.0f), 0.8f);
            expected[i] = b.x != kInf && sp.x != kInf && std::max(b.x, sp.x) < std::min(b.y, sp.y);
            actual[i] = alpha >= 128;
        }
    const Agreement a = agreement(actual, expected, kSize, kSize);
    MESSAGE(inside << " pixels in the mesh footprint (" << insideDrawn << " drawn), " << outside << " outside ("
                   << outsideDrawn << " drawn); voxel depth before the front face: " << beforeFront
                   << ", behind the back face: " << behindBack << "; coverage vs analytic box & sphere: "
                   << 100.0 * a.share() << " % agree, " << a.disagreeInside << " away from edges; " << s.bricksProduced
                   << " bricks");
    CHECK(inside > 1000);
    CHECK(insideDrawn > 500);
    CHECK(outsideDrawn == 0);
    CHECK(beforeFront == 0);
    CHECK(behindBack == 0);
    CHECK(a.share() >= 0.98);
    CHECK(a.disagreeInside == 0);
}

// Every t where a ray crosses a mesh placed by `model`, sorted (Moller-Trumbore on each triangle).
std::vector<float> rayMeshCrossings(const Ray& r, const gvexample::MeshData& mesh, const glm::mat4& model) {
    std::vector<float> ts;
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
        const glm::vec3 a = glm::vec3(model * glm::vec4(mesh.positions[mesh.indices[i]], 1.0f));
        const glm::vec3 b = glm::vec3(model * glm::vec4(mesh.positions[mesh.indices[i + 1]], 1.0f));
        const glm::vec3 c = glm::vec3(model * glm::vec4(mesh.positions[mesh.indices[i + 2]], 1.0f));
        const glm::vec3 e1 = b - a, e2 = c - a, p = glm::cross(r.dir, e2);
        const float det = glm::dot(e1, p);
        if (std::abs(det) < 1e-12f) continue;
        const glm::vec3 tv = r.origin - a;
        const float u = glm::dot(tv, p) / det;
        if (u < 0.0f || u > 1.0f) continue;
        const glm::vec3 q = glm::cross(tv, e1);
        const float v = glm::dot(r.dir, q) / det;
        if (v < 0.0f || u + v > 1.0f) continue;
        const float t = glm::dot(e2, q) / det;
        if (t > 0.0f) ts.push_back(t);
    }
    std::sort(ts.begin(), ts.end());
    return ts;
}

TEST_CASE("interop: a depth-peeled torus carves the volume into every interval of the rays inside it") {
    GV_REQUIRE_CONTEXT();
    SphereBehindProxy setup;
    auto& [desc, volume, scene, camera] = setup;
    // A thick torus in the sphere's equatorial plane, seen 20 degrees above it and moved towards
    // the eye: rays through the near side of its ring (outside the sphere) leave it, cross the
    // hole and enter its far side (inside the sphere). Their voxels are in the second interval,
    // which a single front / back pair never draws.
    const gvexample::MeshData torus = gvexample::torusMesh(0.22f, 64, 24);
    const gvexample::Mesh torusMesh(torus);
    const glm::vec3 eye = glm::vec3(glm::inverse(camera.view) * glm::vec4(0, 0, 0, 1));
    const glm::vec3 towardsEye = glm::normalize(glm::vec3(eye.x, 0.0f, eye.z));
    const glm::mat4 meshModel = glm::translate(glm::mat4(1.0f), 0.55f * towardsEye) * glm::scale(glm::mat4(1.0f), glm::vec3(1.3f));
    const gv::FrameStats peeled = scene.drawCarvedPeeled(volume, camera, torusMesh, meshModel, quality(), 3);
    CHECK(peeled.converged);
    const gv::Image image = scene.framebuffer.readColor();
    scene.drawCarved(volume, camera, torusMesh, meshModel, quality());
    const gv::Image single = gv::readTexture(scene.target.color);

    std::vector<int> actual(size_t(kSize * kSize)), expected(actual.size()), singleActual(actual.size()), firstOnly(actual.size());
    size_t twoIntervals = 0, onlyLaterIntervals = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t i = size_t(y * kSize + x);
            const Ray r = pixelRay(camera, kSize, kSize, x, y);
            const std::vector<float> ts = rayMeshCrossings(r, torus, meshModel);
            const glm::vec2 sp = raySphere(r, glm::vec3(0.0f), 0.8f);
            bool any = false, first = false;
            size_t intervalsInSphere = 0;
            for (size_t k = 0; k + 1 < ts.size(); k += 2) {
                const bool overlaps = sp.x != kInf && std::max(ts[k], sp.x) < std::min(ts[k + 1], sp.y);
                intervalsInSphere += overlaps;
                any = any || overlaps;
                if (k == 0) first = overlaps;
            }
            twoIntervals += intervalsInSphere >= 2;
            onlyLaterIntervals += any && !first;
            expected[i] = any;
            firstOnly[i] = first;
            actual[i] = image.rgba[i * 4 + 3] >= 128;
            singleActual[i] = single.rgba[i * 4 + 3] >= 128;
        }
    const Agreement a = agreement(actual, expected, kSize, kSize), s = agreement(singleActual, firstOnly, kSize, kSize);
    const Agreement missed = agreement(singleActual, expected, kSize, kSize);
    MESSAGE(twoIntervals << " pixels cross the sphere in two torus intervals, " << onlyLaterIntervals
                         << " meet it only in a later one; peeled vs analytic: " << 100.0 * a.share() << " % agree, "
                         << a.disagreeInside << " away from edges; one pair vs its first interval: " << 100.0 * s.share()
                         << " %; one pair vs every interval: " << missed.disagreeInside << " pixels wrong away from edges");
    CHECK(onlyLaterIntervals > 100);
    CHECK(a.share() >= 0.98);
    CHECK(a.disagreeInside == 0);
    CHECK(s.disagreeInside == 0);          // drawCarved: exactly the first interval
    CHECK(missed.disagreeInside > 50);     // ... which misses what only the later ones hold
}

TEST_CASE("interop: clip planes cut the sphere like the analytic half-spaces, and what they cut is never produced") {
    GV_REQUIRE_CONTEXT();
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
    // World space (the orbit camera's model maps the tree onto [-1, 1]^3): cut away x > 0.2 and
    // the half-space above a tilted plane.
    const std::vector<glm::vec4> planes = {{1.0f, 0.0f, 0.0f, 0.2f}, {0.0f, 1.0f, 0.5f, 0.3f}};
    gv::RenderOptions clipped = quality();
    clipped.clipPlanes = planes;
    gv::Volume cut(treeDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gv::Volume whole(treeDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(kSize, kSize), wholeTarget(kSize, kSize);
    const gv::FrameStats s = cut.renderFrame(camera, target, clipped);
    const gv::FrameStats w = whole.renderFrame(camera, wholeTarget, quality());
    CHECK(s.converged);
    const gv::Image image = gv::readTexture(target.color);
    std::vector<int> actual(size_t(kSize * kSize)), expected(actual.size());
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t i = size_t(y * kSize + x);
            const Ray r = pixelRay(camera, kSize, kSize, x, y);
            glm::vec2 span = raySphere(r, glm::vec3(0.0f), 0.8f);
            for (const glm::vec4& p : planes) {  // keep n.p <= d
                const glm::vec3 n(p);
                const float at0 = glm::dot(n, r.origin) - p.w, slope = glm::dot(n, r.dir);
                if (std::abs(slope) < 1e-12f) {
                    if (at0 > 0.0f) span = {kInf, kInf};
                } else if (slope > 0.0f) {
                    span.y = std::min(span.y, -at0 / slope);
                } else {
                    span.x = std::max(span.x, -at0 / slope);
                }
            }
            expected[i] = span.x != kInf && span.x < span.y;
            actual[i] = image.rgba[i * 4 + 3] >= 128;
        }
    const Agreement a = agreement(actual, expected, kSize, kSize);
    MESSAGE("clipped sphere vs analytic: " << 100.0 * a.share() << " % agree, " << a.disagreeInside << " away from edges; "
                                           << cut.cache().stats().slotsUsed << " bricks resident against "
                                           << whole.cache().stats().slotsUsed << " unclipped");
    CHECK(a.share() >= 0.98);
    CHECK(a.disagreeInside == 0);
    // The cut-away part (a visible wedge and whatever it uncovered behind it) costs no brick of
    // its own: the clipped sphere holds fewer than the whole one.
    CHECK(cut.cache().stats().slotsUsed < whole.cache().stats().slotsUsed);
    CHECK(w.converged);

    // The fragment path of a proxy box (08, and each instance of 09) cuts by the same planes.
    gvexample::ProxyScene scene(cut, kSize, kSize);
    gv::RenderOptions frozenCut;
    frozenCut.freezeCache = true;
    frozenCut.clipPlanes = planes;
    scene.drawBox(cut, camera, camera.model, frozenCut);
    const gv::ImageDiff fragment = gv::compareImages(scene.framebuffer.readColor(), image);
    MESSAGE("proxy-box fragment path with the same planes vs compute: mean " << fragment.meanAbs << ", max " << fragment.maxAbs);
    CHECK(fragment.meanAbs <= 1.0);

    gv::RenderOptions tooMany = quality();
    tooMany.clipPlanes.assign(gv::layout::GV_MAX_CLIP_PLANES + 1, glm::vec4(1.0f, 0.0f, 0.0f, 0.0f));
    CHECK_THROWS_WITH_AS(cut.renderFrame(camera, target, tooMany), doctest::Contains("RenderOptions::clipPlanes"), gv::Error);
    gv::RenderOptions zero = quality();
    zero.clipPlanes = {glm::vec4(0.0f, 0.0f, 0.0f, 1.0f)};
    CHECK_THROWS_WITH_AS(cut.renderFrame(camera, target, zero), doctest::Contains("clipPlanes[0]"), gv::Error);
}

TEST_CASE("interop: clip layers draw each depth interval with its own transfer function") {
    GV_REQUIRE_CONTEXT();
    // A density ball (1 at the centre, 0 at tree radius 0.4), unlit, and a plane through its
    // centre. Layer 0 = [near, plane] with an opaque red step at density 0.45..0.5, layer 1 =
    // [plane, far] with the same step in green. The step makes the ball an opaque sphere of
    // density ~0.46, tree radius 0.4 * (1 - 0.46) = 0.216 (world 0.432): red where the ray
    // meets it before the plane, green where it meets it only behind the plane (the layer-1 ray
    // starts on the plane, inside the sphere or in front of it), black elsewhere.
    gvexample::DensityBallParams ball;
    const gv::VolumeDesc desc = gvexample::densityBallTree(treeDesc(6), false);
    gv::Volume volume(desc, std::make_shared<gvexample::DensityBallGpuProducer>(ball));
    auto step = [](const glm::vec3& c) {
        return gv::TransferFunction::fromPoints({{0.0f, {c, 0.0f}}, {0.45f, {c, 0.0f}}, {0.5f, {c, 1.0f}}, {1.0f, {c, 1.0f}}});
    };
    const std::vector<gv::TransferFunction> tfs = {step({1, 0, 0}), step({0, 1, 0})};
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
    const glm::vec3 eye = glm::vec3(glm::inverse(camera.view) * glm::vec4(0, 0, 0, 1));
    // The plane: its normal 70 degrees away from the view direction, through the centre (about
    // a third of the ball's disc then shows the cut face, behind the plane).
    const glm::vec3 toEye = glm::normalize(eye);
    const glm::vec3 side = glm::normalize(glm::cross(toEye, glm::vec3(0, 1, 0)));
    const glm::vec3 normal = glm::normalize(std::cos(glm::radians(70.0f)) * toEye + std::sin(glm::radians(70.0f)) * side);
    // planeMesh's normal is +y: rotate +y onto `normal`, scale it past the view.
    const glm::vec3 axis = glm::cross(glm::vec3(0, 1, 0), normal);
    const glm::mat4 planeModel = glm::rotate(glm::mat4(1.0f), std::acos(glm::dot(glm::vec3(0, 1, 0), normal)),
                                             glm::normalize(axis)) *
                                 glm::scale(glm::mat4(1.0f), glm::vec3(20.0f));
    const gvexample::Mesh plane(gvexample::planeMesh());
    gvexample::SceneRenderer renderer;
    gvexample::Framebuffer layer(kSize, kSize, false), out(kSize, kSize);
    layer.bind();
    layer.clear();
    renderer.drawDepth(plane, planeModel, gvexample::clipFromWorld(camera), gvexample::SceneRenderer::Faces::Both);
    gv::RenderTarget scratch(kSize, kSize);
    const gv::FrameStats s = gvexample::renderDepthLayers(volume, camera, scratch, {nullptr, &layer.depth(), nullptr}, tfs,
                                                          quality(), renderer, out);
    CHECK(s.converged);
    const gv::Image image = out.readColor();

    const float iso = 2.0f * ball.radius * (1.0f - 0.46f);
    std::vector<int> expected(size_t(kSize) * kSize);
    size_t counts[3] = {0, 0, 0};
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const Ray r = pixelRay(camera, kSize, kSize, x, y);
            const glm::vec2 sp = raySphere(r, glm::vec3(0.0f), iso);
            const float denom = glm::dot(r.dir, normal);
            const float tPlane = std::abs(denom) > 1e-8f ? -glm::dot(r.origin, normal) / denom : kInf;
            const float layerEnd = tPlane > 0.0f ? tPlane : kInf;  // layer 0 ends at the plane
            int c = kBackground;
            if (sp.x != kInf) c = sp.x < layerEnd ? kRed : sp.y > layerEnd ? kGreen : kBackground;
            expected[size_t(y * kSize + x)] = c;
            ++counts[c];
        }
    const Agreement a = agreement(classifyRedGreen(image), expected, kSize, kSize);
    MESSAGE("reference: " << counts[kRed] << " red, " << counts[kGreen] << " green, " << counts[kBackground]
                          << " background pixels; " << 100.0 * a.share() << " % agree, " << a.disagreeAtEdges
                          << " disagree at edges, " << a.disagreeInside << " elsewhere; " << s.rounds << " rounds, "
                          << s.bricksProduced << " bricks");
    CHECK(counts[kRed] > 250);
    CHECK(counts[kGreen] > 250);
    CHECK(a.share() >= 0.98);
    CHECK(a.disagreeInside == 0);
}

TEST_CASE("interop: goldens of examples 07 and 08") {
    GV_REQUIRE_CONTEXT();
    // llvmpipe is deterministic up to where bricks land in the atlas (the request order of
    // multi-threaded rasterisation), which moves hardware filter weights by a step or two; the
    // tolerance also covers other Mesa versions' rounding (as core/sphere_gpu_quality).
    const gvtest::Tolerance tolerance{24, 0.5, 0.0};
    auto golden = [&](const gv::Image& image, const std::string& name) {
        const gv::ImageDiff d = gvtest::checkGolden(image, name, tolerance);
        MESSAGE(name << " vs golden: max " << d.maxAbs << ", mean " << d.meanAbs << " steps");
    };
    // Example 07's scene in both orders.
    {
        gv::Volume volume(treeDesc(), std::make_shared<gvexample::SphereGpuProducer>());
        gvexample::OpenGlScene scene(kSize, kSize);
        const gv::Camera camera = gvexample::orbitCamera(30.0f, gvexample::OpenGlScene::kElevation,
                                                         gvexample::OpenGlScene::kDistance, 1.0f);
        for (auto order : {gvexample::CompositeOrder::GlFirst, gvexample::CompositeOrder::VoxelsFirst}) {
            const auto t0 = std::chrono::steady_clock::now();
            const gv::FrameStats s = scene.render(volume, camera, order, quality());
            MESSAGE("07 " << std::string(gvexample::compositeOrderName(order)) << ": " << msSince(t0) << " ms, " << s.rounds
                          << " rounds, " << s.bricksProduced << " bricks");
            CHECK(s.converged);
            const std::string name = std::string("interop/07_") + (order == gvexample::CompositeOrder::GlFirst ? "gl_first" : "voxels_first");
            golden(scene.framebuffer.readColor(), name);
        }
    }
    // Example 08's three proxies (the density ball at 30 degrees).
    {
        using gvexample::ProxyDemo;
        const gv::VolumeDesc desc = gvexample::densityBallTree(treeDesc(6));
        gv::Volume volume(desc, std::make_shared<gvexample::DensityBallGpuProducer>(ProxyDemo::ball()));
        gvexample::ProxyScene scene(volume, kSize, kSize);
        const gvexample::Mesh cutter(gvexample::cubeMesh());
        const gv::Camera orbit = gvexample::orbitCamera(30.0f, 20.0f, ProxyDemo::kDistance, 1.0f);
        const float a = glm::radians(30.0f);
        const gv::Camera camera = gvexample::withModel(orbit, ProxyDemo::volumeModel(a, orbit.model));
        gv::RenderOptions o = quality();
        o.lightDirection = gvexample::treeLightDirection(camera.model, gvexample::SceneLight().direction);
        volume.setTransferFunction(ProxyDemo::embers());
        gv::FrameStats s = scene.drawBox(volume, camera, camera.model, o);
        CHECK(s.converged);
        golden(gvexample::onBackground(scene.framebuffer.readColor()), "interop/08_box");
        s = scene.drawCarved(volume, camera, cutter, ProxyDemo::cutter(a), o);
        CHECK(s.converged);
        golden(gvexample::onBackground(gv::readTexture(scene.target.color)), "interop/08_mesh");
        s = scene.drawLayers(volume, camera, cutter, ProxyDemo::cutter(a), {ProxyDemo::glass(), ProxyDemo::embers(), ProxyDemo::glass()}, o);
        CHECK(s.converged);
        golden(gvexample::onBackground(scene.framebuffer.readColor()), "interop/08_layers");
    }
}
