// Lens maps (RenderOptions::lensMap; gv_lens_ray in glsl/gv/camera.glsl): fisheye, panorama,
// magnifier and the user's ray map, each against what it must show by its formula or by an
// ordinary camera that sees the same, and the cone following the map's footprint (a magnified
// region reads finer levels).
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/sphere_scene.hpp"

#include "gv/error.hpp"
#include "gv/image.hpp"
#include "gv/volume.hpp"

#include "sphere.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace {

constexpr float kPi = 3.14159265f;
constexpr float kSphereRadius = 0.8f;  // world units (the sphere producer's radius 0.4 in tree space, model x2)

// The examples' orbit model and projection, the eye `distance` from the sphere's centre.
gv::Camera orbitAt(float distance, float azimuth = 30.0f, float elevation = 20.0f, float aspect = 1.0f) {
    return gvexample::orbitCamera(azimuth, elevation, distance, aspect);
}

gv::RenderOptions withLensMap(gv::LensMap::Kind kind) {
    gv::RenderOptions o = gvtest::quality();
    o.lensMap.kind = kind;
    return o;
}

// Of the pixels that the render or the expected silhouette covers, the share where both agree
// (covered: alpha >= 128 in the render, the pixel centre's direction inside the sphere's
// angular radius for the expectation): the intersection over the union.
double silhouetteAgreement(const gv::Image& image, const std::function<bool(int x, int y)>& expectedCovered,
                           int* union_ = nullptr) {
    int both = 0, either = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            // gv::Image rows run top-down; window y runs up.
            const bool drawn = image.rgba[(size_t(y) * size_t(image.width) + size_t(x)) * 4 + 3] >= 128;
            const bool expected = expectedCovered(x, image.height - 1 - y);
            both += drawn && expected;
            either += drawn || expected;
        }
    if (union_) *union_ = either;
    return either ? double(both) / double(either) : 0.0;
}

// Angle between the eye-space view axis (-z) and an eye-space direction.
float offAxis(const glm::vec3& eyeDir) { return std::acos(glm::clamp(-glm::normalize(eyeDir).z, -1.0f, 1.0f)); }

} // namespace

