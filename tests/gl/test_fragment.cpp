// The GLSL library is includable in a user's fragment shader (ARCHITECTURE.md §6): the same
// functions the compute renderer calls give the same image when a full-screen triangle calls them.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/error.hpp"
#include "gv/log.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int kSize = 96;

gv::VolumeDesc sphereDesc() {
    gv::VolumeDesc desc;
    desc.tree.brickPoolBytes = size_t(24) << 20;
    desc.tree.nodePoolBytes = size_t(1) << 20;
    return desc;
}

gv::Camera testCamera() { return gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f); }

int maxAlpha(const gv::Image& image) {
    int most = 0;
    for (size_t i = 3; i < image.rgba.size(); i += 4) most = std::max(most, int(image.rgba[i]));
    return most;
}

// Converges `volume` for the camera in quality mode, then renders a frozen frame, which leaves
// the frame block holding this camera with feedback off: the compute renderer's image.
gv::Image convergedComputeImage(gv::Volume& volume, const gv::Camera& camera) {
    gv::RenderTarget target(kSize, kSize);
    gv::RenderOptions quality;
    quality.mode = gv::RenderMode::Quality;
    REQUIRE(volume.renderFrame(camera, target, quality).converged);
    gv::RenderOptions frozen;
    frozen.freezeCache = true;
    volume.renderFrame(camera, target, frozen);
    return gv::readTexture(target.color);
}

// One full-screen triangle of `program` (fullscreen.vert + a user's fragment shader) over a
// transparent RGBA8 target, with the volume's pools bound and `uniforms` set.
gv::Image drawFullScreen(const gv::gl::Program& program, const gv::Volume& volume,
                         const std::function<void()>& uniforms = {}) {
    gvtest::FullScreenPass pass(kSize, kSize);
    volume.bindPools();
    program.use();
    if (uniforms) uniforms();
    pass.draw(program);
    return pass.image();
}

} // namespace

