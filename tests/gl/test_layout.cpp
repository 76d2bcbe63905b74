// The GLSL side of the shared layout must agree with C++: a shader writes every constant it
// sees (from the same gv/layout.glsl plus the tree's defines) into a buffer.
#include "common/gl_fixture.hpp"
#include "gv/frame_uniforms.hpp"
#include "gv/gl/objects.hpp"
#include "gv/layout.hpp"
#include "gv/tree.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace gv::layout;

TEST_CASE("layout: GLSL constants, derived sizes and bindings equal the C++ values") {
    GV_REQUIRE_CONTEXT();
    gv::TreeDesc desc;
    desc.branching = 3;
    desc.brickSize = 6;
    desc.channels = {{gv::ChannelFormat::RGBA8, "c"}, {gv::ChannelFormat::R16F, "d"}, {gv::ChannelFormat::R32F, "e"}};
    desc.tileCount = 50;
    desc.brickCount = 40;
    const gv::TreeLayout l = gv::TreeLayout::make(desc);

    const std::vector<std::pair<const char*, uint32_t>> expected = {
        {"GV_NODE_CHILD_MASK", GV_NODE_CHILD_MASK}, {"GV_NODE_HAS_DATA_BIT", GV_NODE_HAS_DATA_BIT},
        {"GV_NODE_CONSTANT_BIT", GV_NODE_CONSTANT_BIT}, {"GV_NODE_TERMINAL_BIT", GV_NODE_TERMINAL_BIT},
        {"GV_NODE_FLAGS_MASK", GV_NODE_FLAGS_MASK}, {"GV_NODE_WORDS", GV_NODE_WORDS},
        {"GV_REQUEST_KIND_SHIFT", GV_REQUEST_KIND_SHIFT}, {"GV_REQUEST_NODE_MASK", GV_REQUEST_NODE_MASK},
        {"GV_REQUEST_HEADER_WORDS", GV_REQUEST_HEADER_WORDS}, {"GV_REQUEST_DEFINES_WORD", GV_REQUEST_DEFINES_WORD}, {"GV_REQUEST_ENTRY_WORDS", GV_REQUEST_ENTRY_WORDS},
        {"GV_JOB_WORDS", GV_JOB_WORDS}, {"GV_OP_WORDS", GV_OP_WORDS}, {"GV_OP_MAKE_CONSTANT", GV_OP_MAKE_CONSTANT},
        {"GV_ANSWER_TERMINAL_FLAG", GV_ANSWER_TERMINAL_FLAG}, {"GV_FRAME_FLAG_NO_FEEDBACK", GV_FRAME_FLAG_NO_FEEDBACK},
        {"GV_BINDING_BRICKS", GV_BINDING_BRICKS}, {"GV_BINDING_RESULTS", GV_BINDING_RESULTS},
        {"GV_NODES_PER_TILE", l.nodesPerTile}, {"GV_BRICK_SIDE", l.brickSide}, {"GV_BRICK_VOXELS", l.voxelsPerBrick},
        {"GV_CHANNEL_COUNT", l.channelCount}, {"gv_channel_words_[0]", l.wordsPerBrick[0]},
        {"gv_channel_words_[1]", l.wordsPerBrick[1]}, {"gv_channel_words_[2]", l.wordsPerBrick[2]},
        {"gv_channel_offset_[1]", uint32_t(l.channelOffset[1])}, {"gv_channel_offset_[2]", uint32_t(l.channelOffset[2])},
        {"gv_channel_format_[1]", GV_FORMAT_R16F}, {"GV_TILE_COUNT", l.tileCount},
    };
    std::string body = "#include \"gv/brick.glsl\"\n#include \"gv/frame.glsl\"\nlayout(local_size_x = 1) in;\n"
                       "layout(std430, binding = 7) buffer Out { uint values[]; };\nvoid main() {\n";
    for (size_t i = 0; i < expected.size(); ++i)
        body += "    values[" + std::to_string(i) + "] = uint(" + expected[i].first + ");\n";
    body += "}\n";

    gv::gl::ProgramCache cache(gvtest::assembler());
    // A layout without a volume: the probe reads no pools, so any hash lets gv/pools.glsl compile.
    gv::gl::Defines defines = l.glslDefines();
    defines.emplace_back("GV_DEFINES_HASH", "0u");
    const gv::gl::Program& program = cache.computeFromText("layout_probe.comp", body, defines);
    gv::gl::Buffer out({expected.size() * 4, gv::gl::BufferMapping::Coherent, true, nullptr, true, "layout-probe"});
    program.use();
    out.bindBase(GL_SHADER_STORAGE_BUFFER, 7);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    gv::gl::Fence fence;
    fence.insert();
    REQUIRE(fence.wait());
    const uint32_t* got = out.mappedAs<const uint32_t>();
    for (size_t i = 0; i < expected.size(); ++i) {
        INFO(expected[i].first);
        CHECK(got[i] == expected[i].second);
    }
}

TEST_CASE("layout: GvFrame uniform offsets equal the C++ FrameUniforms mirror") {
    GV_REQUIRE_CONTEXT();
    // Every member of a std140 block is active, referenced or not: the probe needs only the block.
    const std::string body = "#include \"gv/frame.glsl\"\nlayout(local_size_x = 1) in;\n"
                             "layout(std430, binding = 7) buffer Out { uint v[]; };\nvoid main() { v[0] = gv_frame; }\n";
    gv::gl::ProgramCache cache(gvtest::assembler());
    const gv::gl::Program& program = cache.computeFromText("frame_probe.comp", body);
    // The same list both sides expand (gv/frame_fields.glsl): GLSL names with C++ offsets.
    const std::vector<std::pair<const char*, size_t>> members = {
#define GV_FRAME_FIELD(type, glslName, cppName) {#glslName, offsetof(gv::FrameUniforms, cppName)},
#define GV_FRAME_ARRAY(type, glslName, cppName, count) {#glslName "[0]", offsetof(gv::FrameUniforms, cppName)},
#include "gv/frame_fields.glsl"
#undef GV_FRAME_FIELD
#undef GV_FRAME_ARRAY
    };
    gvtest::checkUniformBlockOffsets(program, "GvFrame", members, sizeof(gv::FrameUniforms));
}
