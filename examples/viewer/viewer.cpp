#include "viewer.hpp"

#include <gv/error.hpp>
#include <gv/gl/shader.hpp>
#include <gv/layout.hpp>
#include <gv/text_file.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gvexample {

// [SECTION] camera

void ViewerCamera::orbit(float dAzimuth, float dElevation) {
    azimuth += dAzimuth;
    elevation = std::clamp(elevation + dElevation, -89.0f, 89.0f);
}

void ViewerCamera::zoom(float factor) { distance = std::clamp(distance * factor, 0.01f, 1000.0f); }

glm::vec3 ViewerCamera::forward() const {
    if (mode == Mode::Orbit) return glm::normalize(-eye());
    const float y = glm::radians(yaw), p = glm::radians(pitch);
    return glm::vec3(std::cos(p) * std::sin(y), std::sin(p), std::cos(p) * std::cos(y));
}

glm::vec3 ViewerCamera::eye() const {
    if (mode == Mode::Fly) return position;
    const float az = glm::radians(azimuth), el = glm::radians(elevation);
    return distance * glm::vec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
}

void ViewerCamera::fly(float f, float r, float u) {
    const glm::vec3 dir = forward();
    const glm::vec3 right = glm::normalize(glm::cross(dir, glm::vec3(0.0f, 1.0f, 0.0f)));
    position += f * dir + r * right + u * glm::vec3(0.0f, 1.0f, 0.0f);
}

void ViewerCamera::look(float dYaw, float dPitch) {
    yaw += dYaw;
    pitch = std::clamp(pitch + dPitch, -89.0f, 89.0f);
}

void ViewerCamera::setMode(Mode m) {
    if (m == mode) return;
    if (m == Mode::Fly) {
        const glm::vec3 d = forward();
        position = eye();
        yaw = glm::degrees(std::atan2(d.x, d.z));
        pitch = glm::degrees(std::asin(std::clamp(d.y, -1.0f, 1.0f)));
    } else {
        // Orbit around the origin from where the fly camera is.
        const glm::vec3 e = position;
        distance = std::max(0.01f, glm::length(e));
        elevation = glm::degrees(std::asin(std::clamp(e.y / distance, -1.0f, 1.0f)));
        azimuth = glm::degrees(std::atan2(e.x, e.z));
    }
    mode = m;
}

gv::Camera ViewerCamera::camera(float aspect) const {
    gv::Camera c = orbitCamera(0.0f, 0.0f, 1.0f, aspect);  // the harness's model and projection
    const glm::vec3 e = eye();
    c.view = glm::lookAt(e, e + forward(), glm::vec3(0.0f, 1.0f, 0.0f));
    return c;
}

// [SECTION] camera path files

std::string formatCameraPath(const std::vector<ViewerCamera>& poses) {
    std::string text = "# gv-viewer camera path: orbit AZIMUTH ELEVATION DISTANCE | fly X Y Z YAW PITCH\n";
    char line[160];
    for (const ViewerCamera& c : poses) {
        if (c.mode == ViewerCamera::Mode::Orbit)
            std::snprintf(line, sizeof line, "orbit %.9g %.9g %.9g\n", double(c.azimuth), double(c.elevation), double(c.distance));
        else
            std::snprintf(line, sizeof line, "fly %.9g %.9g %.9g %.9g %.9g\n", double(c.position.x), double(c.position.y),
                          double(c.position.z), double(c.yaw), double(c.pitch));
        text += line;
    }
    return text;
}

