// The viewer's window: GLFW input into the action layer, Dear ImGui panels over the view.
// Index: [SECTION] input, [SECTION] panels, [SECTION] run loop.
#include "viewer.hpp"

#include <gv/error.hpp>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace gvexample {

namespace {

// [SECTION] input
// GLFW callbacks carry no context pointer of ours (the gv::gl::Context owns the window's user
// pointer), and there is one viewer window per process.
Viewer* gViewer = nullptr;
double gLastX = 0.0, gLastY = 0.0;

void onKey(GLFWwindow*, int key, int, int action, int) {
    if (!gViewer || ImGui::GetIO().WantCaptureKeyboard) return;
    if (action == GLFW_PRESS || action == GLFW_REPEAT) gViewer->press(key);
}

void onCursor(GLFWwindow* window, double x, double y) {
    const float dx = float(x - gLastX), dy = float(y - gLastY);
    gLastX = x;
    gLastY = y;
    if (!gViewer || ImGui::GetIO().WantCaptureMouse) return;
    // 0.3 degrees per pixel: a drag across a 512-pixel window turns about half a circle.
    if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) gViewer->drag(0.3f * dx, -0.3f * dy);
    // Right drags: closer / farther in orbit mode, a move in fly mode.
    if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS) {
        if (gViewer->camera().mode == ViewerCamera::Mode::Orbit) gViewer->camera().zoom(std::pow(1.01f, dy));
        else gViewer->move({CameraMove::Kind::Fly, -0.01f * dy, 0.01f * dx, 0.0f});
    }
}

void onScroll(GLFWwindow*, double, double yOffset) {
    if (!gViewer || ImGui::GetIO().WantCaptureMouse) return;
    if (gViewer->camera().mode == ViewerCamera::Mode::Orbit) gViewer->camera().zoom(std::pow(0.9f, float(yOffset)));
    else gViewer->camera().fly(0.1f * float(yOffset), 0.0f, 0.0f);
}

// Arrow keys move continuously while held: orbit (2 degrees a frame) or fly (a hundredth of the
// distance to the volume's centre a frame, so speed follows scale).
void pollArrows(GLFWwindow* window, Viewer& v) {
    if (ImGui::GetIO().WantCaptureKeyboard) return;
    const float x = float(glfwGetKey(window, GLFW_KEY_RIGHT) == GLFW_PRESS) - float(glfwGetKey(window, GLFW_KEY_LEFT) == GLFW_PRESS);
    const float y = float(glfwGetKey(window, GLFW_KEY_UP) == GLFW_PRESS) - float(glfwGetKey(window, GLFW_KEY_DOWN) == GLFW_PRESS);
    if (x == 0.0f && y == 0.0f) return;
    if (v.camera().mode == ViewerCamera::Mode::Orbit) v.drag(2.0f * x, 2.0f * y);
    else {
        const float step = 0.01f * std::max(0.05f, glm::length(v.camera().eye()));
        v.camera().fly(step * y, step * x, 0.0f);
    }
}

// [SECTION] panels

// Plots are given the full width explicitly: ImGui 1.86's PlotLines does not take -1 for "all".
template <class F> std::vector<float> series(const Viewer& v, F field) {
    std::vector<float> out;
    for (const gv::FrameStats& s : v.history()) out.push_back(float(field(s)));
    if (out.empty()) out.push_back(0.0f);
    return out;
}

void plot(const char* label, const std::vector<float>& values) {
    const float top = std::max(1.0f, *std::max_element(values.begin(), values.end()));
    char overlay[64];
    std::snprintf(overlay, sizeof overlay, "%s %.0f (max %.0f)", label, double(values.back()), double(top));
    ImGui::PlotLines("##plot", values.data(), int(values.size()), 0, overlay, 0.0f, top * 1.1f, ImVec2(ImGui::GetContentRegionAvail().x, 40));
}

