// Soft shadows by cone tracing (gv_shadow_cone, glsl/gv/gigavoxels.glsl; issue "Cone effects",
// must-have 1): one cone from a point towards a sphere light, as wide as the light where it
// reaches it, against the brute force it stands for, the mean of 64 thin cones to points spread
// over the light's disc. On a floor under the sphere, across its shadow's edge.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/sphere_scene.hpp"
#include "harness.hpp"
#include "mandelbulb.hpp"
#include "sphere.hpp"

#include "gv/error.hpp"
#include "gv/gl/shader.hpp"
#include "gv/image.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

struct Visibility {
    std::vector<float> cone, brute, thinCones;
};

// Floor points of tree height 0.02 on a line across the shadow and its edge, with the light at
// `light` (tree space: centre, radius); the queries run in frames until the data they ask for is
// all there.
Visibility shadowOnTheFloor(gv::Volume& volume, const gv::gl::Program& program, const glm::vec4& light, int points) {
    std::vector<glm::vec4> queries;
    for (int i = 0; i < points; ++i) queries.push_back(glm::vec4(0.02f + 0.96f * (float(i) / float(points - 1)), 0.02f, 0.5f, 0.0f));
    gv::gl::Buffer buffer({queries.size() * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, nullptr, true, "shadow-queries"});
    std::vector<glm::vec4> out(queries.size());
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
    bool converged = false;
    for (int frame = 0; frame < 40 && !converged; ++frame) {
        buffer.upload(0, queries.size() * sizeof(glm::vec4), queries.data());
        volume.beginFrame(camera, 1, 1);
        buffer.bindBase(GL_SHADER_STORAGE_BUFFER, 15);
        program.use();
        glUniform4f(program.uniform("u_light"), light.x, light.y, light.z, light.w);
        // The start diameter: a voxel of level 3, about what a floor texel at this distance
        // would be drawn at. Much thinner cones step in voxels of level 8, over a thousand steps
        // per thin cone: 64 of them in one invocation then stopped after 28 on llvmpipe (Mesa
        // 22.3), whose loops give up after a bound on iterations (the thinCones count catches it).
        glUniform1f(program.uniform("u_start"), 1.0f / 64.0f);
        glDispatchCompute(GLuint(queries.size()), 1, 1);
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
        converged = volume.endFrame().converged;
    }
    REQUIRE(converged);
    buffer.download(0, out.size() * sizeof(glm::vec4), out.data());
    Visibility v;
    for (const glm::vec4& o : out) {
        v.cone.push_back(o.x);
        v.brute.push_back(o.y);
        v.thinCones.push_back(o.z);
    }
    return v;
}

} // namespace

TEST_CASE("shadows: a cone's soft shadow matches the mean of 64 thin shadow cones, and its penumbra widens with the light") {
    GV_REQUIRE_CONTEXT();
    gv::VolumeDesc desc = gvtest::treeDesc(8);
    desc.tree.brickPoolBytes = size_t(64) << 20;
    gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>());
    gv::gl::Program program =
        gv::gl::buildComputeProgram(gvtest::assembler().assembleFile("shadow_queries.comp", volume.glslDefines()));
    const int points = 64;
    double lastPenumbra = -1.0;
    // The bound, 0.05, up to a light half the sphere's radius; the widest light, as large
    // as the sphere, reads the root's levels near the light and measured 0.067.
    struct Light { float radius, maxError; };
    for (const Light l : {Light{0.0f, 0.05f}, Light{0.05f, 0.05f}, Light{0.1f, 0.05f}, Light{0.2f, 0.05f}, Light{0.4f, 0.075f}}) {
        const float radius = l.radius;
        CAPTURE(radius);
        // Above and to the side of the sphere (tree centre (0.5, 0.5, 0.5), radius 0.4): the
        // shadow falls on the floor's low x, its edge near x = 0.7.
        const Visibility v = shadowOnTheFloor(volume, program, glm::vec4(1.5f, 2.0f, 0.5f, radius), points);
        double error = 0.0;
        // The penumbra's width along the line, in points: each point counts by how far it is
        // from both full shadow and full light (min(v, 1 - v), so 0.5 for a point half lit).
        double penumbra = 0.0, brutePenumbra = 0.0;
        for (int i = 0; i < points; ++i) {
            error += std::abs(double(v.cone[size_t(i)]) - double(v.brute[size_t(i)]));
            penumbra += std::min(v.cone[size_t(i)], 1.0f - v.cone[size_t(i)]);
            brutePenumbra += std::min(v.brute[size_t(i)], 1.0f - v.brute[size_t(i)]);
        }
        error /= points;
        MESSAGE("light radius " << radius << ": mean |cone - 64 cones| " << error << ", penumbra width " << penumbra << " (64 cones "
                                << brutePenumbra << ") of " << points << " points; under the centre " << v.cone.front() << " / " << v.brute.front()
                                << ", at the far end " << v.cone.back() << " / " << v.brute.back());
        CHECK(error <= l.maxError);
        for (const float n : v.thinCones) CHECK(n == 64.0f);
        if (radius <= 0.2f) {
            CHECK(v.cone.front() < 0.05f);  // deep in the shadow: dark
            CHECK(v.cone.back() > 0.95f);   // past its edge: lit
        }
        CHECK(penumbra > lastPenumbra);
        lastPenumbra = penumbra;
    }
}

