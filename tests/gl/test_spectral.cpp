// Spectral rendering (RenderOptions::spectral; glsl/gv/spectral.glsl, gv/spectral_display.comp;
// src/gv/spectral.hpp): K bands marched instead of RGB. Checked against what they stand for: with
// flat spectra and the RGB-group display the RGB renderer's image; through a homogeneous slab
// of known absorption spectrum, Beer-Lambert's transmitted colour; and the colour matching
// functions and their display weights against known values of CIE 1931.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/sphere_scene.hpp"

#include "gv/error.hpp"
#include "gv/image.hpp"
#include "gv/spectral.hpp"
#include "gv/volume.hpp"

#include "density_ball.hpp"
#include "spectral_scene.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

// A homogeneous slab z0 <= z <= z1 (tree space) across the whole cube: an R32F density of 1
// inside, drawn through a transfer function whose opacity gives extinction kExtinction per
// tree unit. Nodes wholly inside (their brick's border included) are constant, so a ray crosses
// the interior in exact segments; the faces are bricks with the density's one-voxel ramp.
constexpr float kExtinction = 1.6f;  // grey extinction per tree unit

class SlabProducer final : public gv::GpuProducer {
public:
    SlabProducer(float z0, float z1) : z0_(z0), z1_(z1) {}
    std::string name() const override { return "slab (test)"; }
    std::string glsl() const override {
        return R"(
uniform float u_z0, u_z1;
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    float voxel = boxSize / float(GV_BRICK_SIZE);
    float lo = boxMin.z - voxel, hi = boxMin.z + boxSize + voxel;
    if (hi <= u_z0 || lo >= u_z1) return GV_ANSWER_EMPTY;
    if (lo >= u_z0 && hi <= u_z1) {
        constantValue = floatBitsToUint(1.0);
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    // The share of the voxel's z extent inside the slab.
    float inside = clamp(min(p.z + 0.5 * voxelSize, u_z1) - max(p.z - 0.5 * voxelSize, u_z0), 0.0, voxelSize) / voxelSize;
    channels[0] = vec4(inside);
    channels[1] = channels[2] = channels[3] = vec4(0.0);
}
)";
    }
    void setUniforms(const gv::gl::Program& p) const override {
        glUniform1f(p.uniform("u_z0"), z0_);
        glUniform1f(p.uniform("u_z1"), z1_);
    }

private:
    float z0_, z1_;
};

gv::VolumeDesc slabTree() {
    gv::VolumeDesc d = gvtest::treeDesc(8);
    d.tree.channels = {{gv::ChannelFormat::R32F, "density"}};
    d.shading.transferFunction = true;
    d.shading.normals = gv::NormalSource::None;
    return d;
}

// Density 0 transparent, 1 white with the opacity that gives kExtinction per tree unit.
gv::TransferFunction slabTransfer() {
    gv::TransferFunction tf;
    tf.opacityLength = 1.0f / 256.0f;
    const float a = 1.0f - std::exp(-kExtinction * tf.opacityLength);
    tf.table = {glm::vec4(1.0f, 1.0f, 1.0f, 0.0f), glm::vec4(1.0f, 1.0f, 1.0f, a)};
    return tf;
}

// Looking down -z at the cube's centre, orthographic over [0.2, 0.8]^2 (tree = world).
gv::Camera alongZ() {
    gv::Camera c;
    c.view = glm::lookAt(glm::vec3(0.5f, 0.5f, 3.0f), glm::vec3(0.5f), glm::vec3(0.0f, 1.0f, 0.0f));
    c.projection = glm::ortho(-0.3f, 0.3f, -0.3f, 0.3f, 0.5f, 10.0f);
    return c;
}

using gvexample::dichroicAbsorption;  // the example's medium

gv::RenderOptions spectralOptions(uint32_t bands, gv::SpectralOptions::Display display) {
    gv::RenderOptions o = gvtest::quality();
    o.spectral.bands = bands;
    o.spectral.display = display;
    return o;
}

glm::vec4 pixel(const gv::Image& img, int x, int y) {
    const uint8_t* p = &img.rgba[(size_t(y) * size_t(img.width) + size_t(x)) * 4];
    return glm::vec4(p[0], p[1], p[2], p[3]);
}

} // namespace

