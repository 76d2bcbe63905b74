#include "common/gl_fixture.hpp"
#include "gv/error.hpp"
#include "gv/gl/gl.hpp"

#include <doctest/doctest.h>

#include <cstdlib>

TEST_CASE("context: a 4.5 core context with compute shaders on the requested backend") {
    GV_REQUIRE_CONTEXT();
    const gv::gl::ContextInfo& info = gvContext->info();
    MESSAGE("backend " << std::string(gv::gl::backendName(info.backend)) << ": " << info.renderer << " / " << info.version);
    GLint major = 0, minor = 0, profile = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
    CHECK(major * 10 + minor >= 45);
    CHECK((profile & GL_CONTEXT_CORE_PROFILE_BIT) != 0);
    GLint groups = 0;
    glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 0, &groups);
    CHECK(groups >= 65535);
    CHECK_FALSE(info.renderer.empty());
}

TEST_CASE("context: backend names parse both ways") {
    using gv::gl::Backend;
    for (Backend b : {Backend::Auto, Backend::EglSurfaceless, Backend::EglDevice, Backend::OSMesa, Backend::Glfw})
        CHECK(gv::gl::parseBackend(gv::gl::backendName(b)) == b);
    CHECK_FALSE(gv::gl::parseBackend("vulkan").has_value());
}

TEST_CASE("context: a failed explicit backend reports which backend failed and why") {
    // Without a display server GLFW cannot open a window: a deterministic failure here.
    if (std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY")) {
        MESSAGE("a display is present; the failure path is not reachable with glfw here");
        return;
    }
    gv::gl::ContextDesc desc;
    desc.backend = gv::gl::Backend::Glfw;
    try {
        auto ctx = gv::gl::Context::create(desc);
        FAIL("glfw made a context without a display");
    } catch (const gv::Error& e) {
        CHECK(e.code() == gv::ErrorCode::NoContext);
        CHECK(std::string(e.what()).find("glfw:") != std::string::npos);
        CHECK(std::string(e.what()).find("GV_GL_BACKEND") != std::string::npos);
    }
    gvtest::context();  // the shared context is current again for later cases
}