TEST_CASE("fragment: gv_cone_march in a user's fragment shader equals the compute renderer") {
    GV_REQUIRE_CONTEXT();
    const int size = kSize;
    gv::Volume volume(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    const gv::Image compute = convergedComputeImage(volume, testCamera());
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"), assembler.assembleFile("user_volume.frag", volume.glslDefines()));
    const gv::Image fragment = drawFullScreen(program, volume);

    size_t covered = 0;
    for (size_t i = 3; i < fragment.rgba.size(); i += 4) covered += fragment.rgba[i] > 128;
    CHECK(covered > size_t(size * size / 4));
    // Same functions, same data: any difference is the fragment stage's arithmetic (derivative-
    // free here, so none expected on llvmpipe).
    gvtest::checkImage(fragment, compute, "fragment_vs_compute", {2, 0.05, 0.0});
}

TEST_CASE("fragment: the minimal fragment shader of docs/glsl-api.md, as printed, draws the compute renderer's image") {
    GV_REQUIRE_CONTEXT();
    std::ifstream doc(GV_GLSL_API_DOC);
    REQUIRE_MESSAGE(doc, "cannot read " << GV_GLSL_API_DOC);
    std::stringstream text;
    text << doc.rdbuf();
    const std::string page = text.str();
    const size_t begin = page.find("```glsl\n");
    REQUIRE(begin != std::string::npos);
    const size_t end = page.find("```", begin + 8);
    REQUIRE(end != std::string::npos);
    const std::string snippet = page.substr(begin + 8, end - begin - 8);
    REQUIRE(snippet.find("gv_cone_trace") != std::string::npos);

    gv::Volume volume(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    const gv::Camera camera = testCamera();
    const gv::Image compute = convergedComputeImage(volume, camera);
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"), assembler.assembleText("glsl-api.md.frag", snippet, volume.glslDefines()));
    const glm::mat4 clipFromTree = camera.projection * camera.view * camera.model;
    const glm::mat4 treeFromNdc = glm::inverse(clipFromTree);
    const gv::Image fragment = drawFullScreen(program, volume, [&] {
        glUniformMatrix4fv(program.uniform("u_tree_from_ndc"), 1, GL_FALSE, glm::value_ptr(treeFromNdc));
        glUniformMatrix4fv(program.uniform("u_clip_from_tree"), 1, GL_FALSE, glm::value_ptr(clipFromTree));
        glUniform2f(program.uniform("u_inv_viewport"), 1.0f / float(kSize), 1.0f / float(kSize));
    });
    // The snippet discards empty pixels (the clear colour stays) and writes the premultiplied
    // colour: the compute renderer's image, whose empty pixels are transparent black too.
    gvtest::checkImage(fragment, compute, "glsl_api_doc_vs_compute", {2, 0.05, 0.0});
}

TEST_CASE("fragment: gv_sample_lod and gv_sample_region from a compute shader: inside, outside, and a region across the surface") {
    GV_REQUIRE_CONTEXT();
    gv::VolumeDesc desc;
    desc.tree.maxDepth = 6;
    desc.tree.brickPoolBytes = size_t(24) << 20;
    desc.tree.nodePoolBytes = size_t(1) << 20;
    gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(96, 96);
    gv::RenderOptions quality;
    quality.mode = gv::RenderMode::Quality;
    REQUIRE(volume.renderFrame(gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f), target, quality).converged);
    const gvexample::SphereParams sphere;
    const glm::vec3 surface = sphere.centre + glm::vec3(sphere.radius, 0.0f, 0.0f);
    // (point, level of detail) for gv_sample_lod, then (point, cube side) for gv_sample_region.
    const std::vector<glm::vec4> lodQueries = {
        {sphere.centre + glm::vec3(0.0f, 0.0f, 0.3f), 5.0f},   // inside, where rays reached (front of the sphere)
        {glm::vec3(0.03f), 5.0f},                               // the empty corner of the tree
        {glm::vec3(1.5f), 5.0f},                                // outside the tree
    };
    const std::vector<glm::vec4> regionQueries = {
        {surface, 0.5f},                                        // half the tree: the root's voxels
        {surface - glm::vec3(0.15f, 0.0f, 0.0f), 0.02f},        // a small cube inside, near the surface
    };
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program program = gv::gl::buildComputeProgram(assembler.assembleFile("sample_queries.comp", volume.glslDefines()));
    const auto run = [&](const std::vector<glm::vec4>& queries, int region) {
        gv::gl::Buffer buffer({queries.size() * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, queries.data(), true,
                               "sample-queries"});
        buffer.bindBase(GL_SHADER_STORAGE_BUFFER, 15);
        volume.bindPools();
        program.use();
        glUniform1i(program.uniform("u_region"), region);
        glDispatchCompute(GLuint(queries.size()), 1, 1);
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
        std::vector<glm::vec4> out(queries.size());
        buffer.download(0, out.size() * sizeof(glm::vec4), out.data());
        gv::gl::checkGlError("sample queries");
        return out;
    };
    const std::vector<glm::vec4> lod = run(lodQueries, 0), region = run(regionQueries, 1);
    MESSAGE("inside " << lod[0].a << ", corner " << lod[1].a << ", outside " << lod[2].a << "; region across the surface "
                      << region[0].a << ", small region inside " << region[1].a);
    CHECK(lod[0].a > 0.99f);  // premultiplied: the producer's colour at full opacity
    CHECK(lod[0].r == doctest::Approx(sphere.colour.r).epsilon(0.02));
    CHECK(lod[1] == glm::vec4(0.0f));
    CHECK(lod[2] == glm::vec4(0.0f));
    // The root's voxel around the surface point is partly inside: pre-filtered, neither full nor empty.
    CHECK(region[0].a > 0.05f);
    CHECK(region[0].a < 0.95f);
    CHECK(region[1].a > 0.99f);
}

TEST_CASE("fragment: requests from a user's fragment shader feed the cache until it converges") {
    GV_REQUIRE_CONTEXT();
    const int size = 96;
    gv::VolumeDesc desc;
    desc.tree.brickPoolBytes = size_t(24) << 20;
    desc.tree.nodePoolBytes = size_t(1) << 20;
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);

    // Reference: the library's compute renderer on its own volume.
    gv::Volume reference(desc, std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(size, size);
    gv::RenderOptions quality;
    quality.mode = gv::RenderMode::Quality;
    REQUIRE(reference.renderFrame(camera, target, quality).converged);
    const gv::Image compute = gv::readTexture(target.color);

    // The user's volume is only ever drawn by the fragment shader.
    gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>());
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"),
        assembler.assembleFile("user_volume_feedback.frag", volume.glslDefines()));
    gvtest::FullScreenPass pass(size, size);
    int frames = 0;
    uint64_t bricks = 0;
    gv::FrameStats s;
    for (; frames < 200; ++frames) {
        volume.beginFrame(camera, size, size);
        pass.draw(program);
        s = volume.endFrame();
        bricks += s.bricksProduced;
        if (s.converged) break;
    }
    const gv::Image fragment = pass.image();
    MESSAGE("fragment-shader feedback: converged after " << frames + 1 << " frames, " << bricks << " bricks");
    CHECK(s.converged);
    CHECK(bricks > 0);
    CHECK_THROWS_AS(volume.endFrame(), gv::Error);
    // Acceptance: mean <= 1/255 against the compute render of the same camera.
    const gv::ImageDiff diff = gv::compareImages(fragment, compute);
    MESSAGE("fragment vs compute: mean " << diff.meanAbs << " steps, max " << diff.maxAbs);
    CHECK(diff.meanAbs <= 1.0);
}

