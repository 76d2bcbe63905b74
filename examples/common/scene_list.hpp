// The scenes the viewer can switch between (its scene list, docs/viewer.md): one table of
// factories built from the producers and tree set-ups in examples/common, so the viewer shows
// the examples' own scenes instead of copies of them.
#pragma once

#include "harness.hpp"

#include <functional>
#include <string>
#include <vector>

namespace gvexample {

// A producer parameter the viewer's panel (and PageUp / PageDown for the first one) may edit.
struct SceneParameter {
    std::string name;
    float min = 0.0f, max = 1.0f, step = 0.1f;
    std::function<float()> get;
    std::function<void(float)> set;  // edits the producer's (or the renderer hook's) parameters
    // What an edit makes stale: Everything for parameters that shape every brick (the viewer
    // clears the cache), None for parameters the renderer applies at render time (no brick
    // changes, so nothing is produced again).
    enum class Invalidation { None, Everything } invalidation = Invalidation::Everything;
};

struct ViewerScene {
    Scene scene;
    std::vector<SceneParameter> parameters;
    uint32_t maxDepth = 0;  // the scene's preferred tree depth (0: the options')
};

struct SceneEntry {
    std::string name;     // e.g. "01-simple-sphere": the example it comes from
    std::string summary;  // one line
    std::function<ViewerScene()> make;
};

const std::vector<SceneEntry>& sceneList();
// Index of a scene by name, or -1.
int findScene(const std::string& name);
std::string sceneNames();  // "01-simple-sphere, ..." for messages

} // namespace gvexample
