// An OpenGL floor receiving a voxel sphere's soft shadow (examples/scenes/soft_shadows.hpp,
// example 10-soft-shadows; issue "Cone effects", must-have 1 b and c): the shadow-map pass and
// the per-fragment cones against the exact visible fraction of a spherical light behind a sphere
// occluder, and against each other.
#include "common/gl_fixture.hpp"
#include "harness.hpp"
#include "soft_shadows.hpp"
#include "sphere.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kTexels = 256;           // shadow map side, and the top-down view's
constexpr float kOccluderRadius = 0.8f;  // the simple sphere (tree radius 0.4) placed by the harness's model (scale 2)

// Solid angle of the intersection of two spherical caps of half-angles a and b whose axes are
// g apart (Mazonka 2012, "Solid angle of conical surfaces, polyhedral cones, and intersecting
// spherical caps", eq. 49, for a, b <= pi/2):
//   O = 2 [pi - acos((cos g - cos a cos b) / (sin a sin b)) - acos((cos b - cos g cos a) / (sin g sin a)) cos a
//                - acos((cos a - cos g cos b) / (sin g sin b)) cos b]      for |a - b| < g < a + b,
// 0 for g >= a + b, and the smaller cap whole for g <= |a - b|.
double capOverlap(double a, double b, double g) {
    if (g >= a + b) return 0.0;
    if (g <= std::abs(a - b)) return 2.0 * kPi * (1.0 - std::cos(std::min(a, b)));
    const auto acosClamped = [](double x) { return std::acos(std::clamp(x, -1.0, 1.0)); };
    const double ca = std::cos(a), cb = std::cos(b), cg = std::cos(g), sa = std::sin(a), sb = std::sin(b), sg = std::sin(g);
    return 2.0 * (kPi - acosClamped((cg - ca * cb) / (sa * sb)) - acosClamped((cb - cg * ca) / (sg * sa)) * ca -
                  acosClamped((ca - cg * cb) / (sg * sb)) * cb);
}

// The exact share of a spherical light (centre l, radius a) that floor point p sees past a
// sphere occluder (centre c, radius rho) between them. From p the light is a cap of half-angle
// asin(a / |l - p|) and the occluder one of asin(rho / |c - p|), g apart; the occluder hides
// their overlap, and the light is uniformly bright over its solid angle (a Lambertian sphere's
// radiance is the same from every direction), so visible = 1 - overlap / (2 pi (1 - cos a')).
// A point light (a = 0) is seen or not: visible = (g > occluder angle).
// On the floor, by similar triangles through the occluder's rim, the penumbra is about
// 2 a d_of / d_lo wide (d_of: occluder to floor along the ray, d_lo: light to occluder): it
// grows linearly with the light's radius, from zero for a point light.
double visibleFraction(const glm::dvec3& p, const glm::dvec3& l, double a, const glm::dvec3& c, double rho) {
    const glm::dvec3 toLight = l - p, toOccluder = c - p;
    const double occluder = std::asin(std::min(rho / glm::length(toOccluder), 1.0));
    const double g = std::acos(std::clamp(glm::dot(glm::normalize(toLight), glm::normalize(toOccluder)), -1.0, 1.0));
    if (a <= 0.0) return g > occluder ? 1.0 : 0.0;
    const double light = std::asin(std::min(a / glm::length(toLight), 1.0));
    return 1.0 - capOverlap(light, occluder, g) / (2.0 * kPi * (1.0 - std::cos(light)));
}

// The floor square and light of these tests: the light above and to +x of the sphere (world
// centre 0, radius 0.8), so its shadow falls towards -x and the texel row through z = 0 crosses
// the shadow's centre and, on its +x side, the edge the light's radius softens.
gvexample::SoftShadowParams testParams(float lightRadius) {
    gvexample::SoftShadowParams p;
    p.light.centre = glm::vec3(2.0f, 2.6f, 0.0f);
    p.light.radius = lightRadius;
    p.floor.centre = glm::vec2(-0.75f, 0.0f);
    p.floor.halfSize = 1.75f;
    p.shadowMapSize = kTexels;
    p.shadows = gvexample::FloorShadows::ShadowMap;
    return p;
}

glm::vec3 texelPoint(const gvexample::FloorSquare& f, int i, int j) {
    const float side = 2.0f * f.halfSize / float(kTexels);
    return {f.centre.x - f.halfSize + (float(i) + 0.5f) * side, f.height, f.centre.y - f.halfSize + (float(j) + 0.5f) * side};
}

