#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "gv/error.hpp"
#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/volume.hpp"

#include <memory>
#include <string>

#include <doctest/doctest.h>

namespace {

// Must match tests/gl/shaders/pattern_colour.glsl.
void patternColour(unsigned x, unsigned y, uint8_t out[4]) {
    out[0] = uint8_t((x * 7u) & 255u);
    out[1] = uint8_t((y * 13u) & 255u);
    out[2] = uint8_t(((x ^ y) * 3u) & 255u);
    out[3] = 255;
}

gv::Image renderPattern(int w, int h) {
    gv::gl::Texture target({GL_TEXTURE_2D, GL_RGBA8, w, h, 1, 1, GL_NEAREST, "pattern"});
    gv::gl::ProgramCache cache(gvtest::assembler());
    const gv::gl::Program& program = cache.compute("pattern.comp");
    program.use();
    target.bindImage(0, GL_WRITE_ONLY);
    glDispatchCompute(GLuint((w + 7) / 8), GLuint((h + 7) / 8), 1);
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    gv::gl::checkGlError("pattern dispatch");
    return gv::readTexture(target);
}

} // namespace

TEST_CASE("shader: a compute pattern matches its CPU reference pixel-exactly (and the golden)") {
    GV_REQUIRE_CONTEXT();
    const int w = 67, h = 45;  // not multiples of the group size: edge groups must clip
    const gv::Image actual = renderPattern(w, h);
    gv::Image expected(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)  // GL row 0 is the bottom; Image row 0 is the top
            patternColour(unsigned(x), unsigned(h - 1 - y), expected.pixel(x, y));
    gvtest::checkImage(actual, expected, "shader_pattern", {0, 0.0, 0.0});
    // Integer arithmetic only: the golden must match exactly on every driver.
    gvtest::checkGolden(actual, "foundation/pattern", {0, 0.0, 0.0});
}

TEST_CASE("shader: a compile error in an included file names that file and line") {
    GV_REQUIRE_CONTEXT();
    gv::gl::ProgramCache cache(gvtest::assembler());
    try {
        cache.compute("broken_main.comp");
        FAIL("broken shader compiled");
    } catch (const gv::Error& e) {
        const std::string m = e.what();
        INFO(m);
        CHECK(e.code() == gv::ErrorCode::ShaderCompile);
        CHECK(m.find("broken_helper.glsl:6:") != std::string::npos);
        CHECK(m.find("undeclared_identifier_gv") != std::string::npos);
    }
}

TEST_CASE("shader: the program cache hits on equal sources+defines and misses otherwise") {
    GV_REQUIRE_CONTEXT();
    gv::gl::ProgramCache cache(gvtest::assembler());
    const gv::gl::Program& a = cache.compute("pattern.comp");
    const gv::gl::Program& b = cache.compute("pattern.comp");
    CHECK(&a == &b);
    CHECK(cache.misses() == 1);
    CHECK(cache.hits() == 1);
    const gv::gl::Program& c = cache.compute("pattern.comp", {{"GV_SOMETHING", "1"}});
    CHECK(&c != &a);
    CHECK(cache.misses() == 2);
    CHECK(cache.size() == 2);
    const std::string text = "layout(local_size_x = 1) in;\nvoid main() {}\n";
    cache.computeFromText("inline.comp", text);
    cache.computeFromText("inline.comp", text);
    CHECK(cache.misses() == 3);
    CHECK(cache.hits() == 2);
}

namespace {

// A GPU producer whose third line does not compile.
class BrokenTorus final : public gv::GpuProducer {
public:
    std::string name() const override { return "broken torus"; }
    std::string glsl() const override {
        return "float torus_sdf(vec3 p) {\n"
               "    vec2 q = vec2(length(p.xz - 0.5) - 0.3, p.y - 0.5);\n"
               "    return length(q) - 0.1 +;\n"
               "}\n";
    }
};

} // namespace

TEST_CASE("shader: a producer that does not compile is named, with the lines of its own text") {
    // The message used to name the library's internal files (gv_producer.glsl, produce_brick.comp).
    GV_REQUIRE_CONTEXT();
    gv::VolumeDesc desc;
    desc.tree.maxDepth = 4;
    desc.tree.brickPoolBytes = size_t(1) << 20;
    desc.tree.nodePoolBytes = size_t(1) << 18;
    try {
        gv::Volume volume(desc, std::make_shared<BrokenTorus>());
        FAIL("the broken producer compiled");
    } catch (const gv::Error& e) {
        const std::string m = e.what();
        CAPTURE(m);
        CHECK(e.code() == gv::ErrorCode::ShaderCompile);
        CHECK(m.find("the GPU producer \"broken torus\" does not compile") == 0);
        CHECK(m.find("producer \"broken torus\" (GpuProducer::glsl):3:") != std::string::npos);
        CHECK(m.find("gv_producer.glsl") == std::string::npos);
        CHECK(m.find("defines gv_produce_node and gv_produce_voxel") != std::string::npos);
    }
}
