// The interactive viewer (gv-viewer, and the window of every runExample example): one volume of
// a scene of the scene list, an orbit / fly camera, the seed's keys (§3.1) through the action
// layer of viewer_input.hpp, and the tree overlay. docs/viewer.md describes keys and panels.
//
// The Viewer holds no window and draws no panel: it renders into its own framebuffer (the
// "view": the volume over the background, plus the wireframe overlay), which a window shows
// and screenshots write. So everything a key does can be driven and checked headless
// (tests/gl/test_viewer.cpp), and the Dear ImGui panels (viewer_window.cpp) are a thin layer
// that reads the state and calls the same setters.
#pragma once

#include "gl_scene.hpp"
#include "harness.hpp"
#include "scene_list.hpp"
#include "viewer_input.hpp"

#include <gv/volume.hpp>

#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace gvexample {

// Orbit: around the volume's centre (world origin) at a distance. Fly: a position and a
// heading (yaw, pitch) moved by arrow keys and mouse drags. Switching keeps the eye and the
// direction it looks in.
struct ViewerCamera {
    enum class Mode { Orbit, Fly };
    Mode mode = Mode::Orbit;
    float azimuth = 30.0f, elevation = 20.0f, distance = 3.2f;  // degrees, degrees, world units
    glm::vec3 position{0.0f, 0.0f, 3.2f};                       // fly
    float yaw = 180.0f, pitch = 0.0f;                           // fly, degrees; yaw 180 looks along -z

    void orbit(float dAzimuth, float dElevation);
    void zoom(float factor);
    void fly(float forward, float right, float up);
    void look(float dYaw, float dPitch);
    void setMode(Mode m);
    glm::vec3 eye() const;
    glm::vec3 forward() const;  // unit view direction
    gv::Camera camera(float aspect) const;
};

// Camera path files (--camera-path, docs/viewer.md): one pose a line, '#' comments,
//   orbit AZIMUTH ELEVATION DISTANCE      or      fly X Y Z YAW PITCH
// parseCameraPath throws gv::Error (BadFile) "FILE:LINE: ..."; load throws Io when unreadable.
std::string formatCameraPath(const std::vector<ViewerCamera>& poses);
std::vector<ViewerCamera> parseCameraPath(const std::string& text, const std::string& fileName);
std::vector<ViewerCamera> loadCameraPath(const std::string& path);
void saveCameraPath(const std::string& path, const std::vector<ViewerCamera>& poses);

enum class OverlayColours { NodeStatus, BrickAge, Level };
const char* overlayColoursName(OverlayColours c);

// What the wireframe showed last frame: cached nodes by status (the seed's "octree and node
// status"), from the node words and the request stamps of the last render:
//   empty, constant   the oracle's answers (no brick, no children)
//   data              a brick is loaded
//   unloaded          the oracle said DATA but no ray has asked for its brick (hidden, or finer
//                     than any pixel needs)
//   waiting           asked for in the last render and still missing (deferred by a budget)
//   starved           the same in a frame whose cache could not serve every request (full)
struct OverlayCounts {
    uint32_t empty = 0, constant = 0, data = 0, unloaded = 0, waiting = 0, starved = 0;  // every node walked
    uint32_t boxes = 0;       // leaf boxes drawn (a subdivided node is its children's outline)
    bool truncated = false;   // the walk stopped at kMaxOverlayNodes
    uint32_t deepestLevel = 0;  // of the boxes drawn
};
inline constexpr uint32_t kMaxOverlayNodes = 100000;

// Everything keys toggle; tests read it to assert a key's effect.
struct ViewerState {
    uint32_t maxLevel = 0;           // +/-: deepest level rendered (RenderOptions::maxDepth)
    bool frozen = false;             // d
    bool showTree = false;           // t
    OverlayColours overlayColours = OverlayColours::NodeStatus;  // o
    bool showFps = false;            // f
    bool showTimings = false;        // i
    bool showCacheCounters = false;  // u
    bool showHelp = false;           // h
    bool lightTuning = false;        // l
    bool showTransferEditor = false; // e
    bool showUi = true;              // tab
    bool recording = false;          // k
    bool replaying = false;          // p
    bool quit = false;               // escape
    float lightAzimuth = 0.0f, lightElevation = 0.0f;  // degrees, of RenderOptions::lightDirection
};

struct ViewerOptions {
    ExampleOptions example;          // size, depth, cache, mode, backend, start camera
    bool depthGiven = false;         // --max-depth given: wins over the scene's preferred depth
    std::string screenshotPrefix;    // s key: <prefix><n>.png (default: the scene name + '-')
    std::string windowOut;           // at exit, the window with its panels to this PNG (windows only)
    std::string cameraPath;          // k / p: the recorded path is written here when recording
                                     // stops, and read from here at start when the file exists
};

// Brick pool MiB for the options: --cache-mb when given, else a quarter of the GPU memory the
// driver reports free (GL_NVX_gpu_memory_info, GL_ATI_meminfo), between 64 and 4096, else the
// harness's size-scaled default (drivers that report nothing, e.g. llvmpipe). `source` says which.
double viewerCacheMb(const ExampleOptions& options, std::string& source);