std::vector<ViewerCamera> parseCameraPath(const std::string& text, const std::string& file) {
    std::vector<ViewerCamera> poses;
    std::istringstream lines(text);
    std::string raw;
    for (int line = 1; std::getline(lines, raw); ++line) {
        const size_t hash = raw.find('#');
        if (hash != std::string::npos) raw.resize(hash);
        std::istringstream words(raw);
        std::string kind;
        if (!(words >> kind)) continue;
        auto fail = [&](const std::string& what) {
            throw gv::Error(gv::ErrorCode::BadFile, file + ":" + std::to_string(line) + ": " + what);
        };
        std::vector<float> v;
        for (std::string w; words >> w;) {
            char* end = nullptr;
            const float f = std::strtof(w.c_str(), &end);
            if (end != w.c_str() + w.size() || !std::isfinite(f)) fail("'" + w + "' is not a number");
            v.push_back(f);
        }
        ViewerCamera c;
        if (kind == "orbit") {
            if (v.size() != 3) fail("'orbit' takes AZIMUTH ELEVATION DISTANCE, got " + std::to_string(v.size()) + " numbers");
            if (!(v[2] > 0.0f)) fail("the orbit distance must be above 0");
            c.azimuth = v[0];
            c.elevation = std::clamp(v[1], -89.0f, 89.0f);
            c.distance = v[2];
        } else if (kind == "fly") {
            if (v.size() != 5) fail("'fly' takes X Y Z YAW PITCH, got " + std::to_string(v.size()) + " numbers");
            c.mode = ViewerCamera::Mode::Fly;
            c.position = glm::vec3(v[0], v[1], v[2]);
            c.yaw = v[3];
            c.pitch = std::clamp(v[4], -89.0f, 89.0f);
        } else {
            fail("unknown pose '" + kind + "'; use orbit or fly");
        }
        poses.push_back(c);
    }
    return poses;
}

std::vector<ViewerCamera> loadCameraPath(const std::string& path) {
    return parseCameraPath(gv::readTextFile(path, "camera path (--camera-path)"), path);
}

void saveCameraPath(const std::string& path, const std::vector<ViewerCamera>& poses) {
    std::ofstream out(path);
    out << formatCameraPath(poses);
    if (!out) throw gv::Error(gv::ErrorCode::Io, path + ": cannot write the camera path (check --camera-path)");
}

const char* overlayColoursName(OverlayColours c) {
    switch (c) {
    case OverlayColours::NodeStatus: return "node status";
    case OverlayColours::BrickAge: return "brick age";
    case OverlayColours::Level: return "LOD level";
    }
    return "?";
}

// [SECTION] cache size

double viewerCacheMb(const ExampleOptions& o, std::string& source) {
    if (o.cacheMb > 0.0) {
        source = "--cache-mb";
        return o.cacheMb;
    }
    // Both extensions report KiB; the NVX value is what is free now on the device.
    constexpr GLenum kNvxAvailable = 0x9049;  // GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX
    constexpr GLenum kAtiVboFree = 0x87FB;    // GL_VBO_FREE_MEMORY_ATI
    GLint extensions = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &extensions);
    GLint kib[4] = {0, 0, 0, 0};
    for (GLint i = 0; i < extensions; ++i) {
        const std::string e = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, GLuint(i)));
        if (e == "GL_NVX_gpu_memory_info") {
            glGetIntegerv(kNvxAvailable, kib);
            source = "a quarter of the free GPU memory (GL_NVX_gpu_memory_info)";
        } else if (e == "GL_ATI_meminfo") {
            glGetIntegerv(kAtiVboFree, kib);
            source = "a quarter of the free GPU memory (GL_ATI_meminfo)";
        }
    }
    if (kib[0] > 0) return std::clamp(double(kib[0]) / 1024.0 / 4.0, 64.0, 4096.0);
    source = "the default for the image size (the driver reports no free GPU memory)";
    return 0.0;  // volumeDescFor's size-scaled default
}

// [SECTION] overlay lines
// Node boxes as GL_LINES in tree space, drawn over the view without depth test (the seed's
// "superimposed wireframe").
struct Viewer::Lines {
    gv::gl::Program program;
    GLuint vao = 0, vbo = 0;
    size_t capacity = 0;
    struct Vertex {
        glm::vec3 position;
        glm::vec4 colour;
    };
    std::vector<Vertex> vertices;