TEST_CASE("lens maps: a sphere ahead of a 180 degree fisheye is the disc the equidistant formula predicts") {
    GV_REQUIRE_CONTEXT();
    // Close enough for a wide disc: the sphere subtends asin(0.8 / 1.25) = 39.8 degrees, a disc
    // of radius 128 * 39.8 / 90 = 56.6 pixels (equidistant: r = R * angle / (fov / 2)).
    constexpr int kSize = 256;
    constexpr float kDistance = 1.25f;
    gv::Volume volume(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
    gv::RenderTarget target(kSize, kSize);
    gv::FrameStats stats;
    const gv::Image image =
        gvtest::renderImage(volume, target, orbitAt(kDistance), withLensMap(gv::LensMap::Kind::Fisheye), &stats);
    CHECK(stats.converged);
    const float angularRadius = std::asin(kSphereRadius / kDistance);
    const float halfFov = 0.5f * kPi;
    int covered = 0;
    const double agreement = silhouetteAgreement(
        image,
        [&](int x, int y) {
            const glm::vec2 u = (glm::vec2(float(x), float(y)) + 0.5f - 0.5f * float(kSize)) / (0.5f * float(kSize));
            return glm::length(u) <= 1.0f && glm::length(u) * halfFov <= angularRadius;
        },
        &covered);
    const double predictedArea = kPi * std::pow(0.5 * kSize * angularRadius / halfFov, 2.0);
    MESSAGE("fisheye: silhouette agreement " << agreement << " over " << covered << " pixels (predicted disc "
                                             << predictedArea << " pixels)");
    CHECK(agreement >= 0.99);
    // Not a perspective projection that happens to match: tan instead of the angle would make the
    // disc 1.29x wider (tan(39.8) / 39.8 in radians).
    CHECK(double(covered) < 1.1 * predictedArea);
    // Outside the image circle the lens sends no ray: the corners stay empty.
    CHECK(image.rgba[3] == 0);
}

TEST_CASE("lens maps: a panorama shows the sphere where its angular radius around the view axis says") {
    GV_REQUIRE_CONTEXT();
    constexpr int kWidth = 512, kHeight = 256;
    constexpr float kDistance = 1.6f;  // 30 degrees: a disc of 42.7 pixels radius at the image centre
    gv::Volume volume(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
    gv::RenderTarget target(kWidth, kHeight);
    gv::FrameStats stats;
    const gv::Image image = gvtest::renderImage(volume, target, orbitAt(kDistance, 30.0f, 20.0f, 2.0f),
                                                withLensMap(gv::LensMap::Kind::Panorama), &stats);
    CHECK(stats.converged);
    const float angularRadius = std::asin(kSphereRadius / kDistance);
    int covered = 0;
    const double agreement = silhouetteAgreement(
        image,
        [&](int x, int y) {
            const float lon = ((float(x) + 0.5f) / float(kWidth) * 2.0f - 1.0f) * kPi;
            const float lat = ((float(y) + 0.5f) / float(kHeight) * 2.0f - 1.0f) * 0.5f * kPi;
            const glm::vec3 dir(std::cos(lat) * std::sin(lon), std::sin(lat), -std::cos(lat) * std::cos(lon));
            return offAxis(dir) <= angularRadius;
        },
        &covered);
    MESSAGE("panorama: silhouette agreement " << agreement << " over " << covered << " pixels");
    CHECK(agreement >= 0.99);
    CHECK(covered > 4000);
}

TEST_CASE("lens maps: the magnifier's disc shows a zoomed camera's image and reads one level finer") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 256;
    constexpr float kZoom = 2.0f, kRadius = 0.5f;  // NDC: a disc of 64 pixels radius at the centre
    // Every sample shades as its level (red = level / 16, opaque): the image is the level map.
    gv::VolumeDesc desc = gvtest::atUserSize(gvtest::treeDesc(10));
    desc.shading.hookGlsl = "vec4 gv_shade(GvSample s) { return vec4(float(s.level) / 16.0, 0.0, 0.0, 1.0); }\n";
    gv::Volume levels(desc, gvtest::gpuSphere());
    gv::Volume shaded(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
    gv::RenderTarget target(kSize, kSize);
    const gv::Camera cam = gvtest::camera();
    gv::RenderOptions magnified = withLensMap(gv::LensMap::Kind::Magnifier);
    magnified.lensMap.zoom = kZoom;
    magnified.lensMap.magnifierRadius = kRadius;

    // Inside the disc the magnifier is the camera whose image is zoomed by kZoom about the
    // centre: the same projection with x and y scaled (NDC / zoom gives the same ray).
    gv::Camera zoomed = cam;
    zoomed.projection = glm::scale(glm::mat4(1.0f), glm::vec3(kZoom, kZoom, 1.0f)) * cam.projection;
    gv::FrameStats stats;
    const gv::Image lens = gvtest::renderImage(shaded, target, cam, magnified, &stats);
    CHECK(stats.converged);
    const gv::Image reference = gvtest::renderImage(shaded, target, zoomed, gvtest::quality());
    const gv::Image plain = gvtest::renderImage(shaded, target, cam, gvtest::quality());
    // Compared inside the disc (less a pixel at the rim), the rest against the plain camera.
    gv::Image lensInside = lens, refInside = reference, lensOutside = lens, refOutside = plain;
    const float rimPixels = kRadius * 0.5f * float(kSize);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const float r = glm::length(glm::vec2(float(x), float(y)) + 0.5f - 0.5f * float(kSize));
            const size_t i = (size_t(y) * kSize + size_t(x)) * 4;
            for (int c = 0; c < 4; ++c) {
                if (r > rimPixels - 1.5f) lensInside.rgba[i + size_t(c)] = refInside.rgba[i + size_t(c)] = 0;
                if (r < rimPixels + 1.5f) lensOutside.rgba[i + size_t(c)] = refOutside.rgba[i + size_t(c)] = 0;
            }
        }
    const gvtest::Tolerance same = gvtest::meanAndOutliers(1.0, 8);
    gvtest::checkImage(lensInside, refInside, "lens_maps/magnifier_inside", same);
    gvtest::checkImage(lensOutside, refOutside, "lens_maps/magnifier_outside", same);

    // The level map: the median drawn level inside the disc against the ring outside it, both
    // on the sphere (the same distance from the eye, within the sphere's radius).
    const gv::Image levelImage = gvtest::renderImage(levels, target, cam, magnified);
    std::vector<int> inside, outside;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t i = (size_t(y) * kSize + size_t(x)) * 4;
            if (levelImage.rgba[i + 3] < 250) continue;
            const float r = glm::length(glm::vec2(float(x), float(y)) + 0.5f - 0.5f * float(kSize));
            const int level = int(std::lround(double(levelImage.rgba[i]) * 16.0 / 255.0));
            if (r < rimPixels - 4.0f) inside.push_back(level);
            else if (r > rimPixels + 4.0f && r < rimPixels + 24.0f) outside.push_back(level);
        }
    REQUIRE(inside.size() > 1000);
    REQUIRE(outside.size() > 1000);
    auto median = [](std::vector<int> v) {
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
        return v[v.size() / 2];
    };
    MESSAGE("magnifier x" << kZoom << ": median level " << median(inside) << " inside the disc, " << median(outside)
                          << " outside");
    CHECK(median(inside) >= median(outside) + 1);
}

