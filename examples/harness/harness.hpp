// Shared harness of the numbered examples: command line, context, camera, run loop, PNG.
// Every example accepts:
//   --headless            no window: render, write --out, exit (default when no display)
//   --frames N            frames to render (headless default 1; each frame in quality mode
//                         renders and produces until rays ask for nothing)
//   --out FILE.png        image to write (headless default: <example>.png)
//   --width W --height H  image size (default 512 x 512)
//   --max-depth D         deepest tree level (default 10: 8192^3 virtual voxels)
//   --cache-mb M          brick pool size in MiB (default: 320 per 512^2 pixels, which holds a
//                         converged full-screen opaque surface, up to 2048; node pool = M/64)
//   --mode progressive|quality|budget   production mode (headless default quality)
//   --budget-ms T         production budget of --mode budget (default 8)
//   --azimuth A --elevation E --distance R   orbit camera (degrees, degrees, world units)
//   --backend egl|egl-device|osmesa|glfw     GL backend (default: GV_GL_BACKEND or auto)
//   --stats               also count samples and node descents per ray (slower)
//   --bricks atlas|buffer brick storage (default: atlas, see gv::BrickStorage)
//   --script FILE         replay key presses and camera moves in the viewer (docs/viewer.md),
//                         in a window when a display exists, then exit
#pragma once

#include <gv/gl/context.hpp>
#include <gv/image.hpp>
#include <gv/error.hpp>
#include <gv/space.hpp>
#include <gv/volume.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gvexample {

struct ExampleOptions {
    std::string name;             // e.g. "01-simple-sphere"
    bool headless = false;
    int frames = 0;               // 0 = default for the mode
    std::string out;
    int width = 512, height = 512;
    uint32_t maxDepth = 10;
    uint32_t maxDepthLimit = 0;   // the largest --max-depth: 0 = gv::maxTreeDepth() (a voxel tree's)
    double cacheMb = 0.0;         // 0 = scaled with the image size
    gv::RenderMode mode = gv::RenderMode::Quality;
    bool modeGiven = false;
    double budgetMs = 8.0;
    uint32_t levelsAhead = gv::RenderOptions{}.levelsAhead;  // --levels-ahead: gv::RenderOptions::levelsAhead
    float azimuth = 30.0f, elevation = 20.0f, distance = 3.2f;
    std::string backend;
    bool stats = false;
    gv::BrickStorage bricks = gv::BrickStorage::Auto;
    std::string script;           // --script: viewer input file
    std::vector<glm::vec4> cuts;  // --cut: world half-spaces cut away (gv::RenderOptions::clipPlanes)
};

// An option of one example only (e.g. --power of the Mandelbulb). `parse` gets the value (""
// for a flag without one) and returns an error message, or "" when the value is fine.
struct ExtraOption {
    std::string flag;        // "--power"
    std::string valueName;   // "P"; empty for a flag without a value
    std::string help;        // one line
    std::function<std::string(const std::string& value)> parse;
};

// Parses argv over `defaults` (an example's own camera, depth, ...: what --help prints as the
// default, and what holds where the option is not given); prints usage and exits on --help;
// exits with status 2 and a message naming the option on a bad one.
ExampleOptions parseOptions(int argc, char** argv, const std::string& name, const std::string& summary,
                            const std::vector<ExtraOption>& extras = {}, const ExampleOptions& defaults = {});
// Prints "gv-NAME: MESSAGE (see --help)" and exits with status 2: a bad option or input file.
[[noreturn]] void usageError(const std::string& name, const std::string& message);
// "progressive", "quality" or "budget".
const char* renderModeName(gv::RenderMode mode);
// Number parsing for ExtraOption::parse: "" on success, else a message naming the range. NaN and
// infinities are refused (they are outside every range).
std::string parseNumber(const std::string& value, double lo, double hi, double& out);
// The same for counts: a fraction is refused too.
std::string parseWholeNumber(const std::string& value, double lo, double hi, double& out);
// A plane given as "NX,NY,NZ,D" (the half-space n.p > D): "" on success, else the fix. The normal
// must be non-zero and finite; it is not normalised.
std::string parsePlane(const std::string& text, glm::vec4& plane);
// A point or vector given as "X,Y,Z": "" on success, else the fix. Every component must be finite.
std::string parseVec3(const std::string& text, glm::vec3& out);
// An ExtraOption::parse that stores a number in [lo, hi] into `target` (which must outlive it).
std::function<std::string(const std::string&)> numberInto(float& target, double lo, double hi);

// A perspective orbit camera around the volume, which sits in world space [-1,1]^3.
gv::Camera orbitCamera(float azimuthDeg, float elevationDeg, float distance, float aspect);

// One line of frame statistics: rounds, requests, production, cache occupancy, times.
std::string frameStatsLine(const gv::FrameStats& stats);

// The default brick pool grows with the image (320 MiB per 512^2 pixels) up to this.
inline constexpr double kMaxDefaultCacheMb = 2048.0;  // llvmpipe refuses a 4 GiB atlas

// Tree description from the options (depth and cache size), sphere-friendly defaults.
gv::VolumeDesc volumeDescFor(const ExampleOptions& options);