void plotMs(const char* label, const std::vector<float>& values) {
    const float top = std::max(0.1f, *std::max_element(values.begin(), values.end()));
    char overlay[64];
    std::snprintf(overlay, sizeof overlay, "%s %.2f ms (max %.2f)", label, double(values.back()), double(top));
    ImGui::PlotLines("##plot", values.data(), int(values.size()), 0, overlay, 0.0f, top * 1.1f, ImVec2(ImGui::GetContentRegionAvail().x, 40));
}

void cachePlots(const Viewer& v) {
    ImGui::PushID("requests"); plot("requests", series(v, [](const gv::FrameStats& s) { return s.requests; })); ImGui::PopID();
    ImGui::PushID("served"); plot("served", series(v, [](const gv::FrameStats& s) { return s.served; })); ImGui::PopID();
    ImGui::PushID("starved"); plot("starved", series(v, [](const gv::FrameStats& s) { return s.starved; })); ImGui::PopID();
    ImGui::PushID("evictions");
    plot("evictions", series(v, [](const gv::FrameStats& s) { return s.tilesEvicted + s.slotsEvicted; }));
    ImGui::PopID();
}

void timingPlots(const Viewer& v) {
    ImGui::PushID("total"); plotMs("frame", series(v, [](const gv::FrameStats& s) { return s.totalMs; })); ImGui::PopID();
    ImGui::PushID("render"); plotMs("render", series(v, [](const gv::FrameStats& s) { return s.renderMs; })); ImGui::PopID();
    ImGui::PushID("produce"); plotMs("production", series(v, [](const gv::FrameStats& s) { return s.productionMs; })); ImGui::PopID();
    ImGui::PushID("plan"); plotMs("plan", series(v, [](const gv::FrameStats& s) { return s.planMs; })); ImGui::PopID();
}

void occupancy(const Viewer& v) {
    const gv::TreeLayout& l = v.volume().layout();
    const gv::FrameStats& s = v.lastStats();
    char text[64];
    std::snprintf(text, sizeof text, "node tiles %u / %u", s.tilesUsed, l.tileCount - 1);
    ImGui::ProgressBar(float(s.tilesUsed) / float(std::max(1u, l.tileCount - 1)), ImVec2(-1, 0), text);
    std::snprintf(text, sizeof text, "bricks %u / %u", s.slotsUsed, l.brickCount - 1);
    ImGui::ProgressBar(float(s.slotsUsed) / float(std::max(1u, l.brickCount - 1)), ImVec2(-1, 0), text);
    if (s.starved > 0)
        ImGui::TextColored(ImVec4(1, 0.2f, 0.2f, 1), "CACHE FULL: %llu requests starved", (unsigned long long)s.starved);
    else
        ImGui::TextDisabled("cache not full");
}

// Control points edited in the panel; taken from the volume's table when the editor opens on a
// scene (so the first edit changes the function shown, not a stand-in).
struct TransferEditor {
    std::vector<std::pair<float, glm::vec4>> points;
    std::vector<float> histogram;
    int framesSinceHistogram = 1 << 20;
    const gv::Volume* volume = nullptr;  // the points belong to this volume

    void sync(const Viewer& viewer) {
        const gv::Volume& v = viewer.volume();
        if (volume == &v) return;
        volume = &v;
        const gv::TransferFunction& tf = viewer.transferFunction();
        points.clear();
        for (int i = 0; i <= 4; ++i) {
            const float pos = float(i) / 4.0f;
            points.push_back({pos, tf.lookup(tf.domainMin + pos * (tf.domainMax - tf.domainMin))});
        }
        framesSinceHistogram = 1 << 20;
    }
};

