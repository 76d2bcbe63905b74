#include "gv/gl/shader.hpp"

#include "gv/error.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#ifndef GV_GLSL_BUILD_DIR
#define GV_GLSL_BUILD_DIR ""
#endif
#ifndef GV_GLSL_INSTALL_DIR
#define GV_GLSL_INSTALL_DIR ""
#endif

namespace fs = std::filesystem;

namespace gv::gl {

namespace {

bool readFile(const fs::path& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream s;
    s << in.rdbuf();
    out = s.str();
    return true;
}

const char* embeddedLookup(const std::string& name) {
    for (const EmbeddedFile* f = embeddedGlslFiles(); f->name; ++f)
        if (name == f->name) return f->text;
    return nullptr;
}

} // namespace

ShaderAssembler::ShaderAssembler() = default;

void ShaderAssembler::addSearchPath(const fs::path& folder) { searchPaths_.push_back(folder); }

void ShaderAssembler::addVirtualFile(const std::string& name, std::string text, std::string shownAs) {
    virtualFiles_[name] = std::move(text);
    if (shownAs.empty()) shownNames_.erase(name);
    else shownNames_[name] = std::move(shownAs);
}

const std::string& ShaderAssembler::shownName(const std::string& name) const {
    const auto it = shownNames_.find(name);
    return it != shownNames_.end() ? it->second : name;
}

std::string ShaderAssembler::load(const std::string& name, const fs::path& fromFolder,
                                  fs::path* foundFolder) const {
    if (auto it = virtualFiles_.find(name); it != virtualFiles_.end()) {
        if (foundFolder) *foundFolder = fs::path();
        return it->second;
    }
    std::vector<fs::path> folders;
    if (!fromFolder.empty()) folders.push_back(fromFolder);
    folders.insert(folders.end(), searchPaths_.begin(), searchPaths_.end());
    if (const char* env = std::getenv("GV_GLSL_PATH")) {
        std::stringstream ss(env);
        for (std::string p; std::getline(ss, p, ':');)
            if (!p.empty()) folders.emplace_back(p);
    }
    for (const char* dir : {GV_GLSL_BUILD_DIR, GV_GLSL_INSTALL_DIR})
        if (*dir) folders.emplace_back(dir);

    std::string text;
    for (const fs::path& folder : folders) {
        const fs::path candidate = folder / name;
        if (readFile(candidate, text)) {
            if (foundFolder) *foundFolder = candidate.parent_path();
            return text;
        }
    }
    if (const char* embedded = embeddedLookup(name)) {
        if (foundFolder) *foundFolder = fs::path();
        return embedded;
    }
    std::string searched;
    for (const fs::path& f : folders) searched += "\n  " + f.string();
    searched += "\n  (the library's embedded glsl/ copy)";
    throw Error(ErrorCode::ShaderInclude, "GLSL file \"" + name + "\" not found; searched:" + searched +
                                              "\nAdd its folder with ShaderAssembler::addSearchPath "
                                              "or GV_GLSL_PATH.");
}

void ShaderAssembler::expand(const std::string& name, const std::string& text, const fs::path& folder,
                             AssembledSource& out, std::vector<std::string>& stack) const {
    if (std::find(stack.begin(), stack.end(), name) != stack.end() || stack.size() > 32) {
        std::string chain;
        for (const std::string& s : stack) chain += s + " -> ";
        throw Error(ErrorCode::ShaderInclude, "GLSL include cycle: " + chain + name);
    }
    stack.push_back(name);
    const size_t fileId = out.files.size();
    out.files.push_back(shownName(name));
    out.text += "#line 1 " + std::to_string(fileId) + "\n";

    std::istringstream in(text);
    std::string line;
    int lineNumber = 0;
    static const std::regex includeRe(R"(^\s*#\s*include\s*"([^"]+)\"\s*(//.*)?$)");
    static const std::regex versionRe(R"(^\s*#\s*version\b.*)");
    std::smatch m;
    while (std::getline(in, line)) {
        ++lineNumber;
        if (std::regex_match(line, m, includeRe)) {
            const std::string target = m[1];
            fs::path targetFolder;
            std::string targetText;
            try {
                targetText = load(target, folder, &targetFolder);
            } catch (const Error& e) {
                throw Error(ErrorCode::ShaderInclude, shownName(name) + ":" + std::to_string(lineNumber) + ": " + e.what());
            }
            expand(target, targetText, targetFolder, out, stack);
            out.text += "#line " + std::to_string(lineNumber + 1) + " " + std::to_string(fileId) + "\n";
        } else if (std::regex_match(line, versionRe)) {
            // The assembler owns #version; keep line numbering intact.
            out.text += "\n";
        } else {
            out.text += line;
            out.text += '\n';
        }
    }
    stack.pop_back();
}

AssembledSource ShaderAssembler::assembleText(const std::string& name, const std::string& text,
                                              const Defines& defines) const {
    AssembledSource out;
    out.text = "#version 450 core\n";
    for (const auto& [key, value] : defines) out.text += "#define " + key + " " + value + "\n";
    std::vector<std::string> stack;
    expand(name, text, fs::path(), out, stack);
    return out;
}

AssembledSource ShaderAssembler::assembleFile(const std::string& name, const Defines& defines) const {
    fs::path folder;
    const std::string text = load(name, fs::path(), &folder);
    AssembledSource out;
    out.text = "#version 450 core\n";
    for (const auto& [key, value] : defines) out.text += "#define " + key + " " + value + "\n";
    std::vector<std::string> stack;
    expand(name, text, folder, out, stack);
    return out;
}

std::string ShaderAssembler::translateLog(const std::string& log, const AssembledSource& source) {
    // Mesa: "0:12(5): error: ...";  NVIDIA: "0(12) : error C0000: ...".
    static const std::regex mesaRe(R"(^(\d+):(\d+)\((\d+)\):\s*(.*)$)");
    static const std::regex nvRe(R"(^(\d+)\((\d+)\)\s*:\s*(.*)$)");
    std::istringstream in(log);
    std::string line, out;
    std::smatch m;
    auto fileName = [&](const std::string& id) {
        const size_t i = size_t(std::stoul(id));
        return i < source.files.size() ? source.files[i] : "source " + id;
    };
    while (std::getline(in, line)) {
        if (std::regex_match(line, m, mesaRe))
            out += fileName(m[1]) + ":" + std::string(m[2]) + ": " + std::string(m[4]) + "\n";
        else if (std::regex_match(line, m, nvRe))
            out += fileName(m[1]) + ":" + std::string(m[2]) + ": " + std::string(m[3]) + "\n";
        else if (!line.empty())
            out += line + "\n";
    }
    return out;
}

namespace {

GLuint compileStage(GLenum stage, const AssembledSource& source) {
    const GLuint shader = glCreateShader(stage);
    const char* text = source.text.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
        std::string log(size_t(std::max(length, 1)), '\0');
        glGetShaderInfoLog(shader, length, nullptr, log.data());
        glDeleteShader(shader);
        const std::string main = source.files.empty() ? "shader" : source.files.front();
        throw Error(ErrorCode::ShaderCompile, "GLSL compile of " + main + " failed:\n" +
                                                  ShaderAssembler::translateLog(log.c_str(), source));
    }
    return shader;
}

Program link(std::initializer_list<GLuint> shaders, const std::string& name) {
    const GLuint program = glCreateProgram();
    for (GLuint s : shaders) glAttachShader(program, s);
    glLinkProgram(program);
    for (GLuint s : shaders) {
        glDetachShader(program, s);
        glDeleteShader(s);
    }
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint length = 0;
        glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
        std::string log(size_t(std::max(length, 1)), '\0');
        glGetProgramInfoLog(program, length, nullptr, log.data());
        glDeleteProgram(program);
        throw Error(ErrorCode::ShaderCompile, "GLSL link of " + name + " failed:\n" + log.c_str());
    }
    return Program(program);
}

} // namespace

Program buildComputeProgram(const AssembledSource& source) {
    return link({compileStage(GL_COMPUTE_SHADER, source)}, source.files.empty() ? "" : source.files[0]);
}

Program buildGraphicsProgram(const AssembledSource& vertex, const AssembledSource& fragment) {
    const GLuint vs = compileStage(GL_VERTEX_SHADER, vertex);
    GLuint fs = 0;
    try {
        fs = compileStage(GL_FRAGMENT_SHADER, fragment);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    return link({vs, fs}, vertex.files.empty() ? "" : vertex.files[0]);
}

const Program& ProgramCache::lookup(std::string key, const AssembledSource* a, const AssembledSource* b) {
    if (auto it = programs_.find(key); it != programs_.end()) {
        ++hits_;
        return *it->second;
    }
    ++misses_;
    auto program = std::make_unique<Program>(b ? buildGraphicsProgram(*a, *b) : buildComputeProgram(*a));
    return *programs_.emplace(std::move(key), std::move(program)).first->second;
}

const Program& ProgramCache::compute(const std::string& file, const Defines& defines) {
    const AssembledSource s = assembler_.assembleFile(file, defines);
    return lookup("C" + s.text, &s, nullptr);
}

const Program& ProgramCache::computeFromText(const std::string& name, const std::string& text,
                                             const Defines& defines) {
    const AssembledSource s = assembler_.assembleText(name, text, defines);
    return lookup("C" + s.text, &s, nullptr);
}

const Program& ProgramCache::graphics(const std::string& vertexFile, const std::string& fragmentFile,
                                      const Defines& defines) {
    const AssembledSource v = assembler_.assembleFile(vertexFile, defines);
    const AssembledSource f = assembler_.assembleFile(fragmentFile, defines);
    return lookup("G" + v.text + '\x1f' + f.text, &v, &f);
}

} // namespace gv::gl
