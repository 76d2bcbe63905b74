// The scenes the viewer can switch between (its scene list, docs/viewer.md): one table of
// factories built from the producers and tree set-ups in examples/scenes, so the viewer shows
// the examples' own scenes instead of copies of them.
#pragma once

#include "harness.hpp"
#include "hypertexture_variants.hpp"
#include "mandelbulb.hpp"

#include <functional>
#include <string>
#include <vector>

namespace gvexample {

struct ViewerScene {
    Scene scene;
    uint32_t maxDepth = 0;  // the scene's preferred tree depth (0: the options')
};

struct SceneEntry {
    std::string name;     // e.g. "01-simple-sphere": the example it comes from
    std::string summary;  // one line
    std::function<ViewerScene(const ExampleOptions&)> make;  // with the viewer's options (image size)
};

const std::vector<SceneEntry>& sceneList();

// Producer parameters shared by the scene list and the examples' own scenes (03, 04).
SceneParameter mandelbulbPowerParameter(std::shared_ptr<MandelbulbGpuProducer> producer);
// Amplitude and frequency. Dynamic: applied by the renderer hook through `live` (no invalidation,
// amplitude up to the stored skin's HyperParams::maxAmplitude); other variants: in the bricks.
std::vector<SceneParameter> hyperParameters(std::shared_ptr<HyperProducer> producer, std::shared_ptr<HyperParams> live,
                                            HyperVariant variant);
// Index of a scene by name, or -1.
int findScene(const std::string& name);
std::string sceneNames();  // "01-simple-sphere, ..." for messages

} // namespace gvexample
