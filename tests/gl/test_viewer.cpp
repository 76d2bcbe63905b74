// The viewer's keys, each asserted by its effect (issue "Interactive viewer"): a Viewer made
// headless on the test context, driven through press() / script commands, the same action
// layer the window's GLFW callbacks call. Effects are read from Volume statistics, the cache
// manager and the view image. 96^2 views keep each case to about a second on llvmpipe.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "mandelbulb.hpp"
#include "scene_list.hpp"
#include "sphere.hpp"
#include "viewer.hpp"
#include "volume_scene.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <string>

namespace {

constexpr int kSize = 96;

std::unique_ptr<gvexample::Viewer> makeViewer(const std::string& scene, gv::RenderMode mode = gv::RenderMode::Progressive,
                                              uint32_t maxDepth = 7) {
    gvexample::ViewerOptions o;
    o.example.name = "viewer-test";
    o.example.width = o.example.height = kSize;
    o.example.maxDepth = maxDepth;
    o.example.cacheMb = 16.0;  // fixed: the free-memory default differs between machines
    o.example.mode = mode;
    o.depthGiven = true;
    o.screenshotPrefix = gvtest::outputPath("viewer-shot-");
    const int index = gvexample::findScene(scene);
    REQUIRE(index >= 0);
    return std::make_unique<gvexample::Viewer>(o, gvexample::sceneList(), size_t(index));
}

void frames(gvexample::Viewer& v, int n) {
    for (int i = 0; i < n; ++i) v.frame();
}

// A key press as a script line: parser -> command -> Viewer::press -> action, the path of
// --script files (and, from press() on, of the window's key callback).
void press(gvexample::Viewer& v, const char* name) {
    const std::vector<gvexample::ScriptCommand> c = gvexample::parseScript(std::string("key ") + name, "test-script");
    REQUIRE(c.size() == 1);
    REQUIRE(gvexample::bindingForKey(c[0].key) != nullptr);
    gvexample::runScriptCommand(v, c[0]);
}

double meanDifference(const gv::Image& a, const gv::Image& b) { return gv::compareImages(a, b).meanAbs; }

} // namespace

TEST_CASE("viewer: c clears the cache, the next frame produces it again") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("01-simple-sphere");
    frames(*v, 4);
    REQUIRE(v->volume().cache().stats().tilesUsed > 4);
    REQUIRE(v->volume().cache().stats().slotsUsed > 4);
    press(*v, "c");
    CHECK(v->volume().cache().stats().tilesUsed == 0);
    CHECK(v->volume().cache().stats().slotsUsed <= 1);  // the root's pinned brick may stay
    const gv::FrameStats first = v->frame();  // the root's children
    CHECK(first.subdivisions > 0);
    const gv::FrameStats& second = v->frame();
    CHECK(first.bricksProduced + second.bricksProduced > 0);
}

TEST_CASE("viewer: d freezes the cache, moving the camera produces nothing until d again") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("01-simple-sphere");
    frames(*v, 3);
    press(*v, "d");
    CHECK(v->state().frozen);
    const uint32_t slots = v->volume().cache().stats().slotsUsed, tiles = v->volume().cache().stats().tilesUsed;
    const gv::Image before = v->viewImage();
    for (int i = 0; i < 3; ++i) {
        v->move({gvexample::CameraMove::Kind::Zoom, 0.7f});  // closer: rays would ask for finer bricks
        v->move({gvexample::CameraMove::Kind::Orbit, 25.0f, 5.0f});
        const gv::FrameStats& s = v->frame();
        CHECK(s.bricksProduced == 0);
        CHECK(s.subdivisions == 0);
        CHECK(s.requests == 0);
    }
    CHECK(v->volume().cache().stats().slotsUsed == slots);
    CHECK(v->volume().cache().stats().tilesUsed == tiles);
    CHECK(meanDifference(v->viewImage(), before) > 1.0);  // the camera did move: what is stored, seen anew
    press(*v, "d");
    CHECK_FALSE(v->state().frozen);
    const gv::FrameStats& s = v->frame();
    CHECK(s.requests > 0);
    CHECK(s.bricksProduced + s.subdivisions > 0);
}

TEST_CASE("viewer: + and - bound the deepest level that gets bricks") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("01-simple-sphere", gv::RenderMode::Quality);
    REQUIRE(v->state().maxLevel == 7);
    press(*v, "-");
    press(*v, "minus");
    press(*v, "-");
    press(*v, "-");
    CHECK(v->state().maxLevel == 3);
    frames(*v, 2);
    CHECK(gvexample::deepestBrickLevel(v->volume()) == 3);
    press(*v, "+");
    CHECK(v->state().maxLevel == 4);
    frames(*v, 2);
    CHECK(gvexample::deepestBrickLevel(v->volume()) == 4);
    for (int i = 0; i < 10; ++i) press(*v, "+");
    CHECK(v->state().maxLevel == 7);  // the tree's depth bounds it
    for (int i = 0; i < 10; ++i) press(*v, "-");
    CHECK(v->state().maxLevel == 1);  // 0 would mean "the tree's depth" to the renderer
}