void transferEditorPanel(Viewer& v, TransferEditor& editor) {
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(display.x - 8, 40), ImGuiCond_FirstUseEver, ImVec2(1, 0));
    ImGui::SetNextWindowSize(ImVec2(330, 0), ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("Transfer function (e)", &v.state().showTransferEditor)) {
        ImGui::End();
        return;
    }
    if (!v.hasTransferFunction()) {
        ImGui::TextWrapped("This scene has no transfer function (try 08-density-ball).");
        ImGui::End();
        return;
    }
    editor.sync(v);
    // The histogram reads bricks back: refresh it every 10 frames, not every frame.
    if (++editor.framesSinceHistogram >= 10) {
        editor.histogram = v.histogram();
        editor.framesSinceHistogram = 0;
    }
    ImGui::PlotHistogram("##hist", editor.histogram.data(), int(editor.histogram.size()), 0, "cached voxels", 0.0f, 1.0f,
                         ImVec2(ImGui::GetContentRegionAvail().x, 60));
    bool changed = false;
    for (size_t i = 0; i < editor.points.size(); ++i) {
        ImGui::PushID(int(i));
        ImGui::SetNextItemWidth(90);
        changed |= ImGui::SliderFloat("##pos", &editor.points[i].first, 0.0f, 1.0f, "%.2f");
        ImGui::SameLine();
        changed |= ImGui::ColorEdit4("##rgba", &editor.points[i].second.x, ImGuiColorEditFlags_NoInputs);
        ImGui::SameLine();
        if (editor.points.size() > 2 && ImGui::SmallButton("x")) {
            editor.points.erase(editor.points.begin() + long(i));
            changed = true;
        }
        ImGui::PopID();
    }
    if (ImGui::Button("add point")) {
        editor.points.push_back({0.5f, {1, 1, 1, 0.5f}});
        changed = true;
    }
    if (changed) {
        const gv::TransferFunction& current = v.transferFunction();
        gv::TransferFunction tf = gv::TransferFunction::fromPoints(editor.points, current.table.size());
        tf.domainMin = current.domainMin;
        tf.domainMax = current.domainMax;
        tf.opacityLength = current.opacityLength;
        v.setTransferFunction(tf);  // render-time only: nothing is produced again
    }
    ImGui::End();
}