class Viewer {
public:
    // Needs a current GL context; makes the volume of scenes[scene]. `scenes` is the scene
    // list n / b and the panel switch through: sceneList() for gv-viewer, an example's own scene
    // for the window of runExample.
    Viewer(const ViewerOptions& options, std::vector<SceneEntry> scenes, size_t scene);
    ~Viewer();
    Viewer(const Viewer&) = delete;
    Viewer& operator=(const Viewer&) = delete;

    // The action layer: a key (GLFW code) runs its binding's action; unbound keys do nothing.
    // Returns whether the key was bound.
    bool press(int key);
    void apply(Action action);
    // The left mouse drag / script "orbit": turns the camera (orbit: around the volume; fly:
    // looks around), or the light while light tuning is on.
    void drag(float dx, float dy);
    void move(const CameraMove& m);  // script camera commands (orbit goes through drag)

    // Renders one frame into the view (replaying the camera path if on), updates statistics
    // and the overlay. Returns the frame's statistics.
    const gv::FrameStats& frame();

    // Scene and tuning (the panels call these as the keys do).
    // A scene that cannot be made is skipped, going on forwards (or backwards: b).
    void selectScene(size_t index, bool backwards = false);
    void setPriority(gv::PriorityPolicy policy);  // remakes the volume: the cache restarts
    void setParameter(size_t index, float value);  // clamps; invalidates as the parameter says
    void setTransferFunction(const gv::TransferFunction& tf);
    void writeScreenshot(const std::string& path);

    const ViewerState& state() const { return state_; }
    ViewerState& state() { return state_; }  // panels edit the flags frame() reads
    uint32_t treeDepth() const { return treeDepth_; }
    gv::RenderOptions& renderOptions() { return render_; }
    ViewerCamera& camera() { return camera_; }
    gv::Volume& volume() { return *volume_; }
    const gv::Volume& volume() const { return *volume_; }
    const ViewerScene& scene() const { return *scene_; }
    const std::vector<SceneEntry>& scenes() const { return scenes_; }
    size_t sceneIndex() const { return sceneIndex_; }
    gv::PriorityPolicy priority() const { return policy_; }
    const gv::FrameStats& lastStats() const { return last_; }
    const std::deque<gv::FrameStats>& history() const { return history_; }  // oldest first
    const OverlayCounts& overlay() const { return overlay_; }
    const std::vector<ViewerCamera>& cameraPath() const { return path_; }
    const Framebuffer& view() const { return *view_; }
    gv::Image viewImage() const;  // what screenshots write
    int screenshots() const { return screenshots_; }
    const std::string& lastScreenshot() const { return lastScreenshot_; }
    // Histogram of channel 0 of the cached bricks over the transfer function's domain (64 bins,
    // normalised to the fullest bin); reads up to `maxBricks` bricks back (stalls).
    std::vector<float> histogram(size_t maxBricks = 256) const;
    bool hasTransferFunction() const;
    // The scene's transfer function (Scene::transferFunction) when it keeps one, else the volume's.
    const gv::TransferFunction& transferFunction() const;
    double cacheMb() const { return cacheMb_; }
    const std::string& cacheSource() const { return cacheSource_; }

    static constexpr size_t kHistoryFrames = 240;

private:
    void makeVolume();
    void updateLight();
    void drawOverlay(const gv::Camera& camera);

    ViewerOptions options_;
    std::vector<SceneEntry> scenes_;
    size_t sceneIndex_ = 0;
    std::unique_ptr<ViewerScene> scene_;
    std::unique_ptr<gv::Volume> volume_;
    gv::PriorityPolicy policy_ = gv::PriorityPolicy::CoarseFirst;
    uint32_t treeDepth_ = 0;
    double cacheMb_ = 0.0;
    std::string cacheSource_;
    ViewerState state_;
    gv::RenderOptions render_;
    ViewerCamera camera_, startCamera_;
    std::vector<ViewerCamera> path_;
    size_t replayIndex_ = 0;
    gv::FrameStats last_;
    std::deque<gv::FrameStats> history_;
    OverlayCounts overlay_;
    int frameCount_ = 0, screenshots_ = 0;
    std::string lastScreenshot_;

    std::unique_ptr<gv::RenderTarget> target_;
    std::unique_ptr<Framebuffer> view_;
    std::unique_ptr<SceneRenderer> renderer_;
    struct Lines;
    std::unique_ptr<Lines> lines_;
};

// The interactive run loop (viewer_window.cpp) in `context`: its GLFW window with the panels,
// or, when `headless`, frames without a window (--frames of them, default 1). `script` (may be
// empty) is replayed first; with a script the loop ends when it does. Writes --out at the end,
// calls the scene's finish(), checks glGetError every frame. Returns the exit status (0; 1 on a
// GL error or a gv::Error).
int runViewerIn(gv::gl::Context& context, bool headless, const ViewerOptions& options, const std::vector<SceneEntry>& scenes,
                size_t scene, const std::vector<ScriptCommand>& script);
// Makes the context (createExampleContext: a window when a display exists) and runs the loop.
int runViewer(const ViewerOptions& options, const std::vector<SceneEntry>& scenes, size_t scene,
              const std::vector<ScriptCommand>& script);

// Runs one script command on a viewer (frames: renders them; key: presses).
void runScriptCommand(Viewer& viewer, const ScriptCommand& command);

} // namespace gvexample