TEST_CASE("viewer: t draws the node-status wireframe, o cycles its colours") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("01-simple-sphere", gv::RenderMode::Quality, 5);
    frames(*v, 1);
    const gv::Image plain = v->viewImage();
    CHECK(v->overlay().boxes == 0);
    press(*v, "t");
    CHECK(v->state().showTree);
    frames(*v, 1);
    const gvexample::OverlayCounts c = v->overlay();
    // The sphere: empty corners, a constant core, data on the surface; converged, nothing waits.
    CHECK(c.empty > 0);
    CHECK(c.constant > 0);
    CHECK(c.data > 0);
    CHECK(c.waiting == 0);
    CHECK(c.starved == 0);
    CHECK(c.boxes > 0);
    CHECK(c.deepestLevel == gvexample::deepestBrickLevel(v->volume()));
    const gv::Image status = v->viewImage();
    CHECK(meanDifference(status, plain) > 1.0);
    press(*v, "o");
    CHECK(v->state().overlayColours == gvexample::OverlayColours::BrickAge);
    frames(*v, 1);
    const gv::Image age = v->viewImage();
    press(*v, "o");
    CHECK(v->state().overlayColours == gvexample::OverlayColours::Level);
    frames(*v, 1);
    const gv::Image level = v->viewImage();
    CHECK(meanDifference(age, status) > 0.2);
    CHECK(meanDifference(level, age) > 0.2);
    press(*v, "o");
    CHECK(v->state().overlayColours == gvexample::OverlayColours::NodeStatus);
    press(*v, "t");
    frames(*v, 1);
    CHECK(gv::compareImages(v->viewImage(), plain).maxAbs == 0);
}

TEST_CASE("viewer: a full cache shows starved nodes in the overlay") {
    GV_REQUIRE_CONTEXT();
    gvexample::ViewerOptions o;
    o.example.name = "viewer-test";
    o.example.width = o.example.height = kSize;
    o.example.maxDepth = 7;
    o.example.cacheMb = 0.1;  // a dozen bricks: far fewer than the view asks for
    o.example.mode = gv::RenderMode::Quality;
    o.depthGiven = true;
    gvexample::Viewer v(o, gvexample::sceneList(), size_t(gvexample::findScene("01-simple-sphere")));
    press(v, "t");
    const gv::FrameStats& s = v.frame();
    CHECK(s.starved > 0);
    CHECK(v.overlay().starved > 0);  // asked for in the last render, not served: red
    CHECK(v.overlay().waiting == 0);
    // The request stamps behind it: some node asked in the last render.
    const std::vector<uint32_t> stamps = v.volume().readRequestStamps();
    CHECK(std::count(stamps.begin(), stamps.end(), v.volume().frame()) > 0);
}

TEST_CASE("viewer: l turns the light with drags instead of the camera, r resets it") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("01-simple-sphere", gv::RenderMode::Quality, 5);
    frames(*v, 1);
    const gv::Image lit = v->viewImage();
    const glm::vec3 light = v->renderOptions().lightDirection;
    const glm::vec3 eye = v->camera().eye();
    press(*v, "l");
    v->drag(60.0f, 10.0f);
    CHECK(glm::length(v->camera().eye() - eye) == doctest::Approx(0.0));
    CHECK(glm::dot(v->renderOptions().lightDirection, light) < 0.9f);
    frames(*v, 1);
    CHECK(meanDifference(v->viewImage(), lit) > 1.0);
    press(*v, "r");
    CHECK(glm::length(v->renderOptions().lightDirection - light) < 1e-5f);
    press(*v, "l");
    v->drag(30.0f, 0.0f);
    CHECK(glm::length(v->camera().eye() - eye) > 0.1f);  // drags orbit again
}

