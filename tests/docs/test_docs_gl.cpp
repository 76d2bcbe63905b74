// The documents' GLSL blocks, compiled as printed (tests/docs/README.md): each one as what its
// marker says it is, with the library's ShaderAssembler and the default tree's defines, and
// errors reported at the document's own line numbers.
#include "common/gl_fixture.hpp"
#include "doc_snippets.hpp"

#include "gv/error.hpp"
#include "gv/gl/shader.hpp"
#include "gv/log.hpp"
#include "gv/producer.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kSource = GV_DOCS_SOURCE_DIR;
const fs::path kContexts = GV_DOCS_CONTEXTS_DIR;
const char* const kSnippetFile = "gv_doc_snippet.glsl";

// A GPU producer whose text is a document's block (in its context).
class DocProducer final : public gv::GpuProducer {
public:
    explicit DocProducer(std::string text) : text_(std::move(text)) {}
    std::string name() const override { return "documentation block"; }
    std::string glsl() const override { return text_; }

private:
    std::string text_;
};

// A producer of nothing, for the volume whose defines the fragment and compute blocks get.
const char* const kEmptyProducer = R"GLSL(
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    return GV_ANSWER_EMPTY;
}
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    for (int c = 0; c < 4; ++c) channels[c] = vec4(0.0);
}
)GLSL";

// Compiles `text` (a block's text, possibly altered) as the block `s` says; throws gv::Error.
void compileBlock(const gvdocs::Snippet& s, const std::string& text) {
    gv::gl::ShaderAssembler assembler = gvtest::assembler();
    assembler.addSearchPath(kSource / "examples" / "scenes");  // contexts that include an example's GLSL
    // Padded so that the block's first line is its line in the document: messages then read
    // "docs/...md:LINE: error ...".
    assembler.addVirtualFile(kSnippetFile, std::string(size_t(s.fenceLine), '\n') + text, s.doc);
    const std::string include = std::string("#include \"") + kSnippetFile + "\"";
    const fs::path context = gvdocs::contextPath(kContexts, s);
    const std::string main = context.empty() ? include + "\n" : gvdocs::substitute(gvdocs::readText(context), include);
    const std::string mainName = context.empty() ? s.doc : "tests/docs/contexts/" + context.filename().string();

    gv::VolumeDesc desc;
    desc.tree.maxDepth = 6;
    desc.tree.brickPoolBytes = size_t(1) << 20;
    desc.tree.nodePoolBytes = size_t(256) << 10;
    if (s.kind == "glsl-producer") {
        // The library's own path: the volume registers the text as gv_producer.glsl and compiles
        // produce_nodes.comp and produce_brick.comp with it (and its renderer).
        gv::Volume volume(desc, std::make_shared<DocProducer>(main), &assembler);
        return;
    }
    // What the documents tell users to compile with: a volume's glslDefines() (an empty one).
    const gv::Volume volume(desc, std::make_shared<DocProducer>(kEmptyProducer), &assembler);
    const gv::gl::Defines defines = volume.glslDefines();
    if (s.kind == "glsl-fragment") {
        const std::string vertex = "void main() { gl_Position = vec4(0.0, 0.0, 0.0, 1.0); }\n";
        gv::gl::buildGraphicsProgram(assembler.assembleText("doc-snippet.vert", vertex, defines),
                                     assembler.assembleText(mainName, main, defines));
    } else if (s.kind == "glsl-compute") {
        gv::gl::buildComputeProgram(assembler.assembleText(mainName, main, defines));
    } else {
        FAIL("no GL check for snippet kind " << s.kind);
    }
}

std::vector<gvdocs::Snippet> glslBlocks() {
    std::vector<gvdocs::Snippet> out;
    std::vector<std::string> errors;  // reported by the CPU test
    for (const std::string& doc : gvdocs::checkedDocs(kSource))
        for (const gvdocs::Snippet& s : gvdocs::parseDoc(doc, gvdocs::readText(kSource / doc), errors))
            if (s.isGlsl() && s.kind != "glsl-excerpt") out.push_back(s);
    return out;
}

} // namespace

TEST_CASE("docs-gl: every GLSL block of docs/glsl-api.md and docs/tutorials/*.md compiles as printed") {
    GV_REQUIRE_CONTEXT();
    const std::vector<gvdocs::Snippet> blocks = glslBlocks();
    std::map<std::string, int> compiled;
    for (const gvdocs::Snippet& s : blocks) {
        try {
            compileBlock(s, s.text);
            ++compiled[s.kind];
        } catch (const std::exception& e) {
            const std::string context = s.context.empty() ? std::string() : " in " + s.context;
            FAIL_CHECK(s.where() << " (" << s.kind << context << "):\n" << std::string(e.what()));
        }
    }
    std::string summary;
    for (const auto& [kind, count] : compiled) summary += " " + kind + " " + std::to_string(count);
    MESSAGE("compiled" << summary);
    CHECK(compiled["glsl-fragment"] > 0);
    CHECK(compiled["glsl-producer"] > 0);
    CHECK(compiled["glsl-compute"] > 0);
}

TEST_CASE("docs-gl: a GLSL block broken on purpose fails to compile at its document line") {
    GV_REQUIRE_CONTEXT();
    // The first block of each kind, with the first "vec" type on its first line that has one
    // turned into an unknown type: the compile must fail and name the document and that line.
    // The driver's debug messages about these compiles are expected: keep them out of the log.
    struct QuietLog {
        QuietLog() {
            gv::setLogSink([](gv::LogLevel level, const std::string& m) {
                if (m.find("GL debug") == std::string::npos) std::fprintf(stderr, "[gv %d] %s\n", int(level), m.c_str());
            });
        }
        ~QuietLog() { gv::setLogSink({}); }
    } quiet;
    std::map<std::string, bool> tried;
    for (const gvdocs::Snippet& s : glslBlocks()) {
        if (tried[s.kind]) continue;
        const size_t at = s.text.find("vec");
        if (at == std::string::npos) continue;
        tried[s.kind] = true;
        std::string broken = s.text;
        broken.replace(at, 3, "gv_doc_no_such_type_");
        const int line = s.fenceLine + 1 + int(std::count(s.text.begin(), s.text.begin() + long(at), '\n'));
        const std::string where = s.doc + ":" + std::to_string(line);
        bool failed = false;
        try {
            compileBlock(s, broken);
        } catch (const gv::Error& e) {
            failed = true;
            CHECK(e.code() == gv::ErrorCode::ShaderCompile);
            const std::string message = e.what();
            CHECK_MESSAGE(message.find(where) != std::string::npos, "the message should name " << where << ":\n" << message);
            const size_t at2 = message.find(where);
            MESSAGE(s.kind << " block of " << s.where() << " broken on purpose: "
                           << (at2 == std::string::npos ? message : message.substr(at2, message.find('\n', at2) - at2)));
        }
        CHECK_MESSAGE(failed, s.where() << " (" << s.kind << ") still compiled with an unknown type at " << where);
    }
    CHECK(tried.size() >= 3);
}