TEST_CASE("spectral: the CIE 1931 fit and the display weights match known values") {
    // y-bar's peak near 555 nm, x-bar's near 600 nm, z-bar's near 445 nm (CIE 1931 2-degree tables:
    // y(555) = 1.000, x(600) = 1.062, z(445) = 1.78; the fit is within a few per cent).
    CHECK(gv::cie1931(555.0f).y == doctest::Approx(1.0).epsilon(0.03));
    CHECK(gv::cie1931(600.0f).x == doctest::Approx(1.062).epsilon(0.04));
    CHECK(gv::cie1931(445.0f).z == doctest::Approx(1.78).epsilon(0.05));
    CHECK(gv::cie1931(700.0f).y < 0.01);
    gv::SpectralOptions o;
    o.bands = 16;
    // Radiance 1 in every band is white, and the display of it through the CPU twin too.
    glm::vec3 white(0.0f);
    for (const glm::vec4& w : gv::spectralDisplayWeights(o)) white += glm::vec3(w);
    CHECK(white.r == doctest::Approx(1.0));
    CHECK(white.g == doctest::Approx(1.0));
    CHECK(white.b == doctest::Approx(1.0));
    // A long-wavelength band alone is red, a short one blue, the middle green.
    const std::vector<glm::vec4> w = gv::spectralDisplayWeights(o);
    CHECK(w[14].r > 5.0f * std::max(w[14].g, 0.0f));
    CHECK(w[2].b > 5.0f * std::max(w[2].r, 0.0f));
    CHECK(w[7].g > w[7].r);
    CHECK(gv::bandGroup(o, 15) == 0u);
    CHECK(gv::bandGroup(o, 7) == 1u);
    CHECK(gv::bandGroup(o, 0) == 2u);
}

TEST_CASE("spectral: with flat spectra the K-band render equals the RGB render") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 192;
    gv::RenderTarget target(kSize, kSize);
    const gvtest::Tolerance same = gvtest::meanAndOutliers(1.0, 0, 8);  // the acceptance bound: mean <= 1/255
    const gv::RenderOptions rgb = gvtest::quality();
    for (uint32_t bands : {3u, 9u, 16u}) {
        CAPTURE(bands);
        const gv::RenderOptions flat = spectralOptions(bands, gv::SpectralOptions::Display::RgbGroups);
        {  // opaque, lit: the sphere
            gv::Volume volume(gvtest::atUserSize(gvtest::treeDesc(10)), gvtest::gpuSphere());
            gv::FrameStats stats;
            const gv::Image expected = gvtest::renderImage(volume, target, gvtest::camera(), rgb, &stats);
            CHECK(stats.converged);
            const gv::Image actual = gvtest::renderImage(volume, target, gvtest::camera(), flat, &stats);
            CHECK(stats.converged);
            const gvtest::ImageCheck c = gvtest::checkImage(actual, expected, "spectral/flat_sphere_" + std::to_string(bands), same);
            MESSAGE(bands << " bands, sphere: mean " << c.meanAbs << "/255, max " << c.maxAbs);
        }
        {  // semi-transparent, through a transfer function: the density ball
            gv::Volume volume(gvexample::densityBallTree(gvtest::treeDesc(9)),
                              std::make_shared<gvexample::DensityBallGpuProducer>());
            volume.setTransferFunction(gv::TransferFunction::preset("fire"));
            const gv::Image expected = gvtest::renderImage(volume, target, gvtest::camera(), rgb);
            const gv::Image actual = gvtest::renderImage(volume, target, gvtest::camera(), flat);
            const gvtest::ImageCheck c = gvtest::checkImage(actual, expected, "spectral/flat_ball_" + std::to_string(bands), same);
            MESSAGE(bands << " bands, density ball: mean " << c.meanAbs << "/255, max " << c.maxAbs);
        }
    }
}