TEST_CASE("shadows: RenderOptions::shadows darkens what the Mandelbulb hides from the light and leaves the sphere's lit side as it was") {
    GV_REQUIRE_CONTEXT();
    gv::RenderTarget target(128, 128);
    const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
    const auto render = [&](gv::Volume& volume, bool shadows) {
        gv::RenderOptions o;
        o.mode = gv::RenderMode::Quality;
        o.shadows = shadows;
        const gv::FrameStats s = volume.renderFrame(cam, target, o);
        REQUIRE(s.converged);
        return gv::readTexture(target.color);
    };
    const auto luminance = [](const gv::Image& image) {
        double sum = 0.0;
        for (size_t i = 0; i < image.rgba.size(); i += 4) sum += image.rgba[i] + image.rgba[i + 1] + image.rgba[i + 2];
        return sum;
    };
    // A convex sphere shadows nothing of itself: its lit side keeps its colour (no self-shadow
    // acne from the shadow cone's start two voxels off the surface).
    {
        gv::VolumeDesc desc;
        desc.tree.brickPoolBytes = size_t(48) << 20;
        gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>());
        const gv::Image plain = render(volume, false), shadowed = render(volume, true);
        const gv::ImageDiff diff = gv::compareImages(shadowed, plain);
        MESSAGE("sphere with shadows against without: mean " << diff.meanAbs << ", max " << diff.maxAbs << ", " << diff.psnr << " dB");
        CHECK(diff.meanAbs <= 1.0);
    }
    // The Mandelbulb's lobes hide one another from the light.
    {
        gvexample::MandelbulbParams mb;
        gv::VolumeDesc desc;
        desc.tree.maxDepth = 6;
        desc.tree.brickPoolBytes = size_t(48) << 20;
        gvexample::configureMandelbulbTree(desc);
        gv::Volume volume(desc, std::make_shared<gvexample::MandelbulbGpuProducer>(mb));
        const gv::Image plain = render(volume, false), shadowed = render(volume, true);
        const double ratio = luminance(shadowed) / luminance(plain);
        MESSAGE("Mandelbulb with shadows: " << ratio << " of the light without");
        CHECK(ratio < 0.97);
        CHECK(ratio > 0.5);
    }
    gv::Volume volume(gv::VolumeDesc{}, std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderOptions bad;
    bad.lightAngularRadius = -0.1f;
    CHECK_THROWS_WITH_AS(volume.renderFrame(cam, target, bad), doctest::Contains("RenderOptions::lightAngularRadius"), gv::Error);
}

TEST_CASE("shadows: the renderer's one cone per ray draws what a cone per lit sample draws") {
    GV_REQUIRE_CONTEXT();
    // The library's renderer defers each ray's cone to the end of its march, anchored where the
    // ray's opacity reaches one half. A shading hook that calls gv_shade_default (GV_CUSTOM_SHADE) keeps the per-sample cones:
    // the reference, on the Mandelbulb, whose lobes shadow one another.
    constexpr int kSize = 192;
    gv::RenderTarget target(kSize, kSize);
    const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
    gvexample::MandelbulbParams mb;
    gv::VolumeDesc desc;
    desc.tree.maxDepth = 6;
    desc.tree.brickPoolBytes = size_t(48) << 20;
    gvexample::configureMandelbulbTree(desc);
    gv::VolumeDesc perSample = desc;
    perSample.shading.hookGlsl = "vec4 gv_shade(GvSample s) { return gv_shade_default(s); }\n";
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.shadows = true;
    o.lightAngularRadius = 0.1f;
    gv::Volume deferred(desc, std::make_shared<gvexample::MandelbulbGpuProducer>(mb));
    gv::Volume reference(perSample, std::make_shared<gvexample::MandelbulbGpuProducer>(mb));
    REQUIRE(deferred.renderFrame(cam, target, o).converged);
    const gv::Image a = gv::readTexture(target.color);
    REQUIRE(reference.renderFrame(cam, target, o).converged);
    const gv::Image b = gv::readTexture(target.color);
    gvtest::Tolerance close;
    close.maxAbs = 255;
    // Measured 0.62/255 and 39 dB (Mesa 22.3 llvmpipe): a lobe's samples behind the anchoring one
    // take its light, where the per-sample cones saw each their own.
    close.meanAbs = 1.5;
    close.minPsnr = 35.0;
    const gvtest::ImageCheck c = gvtest::checkImage(a, b, "shadows/per_ray_vs_per_sample", close);
    MESSAGE("one cone per ray against one per lit sample: mean " << c.meanAbs << "/255, max " << c.maxAbs << ", "
                                                                           << c.psnr << " dB");
}
