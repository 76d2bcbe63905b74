// gv_doc_extract SOURCE_DIR CONTEXTS_DIR OUT_DIR FILE...
// Writes the translation unit of every C++ block of the checked documents (tests/docs/README.md)
// into OUT_DIR, as FILE names them: <doc stem>_<k>.cpp for the k-th `cpp` block of a document and
// <doc stem>_program_<k>.cpp for its k-th `cpp-program` block. FILE... is the list CMake counted
// at configure time; a different list (or any marker error) fails the build. Files whose content
// did not change are not rewritten, so an unrelated edit of a document recompiles nothing.
// It also writes negative_control.cpp (a block broken on purpose) and negative_control.txt (the
// document line its compile error must name).
#include "doc_snippets.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Writes `text` unless the file holds it already (so that its compile stays up to date).
bool writeIfChanged(const fs::path& file, const std::string& text) {
    try {
        if (fs::exists(file) && gvdocs::readText(file) == text) return true;
    } catch (const std::exception&) {
    }
    std::ofstream out(file, std::ios::binary);
    out << text;
    return bool(out);
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: gv_doc_extract SOURCE_DIR CONTEXTS_DIR OUT_DIR FILE...\n");
        return 2;
    }
    try {
        const fs::path source = argv[1], contexts = argv[2], out = argv[3];
        const std::set<std::string> expected(argv + 4, argv + argc);
        std::vector<std::string> errors;
        std::set<std::string> written;
        fs::create_directories(out);
        for (const std::string& doc : gvdocs::checkedDocs(source)) {
            const std::vector<gvdocs::Snippet> snippets = gvdocs::parseDoc(doc, gvdocs::readText(source / doc), errors);
            const std::string stem = fs::path(doc).stem().string();
            int cpp = 0, programs = 0;
            for (const gvdocs::Snippet& s : snippets) {
                if (!s.isCpp()) continue;
                const std::string name = s.kind == "cpp-program" ? stem + "_program_" + std::to_string(++programs) + ".cpp"
                                                                 : stem + "_" + std::to_string(++cpp) + ".cpp";
                const fs::path contextFile = gvdocs::contextPath(contexts, s);
                std::string contextText;
                if (!contextFile.empty()) {
                    if (!fs::exists(contextFile)) {
                        errors.push_back(s.where() + ": context " + s.context + " not found: " + contextFile.string());
                        continue;
                    }
                    contextText = gvdocs::readText(contextFile);
                }
                std::string unit;
                try {
                    unit = gvdocs::cppTranslationUnit(s, (source / doc).string(), contextFile, contextText);
                } catch (const std::exception& e) {
                    errors.push_back(s.where() + ": " + contextFile.string() + ": " + e.what());
                    continue;
                }
                if (!writeIfChanged(out / name, unit)) errors.push_back("cannot write " + (out / name).string());
                written.insert(name);
            }
        }
        // The negative control (ctest docs/cpp-broken-block-fails): the first `cpp` block with its
        // first "gv::" turned into an unknown namespace must fail to compile at that document line.
        std::string control, controlWhere;
        for (const std::string& doc : gvdocs::checkedDocs(source)) {
            std::vector<std::string> ignored;
            for (const gvdocs::Snippet& s : gvdocs::parseDoc(doc, gvdocs::readText(source / doc), ignored)) {
                const size_t at = s.text.find("gv::");
                if (s.kind != "cpp" || at == std::string::npos) continue;
                gvdocs::Snippet broken = s;
                broken.text.replace(at, 4, "gv_doc_no_such_namespace::");
                const fs::path contextFile = gvdocs::contextPath(contexts, s);
                control = gvdocs::cppTranslationUnit(broken, (source / doc).string(), contextFile,
                                                     contextFile.empty() ? "" : gvdocs::readText(contextFile));
                const long line = s.fenceLine + 1 + std::count(s.text.begin(), s.text.begin() + long(at), '\n');
                controlWhere = doc + ":" + std::to_string(line);
                break;
            }
            if (!control.empty()) break;
        }
        if (control.empty()) errors.push_back("no `cpp` block with \"gv::\" for the negative control");
        for (const auto& [name, text] : {std::pair<std::string, std::string>{"negative_control.cpp", control},
                                         std::pair<std::string, std::string>{"negative_control.txt", controlWhere + "\n"}}) {
            if (!writeIfChanged(out / name, text)) errors.push_back("cannot write " + (out / name).string());
        }
        if (errors.empty() && written != expected) {
            std::string found, counted;
            for (const std::string& n : written) found += " " + n;
            for (const std::string& n : expected) counted += " " + n;
            errors.push_back("the C++ blocks found (" + found + " ) are not those CMake counted (" + counted +
                             " ): re-run cmake (a marker CMake's count does not recognise?)");
        }
        for (const std::string& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
        return errors.empty() ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gv_doc_extract: %s\n", e.what());
        return 1;
    }
}
