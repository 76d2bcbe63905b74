// The code blocks of the documentation, as printed, and what each one is (tests/docs/README.md).
//
// Every fenced code block of docs/glsl-api.md and docs/tutorials/*.md is preceded by a marker,
// an HTML comment that Markdown renderers do not show:
//
//   <!-- snippet: KIND -->                      the block on its own
//   <!-- snippet: KIND in CONTEXT -->           the block in place of the line @SNIPPET@ of
//                                               tests/docs/contexts/CONTEXT.cpp or .glsl
//   <!-- snippet: glsl-excerpt of FILE -->      a declaration copied from glsl/FILE
//
// KIND says how the block is checked (the fence's language must agree with it):
//   cpp            ```cpp   a C++ translation unit, compiled (target gv_doc_snippets)
//   cpp-program    ```cpp   a complete C++ program, compiled, linked and run (ctest docs/<doc>-program-<k>)
//   glsl-fragment  ```glsl  a fragment shader: compiled and linked with a pass-through vertex shader
//   glsl-compute   ```glsl  a compute shader
//   glsl-producer  ```glsl  GpuProducer::glsl() text: a gv::Volume compiles it into its producer kernels
//   glsl-hook      ```glsl  ShadingDesc::hookGlsl text: a gv::Volume compiles it into its renderer
//   glsl-excerpt   ```glsl  must appear in glsl/FILE (comments and spacing aside)
//   shell          ```sh    command lines: not compiled
//   output         ```      what a program prints: not compiled
//   text           ```      formulas, diagrams: not compiled
// An unmarked block, an unknown kind, a language that disagrees with the kind, a missing
// context, an indented (unfenced) code block or a marker without a block is an error.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace gvdocs {

struct Snippet {
    std::string doc;        // the Markdown file, as given to parseDoc
    int fenceLine = 0;      // 1-based line of the opening fence; the block's text starts on the next line
    std::string language;   // the fence's info string ("cpp", "glsl", "sh", "")
    std::string kind;       // cpp, cpp-program, glsl-fragment, ... (see above)
    std::string context;    // "in CONTEXT" (or the FILE of glsl-excerpt); may be empty
    std::string text;       // the block's lines, each ending in '\n', fence indentation removed

    bool compiled() const { return kind != "shell" && kind != "output" && kind != "text"; }
    bool isCpp() const { return kind == "cpp" || kind == "cpp-program"; }
    bool isGlsl() const { return kind.rfind("glsl-", 0) == 0; }
    std::string where() const { return doc + ":" + std::to_string(fenceLine); }
};

// Parses one Markdown text; problems are appended to `errors` as "doc:line: message".
std::vector<Snippet> parseDoc(const std::string& doc, const std::string& markdown, std::vector<std::string>& errors);

// The documents whose blocks are checked: docs/glsl-api.md and docs/tutorials/*.md, sorted, as
// paths relative to `sourceDir`.
std::vector<std::string> checkedDocs(const std::filesystem::path& sourceDir);

// Reads a file (throws std::runtime_error naming it when it cannot).
std::string readText(const std::filesystem::path& path);

// The context file of a snippet (tests/docs/contexts/NAME.cpp or .glsl), or "" without one.
std::filesystem::path contextPath(const std::filesystem::path& contextsDir, const Snippet& s);

// `context` with its @SNIPPET@ line replaced by `replacement` (throws when there is no such
// line). `before` receives the number of context lines above the replaced one.
std::string substitute(const std::string& context, const std::string& replacement, int* before = nullptr);

// The translation unit of a C++ snippet: its context (if any) around it, with #line directives so
// that compiler messages name the Markdown file and line. `docPath` is what #line names.
std::string cppTranslationUnit(const Snippet& s, const std::string& docPath, const std::filesystem::path& contextFile,
                               const std::string& contextText);

// GLSL text without comments and with every run of white space turned into one space
// (glsl-excerpt's comparison).
std::string normalizeGlsl(const std::string& text);

} // namespace gvdocs