    Lines() {
        static const char* kText = R"(
#ifdef GLS_VERTEX_STAGE
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_colour;
uniform mat4 u_clip_from_tree;
out vec4 v_colour;
void main() {
    v_colour = a_colour;
    gl_Position = u_clip_from_tree * vec4(a_position, 1.0);
}
#else
in vec4 v_colour;
layout(location = 0) out vec4 o_colour;
void main() { o_colour = v_colour; }
#endif
)";
        const gv::gl::ShaderAssembler assembler;
        gv::gl::Defines vertex = {{"GLS_VERTEX_STAGE", "1"}};
        program = gv::gl::buildGraphicsProgram(assembler.assembleText("viewer_lines.vert", kText, vertex),
                                               assembler.assembleText("viewer_lines.frag", kText));
        glCreateVertexArrays(1, &vao);
        glEnableVertexArrayAttrib(vao, 0);
        glEnableVertexArrayAttrib(vao, 1);
        glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
        glVertexArrayAttribFormat(vao, 1, 4, GL_FLOAT, GL_FALSE, sizeof(glm::vec3));
        glVertexArrayAttribBinding(vao, 0, 0);
        glVertexArrayAttribBinding(vao, 1, 0);
    }
    ~Lines() {
        if (vbo) glDeleteBuffers(1, &vbo);
        if (vao) glDeleteVertexArrays(1, &vao);
    }
    void addBox(const glm::vec3& lo, float side, const glm::vec4& colour) {
        const glm::vec3 hi = lo + glm::vec3(side);
        const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z},
                                {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}};
        static const int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                          {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
        for (const auto& e : kEdges) {
            vertices.push_back({c[e[0]], colour});
            vertices.push_back({c[e[1]], colour});
        }
    }
    void draw(const glm::mat4& clipFromTree) {
        if (vertices.empty()) return;
        const size_t bytes = vertices.size() * sizeof(Vertex);
        if (bytes > capacity) {
            if (vbo) glDeleteBuffers(1, &vbo);
            glCreateBuffers(1, &vbo);
            capacity = std::max<size_t>(bytes, 1 << 16);
            glNamedBufferStorage(vbo, GLsizeiptr(capacity), nullptr, GL_DYNAMIC_STORAGE_BIT);
            glVertexArrayVertexBuffer(vao, 0, vbo, 0, sizeof(Vertex));
        }
        glNamedBufferSubData(vbo, 0, GLsizeiptr(bytes), vertices.data());
        program.use();
        glUniformMatrix4fv(program.uniform("u_clip_from_tree"), 1, GL_FALSE, glm::value_ptr(clipFromTree));
        glBindVertexArray(vao);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_CULL_FACE);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDrawArrays(GL_LINES, 0, GLsizei(vertices.size()));
        glDisable(GL_BLEND);
        glEnable(GL_DEPTH_TEST);
        glBindVertexArray(0);
    }
};

namespace {

// Status colours: the seed's red for "cache full" (starved), and a cold-to-hot ramp for age.
const glm::vec4 kEmptyColour{0.45f, 0.45f, 0.5f, 0.12f};  // faint: empty space is most of the boxes
const glm::vec4 kConstantColour{0.3f, 0.5f, 1.0f, 0.8f};
const glm::vec4 kDataColour{0.2f, 0.95f, 0.3f, 0.8f};
const glm::vec4 kUnloadedColour{0.2f, 0.5f, 0.25f, 0.35f};
const glm::vec4 kWaitingColour{1.0f, 0.85f, 0.1f, 0.9f};
const glm::vec4 kStarvedColour{1.0f, 0.1f, 0.1f, 1.0f};

glm::vec4 ageColour(uint32_t age) {
    // 0 frames: hot white-yellow; 60 frames and older: cold blue.
    const float t = std::clamp(float(age) / 60.0f, 0.0f, 1.0f);
    return glm::vec4(glm::mix(glm::vec3(1.0f, 0.9f, 0.3f), glm::vec3(0.15f, 0.3f, 1.0f), t), 0.9f);
}

glm::vec4 levelColour(uint32_t level) {
    static const glm::vec3 kPalette[8] = {{1, 1, 1}, {1, 0.3f, 0.3f}, {1, 0.6f, 0.1f}, {1, 1, 0.2f},
                                          {0.3f, 1, 0.3f}, {0.2f, 0.9f, 1}, {0.4f, 0.4f, 1}, {0.9f, 0.3f, 1}};
    return glm::vec4(kPalette[level % 8], 0.85f);
}

const glm::vec3 kBackground(0.08f, 0.09f, 0.11f);  // onBackground's default

} // namespace

// [SECTION] viewer