TEST_CASE("lens maps: a ray map of the camera's own directions renders the camera's image") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 512;  // the size users see: outliers counted there
    gv::Volume volume(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
    gv::RenderTarget target(kSize, kSize);
    const gv::Camera cam = gvtest::camera();
    // Eye-space direction of each pixel centre through the camera's projection.
    const glm::mat4 eyeFromNdc = glm::inverse(cam.projection);
    std::vector<float> directions(size_t(kSize) * kSize * 4, 0.0f);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const glm::vec2 ndc = (glm::vec2(float(x), float(y)) + 0.5f) / float(kSize) * 2.0f - 1.0f;
            const glm::vec4 far = eyeFromNdc * glm::vec4(ndc, 1.0f, 1.0f);
            const glm::vec3 d = glm::normalize(glm::vec3(far) / far.w);
            float* texel = &directions[(size_t(y) * kSize + size_t(x)) * 4];
            texel[0] = d.x, texel[1] = d.y, texel[2] = d.z, texel[3] = 0.0f;  // w 0: cone from the neighbours
        }
    gv::gl::Texture map({GL_TEXTURE_2D, GL_RGBA32F, kSize, kSize, 1, 1, GL_LINEAR, "test-ray-map"});
    glTextureSubImage2D(map.id(), 0, 0, 0, kSize, kSize, GL_RGBA, GL_FLOAT, directions.data());
    gv::RenderOptions mapped = withLensMap(gv::LensMap::Kind::Texture);
    mapped.lensMap.directions = &map;
    gv::FrameStats stats;
    const gv::Image fromMap = gvtest::renderImage(volume, target, cam, mapped, &stats);
    CHECK(stats.converged);
    const gv::Image camera = gvtest::renderImage(volume, target, cam, gvtest::quality());
    const gvtest::Tolerance same = gvtest::meanAndOutliers(1.0, 4);
    gvtest::checkImage(fromMap, camera, "lens_maps/ray_map_pinhole", same);
}

TEST_CASE("lens maps: bad lens map parameters are refused naming the field") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(gvtest::treeDesc(8), gvtest::gpuSphere());
    gv::RenderTarget target(32, 32);
    const gv::Camera cam = gvtest::camera();
    gv::RenderOptions o = withLensMap(gv::LensMap::Kind::Fisheye);
    o.lensMap.fieldOfView = 0.0f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap.fieldOfView"), gv::Error);
    o.lensMap.fieldOfView = std::nanf("");
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap.fieldOfView"), gv::Error);
    o = withLensMap(gv::LensMap::Kind::Magnifier);
    o.lensMap.zoom = 0.0f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap.zoom"), gv::Error);
    o.lensMap.zoom = 2.0f;
    o.lensMap.magnifierRadius = -1.0f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap.magnifierRadius"), gv::Error);
    o = withLensMap(gv::LensMap::Kind::Texture);
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap.directions"), gv::Error);
    gv::gl::Texture wrongFormat({GL_TEXTURE_2D, GL_RGBA8, 32, 32, 1, 1, GL_NEAREST, "test-rgba8"});
    o.lensMap.directions = &wrongFormat;
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap.directions"), gv::Error);
    gv::gl::Texture wrongSize({GL_TEXTURE_2D, GL_RGBA32F, 16, 32, 1, 1, GL_NEAREST, "test-small"});
    o.lensMap.directions = &wrongSize;
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap.directions"), gv::Error);
    o = withLensMap(gv::LensMap::Kind::Fisheye);
    o.lensRadius = 0.1f;
    o.focusDistance = 2.0f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap"), gv::Error);
    o = withLensMap(gv::LensMap::Kind(9));
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, o), doctest::Contains("lensMap.kind"), gv::Error);
    // And a good one still renders after the refusals.
    CHECK_NOTHROW(volume.renderFrame(cam, target, withLensMap(gv::LensMap::Kind::Fisheye)));
}
