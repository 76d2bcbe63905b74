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
// transparent RGBA8 target, with the volume's pools bound and `uniforms` set after use().
gv::Image drawFullScreen(const gv::gl::Program& program, const gv::Volume& volume,
                         const std::function<void()>& uniforms = {}) {
    gv::gl::Texture colour({GL_TEXTURE_2D, GL_RGBA8, kSize, kSize, 1, 1, GL_NEAREST, "fragment-target"});
    GLuint fbo = 0, vao = 0;
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour.id(), 0);
    REQUIRE(glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE);
    glCreateVertexArrays(1, &vao);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, kSize, kSize);
    const float clear[4] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, clear);
    glBindVertexArray(vao);
    volume.bindPools();
    program.use();
    if (uniforms) uniforms();
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    gv::gl::checkGlError("full-screen fragment pass");
    gv::Image image = gv::readTexture(colour);
    glDeleteVertexArrays(1, &vao);
    glDeleteFramebuffers(1, &fbo);
    return image;
}

} // namespace

TEST_CASE("fragment: gv_cone_march in a user's fragment shader equals the compute renderer") {
    GV_REQUIRE_CONTEXT();
    const int size = kSize;
    gv::Volume volume(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    const gv::Image compute = convergedComputeImage(volume, testCamera());
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"), assembler.assembleFile("user_volume.frag", volume.layout().glslDefines()));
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
        assembler.assembleFile("fullscreen.vert"), assembler.assembleText("glsl-api.md.frag", snippet, volume.layout().glslDefines()));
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
    gv::gl::Program program = gv::gl::buildComputeProgram(assembler.assembleFile("sample_queries.comp", volume.layout().glslDefines()));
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
        assembler.assembleFile("user_volume_feedback.frag", volume.layout().glslDefines()));
    gv::gl::Texture colour({GL_TEXTURE_2D, GL_RGBA8, size, size, 1, 1, GL_NEAREST, "fragment-target"});
    GLuint fbo = 0, vao = 0;
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour.id(), 0);
    glCreateVertexArrays(1, &vao);
    int frames = 0;
    uint64_t bricks = 0;
    gv::FrameStats s;
    for (; frames < 200; ++frames) {
        volume.beginFrame(camera, size, size);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glViewport(0, 0, size, size);
        glBindVertexArray(vao);
        program.use();
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        s = volume.endFrame();
        bricks += s.bricksProduced;
        if (s.converged) break;
    }
    gv::gl::checkGlError("fragment feedback frames");
    const gv::Image fragment = gv::readTexture(colour);
    glDeleteVertexArrays(1, &vao);
    glDeleteFramebuffers(1, &fbo);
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
    gv::Volume volume(sphereDesc(), std::make_shared<gvexample::SphereGpuProducer>());
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program feedback = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"), assembler.assembleFile("user_volume_feedback.frag", volume.glslDefines()));
    gv::gl::Defines viewOnly = volume.glslDefines();
    viewOnly.emplace_back("GV_NO_FEEDBACK", "1");
    gv::gl::Program cachedView = gv::gl::buildGraphicsProgram(assembler.assembleFile("fullscreen.vert"),
                                                              assembler.assembleFile("user_volume_feedback.frag", viewOnly));
    gv::gl::Texture colour({GL_TEXTURE_2D, GL_RGBA8, size, size, 1, 1, GL_NEAREST, "outside-target"});
    GLuint fbo = 0, vao = 0;
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour.id(), 0);
    glCreateVertexArrays(1, &vao);
    auto draw = [&](const gv::gl::Program& program) {
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glViewport(0, 0, size, size);
        glBindVertexArray(vao);
        program.use();
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
    };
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
    glDeleteVertexArrays(1, &vao);
    glDeleteFramebuffers(1, &fbo);
}