Viewer::Viewer(const ViewerOptions& options, std::vector<SceneEntry> scenes, size_t scene)
    : options_(options), scenes_(std::move(scenes)), sceneIndex_(scene) {
    if (scene >= scenes_.size())
        throw gv::Error(gv::ErrorCode::BadArgument, "Viewer: scene " + std::to_string(scene) + " is not in the list of " +
                                                        std::to_string(scenes_.size()));
    const ExampleOptions& o = options_.example;
    cacheMb_ = viewerCacheMb(o, cacheSource_);
    camera_.azimuth = o.azimuth;
    camera_.elevation = o.elevation;
    camera_.distance = o.distance;
    startCamera_ = camera_;
    render_.mode = o.mode;
    render_.productionBudgetMs = o.budgetMs;
    render_.levelsAhead = o.levelsAhead;
    render_.collectRenderStats = o.stats;
    render_.clipPlanes = o.cuts;
    target_ = std::make_unique<gv::RenderTarget>(o.width, o.height);
    view_ = std::make_unique<Framebuffer>(o.width, o.height);
    renderer_ = std::make_unique<SceneRenderer>();
    lines_ = std::make_unique<Lines>();
    updateLight();
    if (!options_.cameraPath.empty() && std::filesystem::exists(options_.cameraPath))
        path_ = loadCameraPath(options_.cameraPath);  // p replays it
    makeVolume();
}

Viewer::~Viewer() {
    // The scene's producer may own GL objects: the volume goes first, then the scene.
    if (scene_ && scene_->scene.finish && volume_) scene_->scene.finish(*volume_);
    volume_.reset();
    scene_.reset();
}

void Viewer::makeVolume() {
    // Made before the current scene goes: a scene whose data is missing throws with nothing changed.
    auto next = std::make_unique<ViewerScene>(scenes_[sceneIndex_].make(options_.example));
    if (scene_ && scene_->scene.finish && volume_) scene_->scene.finish(*volume_);
    volume_.reset();
    scene_ = std::move(next);
    ExampleOptions o = options_.example;
    if (!options_.depthGiven && scene_->maxDepth) o.maxDepth = scene_->maxDepth;
    o.cacheMb = cacheMb_;
    gv::VolumeDesc desc = volumeDescFor(o);
    desc.policy = policy_;
    if (scene_->scene.configure) scene_->scene.configure(desc);
    volume_ = makeExampleVolume(o, desc, scene_->scene.producer);
    if (scene_->scene.start) scene_->scene.start(*volume_);
    treeDepth_ = volume_->layout().desc.maxDepth;
    state_.maxLevel = treeDepth_;
    history_.clear();
}

void Viewer::selectScene(size_t index, bool backwards) {
    // A scene that cannot be made (its data is not installed) is skipped, not fatal: the next one
    // in the same direction is tried, and at worst the scene shown before, which was made once.
    const size_t previous = sceneIndex_, count = scenes_.size(), step = backwards ? count - 1 : 1;
    for (size_t candidate = index % count;; candidate = (candidate + step) % count) {
        sceneIndex_ = candidate;
        try {
            makeVolume();
            return;
        } catch (const gv::Error& e) {
            std::fprintf(stderr, "gv-viewer: scene %s skipped: %s\n", scenes_[candidate].name.c_str(), e.what());
            if (candidate == previous) throw;  // not even the scene shown before can be made again
        }
    }
}

void Viewer::setPriority(gv::PriorityPolicy policy) {
    if (policy == policy_) return;
    policy_ = policy;
    const uint32_t level = state_.maxLevel;
    makeVolume();  // the policy is the cache manager's, fixed when the volume is made
    state_.maxLevel = level;
}

void Viewer::setParameter(size_t index, float value) {
    if (index >= scene_->scene.parameters.size()) return;
    const SceneParameter& p = scene_->scene.parameters[index];
    const float v = std::clamp(value, p.min, p.max);
    if (v == p.get()) return;
    p.set(v);
    if (p.invalidation == SceneParameter::Invalidation::Everything) volume_->clearCache();
}

bool Viewer::hasTransferFunction() const { return volume_->shading().transferFunction; }

void Viewer::setTransferFunction(const gv::TransferFunction& tf) {
    if (scene_->scene.transferFunction) scene_->scene.transferFunction() = tf;
    volume_->setTransferFunction(tf);
}

const gv::TransferFunction& Viewer::transferFunction() const {
    return scene_->scene.transferFunction ? scene_->scene.transferFunction() : volume_->transferFunction();
}