// The volume of `desc` (needs the current GL context). A brick pool larger than this GL can hold
// (gv::TreeLayout::maxBrickCount) or allocate is refused naming --cache-mb, its limit and the fix.
std::unique_ptr<gv::Volume> makeExampleVolume(const ExampleOptions& options, const gv::VolumeDesc& desc,
                                              std::shared_ptr<const gv::Producer> producer);

// Composites a premultiplied render over an opaque background (what the PNG shows).
gv::Image onBackground(const gv::Image& premultiplied, const glm::vec3& background = glm::vec3(0.08f, 0.09f, 0.11f));
// The end of every headless run: the image (premultiplied, composed on the background) to the
// PNG `path`, after the GPU writes to it are visible, and "gv-NAME: wrote PATH".
void writeExamplePng(const std::string& name, const std::string& path, const gv::gl::Texture& image);
// A gv::Error reported as examples do ("gv-NAME: error (CODE): message" on stderr); returns the
// exit status 1.
int exampleError(const std::string& name, const gv::Error& e);

// The example's GL context: a window unless `headless` (falls back to headless, setting it, when
// no display exists), with the backend of --backend. Prints which one it got.
std::unique_ptr<gv::gl::Context> createExampleContext(const ExampleOptions& options, bool& headless);

// A producer parameter the viewer's Scene panel (and PageUp / PageDown for the first one) edits.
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

// What Scene::draw gets besides the volume, camera and options.
struct DrawInfo {
    int frame = 0, frames = 1;  // frame counts from 0 to frames - 1 (open-ended in a window: a huge count)
    bool headless = true;       // false: in a window, where examples may animate (08 spins its volume)
};

// What an example plugs into the shared run loop. Only the producer is required.
struct Scene {
    std::shared_ptr<const gv::Producer> producer;
    // Adjusts the tree made from the options (channels, shading, policy).
    std::function<void(gv::VolumeDesc&)> configure;
    // Called once the volume exists (e.g. to upload a transfer function).
    std::function<void(gv::Volume&)> start;
    // Called before every frame with the orbit camera of the options: scripted camera paths,
    // parameter edits, invalidations. `frame` counts from 0 to frames - 1.
    std::function<void(gv::Volume&, int frame, int frames, gv::Camera&, gv::RenderOptions&)> beforeFrame;
    // Called after every frame with its statistics.
    std::function<void(gv::Volume&, int frame, const gv::FrameStats&)> afterFrame;
    // Called after the last frame, before the PNG is written (summaries).
    std::function<void(gv::Volume&)> finish;
    // Tunable in a window (viewer.hpp); headless runs ignore them.
    std::vector<SceneParameter> parameters;
    // Scenes that set the volume's transfer function themselves every frame (06: one per clip
    // layer) give the one they draw with here, so the viewer's editor shows and edits it instead
    // of the volume's (which the next frame would overwrite).
    std::function<gv::TransferFunction&()> transferFunction;
    // Examples that draw with GL themselves (07, 08): one frame of `volume` seen by `camera` with
    // `options` (the run loop's, or the viewer's: freeze, max level, modes), its statistics added
    // to `stats` (gl_scene.hpp accumulate), returns the image to show (the options' size; opaque,
    // or premultiplied over the background). It may set `camera` to the one the volume was drawn
    // with (its own model matrix), which the viewer's tree overlay then follows. Without it a
    // frame is volume.renderFrame.
    std::function<const gv::gl::Texture&(gv::Volume& volume, gv::Camera& camera, const gv::RenderOptions& options,
                                         const DrawInfo& info, gv::FrameStats& stats)>
        draw;
};

// Creates the context; in a window hands the scene to the viewer (viewer.hpp: the seed's keys,
// orbit / fly camera, panels; --frames ends it early), headless makes the volume, renders
// --frames frames (default 1) and writes the PNG. Returns the process exit status.
int runExample(const ExampleOptions& options, const std::function<Scene()>& makeScene);
int runExample(const ExampleOptions& options, const std::function<std::shared_ptr<const gv::Producer>()>& makeProducer);

struct ScriptCommand;
// The --script file's commands (none without --script); exits with status 2 and the parser's
// "FILE:LINE: ..." message on a bad file.
std::vector<ScriptCommand> loadScriptOrExit(const ExampleOptions& options);

// What a GigaSpace example (17-19: node and brick types of their own, gv::Space) plugs into
// runSpaceExample: the space, made once the context exists; the camera of each frame; what to
// print after each frame. Headless: renders --frames frames (default 1, each until rays ask for
// nothing), prints their statistics and writes --out.
struct SpaceScene {
    std::function<std::unique_ptr<gv::Space>()> make;
    std::function<gv::SpaceCamera(int frame)> camera;
    gv::SpaceRenderOptions render;
    std::function<void(gv::Space&, int frame, const gv::SpaceFrameStats&)> afterFrame;
};
int runSpaceExample(const ExampleOptions& options, const SpaceScene& scene);
// One line of a space frame's statistics.
std::string spaceStatsLine(const gv::SpaceFrameStats& stats);

} // namespace gvexample
