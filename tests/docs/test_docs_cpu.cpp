// The documents' code blocks without GL (tests/docs/README.md): every block is marked with what it
// is, the marker parser refuses what would let a block escape, excerpts match the library's GLSL,
// and the C++ translation units the build compiled are the documents' current text.
#include "doc_snippets.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kSource = GV_DOCS_SOURCE_DIR;
const fs::path kContexts = GV_DOCS_CONTEXTS_DIR;

std::vector<gvdocs::Snippet> allSnippets(std::vector<std::string>& errors) {
    std::vector<gvdocs::Snippet> all;
    for (const std::string& doc : gvdocs::checkedDocs(kSource)) {
        std::vector<gvdocs::Snippet> s = gvdocs::parseDoc(doc, gvdocs::readText(kSource / doc), errors);
        all.insert(all.end(), s.begin(), s.end());
    }
    return all;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string out;
    for (const std::string& l : lines) out += "\n  " + l;
    return out;
}

// Parses `markdown` and returns its errors.
std::vector<std::string> errorsOf(const std::string& markdown, std::vector<gvdocs::Snippet>* snippets = nullptr) {
    std::vector<std::string> errors;
    std::vector<gvdocs::Snippet> s = gvdocs::parseDoc("test.md", markdown, errors);
    if (snippets) *snippets = s;
    return errors;
}

bool mentions(const std::vector<std::string>& errors, const std::string& text) {
    return std::any_of(errors.begin(), errors.end(), [&](const std::string& e) { return e.find(text) != std::string::npos; });
}

} // namespace

TEST_CASE("docs-cpu: every code block of docs/glsl-api.md and docs/tutorials/*.md is marked with what it is") {
    std::vector<std::string> errors;
    const std::vector<gvdocs::Snippet> snippets = allSnippets(errors);
    std::map<std::string, int> kinds;
    for (const gvdocs::Snippet& s : snippets) {
        ++kinds[s.kind];
        const fs::path context = gvdocs::contextPath(kContexts, s);
        if (context.empty()) continue;
        if (!fs::exists(context)) {
            errors.push_back(s.where() + ": context " + s.context + " not found: " + context.string());
            continue;
        }
        try {
            gvdocs::substitute(gvdocs::readText(context), "");
        } catch (const std::exception& e) {
            errors.push_back(s.where() + ": " + context.string() + ": " + e.what());
        }
    }
    std::string summary;
    for (const auto& [kind, count] : kinds) summary += " " + kind + " " + std::to_string(count);
    MESSAGE(snippets.size() << " code blocks in " << gvdocs::checkedDocs(kSource).size() << " documents:" << summary);
    CHECK_MESSAGE(errors.empty(), "code blocks that escape the check (tests/docs/README.md says how to mark them):"
                                      << joined(errors));
    // The documents do have blocks of the kinds the GL test compiles.
    CHECK(kinds["cpp"] > 0);
    CHECK(kinds["cpp-program"] > 0);
    CHECK(kinds["glsl-fragment"] > 0);
    CHECK(kinds["glsl-producer"] > 0);
}

