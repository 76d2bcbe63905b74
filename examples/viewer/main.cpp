// gv-viewer: the interactive viewer (docs/viewer.md). Opens a window when a display exists;
// --script (an option of every example) replays a file of key presses and camera moves through
// the action layer the window's keys use, so the same program is the viewer's test under Xvfb.
//
//   gv-viewer [--scene NAME] [--script FILE] [--out FILE.png] [--window-out FILE.png] [the examples' options]
#include "scene_list.hpp"
#include "viewer.hpp"

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
    std::string sceneName = gvexample::sceneList().front().name, prefix, windowOut, cameraPath;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--scene", "NAME", "scene to open: " + gvexample::sceneNames(),
         [&](const std::string& v) {
             sceneName = v;
             return gvexample::findScene(v) < 0 ? v + ": unknown scene; use one of " + gvexample::sceneNames() : std::string();
         }},
        {"--window-out", "FILE.png", "at exit, write the window with its panels (--out writes the view only)",
         [&](const std::string& v) {
             windowOut = v;
             return std::string();
         }},
        {"--camera-path", "FILE", "k writes the recorded camera path to FILE; read at start when it exists (p replays it)",
         [&](const std::string& v) {
             cameraPath = v;
             return std::string();
         }},
        {"--screenshot-prefix", "P", "the s key writes P<n>.png (default <scene>-<n>.png)",
         [&](const std::string& v) {
             prefix = v;
             return std::string();
         }},
    };
    gvexample::ViewerOptions options;
    options.example = gvexample::parseOptions(argc, argv, "viewer", "interactive viewer of the examples' scenes", extras);
    for (int i = 1; i < argc; ++i) options.depthGiven = options.depthGiven || std::strcmp(argv[i], "--max-depth") == 0;
    options.screenshotPrefix = prefix;
    options.windowOut = windowOut;
    options.cameraPath = cameraPath;
    // parseOptions names a headless --out default after the program; the viewer writes --out
    // only when asked.
    bool outGiven = false;
    for (int i = 1; i < argc; ++i) outGiven = outGiven || std::strcmp(argv[i], "--out") == 0;
    if (!outGiven) options.example.out.clear();
    const std::vector<gvexample::ScriptCommand> script = gvexample::loadScriptOrExit(options.example);
    return gvexample::runViewer(options, gvexample::sceneList(), size_t(gvexample::findScene(sceneName)), script);
}