void mainPanel(Viewer& v) {
    ViewerState& st = v.state();
    gv::RenderOptions& ro = v.renderOptions();
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(270, 0), ImGuiCond_FirstUseEver);
    ImGui::Begin("GigaVoxels (h: keys)");
    if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) {
        const auto& scenes = v.scenes();  // gv-viewer's list, or an example's own scene
        if (ImGui::BeginCombo("scene", scenes[v.sceneIndex()].name.c_str())) {
            for (size_t i = 0; i < scenes.size(); ++i)
                if (ImGui::Selectable(scenes[i].name.c_str(), i == v.sceneIndex())) v.selectScene(i);
            ImGui::EndCombo();
        }
        ImGui::TextWrapped("%s", scenes[v.sceneIndex()].summary.c_str());
        for (size_t i = 0; i < v.scene().scene.parameters.size(); ++i) {
            const SceneParameter& p = v.scene().scene.parameters[i];
            float value = p.get();
            if (ImGui::SliderFloat(p.name.c_str(), &value, p.min, p.max)) v.setParameter(i, value);
            ImGui::SameLine();
            ImGui::TextDisabled(p.invalidation == SceneParameter::Invalidation::None ? "(render)" : "(re-produce)");
        }
    }
    if (ImGui::CollapsingHeader("Renderer", ImGuiTreeNodeFlags_DefaultOpen)) {
        int mode = int(ro.mode);
        ImGui::RadioButton("progressive", &mode, int(gv::RenderMode::Progressive));
        ImGui::SameLine();
        ImGui::RadioButton("quality", &mode, int(gv::RenderMode::Quality));
        ImGui::SameLine();
        ImGui::RadioButton("budget", &mode, int(gv::RenderMode::TimeBudget));
        ro.mode = gv::RenderMode(mode);
        float budget = float(ro.productionBudgetMs);
        if (ImGui::SliderFloat("budget ms", &budget, 0.1f, 100.0f, "%.1f", ImGuiSliderFlags_Logarithmic))
            ro.productionBudgetMs = budget;
        static const char* kPolicies[] = {"coarse first", "parent missing first", "nearest first"};
        int policy = int(v.priority());
        if (ImGui::Combo("priority", &policy, kPolicies, 3)) v.setPriority(gv::PriorityPolicy(policy));
        int level = int(st.maxLevel);
        if (ImGui::SliderInt("max level (+/-)", &level, 1, int(v.treeDepth()))) st.maxLevel = uint32_t(level);
        ImGui::SliderFloat("opacity threshold", &ro.opacityThreshold, 0.5f, 1.0f);
        ImGui::SliderFloat("step factor", &ro.stepFactor, 0.1f, 2.0f);
        ImGui::SliderFloat("cone aperture", &ro.apertureScale, 0.25f, 8.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
        int adaptive = int(ro.adaptiveResolution);
        if (ImGui::SliderInt("1/N size in motion", &adaptive, 1, 4)) ro.adaptiveResolution = uint32_t(adaptive);
        ImGui::SliderFloat("opacity LOD", &ro.opacityLod, 0.0f, 4.0f);
        ImGui::Checkbox("self-shadowing", &ro.shadows);
        ImGui::SameLine();
        ImGui::Checkbox("level blend", &ro.levelBlend);
        ImGui::Checkbox("freeze cache (d)", &st.frozen);
        ImGui::SameLine();
        ImGui::Checkbox("tune light (l)", &st.lightTuning);
    }
    if (ImGui::CollapsingHeader("Cache", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::Text("%.0f MiB bricks: %s", v.cacheMb() > 0 ? v.cacheMb() : double(v.volume().layout().desc.brickPoolBytes) / 1048576.0,
                    v.cacheSource().c_str());
        occupancy(v);
        cachePlots(v);
        if (ImGui::Button("clear cache (c)")) v.apply(Action::ClearCache);
    }
    if (ImGui::CollapsingHeader("Visualisation")) {
        ImGui::Checkbox("tree wireframe (t)", &st.showTree);
        int colours = int(st.overlayColours);
        ImGui::RadioButton("status", &colours, 0);
        ImGui::SameLine();
        ImGui::RadioButton("brick age", &colours, 1);
        ImGui::SameLine();
        ImGui::RadioButton("level", &colours, 2);
        st.overlayColours = OverlayColours(colours);
        const OverlayCounts& c = v.overlay();
        ImGui::TextColored(ImVec4(0.6f, 0.6f, 0.65f, 1), "empty %u", c.empty);
        ImGui::SameLine();
        ImGui::TextColored(ImVec4(0.3f, 0.5f, 1, 1), "constant %u", c.constant);
        ImGui::SameLine();
        ImGui::TextColored(ImVec4(0.2f, 0.95f, 0.3f, 1), "data %u", c.data);
        ImGui::TextColored(ImVec4(0.2f, 0.5f, 0.25f, 1), "unloaded %u", c.unloaded);
        ImGui::SameLine();
        ImGui::TextColored(ImVec4(1, 0.85f, 0.1f, 1), "requested %u", c.waiting);
        ImGui::SameLine();
        ImGui::TextColored(ImVec4(1, 0.1f, 0.1f, 1), "starved %u", c.starved);
        ImGui::Text("%u boxes%s, deepest level %u", c.boxes, c.truncated ? " (truncated)" : "", c.deepestLevel);
    }
    if (ImGui::CollapsingHeader("Camera")) {
        ImGui::Text("%s (m); path: %zu poses%s%s", v.camera().mode == ViewerCamera::Mode::Orbit ? "orbit" : "fly",
                    v.cameraPath().size(), st.recording ? ", recording" : "", st.replaying ? ", replaying" : "");
        if (ImGui::Button(st.recording ? "stop recording (k)" : "record (k)")) v.apply(Action::ToggleRecordPath);
        ImGui::SameLine();
        if (ImGui::Button("replay (p)")) v.apply(Action::ReplayPath);
        ImGui::SameLine();
        if (ImGui::Button("screenshot (s)")) v.apply(Action::Screenshot);
    }
    ImGui::End();
}

void overlays(Viewer& v, double fps) {
    ViewerState& st = v.state();
    const ImGuiWindowFlags corner = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                    ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav;
    const ImVec2 size = ImGui::GetIO().DisplaySize;
    if (st.showFps) {
        ImGui::SetNextWindowPos(ImVec2(size.x - 8, 8), ImGuiCond_Always, ImVec2(1, 0));
        ImGui::SetNextWindowBgAlpha(0.5f);
        ImGui::Begin("fps", nullptr, corner);
        ImGui::Text("%.1f FPS (%.1f ms)", fps, fps > 0 ? 1000.0 / fps : 0.0);
        ImGui::End();
    }
    if (st.showTimings) {
        ImGui::SetNextWindowPos(ImVec2(size.x - 8, size.y - 60), ImGuiCond_FirstUseEver, ImVec2(1, 1));
        ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_FirstUseEver);
        ImGui::Begin("Timings (i)", &st.showTimings);
        timingPlots(v);
        ImGui::End();
    }
    if (st.showCacheCounters) {
        const gv::FrameStats& s = v.lastStats();
        ImGui::SetNextWindowPos(ImVec2(size.x - 8, size.y - 8), ImGuiCond_Always, ImVec2(1, 1));
        ImGui::SetNextWindowBgAlpha(0.5f);
        ImGui::Begin("cache counters", nullptr, corner);
        ImGui::Text("frame %u: %llu requests, %llu served, %llu starved", s.frame, (unsigned long long)s.requests,
                    (unsigned long long)s.served, (unsigned long long)s.starved);
        ImGui::Text("%llu subdivisions, %llu bricks, %llu evictions, %u tiles / %u bricks", (unsigned long long)s.subdivisions,
                    (unsigned long long)s.bricksProduced, (unsigned long long)(s.tilesEvicted + s.slotsEvicted), s.tilesUsed,
                    s.slotsUsed);
        ImGui::Text("%s%s level <= %u", st.frozen ? "FROZEN, " : "", s.converged ? "converged," : "", st.maxLevel);
        ImGui::End();
    }
    if (st.showHelp) {
        ImGui::SetNextWindowPos(ImVec2(size.x * 0.5f, size.y * 0.5f), ImGuiCond_FirstUseEver, ImVec2(0.5f, 0.5f));
        ImGui::SetNextWindowSize(ImVec2(420, 0), ImGuiCond_FirstUseEver);
        ImGui::Begin("Keys (h)", &st.showHelp);
        for (const KeyBinding& b : keyBindings()) {
            ImGui::Text("%-10s", b.name);
            ImGui::SameLine(90);
            ImGui::TextUnformatted(b.help);
        }
        ImGui::TextWrapped("Mouse: left drag orbits (fly: looks; light tuning: turns the light), wheel and right drag "
                           "zoom (fly: move). Arrows: orbit, or move in fly mode.");
        ImGui::End();
    }
}