gv::VolumeDesc testDesc() {
    gv::VolumeDesc desc;
    desc.tree.maxDepth = 8;
    desc.tree.brickPoolBytes = size_t(192) << 20;  // the hard shadow's thin cones read the sphere fine: 12 581 bricks starved at 96 MiB
    desc.tree.nodePoolBytes = size_t(4) << 20;
    return desc;
}

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    return o;
}

// The harness's model with a camera straight above the floor square, orthographic, one pixel
// per shadow-map texel: x to the right, -z up, so the image read back (row 0 at the top) has the
// shadow map's rows in its order.
gv::Camera topDownCamera(const gvexample::FloorSquare& f) {
    gv::Camera c = gvexample::orbitCamera(0.0f, 0.0f, 3.0f, 1.0f);
    const glm::vec3 centre(f.centre.x, f.height, f.centre.y);
    c.view = glm::lookAt(centre + glm::vec3(0.0f, 5.0f, 0.0f), centre, glm::vec3(0.0f, 0.0f, -1.0f));
    c.projection = glm::ortho(-f.halfSize, f.halfSize, -f.halfSize, f.halfSize, 0.1f, 20.0f);
    return c;
}

struct Profile {
    std::vector<double> measured, exact;
};

// The shadow map's row through z = 0 (its middle), converged, beside the exact visibility.
Profile shadowMapRow(gv::Volume& volume, gvexample::SoftShadowScene& scene) {
    const gv::Camera camera = topDownCamera(scene.params.floor);
    const gv::FrameStats s = scene.computeShadowMap(volume, camera, quality());
    INFO(gvexample::frameStatsLine(s));
    REQUIRE(s.converged);
    const std::vector<float> map = scene.readShadowMap();
    const int row = kTexels / 2;
    Profile p;
    const gvexample::SphereLight& l = scene.params.light;
    for (int i = 0; i < kTexels; ++i) {
        p.measured.push_back(map[size_t(row) * kTexels + size_t(i)]);
        p.exact.push_back(visibleFraction(texelPoint(scene.params.floor, i, row), l.centre, l.radius, glm::dvec3(0.0), kOccluderRadius));
    }
    return p;
}

// The 10 % - 90 % rise of the shadow's +x edge, in texels: from the darkest texel outwards, the
// first to reach 0.1 and the first to reach 0.9, each placed between its texel and the one
// before by linear interpolation.
struct Edge {
    double at10 = 0.0, at90 = 0.0;
    double width() const { return at90 - at10; }
};
Edge risingEdge(const std::vector<double>& v) {
    const size_t darkest = size_t(std::min_element(v.begin(), v.end()) - v.begin());
    Edge e;
    const auto crossing = [&](double level) {
        for (size_t i = darkest + 1; i < v.size(); ++i)
            if (v[i] >= level) return double(i - 1) + (level - v[i - 1]) / std::max(v[i] - v[i - 1], 1e-9);
        return double(v.size());
    };
    e.at10 = crossing(0.1);
    e.at90 = crossing(0.9);
    return e;
}

double meanAbsDifference(const std::vector<double>& a, const std::vector<double>& b) {
    double sum = 0.0;
    for (size_t i = 0; i < a.size(); ++i) sum += std::abs(a[i] - b[i]);
    return sum / double(a.size());
}

} // namespace

