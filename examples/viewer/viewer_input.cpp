#include "viewer_input.hpp"

#include <gv/error.hpp>
#include <gv/text_file.hpp>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace gvexample {

const std::vector<KeyBinding>& keyBindings() {
    static const std::vector<KeyBinding> bindings = {
        {GLFW_KEY_KP_ADD, "plus", Action::DeeperLevel, "max subdivision level + 1"},
        {GLFW_KEY_EQUAL, "equal", Action::DeeperLevel, "max subdivision level + 1 (the '+' key without shift)"},
        {GLFW_KEY_MINUS, "minus", Action::CoarserLevel, "max subdivision level - 1"},
        {GLFW_KEY_KP_SUBTRACT, "kp-minus", Action::CoarserLevel, "max subdivision level - 1"},
        {GLFW_KEY_T, "t", Action::ToggleTree, "tree wireframe overlay (node boxes)"},
        {GLFW_KEY_O, "o", Action::CycleOverlayColours, "overlay colours: node status, brick age, LOD level"},
        {GLFW_KEY_D, "d", Action::ToggleFreeze, "freeze the cache: render what is stored, produce nothing"},
        {GLFW_KEY_C, "c", Action::ClearCache, "clear the cache (everything is produced again)"},
        {GLFW_KEY_F, "f", Action::ToggleFps, "frames per second"},
        {GLFW_KEY_I, "i", Action::ToggleTimings, "timing plots (render, production, plan)"},
        {GLFW_KEY_U, "u", Action::ToggleCacheCounters, "cache plots (requests, served, starved, evictions)"},
        {GLFW_KEY_H, "h", Action::ToggleHelp, "this help"},
        {GLFW_KEY_L, "l", Action::ToggleLightTuning, "light tuning: mouse drags turn the light"},
        {GLFW_KEY_R, "r", Action::ResetLight, "reset the light"},
        {GLFW_KEY_E, "e", Action::ToggleTransferEditor, "transfer-function editor (scenes with a transfer function)"},
        {GLFW_KEY_PAGE_UP, "page-up", Action::SceneParameterUp, "the scene's first producer parameter up"},
        {GLFW_KEY_PAGE_DOWN, "page-down", Action::SceneParameterDown, "the scene's first producer parameter down"},
        {GLFW_KEY_S, "s", Action::Screenshot, "screenshot of the view (<scene>-<n>.png)"},
        {GLFW_KEY_M, "m", Action::ToggleCameraMode, "camera: orbit <-> fly"},
        {GLFW_KEY_K, "k", Action::ToggleRecordPath, "start / stop recording the camera path"},
        {GLFW_KEY_P, "p", Action::ReplayPath, "replay the recorded camera path"},
        {GLFW_KEY_N, "n", Action::NextScene, "next scene"},
        {GLFW_KEY_B, "b", Action::PreviousScene, "previous scene"},
        {GLFW_KEY_TAB, "tab", Action::ToggleUi, "hide / show the panels"},
        {GLFW_KEY_ESCAPE, "escape", Action::Quit, "quit"},
    };
    return bindings;
}

const KeyBinding* bindingForKey(int key) {
    for (const KeyBinding& b : keyBindings())
        if (b.key == key) return &b;
    return nullptr;
}

int keyForName(const std::string& name) {
    // '+' and '-' as written in the seed are accepted too.
    if (name == "+") return GLFW_KEY_KP_ADD;
    if (name == "-") return GLFW_KEY_MINUS;
    for (const KeyBinding& b : keyBindings())
        if (name == b.name) return b.key;
    return -1;
}

std::string keyNames() {
    std::string names;
    for (const KeyBinding& b : keyBindings()) names += (names.empty() ? "" : ", ") + std::string(b.name);
    return names;
}

