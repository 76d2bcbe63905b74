// The viewer's action layer (docs/viewer.md): key -> action -> effect on the viewer state.
//
// The window's GLFW callbacks and the scripted input files go through the same two steps: a key
// code (GLFW's GLFW_KEY_* values, also used without a window) is looked up in one binding table,
// which names an Action; Viewer::apply(Action) has the effect. So the help panel, the key
// documentation, the script parser and the window all read the table below, and a scripted test
// that presses a key runs exactly what a user pressing it runs.
//
// Script files (one command a line, '#' starts a comment, blank lines ignored):
//   key NAME [COUNT]     press a key (e.g. "key c", "key plus 3"); NAME as in keyNames()
//   frames N             render N frames (1 to 100000)
//   orbit DAZ DEL        orbit camera: turn by DAZ degrees of azimuth, DEL of elevation
//   zoom F               orbit camera: distance *= F (> 0; < 1 comes closer)
//   fly F R U            fly camera: move F forward, R right, U up (world units)
//   look DYAW DPITCH     fly camera: turn (degrees)
//   screenshot FILE.png  write the view (volume and overlays, without panels)
// No GL here: parsing and the table are tested without a context (tests/cpu/test_viewer_input.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gvexample {

enum class Action {
    DeeperLevel,          // +  : max subdivision level + 1
    CoarserLevel,         // -  : max subdivision level - 1
    ToggleTree,           // t  : tree / node-status wireframe overlay
    CycleOverlayColours,  // o  : wireframe colours: node status -> brick age -> LOD level
    ToggleFreeze,         // d  : freeze the cache (render what is stored, produce nothing)
    ClearCache,           // c  : drop every tile and brick but the root
    ToggleFps,            // f  : frames per second
    ToggleTimings,        // i  : per-frame timing plots (render, production, plan)
    ToggleCacheCounters,  // u  : per-frame cache plots (requests, served, starved, evictions)
    ToggleHelp,           // h  : key list
    ToggleLightTuning,    // l  : mouse drags turn the light instead of the camera
    ResetLight,           // r  : the light back to its default
    ToggleTransferEditor, // e  : transfer-function editor with the volume histogram
    SceneParameterUp,     // page-up   : the scene's first producer parameter up one step
    SceneParameterDown,   // page-down : ... down one step
    Screenshot,           // s  : write the view to <scene>-<n>.png
    ToggleCameraMode,     // m  : orbit <-> fly
    ToggleRecordPath,     // k  : start / stop recording the camera path
    ReplayPath,           // p  : replay the recorded camera path
    NextScene,            // n  : next scene of the list
    PreviousScene,        // b  : previous scene
    ToggleUi,             // tab: hide / show every panel
    Quit,                 // escape
};

struct KeyBinding {
    int key;              // GLFW_KEY_* code
    const char* name;     // script name ("c", "plus", "page-up")
    Action action;
    const char* help;     // one line for the help panel and docs/viewer.md
};

// Every binding, in help order. Some actions have two keys (plus: '+' on the keypad and '=').
const std::vector<KeyBinding>& keyBindings();
// The binding of a key code, or nullptr (keys the viewer ignores).
const KeyBinding* bindingForKey(int key);
// Key code of a script name, or -1.
int keyForName(const std::string& name);
std::string keyNames();  // "plus, minus, t, ..." for error messages

// Camera moves of scripts; the window's mouse and arrow-key handlers make the same calls.
struct CameraMove {
    enum class Kind { Orbit, Zoom, Fly, Look } kind = Kind::Orbit;
    float a = 0.0f, b = 0.0f, c = 0.0f;
};

struct ScriptCommand {
    enum class Kind { Key, Frames, Camera, Screenshot } kind = Kind::Frames;
    int line = 0;             // 1-based, for messages
    int key = -1;             // Key
    int count = 1;            // Key: presses; Frames: frames
    CameraMove move;
    std::string path = {};    // Screenshot
};

// Parses a script. Throws gv::Error (BadFile) "FILE:LINE: what is wrong; the fix".
std::vector<ScriptCommand> parseScript(const std::string& text, const std::string& fileName);
std::vector<ScriptCommand> loadScript(const std::string& path);  // gv::Error (Io) when it cannot be read

} // namespace gvexample
