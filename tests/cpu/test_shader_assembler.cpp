// The assembler is plain text work: tested without a GL context.
#include "gv/error.hpp"
#include "gv/gl/shader.hpp"

#include <doctest/doctest.h>

using gv::gl::AssembledSource;
using gv::gl::ShaderAssembler;

TEST_CASE("assembler: prepends #version and defines, expands includes with #line markers") {
    ShaderAssembler a;
    a.addVirtualFile("inc/a.glsl", "float a() { return 1.0; }\n");
    const AssembledSource s =
        a.assembleText("main.comp", "// line 1\n#include \"inc/a.glsl\"\nvoid main() {}\n", {{"GV_N", "3"}});
    CHECK(s.text.rfind("#version 450 core\n#define GV_N 3\n", 0) == 0);
    REQUIRE(s.files.size() == 2);
    CHECK(s.files[0] == "main.comp");
    CHECK(s.files[1] == "inc/a.glsl");
    CHECK(s.text.find("#line 1 1\nfloat a()") != std::string::npos);
    // Back in main.comp, the next line is line 3 of file 0.
    CHECK(s.text.find("#line 3 0\nvoid main()") != std::string::npos);
}

TEST_CASE("assembler: a missing include names the including file, line and searched folders") {
    ShaderAssembler a;
    a.addSearchPath("/nonexistent-gv-folder");
    try {
        a.assembleText("user.frag", "\n\n#include \"nope.glsl\"\n");
        FAIL("missing include accepted");
    } catch (const gv::Error& e) {
        const std::string m = e.what();
        CHECK(e.code() == gv::ErrorCode::ShaderInclude);
        CHECK(m.find("user.frag:3:") != std::string::npos);
        CHECK(m.find("nope.glsl") != std::string::npos);
        CHECK(m.find("/nonexistent-gv-folder") != std::string::npos);
    }
}

TEST_CASE("assembler: include cycles are an error, not a hang") {
    ShaderAssembler a;
    a.addVirtualFile("x.glsl", "#include \"y.glsl\"\n");
    a.addVirtualFile("y.glsl", "#include \"x.glsl\"\n");
    CHECK_THROWS_WITH_AS(a.assembleFile("x.glsl"), doctest::Contains("cycle"), gv::Error);
}

TEST_CASE("assembler: a #version line in a source is replaced, keeping line numbers") {
    ShaderAssembler a;
    const AssembledSource s = a.assembleText("m.comp", "#version 430\nvoid main() {}\n");
    CHECK(s.text.find("#version 430") == std::string::npos);
    CHECK(s.text.find("#line 1 0\n\nvoid main()") != std::string::npos);
}

TEST_CASE("assembler: driver logs are rewritten to file:line") {
    AssembledSource s;
    s.files = {"main.comp", "gv/layout.glsl"};
    const std::string mesa = ShaderAssembler::translateLog("1:42(7): error: `x' undeclared\n", s);
    CHECK(mesa == "gv/layout.glsl:42: error: `x' undeclared\n");
    const std::string nv = ShaderAssembler::translateLog("0(9) : error C1008: undefined variable\n", s);
    CHECK(nv == "main.comp:9: error C1008: undefined variable\n");
}

TEST_CASE("assembler: the library's glsl/ folder is found (source tree or embedded copy)") {
    ShaderAssembler a;
    const std::string text = a.load("gv/layout.glsl", {});
    CHECK(text.find("GV_LAYOUT_GLSL") != std::string::npos);
    bool embedded = false;
    for (const gv::gl::EmbeddedFile* f = gv::gl::embeddedGlslFiles(); f->name; ++f)
        embedded |= std::string(f->name) == "gv/layout.glsl";
    CHECK(embedded);
}
