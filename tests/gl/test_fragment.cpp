// The GLSL library is includable in a user's fragment shader (ARCHITECTURE.md §6): the same
// functions the compute renderer calls give the same image when a full-screen triangle calls them.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/error.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

TEST_CASE("fragment: gv_cone_march in a user's fragment shader equals the compute renderer") {
    GV_REQUIRE_CONTEXT();
    const int size = 96;
    gv::VolumeDesc desc;
    desc.tree.brickPoolBytes = size_t(24) << 20;
    desc.tree.nodePoolBytes = size_t(1) << 20;
    gv::Volume volume(desc, std::make_shared<gvexample::SphereGpuProducer>());
    gv::RenderTarget target(size, size);
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
    gv::RenderOptions quality;
    quality.mode = gv::RenderMode::Quality;
    REQUIRE(volume.renderFrame(camera, target, quality).converged);
    // A frozen frame leaves the frame block holding this camera, with feedback off.
    gv::RenderOptions frozen;
    frozen.freezeCache = true;
    volume.renderFrame(camera, target, frozen);
    const gv::Image compute = gv::readTexture(target.color);

    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(
        assembler.assembleFile("fullscreen.vert"), assembler.assembleFile("user_volume.frag", volume.layout().glslDefines()));
    gv::gl::Texture colour({GL_TEXTURE_2D, GL_RGBA8, size, size, 1, 1, GL_NEAREST, "fragment-target"});
    GLuint fbo = 0, vao = 0;
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour.id(), 0);
    REQUIRE(glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE);
    glCreateVertexArrays(1, &vao);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, size, size);
    glBindVertexArray(vao);
    volume.bindPools();
    program.use();
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    gv::gl::checkGlError("fragment pass");
    const gv::Image fragment = gv::readTexture(colour);
    glDeleteVertexArrays(1, &vao);
    glDeleteFramebuffers(1, &fbo);

    size_t covered = 0;
    for (size_t i = 3; i < fragment.rgba.size(); i += 4) covered += fragment.rgba[i] > 128;
    CHECK(covered > size_t(size * size / 4));
    // Same functions, same data: any difference is the fragment stage's arithmetic (derivative-
    // free here, so none expected on llvmpipe).
    gvtest::checkImage(fragment, compute, "fragment_vs_compute", {2, 0.05, 0.0});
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