TEST_CASE("viewer: page-up edits the producer and clears what it made, a renderer parameter produces nothing") {
    GV_REQUIRE_CONTEXT();
    {
        auto v = makeViewer("03-mandelbulb", gv::RenderMode::Quality, 5);
        frames(*v, 1);
        const float power = v->scene().scene.parameters.at(0).get();
        REQUIRE(v->volume().cache().stats().slotsUsed > 1);
        press(*v, "page-up");
        CHECK(v->scene().scene.parameters[0].get() == doctest::Approx(power + 0.5f));
        CHECK(v->volume().cache().stats().tilesUsed == 0);  // every brick held the old power
        press(*v, "page-down");
        CHECK(v->scene().scene.parameters[0].get() == doctest::Approx(power));
    }
    {
        auto v = makeViewer("04-hypertexture-dynamic", gv::RenderMode::Quality, 5);
        const gv::FrameStats first = v->frame();
        const gv::Image before = v->viewImage();
        const uint32_t slots = v->volume().cache().stats().slotsUsed;
        const float amplitude = v->scene().scene.parameters.at(0).get();
        press(*v, "page-down");  // the amplitude: the renderer hook applies it
        CHECK(v->scene().scene.parameters[0].get() == doctest::Approx(amplitude - 0.01f));
        CHECK(v->volume().cache().stats().slotsUsed == slots);
        // The thinner skin uncovers a few bricks rays had not needed yet; nothing is made again.
        const gv::FrameStats& s = v->frame();
        CHECK(s.bricksProduced * 10 < first.bricksProduced);
        CHECK(meanDifference(v->viewImage(), before) > 0.05);
    }
}

TEST_CASE("viewer: s writes the view, m switches orbit and fly keeping the view, k and p record and replay") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("01-simple-sphere");
    frames(*v, 2);
    press(*v, "s");
    REQUIRE(v->screenshots() == 1);
    REQUIRE(std::filesystem::exists(v->lastScreenshot()));
    CHECK(gv::compareImages(gv::readPng(v->lastScreenshot()), v->viewImage()).maxAbs == 0);

    const glm::vec3 eye = v->camera().eye(), forward = v->camera().forward();
    press(*v, "m");
    CHECK(v->camera().mode == gvexample::ViewerCamera::Mode::Fly);
    CHECK(glm::length(v->camera().eye() - eye) < 1e-4f);
    CHECK(glm::dot(v->camera().forward(), forward) > 0.9999f);
    v->move({gvexample::CameraMove::Kind::Fly, 0.5f, 0.0f, 0.0f});
    CHECK(glm::length(v->camera().eye()) == doctest::Approx(glm::length(eye) - 0.5f).epsilon(1e-3));
    press(*v, "m");
    CHECK(v->camera().mode == gvexample::ViewerCamera::Mode::Orbit);
    CHECK(v->camera().distance == doctest::Approx(glm::length(eye) - 0.5f).epsilon(1e-3));

    press(*v, "k");
    CHECK(v->state().recording);
    std::vector<glm::vec3> eyes;
    for (int i = 0; i < 3; ++i) {
        v->move({gvexample::CameraMove::Kind::Orbit, 15.0f, 0.0f});
        eyes.push_back(v->camera().eye());
        v->frame();
    }
    press(*v, "k");
    CHECK_FALSE(v->state().recording);
    REQUIRE(v->cameraPath().size() == 3);
    v->move({gvexample::CameraMove::Kind::Orbit, 90.0f, 0.0f});
    press(*v, "p");
    CHECK(v->state().replaying);
    for (int i = 0; i < 3; ++i) {
        v->frame();
        CHECK(glm::length(v->camera().eye() - eyes[size_t(i)]) < 1e-5f);
    }
    CHECK_FALSE(v->state().replaying);
}

TEST_CASE("viewer: panel keys toggle their panels and leave the view alone, n and b switch scenes") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("01-simple-sphere", gv::RenderMode::Quality, 5);
    frames(*v, 1);
    const gv::Image view = v->viewImage();
    const std::pair<const char*, bool gvexample::ViewerState::*> panels[] = {
        {"f", &gvexample::ViewerState::showFps},         {"i", &gvexample::ViewerState::showTimings},
        {"u", &gvexample::ViewerState::showCacheCounters}, {"h", &gvexample::ViewerState::showHelp},
        {"e", &gvexample::ViewerState::showTransferEditor}, {"tab", &gvexample::ViewerState::showUi},
    };
    for (const auto& [key, flag] : panels) {
        INFO(key);
        const bool before = v->state().*flag;
        press(*v, key);
        CHECK(v->state().*flag != before);
    }
    frames(*v, 1);
    CHECK(gv::compareImages(v->viewImage(), view).maxAbs == 0);  // panels are not in the view

    press(*v, "n");
    CHECK(v->sceneIndex() == 1);
    CHECK(v->volume().cache().stats().tilesUsed == 0);  // a new volume
    press(*v, "b");
    press(*v, "b");
    CHECK(v->sceneIndex() == gvexample::sceneList().size() - 1);
    CHECK_FALSE(v->press(GLFW_KEY_F7));  // unbound keys do nothing
    press(*v, "escape");
    CHECK(v->state().quit);
}