void Viewer::updateLight() {
    const glm::vec3 d = glm::normalize(gv::RenderOptions{}.lightDirection);
    const float az = glm::radians(state_.lightAzimuth), el = glm::radians(state_.lightElevation);
    // Turn the default direction: azimuth about the tree's y axis, elevation towards it.
    glm::mat4 r = glm::rotate(glm::mat4(1.0f), az, glm::vec3(0.0f, 1.0f, 0.0f));
    const glm::vec3 side = glm::normalize(glm::cross(d, glm::vec3(0.0f, 1.0f, 0.0f)));
    r = r * glm::rotate(glm::mat4(1.0f), el, side);
    render_.lightDirection = glm::normalize(glm::vec3(r * glm::vec4(d, 0.0f)));
}

bool Viewer::press(int key) {
    const KeyBinding* b = bindingForKey(key);
    if (!b) return false;
    apply(b->action);
    return true;
}

void Viewer::apply(Action action) {
    switch (action) {
    case Action::DeeperLevel: state_.maxLevel = std::min(state_.maxLevel + 1, treeDepth_); break;
    case Action::CoarserLevel: state_.maxLevel = std::max(state_.maxLevel, 2u) - 1; break;  // 0 would mean the tree's depth
    case Action::ToggleTree: state_.showTree = !state_.showTree; break;
    case Action::CycleOverlayColours:
        state_.overlayColours = OverlayColours((int(state_.overlayColours) + 1) % 3);
        break;
    case Action::ToggleFreeze: state_.frozen = !state_.frozen; break;
    case Action::ClearCache: volume_->clearCache(); break;
    case Action::ToggleFps: state_.showFps = !state_.showFps; break;
    case Action::ToggleTimings: state_.showTimings = !state_.showTimings; break;
    case Action::ToggleCacheCounters: state_.showCacheCounters = !state_.showCacheCounters; break;
    case Action::ToggleHelp: state_.showHelp = !state_.showHelp; break;
    case Action::ToggleLightTuning: state_.lightTuning = !state_.lightTuning; break;
    case Action::ResetLight:
        state_.lightAzimuth = state_.lightElevation = 0.0f;
        updateLight();
        break;
    case Action::ToggleTransferEditor: state_.showTransferEditor = !state_.showTransferEditor; break;
    case Action::SceneParameterUp:
    case Action::SceneParameterDown:
        if (!scene_->scene.parameters.empty()) {
            const SceneParameter& p = scene_->scene.parameters[0];
            setParameter(0, p.get() + (action == Action::SceneParameterUp ? p.step : -p.step));
        }
        break;
    case Action::Screenshot: {
        const std::string prefix =
            options_.screenshotPrefix.empty() ? scenes_[sceneIndex_].name + "-" : options_.screenshotPrefix;
        writeScreenshot(prefix + std::to_string(screenshots_ + 1) + ".png");
        break;
    }
    case Action::ToggleCameraMode:
        camera_.setMode(camera_.mode == ViewerCamera::Mode::Orbit ? ViewerCamera::Mode::Fly : ViewerCamera::Mode::Orbit);
        break;
    case Action::ToggleRecordPath:
        state_.recording = !state_.recording;
        if (state_.recording) {
            path_.clear();
            state_.replaying = false;
        } else if (!options_.cameraPath.empty()) {
            saveCameraPath(options_.cameraPath, path_);
            std::printf("gv-%s: wrote %s (%zu poses)\n", options_.example.name.c_str(), options_.cameraPath.c_str(), path_.size());
        }
        break;
    case Action::ReplayPath:
        state_.recording = false;
        state_.replaying = !path_.empty();
        replayIndex_ = 0;
        break;
    case Action::NextScene: selectScene(sceneIndex_ + 1); break;
    case Action::PreviousScene: selectScene(sceneIndex_ + scenes_.size() - 1, true); break;
    case Action::ToggleUi: state_.showUi = !state_.showUi; break;
    case Action::Quit: state_.quit = true; break;
    }
}

void Viewer::drag(float dx, float dy) {
    if (state_.lightTuning) {
        state_.lightAzimuth += dx;
        state_.lightElevation = std::clamp(state_.lightElevation + dy, -89.0f, 89.0f);
        updateLight();
    } else if (camera_.mode == ViewerCamera::Mode::Orbit) {
        camera_.orbit(dx, dy);
    } else {
        camera_.look(dx, dy);
    }
}