namespace {

[[noreturn]] void scriptError(const std::string& file, int line, const std::string& message) {
    throw gv::Error(gv::ErrorCode::BadFile, file + ":" + std::to_string(line) + ": " + message);
}

float number(const std::string& file, int line, const std::string& command, const std::string& field,
             const std::string& word) {
    char* end = nullptr;
    errno = 0;
    const float v = std::strtof(word.c_str(), &end);
    if (word.empty() || end != word.c_str() + word.size() || errno != 0 || !std::isfinite(v))
        scriptError(file, line, "'" + command + "': " + field + " must be a number, got '" + word + "'");
    return v;
}

int count(const std::string& file, int line, const std::string& command, const std::string& word) {
    const float v = number(file, line, command, "the count", word);
    if (v < 1.0f || v > 100000.0f || v != std::floor(v))
        scriptError(file, line, "'" + command + "': the count must be a whole number from 1 to 100000, got '" + word + "'");
    return int(v);
}

} // namespace

std::vector<ScriptCommand> parseScript(const std::string& text, const std::string& file) {
    std::vector<ScriptCommand> commands;
    std::istringstream lines(text);
    std::string raw;
    int line = 0;
    while (std::getline(lines, raw)) {
        ++line;
        const size_t hash = raw.find('#');
        if (hash != std::string::npos) raw.resize(hash);
        std::istringstream words(raw);
        std::vector<std::string> w;
        for (std::string s; words >> s;) w.push_back(s);
        if (w.empty()) continue;
        const std::string& name = w[0];
        auto expectArgs = [&](size_t lo, size_t hi, const char* usage) {
            if (w.size() - 1 < lo || w.size() - 1 > hi)
                scriptError(file, line, "'" + name + "' takes " + usage + ", got " + std::to_string(w.size() - 1) +
                                            " argument(s)");
        };
        ScriptCommand c;
        c.line = line;
        if (name == "key") {
            expectArgs(1, 2, "a key name and an optional count (key c 2)");
            c.kind = ScriptCommand::Kind::Key;
            c.key = keyForName(w[1]);
            if (c.key < 0) scriptError(file, line, "unknown key '" + w[1] + "'; use one of: " + keyNames());
            if (w.size() == 3) c.count = count(file, line, name, w[2]);
        } else if (name == "frames") {
            expectArgs(1, 1, "a frame count (frames 4)");
            c.count = count(file, line, name, w[1]);
        } else if (name == "orbit" || name == "look") {
            expectArgs(2, 2, name == "orbit" ? "two angles in degrees (orbit DAZ DEL)" : "two angles in degrees (look DYAW DPITCH)");
            c.kind = ScriptCommand::Kind::Camera;
            c.move = {name == "orbit" ? CameraMove::Kind::Orbit : CameraMove::Kind::Look,
                      number(file, line, name, "the first angle", w[1]), number(file, line, name, "the second angle", w[2])};
        } else if (name == "zoom") {
            expectArgs(1, 1, "a distance factor (zoom 0.8)");
            c.kind = ScriptCommand::Kind::Camera;
            c.move = {CameraMove::Kind::Zoom, number(file, line, name, "the factor", w[1])};
            if (!(c.move.a > 0.0f)) scriptError(file, line, "'zoom': the factor must be above 0, got '" + w[1] + "'");
        } else if (name == "fly") {
            expectArgs(3, 3, "three distances (fly FORWARD RIGHT UP)");
            c.kind = ScriptCommand::Kind::Camera;
            c.move = {CameraMove::Kind::Fly, number(file, line, name, "FORWARD", w[1]), number(file, line, name, "RIGHT", w[2]),
                      number(file, line, name, "UP", w[3])};
        } else if (name == "screenshot") {
            expectArgs(1, 1, "a file name (screenshot view.png)");
            c.kind = ScriptCommand::Kind::Screenshot;
            c.path = w[1];
        } else {
            scriptError(file, line, "unknown command '" + name + "'; use key, frames, orbit, zoom, fly, look or screenshot");
        }
        commands.push_back(c);
    }
    return commands;
}

std::vector<ScriptCommand> loadScript(const std::string& path) {
    return parseScript(gv::readTextFile(path, "script file (--script)"), path);
}

} // namespace gvexample