TEST_CASE("fragment: a draw outside beginFrame/endFrame is counted and reported once, a GV_NO_FEEDBACK one is not") {
    // Such a draw gave a black or stale image and no message.
    GV_REQUIRE_CONTEXT();
    const int size = 64;
    // The counter is read from the mapped pool, or from its device-local readback.
    gv::VolumeDesc desc = sphereDesc();
    SUBCASE("mapped pools") { desc.tree.placement = gv::PoolPlacement::Mapped; }
    SUBCASE("device-local pools") { desc.tree.placement = gv::PoolPlacement::DeviceLocal; }
    gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>());
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program feedback = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"), assembler.assembleFile("user_volume_feedback.frag", volume.glslDefines()));
    gv::gl::Defines viewOnly = volume.glslDefines();
    viewOnly.emplace_back("GV_NO_FEEDBACK", "1");
    gv::gl::Program cachedView = gv::gl::buildGraphicsProgram(assembler.assembleFile("fullscreen.vert"),
                                                              assembler.assembleFile("user_volume_feedback.frag", viewOnly));
    gvtest::FullScreenPass pass(size, size);
    auto draw = [&](const gv::gl::Program& program) { pass.draw(program); };
    std::vector<std::string> warnings;
    gv::setLogSink([&](gv::LogLevel level, const std::string& m) {
        if (level == gv::LogLevel::Warning) warnings.push_back(m);
    });
    auto frame = [&] {
        volume.beginFrame(testCamera(), size, size);
        draw(feedback);
        return volume.endFrame();
    };
#ifdef NDEBUG
    draw(feedback);  // before the first beginFrame
    const gv::FrameStats first = frame();
    draw(feedback);  // after endFrame
    const gv::FrameStats second = frame();
    gv::RenderTarget target(size, size);
    volume.renderFrame(testCamera(), target);
    draw(cachedView);  // after renderFrame, meant: GV_NO_FEEDBACK draws the cache
    const gv::FrameStats third = frame();
    gv::setLogSink(nullptr);
    MESSAGE("outside a frame: " << first.raysOutsideFrame << " then " << second.raysOutsideFrame << " rays");
    CHECK(first.raysOutsideFrame > 0);
    CHECK(first.raysOutsideFrame <= uint64_t(size) * size);
    CHECK(second.raysOutsideFrame > 0);
    CHECK(third.raysOutsideFrame == 0);
    REQUIRE(warnings.size() == 1);
    CHECK(warnings[0].find("while no frame was open") != std::string::npos);
    CHECK(warnings[0].find("Draw between Volume::beginFrame and endFrame, or compile the shader with GV_NO_FEEDBACK") !=
          std::string::npos);
#else
    draw(feedback);  // debug builds stop at the first frame that sees it
    CHECK_THROWS_WITH(frame(), doctest::Contains("while no frame was open"));
    gv::setLogSink(nullptr);
#endif
}

