// The GL tier's shared context. One context per test process, made on first use.
#pragma once

#include "gv/gl/context.hpp"
#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/image.hpp"

#include "gl_scene.hpp"  // gvexample::Framebuffer

#include <string>
#include <utility>
#include <vector>

namespace gvtest {

void setBackend(const std::string& name);
void shutdown();

// The context, or nullptr after printing "[gv-skip] <reason>" (ctest then reports the test as
// skipped). With GV_REQUIRE_GL=1 a missing context is a test failure instead.
gv::gl::Context* context();

// An assembler that also finds tests/gl/shaders/.
gv::gl::ShaderAssembler& assembler();

// Checks (doctest CHECKs) that the uniform block `block` of `program` has each member at the
// offset its C++ mirror gives ({GLSL name, offsetof}), and the mirror's size.
void checkUniformBlockOffsets(const gv::gl::Program& program, const char* block,
                              const std::vector<std::pair<const char*, size_t>>& members, size_t size);

// The examples' framebuffer (RGBA8 colour, cleared transparent) and what a full-screen triangle
// needs besides (the fragment tests' user shaders: fullscreen.vert + a fragment shader of the
// GLSL library).
class FullScreenPass {
public:
    FullScreenPass(int width, int height);
    ~FullScreenPass();
    FullScreenPass(const FullScreenPass&) = delete;
    FullScreenPass& operator=(const FullScreenPass&) = delete;

    void clear() { target_.clear(); }
    // Binds the framebuffer, viewport (unless `setViewport` is false: a test of what a draw
    // with the caller's viewport does) and vertex array, uses `program` and draws 3 vertices;
    // the default framebuffer is bound again after it.
    void draw(const gv::gl::Program& program, bool setViewport = true);
    gv::Image image() const { return target_.readColor(); }

private:
    gvexample::Framebuffer target_;
    unsigned vao_ = 0;
};

} // namespace gvtest

// First statement of every GL test case.
#define GV_REQUIRE_CONTEXT()                          \
    gv::gl::Context* gvContext = gvtest::context();   \
    if (!gvContext) return;                           \
    (void)gvContext