void Viewer::move(const CameraMove& m) {
    switch (m.kind) {
    case CameraMove::Kind::Orbit: drag(m.a, m.b); break;
    case CameraMove::Kind::Zoom: camera_.zoom(m.a); break;
    case CameraMove::Kind::Fly: camera_.fly(m.a, m.b, m.c); break;
    case CameraMove::Kind::Look: camera_.look(m.a, m.b); break;
    }
}

const gv::FrameStats& Viewer::frame() {
    if (state_.replaying) {
        if (replayIndex_ < path_.size()) camera_ = path_[replayIndex_++];
        if (replayIndex_ >= path_.size()) state_.replaying = false;
    } else if (state_.recording) {
        path_.push_back(camera_);
    }
    const ExampleOptions& o = options_.example;
    gv::Camera camera = camera_.camera(float(o.width) / float(o.height));
    gv::RenderOptions ro = render_;
    ro.freezeCache = state_.frozen;
    ro.maxDepth = state_.maxLevel;
    // Scenes that animate over --frames (03's fly-in) get them; an open-ended session, a huge count.
    const int frames = options_.example.frames > 0 ? options_.example.frames : 1 << 30;
    if (scene_->scene.beforeFrame) scene_->scene.beforeFrame(*volume_, frameCount_, frames, camera, ro);
    const gv::gl::Texture* image = &target_->color;
    if (scene_->scene.draw) {
        last_ = {};
        image = &scene_->scene.draw(*volume_, camera, ro, DrawInfo{frameCount_, frames, options_.example.headless}, last_);
    } else {
        last_ = volume_->renderFrame(camera, *target_, ro);
    }
    if (scene_->scene.afterFrame) scene_->scene.afterFrame(*volume_, frameCount_, last_);
    ++frameCount_;
    history_.push_back(last_);
    while (history_.size() > kHistoryFrames) history_.pop_front();

    view_->bind();
    view_->clear(glm::vec4(kBackground, 1.0f));
    // Premultiplied "over" the background. Over also keeps the nearer depth, for which a draw's
    // image has none: the render target's stands in (the view's depth is not used after).
    glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
    renderer_->composite(*image, &target_->depth, Composite::Over);
    overlay_ = {};
    if (state_.showTree) drawOverlay(camera);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return last_;
}

// Walks the cached tree from the root through the node pool (its flags say what the oracle
// answered; the cache manager's mirrors say nothing about empty or constant nodes).
void Viewer::drawOverlay(const gv::Camera& camera) {
    namespace L = gv::layout;
    const std::vector<uint32_t> nodes = volume_->readNodes();
    const std::vector<uint32_t> stamps = volume_->readRequestStamps();
    const gv::TreeLayout& layout = volume_->layout();
    const uint32_t n = layout.desc.branching, perTile = layout.nodesPerTile;
    const uint32_t frame = volume_->frame();
    const bool starvedFrame = last_.starved > 0;
    struct Item {
        uint32_t node, level;
        glm::vec3 lo;
        float side;
    };
    std::vector<Item> stack = {{L::GV_ROOT_NODE, 0, glm::vec3(0.0f), 1.0f}};
    lines_->vertices.clear();
    while (!stack.empty()) {
        const Item it = stack.back();
        stack.pop_back();
        if (size_t(it.node) * 2 + 1 >= nodes.size()) continue;
        if (overlay_.empty + overlay_.constant + overlay_.data + overlay_.unloaded + overlay_.waiting + overlay_.starved >=
            kMaxOverlayNodes) {
            overlay_.truncated = true;
            break;
        }
        const uint32_t child = nodes[size_t(it.node) * 2], data = nodes[size_t(it.node) * 2 + 1];
        glm::vec4 colour;
        bool draw = true;
        if (child & L::GV_NODE_CONSTANT_BIT) {
            const bool empty = data == 0;
            empty ? ++overlay_.empty : ++overlay_.constant;
            colour = empty ? kEmptyColour : kConstantColour;
            // Only the node status view shows empty space; age and level views show data.
            draw = state_.overlayColours == OverlayColours::NodeStatus || !empty;
            if (state_.overlayColours == OverlayColours::BrickAge) draw = false;  // no brick, no age
        } else if ((child & L::GV_NODE_HAS_DATA_BIT) && data != L::GV_NULL_SLOT) {
            ++overlay_.data;
            colour = kDataColour;
            if (state_.overlayColours == OverlayColours::BrickAge) {
                const uint32_t used = volume_->lastUsedFrame(gv::SlotId{data});
                colour = ageColour(frame >= used ? frame - used : 0);
            }
        } else {
            const bool asked = stamps[2 * size_t(it.node)] == frame || stamps[2 * size_t(it.node) + 1] == frame;
            if (!asked) {
                ++overlay_.unloaded;
                colour = kUnloadedColour;
            } else {
                starvedFrame ? ++overlay_.starved : ++overlay_.waiting;
                colour = starvedFrame ? kStarvedColour : kWaitingColour;
            }
            draw = state_.overlayColours == OverlayColours::NodeStatus;
        }
        if (state_.overlayColours == OverlayColours::Level) colour = levelColour(it.level);
        const uint32_t tile = child & L::GV_NODE_CHILD_MASK;
        // Leaves only: a subdivided node's box is the outline of its children's.
        if (draw && tile == L::GV_NULL_TILE) {
            lines_->addBox(it.lo, it.side, colour);
            ++overlay_.boxes;
            overlay_.deepestLevel = std::max(overlay_.deepestLevel, it.level);
        }
        if (tile == L::GV_NULL_TILE || (child & L::GV_NODE_CONSTANT_BIT)) continue;
        const float side = it.side / float(n);
        for (uint32_t z = 0; z < n; ++z)
            for (uint32_t y = 0; y < n; ++y)
                for (uint32_t x = 0; x < n; ++x)
                    stack.push_back({tile * perTile + x + n * (y + n * z), it.level + 1,
                                     it.lo + side * glm::vec3(float(x), float(y), float(z)), side});
    }
    lines_->draw(camera.projection * camera.view * camera.model);
}