TEST_CASE("shadow floor: the penumbra widens with the light radius and follows the exact visible fraction of the light") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(testDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gvexample::SoftShadowScene scene(volume, kTexels, kTexels, testParams(0.1f));
    double lastWidth = 0.0;
    for (const float radius : {0.1f, 0.2f, 0.4f, 0.6f}) {
        CAPTURE(radius);
        scene.params.light.radius = radius;
        const Profile p = shadowMapRow(volume, scene);
        const double error = meanAbsDifference(p.measured, p.exact);
        const Edge measured = risingEdge(p.measured), exact = risingEdge(p.exact);
        MESSAGE("light radius " << radius << " (world): mean |cone - exact| " << error << " over " << kTexels
                                << " texels; 10-90 % penumbra " << measured.width() << " texels (exact " << exact.width()
                                << "), its middle at " << 0.5 * (measured.at10 + measured.at90) << " (exact "
                                << 0.5 * (exact.at10 + exact.at90) << ")");
        // The row crosses the whole shadow: its light-side edge near the sphere and its far end,
        // 1.8 units further from it, where the cone reaching the occluder is widest and reads the
        // coarsest levels (for radius 0.4 about 0.4 wide there: the root's 8^3 voxels), whose
        // blurred rim lets too much light through: at the far end the cone saw 0.96 where the
        // disc is 0.51 seen. That is the method's error, not the floor's: the mean of 64 thin
        // cones per texel (SoftShadowParams::lightSamples 64, 7 minutes on llvmpipe, so not
        // run here) was 0.007-0.008 off the exact fraction for every radius. Measured with one
        // cone: 0.019, 0.047, 0.091, 0.088. Bounds: the 0.05 for lights up to a quarter
        // of the occluder's radius, 0.10 for wider ones (test_shadows.cpp measured 0.067 against
        // the thin cones for a light as wide as the sphere).
        CHECK(error <= (radius <= 0.2f ? 0.05 : 0.10));
        CHECK(measured.width() > lastWidth);
        // Within a factor of two of the exact width: the cone's profile is not the disc's, but
        // it must scale with it. Measured 1.2-1.4 times the exact width (test_shadows.cpp: the
        // cone's penumbra is the wider one), its middle 0.6-7.7 texels towards the shadow (the
        // far rim's too-light coarse levels shrink it): bounded by 0.6 of the exact width + 2.
        CHECK(measured.width() > 0.5 * exact.width());
        CHECK(measured.width() < 2.0 * exact.width());
        CHECK(std::abs(0.5 * (measured.at10 + measured.at90) - 0.5 * (exact.at10 + exact.at90)) < 0.6 * exact.width() + 2.0);
        lastWidth = measured.width();
    }
}

TEST_CASE("shadow floor: a light of radius 0 casts a hard edge where the occluder's tangent rays meet the floor") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(testDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gvexample::SoftShadowScene scene(volume, kTexels, kTexels, testParams(0.0f));
    const Profile p = shadowMapRow(volume, scene);
    const Edge measured = risingEdge(p.measured), exact = risingEdge(p.exact);
    MESSAGE("point light: 10-90 % edge " << measured.width() << " texels at " << measured.at10 << "-" << measured.at90
                                         << ", exact edge at " << exact.at90 << "; mean |cone - exact| "
                                         << meanAbsDifference(p.measured, p.exact));
    // The cone starts one texel wide (what the texel stands for) and stays so: its edge spreads
    // over about that, plus the voxel sphere's one-voxel coverage ramp.
    CHECK(measured.width() <= 2.5);
    CHECK(std::abs(measured.at10 - exact.at90) <= 2.5);
    CHECK(std::abs(measured.at90 - exact.at90) <= 2.5);
}

TEST_CASE("shadow floor: the shadow-map pass and the per-fragment cones give the floor the same shadow") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(testDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gvexample::SoftShadowScene scene(volume, kTexels, kTexels, testParams(0.3f));
    const gv::Camera camera = topDownCamera(scene.params.floor);
    REQUIRE(scene.computeShadowMap(volume, camera, quality()).converged);
    const std::vector<float> map = scene.readShadowMap();

    // The same floor drawn from above, one pixel per texel, each fragment marching its own cone
    // inside the feedback rounds; the fragment's footprint (its derivatives) is one texel.
    scene.params.shadows = gvexample::FloorShadows::PerFragment;
    const gvexample::Framebuffer view(kTexels, kTexels);
    const gv::FrameStats s = scene.drawFloor(volume, camera, quality(), view, true);
    REQUIRE(s.converged);
    CHECK(s.raysMade);
    const gv::Image image = view.readColor();
    double sum = 0.0, shadowed = 0.0;
    size_t outliers = 0;
    for (size_t t = 0; t < map.size(); ++t) {
        const double fragment = image.rgba[4 * t] / 255.0;
        const double d = std::abs(fragment - double(map[t]));
        sum += d;
        if (d > 0.05) ++outliers;
        shadowed += 1.0 - map[t];
    }
    const double mean = sum / double(map.size());
    MESSAGE("per fragment against the shadow map: mean |difference| " << mean << ", " << outliers << " of " << map.size()
                                                                        << " texels differ by more than 0.05; shadowed share "
                                                                        << shadowed / double(map.size()));
    // Both march the same cone from the same point (the 8-bit colour rounds the fragment's to
    // 1/255); what may differ is which levels the cache held when each converged.
    CHECK(mean <= 0.01);
    CHECK(outliers <= map.size() / 200);
    CHECK(shadowed / double(map.size()) > 0.05);  // the shadow is on this floor at all
}