TEST_CASE("viewer: the transfer-function scene's histogram counts cached voxels, edits produce nothing") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("08-density-ball", gv::RenderMode::Quality, 5);
    REQUIRE(v->hasTransferFunction());
    frames(*v, 1);
    const std::vector<float> h = v->histogram();
    REQUIRE(h.size() == 64);
    CHECK(*std::max_element(h.begin(), h.end()) == doctest::Approx(1.0f));
    CHECK(std::count_if(h.begin(), h.end(), [](float x) { return x > 0.0f; }) > 4);  // a ramp of densities
    const gv::Image before = v->viewImage();
    v->setTransferFunction(gv::TransferFunction::preset("cool-warm"));
    const gv::FrameStats& s = v->frame();
    CHECK(s.bricksProduced == 0);
    CHECK(meanDifference(v->viewImage(), before) > 1.0);
    auto sphere = makeViewer("01-simple-sphere");
    CHECK_FALSE(sphere->hasTransferFunction());
}

TEST_CASE("viewer: the MRI scene of 06 - the editor edits the transfer function it draws with, l turns its light") {
    GV_REQUIRE_CONTEXT();
    REQUIRE_MESSAGE(!gvexample::defaultVolumePath().empty(),
                    "the ch2 MRI template is missing: install the Debian package mricron-data (./gv.sh deps)");
    auto v = makeViewer("06-volume-viewer", gv::RenderMode::Quality, 5);
    REQUIRE(v->hasTransferFunction());
    frames(*v, 1);
    const gv::Image head = v->viewImage();
    CHECK(v->volume().cache().stats().slotsUsed > 1);
    // The scene sets the volume's transfer function before every pass (06's clip layers): an edit
    // must land in the scene's, or the next frame would undo it. Colours only, the same opacity:
    // rays stop where they stopped, so nothing new is produced.
    gv::TransferFunction recoloured = v->transferFunction();
    for (glm::vec4& entry : recoloured.table) entry = glm::vec4(entry.b, entry.r, entry.g, entry.a);
    v->setTransferFunction(recoloured);
    CHECK(v->transferFunction().table == recoloured.table);
    const gv::FrameStats& edited = v->frame();
    CHECK(edited.bricksProduced == 0);
    CHECK(meanDifference(v->viewImage(), head) > 1.0);
    CHECK(v->volume().transferFunction().table == recoloured.table);
    // The light is a world direction for this scene too.
    const gv::Image recolouredImage = v->viewImage();
    press(*v, "l");
    v->drag(80.0f, 0.0f);
    frames(*v, 1);
    CHECK(meanDifference(v->viewImage(), recolouredImage) > 0.5);
}

TEST_CASE("viewer: the cache size comes from --cache-mb, else from the driver's free GPU memory, else the image size") {
    GV_REQUIRE_CONTEXT();
    gvexample::ExampleOptions o;
    o.cacheMb = 96.0;
    std::string source;
    CHECK(gvexample::viewerCacheMb(o, source) == 96.0);
    CHECK(source == "--cache-mb");
    o.cacheMb = 0.0;
    o.width = 1024;
    o.height = 512;
    const double mb = gvexample::viewerCacheMb(o, source);
    MESSAGE("default: " << mb << " MiB from " << source);
    if (source.find("a quarter of the free GPU memory") != std::string::npos) {  // a GPU driver, bounded
        CHECK(mb >= 64.0);
        CHECK(mb <= 4096.0);
    } else {  // llvmpipe reports nothing: the pool scales with the image, 320 MiB per 512^2 pixels
        CHECK(source.find("image size") != std::string::npos);
        CHECK(mb == 0.0);
        o.cacheMb = mb;
        CHECK(gvexample::volumeDescFor(o).tree.brickPoolBytes == size_t(640) << 20);
        o.width = o.height = 128;  // a small image: the 64 MiB floor
        CHECK(gvexample::volumeDescFor(o).tree.brickPoolBytes == size_t(64) << 20);
    }
}

TEST_CASE("viewer: a priority change remakes the volume with that policy") {
    GV_REQUIRE_CONTEXT();
    auto v = makeViewer("01-simple-sphere");
    frames(*v, 2);
    REQUIRE(v->volume().cache().stats().tilesUsed > 0);
    v->setPriority(gv::PriorityPolicy::NearestFirst);
    CHECK(v->priority() == gv::PriorityPolicy::NearestFirst);
    CHECK(v->volume().cache().desc().policy == gv::PriorityPolicy::NearestFirst);
    CHECK(v->volume().cache().stats().tilesUsed == 0);
}

