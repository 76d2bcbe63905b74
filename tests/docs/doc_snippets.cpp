#include "doc_snippets.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace gvdocs {

namespace {

struct KindInfo {
    const char* kind;
    std::vector<std::string> languages;  // fence info strings that agree with it
    bool needsFile;                      // glsl-excerpt: "of FILE"
};

const std::vector<KindInfo>& kinds() {
    static const std::vector<KindInfo> k = {
        {"cpp", {"cpp", "c++"}, false},
        {"cpp-program", {"cpp", "c++"}, false},
        {"glsl-fragment", {"glsl"}, false},
        {"glsl-compute", {"glsl"}, false},
        {"glsl-producer", {"glsl"}, false},
        {"glsl-hook", {"glsl"}, false},
        {"glsl-excerpt", {"glsl"}, true},
        {"shell", {"sh", "bash", "shell", "console"}, false},
        {"output", {"", "text"}, false},
        {"text", {"", "text"}, false},
    };
    return k;
}

std::string trim(const std::string& s) {
    const size_t b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    const size_t e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

size_t indentOf(const std::string& line) {
    size_t n = 0;
    for (char c : line) {
        if (c == ' ') ++n;
        else if (c == '\t') n += 4;
        else break;
    }
    return n;
}

bool blank(const std::string& line) { return trim(line).empty(); }

// A fence opener or closer: up to 3 spaces of indentation, then 3+ backticks or tildes.
bool fenceAt(const std::string& line, size_t& indent, std::string& fence, std::string& info) {
    indent = 0;
    while (indent < line.size() && line[indent] == ' ') ++indent;
    if (indent > 3 || indent >= line.size() || (line[indent] != '`' && line[indent] != '~')) return false;
    const char c = line[indent];
    size_t n = indent;
    while (n < line.size() && line[n] == c) ++n;
    if (n - indent < 3) return false;
    fence = line.substr(indent, n - indent);
    info = trim(line.substr(n));
    return true;
}

// The content indentation of a list item starting on this line ("- x" -> 2, "12. x" -> 4), or 0.
size_t listItemIndent(const std::string& line) {
    static const std::regex item(R"(^( *)([-*+]|[0-9]+[.)])( +)\S.*)");
    std::smatch m;
    if (!std::regex_match(line, m, item)) return 0;
    return m[1].length() + m[2].length() + m[3].length();
}

} // namespace

std::vector<Snippet> parseDoc(const std::string& doc, const std::string& markdown, std::vector<std::string>& errors) {
    std::vector<std::string> lines;
    {
        std::istringstream in(markdown);
        for (std::string line; std::getline(in, line);) lines.push_back(line);
    }
    const auto error = [&](int line, const std::string& message) {
        errors.push_back(doc + ":" + std::to_string(line) + ": " + message);
    };
    static const std::regex markerRe(R"(^\s*<!--\s*snippet:\s*([a-z+-]+)(?:\s+(in|of)\s+(\S+))?\s*-->\s*$)");
    static const std::regex anyMarkerRe(R"(^\s*<!--\s*snippet\b.*)");

    std::vector<Snippet> out;
    int pendingMarkerLine = 0;  // a marker waiting for its block
    std::smatch pendingMatch;
    std::string pendingMarker;
    size_t listIndent = 0;      // content indent of the list we are in (0: none)
    bool previousBlank = true;
    for (size_t i = 0; i < lines.size(); ++i) {
        const std::string& line = lines[i];
        const int lineNo = int(i) + 1;
        size_t indent = 0;
        std::string fence, info;
        if (fenceAt(line, indent, fence, info)) {
            // Find the closing fence: the same character, at least as long, nothing after it.
            size_t j = i + 1;
            std::string text;
            bool closed = false;
            for (; j < lines.size(); ++j) {
                size_t ci = 0;
                std::string cf, cinfo;
                if (fenceAt(lines[j], ci, cf, cinfo) && cf[0] == fence[0] && cf.size() >= fence.size() && cinfo.empty()) {
                    closed = true;
                    break;
                }
                std::string content = lines[j];
                size_t strip = 0;
                while (strip < indent && strip < content.size() && content[strip] == ' ') ++strip;
                text += content.substr(strip) + "\n";
            }
            if (!closed) error(lineNo, "code block is never closed");
            Snippet s;
            s.doc = doc;
            s.fenceLine = lineNo;
            s.language = info.substr(0, info.find_first_of(" \t"));
            s.text = text;
            if (!pendingMarkerLine) {
                error(lineNo, "code block (```" + s.language +
                                  ") without a snippet marker: put <!-- snippet: KIND --> on the line above it "
                                  "(tests/docs/README.md lists the kinds; shell, output and text are not compiled)");
            } else {
                std::smatch m;
                std::regex_match(pendingMarker, m, markerRe);
                s.kind = m[1];
                const std::string preposition = m[2];
                s.context = m[3];
                const auto k = std::find_if(kinds().begin(), kinds().end(), [&](const KindInfo& ki) { return s.kind == ki.kind; });
                if (k == kinds().end()) {
                    error(pendingMarkerLine, "unknown snippet kind \"" + s.kind + "\"");
                } else {
                    if (std::find(k->languages.begin(), k->languages.end(), s.language) == k->languages.end())
                        error(lineNo, "a " + s.kind + " block must be fenced as ```" + k->languages.front() + ", not ```" +
                                          s.language);
                    if (k->needsFile && (preposition != "of" || s.context.empty()))
                        error(pendingMarkerLine, s.kind + " needs the file it is copied from: <!-- snippet: " + s.kind +
                                                     " of gv/FILE.glsl -->");
                    if (!k->needsFile && preposition == "of")
                        error(pendingMarkerLine, "\"of FILE\" is for glsl-excerpt only; a context is \"in NAME\"");
                    if (!s.compiled() && !s.context.empty())
                        error(pendingMarkerLine, s.kind + " blocks are not compiled and take no context");
                }
                out.push_back(s);
            }
            pendingMarkerLine = 0;
            i = j;  // past the closing fence
            previousBlank = false;
            continue;
        }
        if (std::regex_match(line, anyMarkerRe)) {
            if (pendingMarkerLine) error(pendingMarkerLine, "snippet marker not followed by a code block");
            if (!std::regex_match(line, markerRe)) {
                error(lineNo, "malformed snippet marker; write <!-- snippet: KIND -->, <!-- snippet: KIND in CONTEXT --> "
                              "or <!-- snippet: glsl-excerpt of FILE -->");
                pendingMarkerLine = 0;
            } else {
                pendingMarkerLine = lineNo;
                pendingMarker = line;
            }
            previousBlank = false;
            continue;
        }
        if (blank(line)) {
            previousBlank = true;
            continue;
        }
        if (pendingMarkerLine) {
            error(pendingMarkerLine, "snippet marker not followed by a code block");
            pendingMarkerLine = 0;
        }
        // Indented code blocks (4 spaces past the paragraph level after a blank line) would escape
        // the markers: refuse them.
        const size_t item = listItemIndent(line);
        const size_t level = indentOf(line);
        if (item) {
            listIndent = item;
        } else if (previousBlank) {
            const size_t base = listIndent;
            if (level >= base + 4) {
                error(lineNo, "indented code block: fence it (```) and mark it with <!-- snippet: KIND -->");
            } else if (level < base) {
                listIndent = 0;  // a paragraph outside the list ends it
                if (level >= 4) error(lineNo, "indented code block: fence it (```) and mark it with <!-- snippet: KIND -->");
            }
        }
        previousBlank = false;
    }
    if (pendingMarkerLine) error(pendingMarkerLine, "snippet marker not followed by a code block");
    return out;
}

std::vector<std::string> checkedDocs(const fs::path& sourceDir) {
    std::vector<std::string> docs = {"docs/glsl-api.md"};
    std::vector<std::string> tutorials;
    for (const fs::directory_entry& e : fs::directory_iterator(sourceDir / "docs" / "tutorials"))
        if (e.is_regular_file() && e.path().extension() == ".md")
            tutorials.push_back("docs/tutorials/" + e.path().filename().string());
    std::sort(tutorials.begin(), tutorials.end());
    docs.insert(docs.end(), tutorials.begin(), tutorials.end());
    return docs;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path.string());
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

fs::path contextPath(const fs::path& contextsDir, const Snippet& s) {
    if (s.context.empty() || s.kind == "glsl-excerpt") return {};
    return contextsDir / (s.context + (s.isCpp() ? ".cpp" : ".glsl"));
}

std::string substitute(const std::string& context, const std::string& replacement, int* before) {
    std::istringstream in(context);
    std::string out;
    int count = 0;
    bool done = false;
    for (std::string line; std::getline(in, line);) {
        if (!done && trim(line) == "@SNIPPET@") {
            out += replacement;
            if (!replacement.empty() && replacement.back() != '\n') out += '\n';
            done = true;
            if (before) *before = count;
        } else {
            out += line + "\n";
        }
        ++count;
    }
    if (!done) throw std::runtime_error("context has no @SNIPPET@ line");
    return out;
}

std::string cppTranslationUnit(const Snippet& s, const std::string& docPath, const fs::path& contextFile,
                               const std::string& contextText) {
    const std::string header = "// Generated from " + s.where() + " (snippet: " + s.kind +
                               (s.context.empty() ? "" : " in " + s.context) + "): edit the document, not this file.\n";
    const std::string snippet = "#line " + std::to_string(s.fenceLine + 1) + " \"" + docPath + "\"\n" + s.text;
    if (contextFile.empty()) return header + snippet;
    int before = 0;
    substitute(contextText, "", &before);
    const std::string resume = "#line " + std::to_string(before + 2) + " \"" + contextFile.string() + "\"\n";
    return header + "#line 1 \"" + contextFile.string() + "\"\n" + substitute(contextText, snippet + resume);
}

std::string normalizeGlsl(const std::string& text) {
    std::string noComments;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text.compare(i, 2, "//") == 0) {
            while (i < text.size() && text[i] != '\n') ++i;
            noComments += ' ';
        } else if (text.compare(i, 2, "/*") == 0) {
            const size_t end = text.find("*/", i + 2);
            i = end == std::string::npos ? text.size() : end + 1;
            noComments += ' ';
        } else {
            noComments += text[i];
        }
    }
    std::string out;
    bool space = false;
    for (char c : noComments) {
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
            space = true;
        } else {
            if (space && !out.empty()) out += ' ';
            space = false;
            out += c;
        }
    }
    return out;
}

} // namespace gvdocs
