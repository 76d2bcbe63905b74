// GLSL assembly and program building.
//
// A shader is assembled from ordered pieces: "#version 450", extension lines, the caller's
// defines, then the main source with every `#include "name"` expanded in place. Each piece
// gets a `#line L F` marker where F indexes Assembled::files, so a compiler message
// "F:L" or "F(L)" is rewritten to "name.glsl:L: ..." naming the included file.
//
// Include lookup order: the including file's folder, the assembler's search paths (in the
// order added), $GV_GLSL_PATH (':'-separated), the glsl/ folder of the build or install tree,
// and last the copy of glsl/ embedded in the library (so installed tools run anywhere).
#pragma once

#include "gv/gl/defines.hpp"
#include "gv/gl/objects.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace gv::gl {


struct AssembledSource {
    std::string text;
    std::vector<std::string> files;  // source-string number → file name as written in #include
};

class ShaderAssembler {
public:
    ShaderAssembler();

    void addSearchPath(const std::filesystem::path& folder);
    // Registers an in-memory file that #include "name" finds before any folder. Messages (include
    // errors, translated compile logs) call it `shownAs` when given: the user's text by the name
    // the user knows (e.g. the producer's), with its own line numbers.
    void addVirtualFile(const std::string& name, std::string text, std::string shownAs = {});
    // The name messages use for an include target: its shownAs, else the name itself.
    const std::string& shownName(const std::string& name) const;

    // Assembles the named file (looked up like an include).
    AssembledSource assembleFile(const std::string& name, const Defines& defines = {}) const;
    // Assembles source text; `name` is used in messages.
    AssembledSource assembleText(const std::string& name, const std::string& text,
                                 const Defines& defines = {}) const;

    // Text of an include target, or throws ErrorCode::ShaderInclude.
    std::string load(const std::string& name, const std::filesystem::path& fromFolder,
                     std::filesystem::path* foundFolder = nullptr) const;

    // Rewrites driver messages ("0:12(3): error", "0(12) : error") to "file.glsl:12: error".
    static std::string translateLog(const std::string& log, const AssembledSource& source);

    const std::vector<std::filesystem::path>& searchPaths() const { return searchPaths_; }

private:
    void expand(const std::string& name, const std::string& text, const std::filesystem::path& folder,
                AssembledSource& out, std::vector<std::string>& stack) const;

    std::vector<std::filesystem::path> searchPaths_;
    std::map<std::string, std::string> virtualFiles_;
    std::map<std::string, std::string> shownNames_;
};

// Compiles and links; throws ErrorCode::ShaderCompile with a translated log.
Program buildComputeProgram(const AssembledSource& source);
Program buildGraphicsProgram(const AssembledSource& vertex, const AssembledSource& fragment);

// Programs cached by their assembled text (which contains sources and defines).
class ProgramCache {
public:
    explicit ProgramCache(const ShaderAssembler& assembler) : assembler_(assembler) {}

    const Program& compute(const std::string& file, const Defines& defines = {});
    const Program& computeFromText(const std::string& name, const std::string& text,
                                   const Defines& defines = {});
    const Program& graphics(const std::string& vertexFile, const std::string& fragmentFile,
                            const Defines& defines = {});

    size_t hits() const { return hits_; }
    size_t misses() const { return misses_; }
    size_t size() const { return programs_.size(); }
    void clear() { programs_.clear(); }

private:
    const Program& lookup(std::string key, const AssembledSource* a, const AssembledSource* b);

    const ShaderAssembler& assembler_;
    std::unordered_map<std::string, std::unique_ptr<Program>> programs_;
    size_t hits_ = 0, misses_ = 0;
};

// The glsl/ tree embedded at build time: {name relative to glsl/, text}, ends with {nullptr, nullptr}.
struct EmbeddedFile { const char* name; const char* text; };
const EmbeddedFile* embeddedGlslFiles();

} // namespace gv::gl
