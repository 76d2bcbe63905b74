#include "common/gl_fixture.hpp"

#include "gv/error.hpp"

#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

namespace gvtest {

namespace {

gv::gl::Backend g_backend = gv::gl::Backend::Auto;
std::unique_ptr<gv::gl::Context> g_context;
std::string g_failure;
bool g_tried = false;

bool glRequired() {
    const char* env = std::getenv("GV_REQUIRE_GL");
    return env && std::strcmp(env, "1") == 0;
}

} // namespace

void setBackend(const std::string& name) {
    auto parsed = gv::gl::parseBackend(name);
    if (!parsed) {
        std::fprintf(stderr, "unknown --gv-backend=%s (use egl, egl-device, osmesa, glfw)\n", name.c_str());
        std::exit(2);
    }
    g_backend = *parsed;
}

void shutdown() { g_context.reset(); }

gv::gl::Context* context() {
    if (!g_tried) {
        g_tried = true;
        try {
            gv::gl::ContextDesc desc;
            desc.backend = g_backend;
            desc.debug = true;
            g_context = gv::gl::Context::create(desc);
        } catch (const gv::Error& e) {
            g_failure = e.what();
        }
    }
    if (g_context) {
        g_context->makeCurrent();
        return g_context.get();
    }
    if (glRequired()) {
        FAIL("GV_REQUIRE_GL=1 but no GL context: " << g_failure);
    } else {
        std::printf("[gv-skip] no GL 4.5 context for backend %s: %s\n", gv::gl::backendName(g_backend),
                    g_failure.c_str());
    }
    return nullptr;
}

gv::gl::ShaderAssembler& assembler() {
    static gv::gl::ShaderAssembler a = [] {
        gv::gl::ShaderAssembler s;
        s.addSearchPath(GV_TEST_SHADER_DIR);
        return s;
    }();
    return a;
}

FullScreenPass::FullScreenPass(int width, int height) : target_(width, height) {
    glCreateVertexArrays(1, &vao_);
    clear();
}

FullScreenPass::~FullScreenPass() { glDeleteVertexArrays(1, &vao_); }

void FullScreenPass::draw(const gv::gl::Program& program, bool setViewport) {
    if (setViewport) target_.bind();
    else glBindFramebuffer(GL_FRAMEBUFFER, target_.id());
    glBindVertexArray(vao_);
    program.use();
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    gv::gl::checkGlError("full-screen pass");
}

void checkUniformBlockOffsets(const gv::gl::Program& program, const char* block,
                              const std::vector<std::pair<const char*, size_t>>& members, size_t size) {
    for (const auto& [name, offset] : members) {
        INFO(name);
        const GLuint index = glGetProgramResourceIndex(program.id(), GL_UNIFORM, name);
        REQUIRE(index != GL_INVALID_INDEX);
        GLint got = -1;
        const GLenum prop = GL_OFFSET;
        glGetProgramResourceiv(program.id(), GL_UNIFORM, index, 1, &prop, 1, nullptr, &got);
        CHECK(size_t(got) == offset);
    }
    const GLuint blockIndex = glGetProgramResourceIndex(program.id(), GL_UNIFORM_BLOCK, block);
    REQUIRE(blockIndex != GL_INVALID_INDEX);
    GLint bytes = 0;
    const GLenum prop = GL_BUFFER_DATA_SIZE;
    glGetProgramResourceiv(program.id(), GL_UNIFORM_BLOCK, blockIndex, 1, &prop, 1, nullptr, &bytes);
    CHECK(size_t(bytes) == size);
}

} // namespace gvtest