gv::Image Viewer::viewImage() const {
    glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    return view_->readColor();
}

void Viewer::writeScreenshot(const std::string& path) {
    gv::writePng(path, viewImage());
    ++screenshots_;
    lastScreenshot_ = path;
    std::printf("gv-%s: wrote %s\n", options_.example.name.c_str(), path.c_str());
}

std::vector<float> Viewer::histogram(size_t maxBricks) const {
    constexpr size_t kBins = 64;
    std::vector<float> bins(kBins, 0.0f);
    if (!hasTransferFunction()) return bins;
    const gv::TransferFunction& tf = volume_->transferFunction();
    const gv::TreeLayout& layout = volume_->layout();
    if (layout.channelCount == 0) return bins;
    const gv::ChannelFormat format = layout.desc.channels[0].format;
    const std::vector<gv::SlotId> slots = volume_->cache().lruSlots();
    const size_t begin = slots.size() > maxBricks ? slots.size() - maxBricks : 0;  // most recent
    const float scale = float(kBins) / (tf.domainMax - tf.domainMin);
    auto add = [&](float v) {
        const float b = (v - tf.domainMin) * scale;
        if (b >= 0.0f && b < float(kBins)) bins[size_t(b)] += 1.0f;
    };
    for (size_t i = begin; i < slots.size(); ++i) {
        const std::vector<uint32_t> words = volume_->readBrick(slots[i], 0);
        for (uint32_t w : words) {
            if (format == gv::ChannelFormat::R16F) {
                const glm::vec2 pair = glm::unpackHalf2x16(w);
                add(pair.x);
                add(pair.y);
            } else if (format == gv::ChannelFormat::R32F) {
                float f;
                std::memcpy(&f, &w, 4);
                add(f);
            } else {
                add(float(w >> 24) / 255.0f);  // RGBA8: the opacity
            }
        }
    }
    const float top = *std::max_element(bins.begin(), bins.end());
    if (top > 0.0f)
        for (float& b : bins) b /= top;
    return bins;
}

void runScriptCommand(Viewer& viewer, const ScriptCommand& c) {
    switch (c.kind) {
    case ScriptCommand::Kind::Key:
        for (int i = 0; i < c.count; ++i) viewer.press(c.key);
        break;
    case ScriptCommand::Kind::Frames:
        for (int i = 0; i < c.count; ++i) viewer.frame();
        break;
    case ScriptCommand::Kind::Camera: viewer.move(c.move); break;
    case ScriptCommand::Kind::Screenshot: viewer.writeScreenshot(c.path); break;
    }
}

} // namespace gvexample