TEST_CASE("fragment: a shader without its volume's defines does not compile, and one compiled for another volume draws nothing and endFrame names both hashes") {
    // Compiled with layout().glslDefines() on a tree with gradient normals, such a shader
    // differed from renderFrame by mean 8.3, max 143; without defines it read the pools with
    // config.glsl's defaults (1641 holes at 128^2). Neither said anything.
    GV_REQUIRE_CONTEXT();
    const int size = 64;
    gv::VolumeDesc gradientDesc = sphereDesc();
    gradientDesc.shading.normals = gv::NormalSource::Gradient;
    gv::Volume gradient(gradientDesc, std::make_shared<gvexample::SphereGpuProducer>());
    gv::Volume stored(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    auto build = [&](const gv::gl::Defines& defines) {
        return gv::gl::buildGraphicsProgram(assembler.assembleFile("fullscreen.vert"),
                                            assembler.assembleFile("user_volume_feedback.frag", defines));
    };

    // At compile time: no defines, or the layout's alone.
    for (const gv::gl::Defines& wrong : {gv::gl::Defines{}, gradient.layout().glslDefines()}) {
        CAPTURE(wrong.size());
        CHECK_THROWS_WITH_AS(build(wrong), doctest::Contains("compile this shader with gv::Volume::glslDefines()"),
                             gv::Error);
    }
    // Defaults in use with a hand-made hash are refused too: the pools are never read with them.
    gv::gl::Defines partial = gradient.glslDefines();
    partial.erase(std::remove_if(partial.begin(), partial.end(), [](const auto& d) { return d.first == "GV_BRICK_BORDER"; }),
                  partial.end());
    CHECK_THROWS_WITH_AS(build(partial), doctest::Contains("config.glsl's default would misread the pools"), gv::Error);

    // Equal descs give equal defines and hashes; different shading does not.
    CHECK(gradient.definesHash() != stored.definesHash());
    gv::Volume storedTwin(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    CHECK(storedTwin.definesHash() == stored.definesHash());

    // At run time, on both pool placements (the report is read from the mapped pool or from its
    // device-local readback): the gradient volume's program drawn in the stored volume's frame.
    gv::gl::Program forGradient = build(gradient.glslDefines());
    gv::gl::Defines gradientView = gradient.glslDefines();
    gradientView.emplace_back("GV_NO_FEEDBACK", "1");
    gv::gl::Program forGradientView = build(gradientView);
    for (const gv::PoolPlacement placement : {gv::PoolPlacement::Mapped, gv::PoolPlacement::DeviceLocal}) {
        CAPTURE(int(placement));
        gv::VolumeDesc volumeDesc = sphereDesc();
        volumeDesc.tree.placement = placement;
        gv::Volume volume(volumeDesc, std::make_shared<gvexample::SphereGpuProducer>());
        REQUIRE(volume.definesHash() == storedTwin.definesHash());  // placement is not in the defines
        gv::gl::Program forVolume = build(volume.glslDefines());
        gvtest::FullScreenPass pass(size, size);
        // First the right program, until the view is complete: it draws the sphere.
        gv::FrameStats s;
        for (int frames = 0; frames < 200 && !s.converged; ++frames) {
            volume.beginFrame(testCamera(), size, size);
            pass.clear();
            pass.draw(forVolume);
            s = volume.endFrame();
        }
        REQUIRE(s.converged);
        REQUIRE(maxAlpha(pass.image()) > 0);

        // Then the other volume's program over the same, complete cache: nothing, and an error.
        volume.beginFrame(testCamera(), size, size);
        pass.clear();
        pass.draw(forGradient);
        try {
            volume.endFrame();
            FAIL("a shader compiled for another volume drew without an error");
        } catch (const gv::Error& e) {
            const std::string m = e.what();
            char compiled[16], own[16];
            std::snprintf(compiled, sizeof compiled, "0x%08X", unsigned(gradient.definesHash()));
            std::snprintf(own, sizeof own, "0x%08X", unsigned(volume.definesHash()));
            CHECK(m.find(std::string("GV_DEFINES_HASH ") + compiled) != std::string::npos);
            CHECK(m.find(std::string("this volume's is ") + own) != std::string::npos);
            CHECK(m.find("Compile it with the Volume::glslDefines() of the volume it draws") != std::string::npos);
        }
        CHECK(maxAlpha(pass.image()) == 0);  // the sphere is cached: only the check kept it out

        // Reported once: the right program draws again with no error.
        volume.beginFrame(testCamera(), size, size);
        pass.clear();
        pass.draw(forVolume);
        CHECK_NOTHROW(volume.endFrame());
        CHECK(maxAlpha(pass.image()) > 0);

        // A GV_NO_FEEDBACK view of the wrong volume outside any frame: the next frame reports it.
        volume.bindPools();
        pass.clear();
        pass.draw(forGradientView);
        CHECK(maxAlpha(pass.image()) == 0);
        volume.beginFrame(testCamera(), size, size);
        CHECK_THROWS_WITH_AS(volume.endFrame(), doctest::Contains("GV_DEFINES_HASH"), gv::Error);

        // A twin volume (same desc but the placement, same hash) draws with the same program.
        storedTwin.beginFrame(testCamera(), size, size);
        pass.clear();
        pass.draw(forVolume);
        CHECK_NOTHROW(storedTwin.endFrame());
    }
}

TEST_CASE("fragment: a frame whose draws cover no pixel says it made no ray and warns once, naming glViewport") {
    // A fresh EGL context without a surface has a 0 x 0 viewport: a user's draw then made no
    // fragment, asked for nothing, and the documented loop stopped at once on `converged` with
    // an empty image and no message.
    GV_REQUIRE_CONTEXT();
    const int size = 64;
    gv::Volume volume(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"), assembler.assembleFile("user_volume_feedback.frag", volume.glslDefines()));
    gvtest::FullScreenPass pass(size, size);
    std::vector<std::string> warnings;
    gv::setLogSink([&](gv::LogLevel level, const std::string& m) {
        if (level == gv::LogLevel::Warning) warnings.push_back(m);
    });
    GLint viewport[4] = {};
    auto emptyFrame = [&] {
        volume.beginFrame(testCamera(), size, size);
        glViewport(0, 0, 0, 0);  // what the draw met
        pass.draw(program, false);
        return volume.endFrame();
    };
    glGetIntegerv(GL_VIEWPORT, viewport);
    const gv::FrameStats empty = emptyFrame();
    const gv::FrameStats again = emptyFrame();
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
    volume.beginFrame(testCamera(), size, size);
    pass.draw(program);
    const gv::FrameStats drawn = volume.endFrame();
    gv::setLogSink(nullptr);
    CHECK_FALSE(empty.raysMade);
    CHECK(empty.converged);  // the trap: nothing asked for
    CHECK_FALSE(again.raysMade);
    CHECK(drawn.raysMade);
    CHECK_FALSE(drawn.converged);  // the first real frame asks for the sphere
    REQUIRE(warnings.size() == 1);
    CHECK(warnings[0].find("made no ray") != std::string::npos);
    CHECK(warnings[0].find("glViewport") != std::string::npos);
}

TEST_CASE("fragment: with GV_LENS a user's fragment shader draws the compute renderer's depth of field") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    // The frozen frame leaves the frame block with the lens's focal plane and radius.
    gv::RenderTarget target(kSize, kSize);
    gv::RenderOptions lens;
    lens.mode = gv::RenderMode::Quality;
    lens.lensRadius = 0.15f;
    lens.focusDistance = 2.0f;
    REQUIRE(volume.renderFrame(testCamera(), target, lens).converged);
    lens.mode = gv::RenderMode::Progressive;
    lens.freezeCache = true;
    volume.renderFrame(testCamera(), target, lens);
    const gv::Image compute = gv::readTexture(target.color);
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Defines defines = volume.glslDefines();
    defines.emplace_back("GV_LENS", "1");
    gv::gl::Program program = gv::gl::buildGraphicsProgram(assembler.assembleFile("fullscreen.vert"),
                                                           assembler.assembleFile("user_volume.frag", defines));
    const gv::Image fragment = drawFullScreen(program, volume);
    gvtest::checkImage(fragment, compute, "fragment_lens_vs_compute", {2, 0.05, 0.0});
    // And the lens shows: the same shader without GV_LENS draws the sharp pinhole image.
    gv::gl::Program pinhole = gv::gl::buildGraphicsProgram(assembler.assembleFile("fullscreen.vert"),
                                                           assembler.assembleFile("user_volume.frag", volume.glslDefines()));
    CHECK(gv::compareImages(drawFullScreen(pinhole, volume), compute).maxAbs > 16);
}

TEST_CASE("fragment: with GV_RAY_MAP a user's fragment shader draws the compute renderer's lens map") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(kSize, kSize);
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    for (const gv::LensMap::Kind kind : {gv::LensMap::Kind::Fisheye, gv::LensMap::Kind::Magnifier}) {
        CAPTURE(int(kind));
        // The frozen frame leaves the frame block with the lens map's parameters.
        gv::RenderOptions lens;
        lens.mode = gv::RenderMode::Quality;
        lens.lensMap.kind = kind;
        REQUIRE(volume.renderFrame(testCamera(), target, lens).converged);
        lens.mode = gv::RenderMode::Progressive;
        lens.freezeCache = true;
        volume.renderFrame(testCamera(), target, lens);
        const gv::Image compute = gv::readTexture(target.color);
        gv::gl::Defines defines = volume.glslDefines();
        defines.emplace_back("GV_RAY_MAP", std::to_string(uint32_t(kind)) + "u");
        gv::gl::Program program = gv::gl::buildGraphicsProgram(assembler.assembleFile("fullscreen.vert"),
                                                               assembler.assembleFile("user_volume.frag", defines));
        gvtest::checkImage(drawFullScreen(program, volume), compute, "fragment_lens_map_vs_compute", {2, 0.05, 0.0});
    }
}