TEST_CASE("spectral: a homogeneous slab transmits the Beer-Lambert colour of its absorption spectrum") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 96;
    gv::RenderTarget target(kSize, kSize);
    for (const float thickness : {0.25f, 0.5f}) {
        CAPTURE(thickness);
        gv::Volume volume(slabTree(), std::make_shared<SlabProducer>(0.75f - thickness, 0.75f));
        volume.setTransferFunction(slabTransfer());
        gv::RenderOptions o = spectralOptions(16, gv::SpectralOptions::Display::Cie1931);
        o.spectral.emission = 0.0f;  // a filter: it only absorbs
        o.spectral.absorption = dichroicAbsorption(o.spectral);
        o.spectral.backlight.assign(16, 1.0f);  // white light behind it
        // Beer-Lambert per band, then the display's colour matching (its CPU twin).
        std::vector<float> none(16, 0.0f), transmitted(16);
        for (size_t k = 0; k < 16; ++k) transmitted[k] = std::exp(-kExtinction * o.spectral.absorption[k] * thickness);
        const glm::vec4 expected = 255.0f * gv::spectralPixelColour(o.spectral, none, transmitted);
        gv::FrameStats stats;
        const gv::Image image = gvtest::renderImage(volume, target, alongZ(), o, &stats);
        CHECK(stats.converged);
        float worst = 0.0f;
        for (int y = 0; y < kSize; y += 5)
            for (int x = 0; x < kSize; x += 5) {
                const glm::vec4 d = glm::abs(pixel(image, x, y) - expected);
                worst = std::max(worst, std::max(std::max(d.r, d.g), d.b));
            }
        const glm::vec4 centre = pixel(image, kSize / 2, kSize / 2);
        MESSAGE("slab " << thickness << ": expected (" << expected.r << ", " << expected.g << ", " << expected.b
                        << "), centre pixel (" << centre.r << ", " << centre.g << ", " << centre.b << "), worst channel off "
                        << worst << "/255");
        CHECK(worst <= 2.0f);
        // The log optical-depth view of band 15 (680-702 nm): log10(extinction * absorption * thickness).
        o.spectral.display = gv::SpectralOptions::Display::LogOpticalDepth;
        o.spectral.logDepthBand = 15;
        const gv::Image depthView = gvtest::renderImage(volume, target, alongZ(), o);
        const glm::vec4 expectedDepth = 255.0f * gv::spectralPixelColour(o.spectral, none, transmitted);
        CHECK(std::abs(pixel(depthView, kSize / 2, kSize / 2).r - expectedDepth.r) <= 2.0f);
    }
}

TEST_CASE("spectral: a dichroic medium turns from green to red with thickness, which RGB averages cannot follow") {
    GV_REQUIRE_CONTEXT();
    // Pumpkin-seed oil's dichromatism (Kreft and Kreft 2007): two clear windows, a narrow one in
    // the green and a wide one in the red. Thin layers look green (the eye is most sensitive
    // there), thick ones red (the narrow window is closed first). Averaged into three bands the
    // windows smear into the opaque parts around them and the hue shift is lost.
    gv::SpectralOptions sixteen;
    sixteen.bands = 16;
    sixteen.emission = 0.0f;
    sixteen.absorption = dichroicAbsorption(sixteen);
    sixteen.backlight.assign(16, 1.0f);
    auto hue = [&](float thickness) {
        std::vector<float> none(16, 0.0f), t(16);
        for (size_t k = 0; k < 16; ++k) t[k] = std::exp(-kExtinction * sixteen.absorption[k] * thickness);
        return gv::spectralPixelColour(sixteen, none, t);
    };
    const glm::vec4 thin = hue(0.125f), thick = hue(0.75f);
    MESSAGE("16 bands: thin (" << thin.r << ", " << thin.g << ", " << thin.b << "), thick (" << thick.r << ", " << thick.g
                               << ", " << thick.b << ")");
    CHECK(thin.g > thin.r);
    CHECK(thick.r > thick.g);

    // And the renderer shows it: the slab at both thicknesses, 16 bands.
    gv::RenderTarget target(32, 32);
    for (const float thickness : {0.125f, 0.75f}) {
        gv::Volume volume(slabTree(), std::make_shared<SlabProducer>(0.75f - thickness, 0.75f));
        volume.setTransferFunction(slabTransfer());
        gv::RenderOptions o = spectralOptions(16, gv::SpectralOptions::Display::Cie1931);
        o.spectral = sixteen;
        const glm::vec4 c = pixel(gvtest::renderImage(volume, target, alongZ(), o), 16, 16);
        MESSAGE("slab " << thickness << ": (" << c.r << ", " << c.g << ", " << c.b << ")");
        if (thickness < 0.2f) CHECK(c.g > c.r);
        else CHECK(c.r > c.g);
    }
}