void shutdownImGui(bool& running) {
    if (!running) return;
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    gViewer = nullptr;
    running = false;
}

} // namespace

// [SECTION] run loop

int runViewer(const ViewerOptions& options, const std::vector<SceneEntry>& scenes, size_t scene,
              const std::vector<ScriptCommand>& script) {
    try {
        bool headless = options.example.headless;
        const std::unique_ptr<gv::gl::Context> context = createExampleContext(options.example, headless);
        return runViewerIn(*context, headless, options, scenes, scene, script);
    } catch (const gv::Error& e) {
        return exampleError(options.example.name, e);
    }
}

int runViewerIn(gv::gl::Context& context, bool headless, const ViewerOptions& options, const std::vector<SceneEntry>& scenes,
                size_t scene, const std::vector<ScriptCommand>& script) {
    const std::string& name = options.example.name;
    bool imgui = false;
    try {
        Viewer viewer(options, scenes, scene);
        std::printf("gv-%s: scene %s, cache %.0f MiB bricks (%s)\n", name.c_str(), scenes[scene].name.c_str(),
                    double(viewer.volume().layout().desc.brickPoolBytes) / 1048576.0, viewer.cacheSource().c_str());
        GLFWwindow* window = headless ? nullptr : context.window();
        TransferEditor editor;
        if (!headless) {
            gViewer = &viewer;
            glfwSetKeyCallback(window, onKey);
            glfwSetCursorPosCallback(window, onCursor);
            glfwSetScrollCallback(window, onScroll);
            glfwGetCursorPos(window, &gLastX, &gLastY);
            IMGUI_CHECKVERSION();
            ImGui::CreateContext();
            ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini next to the user's files
            ImGui::StyleColorsDark();
            // Installs its callbacks after ours and chains to them.
            ImGui_ImplGlfw_InitForOpenGL(window, true);
            ImGui_ImplOpenGL3_Init("#version 450");
            imgui = true;
        }
        double fps = 0.0;
        // The view scaled to the window, then the panels over it.
        auto drawWindow = [&] {
            int fw = 0, fh = 0;
            glfwGetFramebufferSize(window, &fw, &fh);
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            glViewport(0, 0, fw, fh);
            glBlitNamedFramebuffer(viewer.view().id(), 0, 0, 0, viewer.view().width(), viewer.view().height(), 0, 0, fw, fh,
                                   GL_COLOR_BUFFER_BIT, GL_LINEAR);
            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            if (viewer.state().showUi) {
                mainPanel(viewer);
                overlays(viewer, fps);
                if (viewer.state().showTransferEditor) transferEditorPanel(viewer, editor);
            }
            ImGui::Render();
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            return glm::ivec2(fw, fh);
        };
        size_t next = 0;
        int pendingFrames = 0, frames = 0;
        const int frameLimit = options.example.frames > 0 ? options.example.frames : (script.empty() && headless ? 1 : -1);
        auto lastTime = std::chrono::steady_clock::now();
        int status = 0;
        while (!viewer.state().quit) {
            if (!headless) {
                if (glfwWindowShouldClose(window)) break;
                glfwPollEvents();
                pollArrows(window, viewer);
            }
            // Script: run commands up to the next frame to render.
            while (pendingFrames == 0 && next < script.size()) {
                const ScriptCommand& c = script[next++];
                if (c.kind == ScriptCommand::Kind::Frames) pendingFrames = c.count;
                else runScriptCommand(viewer, c);
            }
            const bool scriptDone = !script.empty() && pendingFrames == 0 && next >= script.size();
            if (scriptDone || (frameLimit > 0 && frames >= frameLimit) || viewer.state().quit) break;
            if (pendingFrames > 0) --pendingFrames;
            viewer.frame();
            ++frames;
            if (!headless) {
                const auto now = std::chrono::steady_clock::now();
                const double seconds = std::chrono::duration<double>(now - lastTime).count();
                fps = 0.9 * fps + 0.1 * (seconds > 0.0 ? 1.0 / seconds : 0.0);
                lastTime = now;
                drawWindow();
                context.swapBuffers();
            }
            const GLenum error = glGetError();
            if (error != GL_NO_ERROR) {
                std::fprintf(stderr, "gv-%s: GL error 0x%04x after frame %d\n", name.c_str(), error, frames);
                status = 1;
                break;
            }
        }
        if (!options.example.out.empty()) viewer.writeScreenshot(options.example.out);
        if (!options.windowOut.empty() && window) {
            // The window as the user sees it, panels included (the back buffer before a swap).
            const glm::ivec2 size = drawWindow();
            gv::Image image(size.x, size.y);
            glReadBuffer(GL_BACK);
            glPixelStorei(GL_PACK_ALIGNMENT, 1);
            glReadPixels(0, 0, size.x, size.y, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
            gv::Image flipped(size.x, size.y);  // GL rows start at the bottom, PNG rows at the top
            const size_t row = size_t(size.x) * 4;
            for (int y = 0; y < size.y; ++y)
                std::copy_n(image.rgba.begin() + long(size_t(y) * row), row, flipped.rgba.begin() + long(size_t(size.y - 1 - y) * row));
            for (size_t p = 3; p < flipped.rgba.size(); p += 4) flipped.rgba[p] = 255;
            gv::writePng(options.windowOut, flipped);
            std::printf("gv-%s: wrote %s (the window)\n", name.c_str(), options.windowOut.c_str());
        }
        std::printf("gv-%s: %d frames, %d screenshots, last frame: %s\n", name.c_str(), frames, viewer.screenshots(),
                    frameStatsLine(viewer.lastStats()).c_str());
        shutdownImGui(imgui);
        return status;
    } catch (const gv::Error& e) {
        shutdownImGui(imgui);
        return exampleError(name, e);
    }
}

} // namespace gvexample