TEST_CASE("viewer: an example's own scene (runExample in a window) gets the keys and its parameters") {
    GV_REQUIRE_CONTEXT();
    // What runExample hands the viewer: a one-scene list made from the example's Scene.
    float radius = 0.4f;
    int made = 0;
    const gvexample::SceneEntry entry{"example", "an example's scene", [&](const gvexample::ExampleOptions&) {
                                          ++made;
                                          gvexample::ViewerScene v;
                                          v.scene.producer = std::make_shared<gvexample::SphereGpuProducer>();
                                          v.scene.parameters.push_back({"radius", 0.1f, 0.45f, 0.05f, [&] { return radius; },
                                                                        [&](float r) { radius = r; }});
                                          return v;
                                      }};
    gvexample::ViewerOptions o;
    o.example.name = "viewer-test";
    o.example.width = o.example.height = kSize;
    o.example.maxDepth = 6;
    o.example.cacheMb = 16.0;
    o.depthGiven = true;
    gvexample::Viewer v(o, {entry}, 0);
    frames(v, 2);
    REQUIRE(v.volume().cache().stats().tilesUsed > 0);
    press(v, "page-down");
    CHECK(radius == doctest::Approx(0.35f));
    CHECK(v.volume().cache().stats().tilesUsed == 0);  // Invalidation::Everything
    press(v, "page-down");
    press(v, "page-down");
    press(v, "page-down");
    press(v, "page-down");
    press(v, "page-down");
    CHECK(radius == doctest::Approx(0.1f));  // clamped to the parameter's range
    press(v, "n");  // the list has one scene: n makes it again
    CHECK(made == 2);
    CHECK(v.sceneIndex() == 0);
}

TEST_CASE("viewer: --camera-path keeps a recorded path for the next session") {
    GV_REQUIRE_CONTEXT();
    const std::string file = gvtest::outputPath("viewer-camera-path.txt");
    std::filesystem::remove(file);
    gvexample::ViewerOptions o;
    o.example.name = "viewer-test";
    o.example.width = o.example.height = kSize;
    o.example.maxDepth = 5;
    o.example.cacheMb = 16.0;
    o.depthGiven = true;
    o.cameraPath = file;
    std::vector<glm::vec3> eyes;
    {
        gvexample::Viewer v(o, gvexample::sceneList(), 0);
        CHECK(v.cameraPath().empty());
        press(v, "k");
        for (int i = 0; i < 2; ++i) {
            v.move({gvexample::CameraMove::Kind::Orbit, 20.0f, 5.0f});
            eyes.push_back(v.camera().eye());
            v.frame();
        }
        press(v, "k");  // stops and writes the file
    }
    REQUIRE(std::filesystem::exists(file));
    gvexample::Viewer v(o, gvexample::sceneList(), 0);
    REQUIRE(v.cameraPath().size() == 2);
    press(v, "p");
    for (const glm::vec3& eye : eyes) {
        v.frame();
        CHECK(glm::length(v.camera().eye() - eye) < 1e-4f);
    }
}

TEST_CASE("example options: a cache larger than the pools can hold is refused naming --cache-mb and its limit") {
    // --cache-mb passed its option check and the library then refused it naming
    // TreeDesc::brickPoolBytes, a field the user of an example never sees.
    GV_REQUIRE_CONTEXT();
    gvexample::ExampleOptions o;
    o.name = "limit-test";
    const auto sphere = std::make_shared<gvexample::SphereGpuProducer>();
    o.cacheMb = 65536.0;
    o.bricks = gv::BrickStorage::Buffer;  // 32-bit word offsets: at most 16383 MiB on every GL
    const gv::VolumeDesc desc = gvexample::volumeDescFor(o);
    CHECK_THROWS_WITH(gvexample::makeExampleVolume(o, desc, sphere),
                      doctest::Contains("--cache-mb 65536 is more than a brick pool can index (2147483 bricks of 8000 "
                                        "bytes); use at most --cache-mb 16383"));
    // An atlas holds (GL_MAX_3D_TEXTURE_SIZE / 10)^3 bricks: one MiB more than that is refused.
    GLint side = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &side);
    o.bricks = gv::BrickStorage::Atlas;
    const double perAxis = double(side / 10);
    o.cacheMb = std::floor(perAxis * perAxis * perAxis * 8000.0 / 1048576.0) + 1.0;
    CHECK_THROWS_WITH(gvexample::makeExampleVolume(o, gvexample::volumeDescFor(o), sphere),
                      doctest::Contains("brick atlas holds"));
}