TEST_CASE("spectral: bad spectral parameters are refused naming the field") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(gvtest::treeDesc(8), gvtest::gpuSphere());
    gv::RenderTarget target(32, 32);
    gv::RenderOptions o = spectralOptions(17, gv::SpectralOptions::Display::Cie1931);
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("spectral.bands"), gv::Error);
    o.spectral.bands = 8;
    o.spectral.absorption = {1.0f, 2.0f};
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("spectral.absorption"), gv::Error);
    o.spectral.absorption.assign(8, 1.0f);
    o.spectral.absorption[3] = -1.0f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("spectral.absorption[3]"), gv::Error);
    o.spectral.absorption.clear();
    o.spectral.backlight.assign(8, std::nanf(""));
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("spectral.backlight[0]"), gv::Error);
    o.spectral.backlight.clear();
    o.spectral.wavelengthMin = 700.0f;
    o.spectral.wavelengthMax = 400.0f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("spectral.wavelengthMin"), gv::Error);
    o.spectral.wavelengthMin = 380.0f;
    o.spectral.wavelengthMax = 730.0f;
    o.spectral.logDepthBand = 8;
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("spectral.logDepthBand"), gv::Error);
    o.spectral.logDepthBand = -1;
    o.spectral.display = gv::SpectralOptions::Display(7);
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("spectral.display"), gv::Error);
    o.spectral.display = gv::SpectralOptions::Display::Cie1931;
    o.spectral.emission = -0.5f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(gvtest::camera(), target, o), doctest::Contains("spectral.emission"), gv::Error);
    o.spectral.emission = 1.0f;
    CHECK_NOTHROW(volume.renderFrame(gvtest::camera(), target, o));
}

TEST_CASE("spectral: a hook's spectrum (hookSpectrum) draws what the same absorption given as options draws") {
    GV_REQUIRE_CONTEXT();
    constexpr int kSize = 48;
    gv::RenderTarget target(kSize, kSize);
    gv::VolumeDesc hooked = slabTree();
    // Band k absorbs 1 + k times the grey extinction; guarded, as RGB renders compile it too.
    hooked.shading.hookGlsl = R"(
#ifdef GV_SPECTRAL_BANDS
void gv_spectrum(GvSample s, vec4 shaded, out float extinction[GV_SPECTRAL_BANDS], out float source[GV_SPECTRAL_BANDS]) {
    gv_spectrum_default(s, shaded, extinction, source);
    for (uint k = 0u; k < GV_SPECTRAL_BANDS; ++k) extinction[k] *= 1.0 + float(k);
}
#endif
)";
    hooked.shading.hookShades = false;
    hooked.shading.hookSpectrum = true;
    gv::Volume byHook(hooked, std::make_shared<SlabProducer>(0.25f, 0.75f));
    gv::Volume byOptions(slabTree(), std::make_shared<SlabProducer>(0.25f, 0.75f));
    byHook.setTransferFunction(slabTransfer());
    byOptions.setTransferFunction(slabTransfer());
    gv::RenderOptions o = spectralOptions(8, gv::SpectralOptions::Display::Cie1931);
    o.spectral.emission = 0.0f;
    o.spectral.backlight.assign(8, 1.0f);
    const gv::Image fromHook = gvtest::renderImage(byHook, target, alongZ(), o);
    for (uint32_t k = 0; k < 8; ++k) o.spectral.absorption.push_back(1.0f + float(k));
    const gv::Image fromOptions = gvtest::renderImage(byOptions, target, alongZ(), o);
    gvtest::Tolerance same;
    same.maxAbs = 1;
    same.meanAbs = 0.5;
    gvtest::checkImage(fromHook, fromOptions, "spectral/hook", same);
    // And the RGB render of the hooked volume still compiles and draws the slab.
    const gv::Image rgb = gvtest::renderImage(byHook, target, alongZ(), gvtest::quality());
    CHECK(pixel(rgb, kSize / 2, kSize / 2).a > 0.0f);
}