TEST_CASE("docs-cpu: the marker parser refuses blocks that would escape the check") {
    std::vector<gvdocs::Snippet> s;
    // Marked blocks of each sort parse, with their kind, context and text.
    CHECK(errorsOf("Text.\n\n<!-- snippet: cpp in volume-desc -->\n```cpp\nint x = 1;\n```\n\n"
                   "<!-- snippet: shell -->\n\n```sh\nls\n```\n<!-- snippet: glsl-excerpt of gv/cone_march.glsl -->\n"
                   "```glsl\nstruct A { int b; };\n```\n",
                   &s)
              .empty());
    REQUIRE(s.size() == 3);
    CHECK(s[0].kind == "cpp");
    CHECK(s[0].context == "volume-desc");
    CHECK(s[0].text == "int x = 1;\n");
    CHECK(s[0].fenceLine == 4);
    CHECK(s[1].kind == "shell");
    CHECK(s[2].context == "gv/cone_march.glsl");
    // Lists: continuation paragraphs are not code; a fenced block inside an item keeps its text.
    CHECK(errorsOf("- item\n  continued\n\n  second paragraph\n\n  <!-- snippet: text -->\n  ```\n  a\n    b\n  ```\n", &s)
              .empty());
    REQUIRE(s.size() == 1);
    CHECK(s[0].text == "a\n  b\n");

    CHECK(mentions(errorsOf("```cpp\nint x;\n```\n"), "test.md:1: code block (```cpp) without a snippet marker"));
    CHECK(mentions(errorsOf("<!-- snippet: cpp -->\n\nSome text.\n```cpp\nint x;\n```\n"), "without a snippet marker"));
    CHECK(mentions(errorsOf("<!-- snippet: cpp -->\n```glsl\nint x;\n```\n"), "must be fenced as ```cpp"));
    CHECK(mentions(errorsOf("<!-- snippet: glsl-fragment -->\n```\nint x;\n```\n"), "must be fenced as ```glsl"));
    CHECK(mentions(errorsOf("<!-- snippet: rust -->\n```rust\nfn f() {}\n```\n"), "unknown snippet kind \"rust\""));
    CHECK(mentions(errorsOf("<!-- snippet: glsl-excerpt -->\n```glsl\nint x;\n```\n"), "needs the file it is copied from"));
    CHECK(mentions(errorsOf("<!-- snippet: shell in x -->\n```sh\nls\n```\n"), "not compiled and take no context"));
    CHECK(mentions(errorsOf("<!-- snippet cpp -->\n```cpp\nint x;\n```\n"), "malformed snippet marker"));
    CHECK(mentions(errorsOf("<!-- snippet: cpp -->\n\nText.\n"), "test.md:1: snippet marker not followed by a code block"));
    CHECK(mentions(errorsOf("Text.\n\n    int x;\n"), "test.md:3: indented code block"));
    CHECK(mentions(errorsOf("- item\n\n      int x;\n"), "test.md:3: indented code block"));
    CHECK(mentions(errorsOf("~~~\nx\n~~~\n"), "without a snippet marker"));
    CHECK(mentions(errorsOf("<!-- snippet: text -->\n```\nnever closed\n"), "never closed"));
}

TEST_CASE("docs-cpu: glsl-excerpt blocks are the library's own declarations") {
    std::vector<std::string> errors;
    int excerpts = 0;
    for (const gvdocs::Snippet& s : allSnippets(errors)) {
        if (s.kind != "glsl-excerpt") continue;
        ++excerpts;
        const std::string library = gvdocs::normalizeGlsl(gvdocs::readText(kSource / "glsl" / s.context));
        const std::string block = gvdocs::normalizeGlsl(s.text);
        CHECK_MESSAGE(library.find(block) != std::string::npos,
                      s.where() << ": the block is not in glsl/" << s.context << " (comments and spacing aside):\n" << s.text);
        // Negative control: the same block with one member renamed is not found.
        std::string changed = block;
        const size_t semicolon = changed.find(';');
        REQUIRE(semicolon != std::string::npos);
        changed.insert(semicolon, "_renamed");
        CHECK(library.find(changed) == std::string::npos);
    }
    CHECK(excerpts > 0);
    CHECK(gvdocs::normalizeGlsl("a  /* x */ b // c\n\tc;") == "a b c;");
}

TEST_CASE("docs-cpu: the C++ translation units the build compiled are the documents' current text") {
    std::vector<std::string> errors;
    std::map<std::string, int> cppCount, programCount;
    int checked = 0;
    for (const gvdocs::Snippet& s : allSnippets(errors)) {
        if (!s.isCpp()) continue;
        const std::string stem = fs::path(s.doc).stem().string();
        const std::string name = s.kind == "cpp-program" ? stem + "_program_" + std::to_string(++programCount[s.doc]) + ".cpp"
                                                         : stem + "_" + std::to_string(++cppCount[s.doc]) + ".cpp";
        const fs::path context = gvdocs::contextPath(kContexts, s);
        const std::string expected =
            gvdocs::cppTranslationUnit(s, (kSource / s.doc).string(), context, context.empty() ? "" : gvdocs::readText(context));
        const fs::path generated = fs::path(GV_DOC_SNIPPETS_DIR) / name;
        REQUIRE_MESSAGE(fs::exists(generated), s.where() << ": " << generated.string()
                                                          << " was never generated: build the target gv_doc_snippets");
        CHECK_MESSAGE(gvdocs::readText(generated) == expected,
                      s.where() << ": " << generated.string() << " is stale: build the target gv_doc_snippets");
        ++checked;
    }
    CHECK(checked > 0);
}
