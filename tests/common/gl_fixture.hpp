// The GL tier's shared context. One context per test process, made on first use.
#pragma once

#include "gv/gl/context.hpp"
#include "gv/gl/shader.hpp"

#include <string>

namespace gvtest {

void setBackend(const std::string& name);
void shutdown();

// The context, or nullptr after printing "[gv-skip] <reason>" (ctest then reports the test as
// skipped). With GV_REQUIRE_GL=1 a missing context is a test failure instead.
gv::gl::Context* context();

// An assembler that also finds tests/gl/shaders/.
gv::gl::ShaderAssembler& assembler();

} // namespace gvtest

// First statement of every GL test case.
#define GV_REQUIRE_CONTEXT()                          \
    gv::gl::Context* gvContext = gvtest::context();   \
    if (!gvContext) return;                           \
    (void)gvContext
