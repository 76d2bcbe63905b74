// The viewer's input without a window or a context: the key table, the script parser
// (examples/viewer/viewer_input.hpp) and camera path files (viewer.hpp). Bad files must fail
// with the file, the line and the fix.
#include "harness.hpp"
#include "viewer.hpp"
#include "viewer_input.hpp"

#include "gv/error.hpp"
#include "gv/shading.hpp"
#include "gv/text_file.hpp"
#include "gv/tree.hpp"

#include <doctest/doctest.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <set>
#include <string>

using gvexample::Action;
using gvexample::ScriptCommand;

namespace {

std::string scriptError(const std::string& text) {
    try {
        gvexample::parseScript(text, "tour.txt");
    } catch (const gv::Error& e) {
        CHECK(e.code() == gv::ErrorCode::BadFile);
        return e.what();
    }
    FAIL("the script was accepted: " << text);
    return "";
}

} // namespace

TEST_CASE("viewer keys: every key of the seed is bound, names and codes round-trip") {
    // Seed 3.1: +/-, t, d, c, f, i, u, h, l, r, e, page-up/down; plus screenshot and camera path.
    const std::pair<const char*, Action> seed[] = {
        {"+", Action::DeeperLevel},          {"-", Action::CoarserLevel},       {"t", Action::ToggleTree},
        {"d", Action::ToggleFreeze},         {"c", Action::ClearCache},         {"f", Action::ToggleFps},
        {"i", Action::ToggleTimings},        {"u", Action::ToggleCacheCounters}, {"h", Action::ToggleHelp},
        {"l", Action::ToggleLightTuning},    {"r", Action::ResetLight},         {"e", Action::ToggleTransferEditor},
        {"page-up", Action::SceneParameterUp}, {"page-down", Action::SceneParameterDown},
        {"s", Action::Screenshot},           {"k", Action::ToggleRecordPath},   {"p", Action::ReplayPath},
    };
    for (const auto& [name, action] : seed) {
        const int key = gvexample::keyForName(name);
        INFO(name);
        REQUIRE(key >= 0);
        REQUIRE(gvexample::bindingForKey(key) != nullptr);
        CHECK(gvexample::bindingForKey(key)->action == action);
    }
    CHECK(gvexample::keyForName("c") == GLFW_KEY_C);
    CHECK(gvexample::keyForName("page-up") == GLFW_KEY_PAGE_UP);
    // '+' without shift on a US keyboard is '=': both raise the level.
    CHECK(gvexample::bindingForKey(GLFW_KEY_EQUAL)->action == Action::DeeperLevel);
    std::set<int> keys;
    for (const gvexample::KeyBinding& b : gvexample::keyBindings()) {
        CHECK(gvexample::keyForName(b.name) == b.key);
        CHECK(keys.insert(b.key).second);  // one action per key
    }
    CHECK(gvexample::bindingForKey(GLFW_KEY_F7) == nullptr);
    CHECK(gvexample::keyForName("no-such-key") == -1);
}

TEST_CASE("viewer script: commands, counts, comments and blank lines") {
    const auto c = gvexample::parseScript("# a tour\n\nkey c\nkey plus 3  # three levels\nframes 4\norbit 10 -5\n"
                                          "zoom 0.5\nfly 0.1 0 -0.2\nlook 5 1\nscreenshot out.png\n",
                                          "tour.txt");
    REQUIRE(c.size() == 8);
    CHECK(c[0].kind == ScriptCommand::Kind::Key);
    CHECK(c[0].key == GLFW_KEY_C);
    CHECK(c[0].line == 3);
    CHECK(c[1].count == 3);
    CHECK(c[1].key == GLFW_KEY_KP_ADD);
    CHECK(c[2].kind == ScriptCommand::Kind::Frames);
    CHECK(c[2].count == 4);
    CHECK(c[3].move.kind == gvexample::CameraMove::Kind::Orbit);
    CHECK(c[3].move.b == doctest::Approx(-5.0));
    CHECK(c[4].move.kind == gvexample::CameraMove::Kind::Zoom);
    CHECK(c[5].move.c == doctest::Approx(-0.2));
    CHECK(c[6].move.kind == gvexample::CameraMove::Kind::Look);
    CHECK(c[7].kind == ScriptCommand::Kind::Screenshot);
    CHECK(c[7].path == "out.png");
    CHECK(c[7].line == 10);
}

TEST_CASE("viewer script: bad lines name the file, the line and the fix") {
    std::string e = scriptError("frames 1\nkey cc\n");
    CHECK(e.find("tour.txt:2:") != std::string::npos);
    CHECK(e.find("unknown key 'cc'") != std::string::npos);
    CHECK(e.find("page-up") != std::string::npos);  // the list of names to use

    e = scriptError("jump 3\n");
    CHECK(e.find("tour.txt:1: unknown command 'jump'") != std::string::npos);
    CHECK(e.find("screenshot") != std::string::npos);

    e = scriptError("frames 0\n");
    CHECK(e.find("tour.txt:1:") != std::string::npos);
    CHECK(e.find("whole number from 1 to 100000") != std::string::npos);
    CHECK(scriptError("frames 2.5\n").find("whole number") != std::string::npos);
    CHECK(scriptError("key c x\n").find("the count must be a number, got 'x'") != std::string::npos);
    CHECK(scriptError("orbit 10\n").find("'orbit' takes two angles") != std::string::npos);
    CHECK(scriptError("orbit 10 north\n").find("got 'north'") != std::string::npos);
    CHECK(scriptError("zoom -1\n").find("above 0") != std::string::npos);
    CHECK(scriptError("zoom nan\n").find("must be a number") != std::string::npos);
    CHECK(scriptError("screenshot\n").find("a file name") != std::string::npos);
}

TEST_CASE("viewer script: an unreadable file is an I/O error naming it") {
    try {
        gvexample::loadScript("no/such/dir/tour.txt");
        FAIL("loadScript accepted a missing file");
    } catch (const gv::Error& e) {
        CHECK(e.code() == gv::ErrorCode::Io);
        CHECK(std::string(e.what()).find("no/such/dir/tour.txt") != std::string::npos);
    }
}

TEST_CASE("text inputs are bounded: a device or a huge file is refused naming it, not read for ever") {
    // /dev/zero once grew a --tf or --script read to 2.1 GB in 15 s.
    auto refused = [](const std::function<void()>& read, const std::string& what) {
        try {
            read();
            FAIL(what << " read /dev/zero");
        } catch (const gv::Error& e) {
            CHECK(e.code() == gv::ErrorCode::BadFile);
            const std::string m = e.what();
            CHECK(m.find("/dev/zero") != std::string::npos);
            CHECK(m.find("more than 16 MiB") != std::string::npos);
            CHECK(m.find(what) != std::string::npos);
        }
    };
    refused([] { gvexample::loadScript("/dev/zero"); }, "script file");
    refused([] { gvexample::loadCameraPath("/dev/zero"); }, "camera path");
    refused([] { gv::TransferFunction::load("/dev/zero"); }, "transfer-function file");
    // The bound itself: a file of exactly the limit is read whole, one byte more is refused.
    const std::string path = std::string(GV_TEST_OUTPUT_DIR) + "/text_file_bound.txt";
    {
        std::ofstream out(path, std::ios::binary);
        out << std::string(1000, 'x');
    }
    CHECK(gv::readTextFile(path, "test file", 1000).size() == 1000);
    CHECK_THROWS_AS(gv::readTextFile(path, "test file", 999), gv::Error);
    std::remove(path.c_str());
}

TEST_CASE("viewer camera path files: poses round-trip, bad lines name the file and the line") {
    gvexample::ViewerCamera orbit;
    orbit.azimuth = 12.5f;
    orbit.elevation = -30.0f;
    orbit.distance = 2.25f;
    gvexample::ViewerCamera fly;
    fly.mode = gvexample::ViewerCamera::Mode::Fly;
    fly.position = glm::vec3(0.1f, -0.2f, 3.0f);
    fly.yaw = 170.0f;
    fly.pitch = 5.0f;
    const auto back = gvexample::parseCameraPath(gvexample::formatCameraPath({orbit, fly}), "path.txt");
    REQUIRE(back.size() == 2);
    CHECK(back[0].mode == gvexample::ViewerCamera::Mode::Orbit);
    CHECK(back[0].azimuth == orbit.azimuth);
    CHECK(back[0].elevation == orbit.elevation);
    CHECK(back[0].distance == orbit.distance);
    CHECK(back[1].mode == gvexample::ViewerCamera::Mode::Fly);
    CHECK(back[1].position == fly.position);
    CHECK(back[1].yaw == fly.yaw);
    CHECK(back[1].pitch == fly.pitch);

    auto error = [](const std::string& text) {
        try {
            gvexample::parseCameraPath(text, "path.txt");
        } catch (const gv::Error& e) {
            CHECK(e.code() == gv::ErrorCode::BadFile);
            return std::string(e.what());
        }
        FAIL("accepted: " << text);
        return std::string();
    };
    CHECK(error("orbit 1 2 3\nspin 1\n").find("path.txt:2: unknown pose 'spin'; use orbit or fly") != std::string::npos);
    CHECK(error("orbit 1 2\n").find("path.txt:1: 'orbit' takes AZIMUTH ELEVATION DISTANCE, got 2") != std::string::npos);
    CHECK(error("fly 1 2 3 x 5\n").find("'x' is not a number") != std::string::npos);
    CHECK(error("orbit 1 2 0\n").find("distance must be above 0") != std::string::npos);
}

TEST_CASE("example options: one source for the depth limit, and a default cache that every image size can have") {
    // The options said depth 1-24 and the library refused past 20; the default cache grew with
    // the image past what an atlas holds (above ~7300^2) and failed with a message that never
    // named --cache-mb.
    CHECK(gv::maxTreeDepth() == 20);
    CHECK(gv::maxTreeDepth(8, 3) == 12);
    CHECK(gv::maxTreeDepth(16, 2) == 19);
    gv::TreeDesc deepest;
    deepest.maxDepth = gv::maxTreeDepth();
    CHECK_NOTHROW(gv::TreeLayout::make(deepest));
    deepest.maxDepth += 1;
    CHECK_THROWS_WITH(gv::TreeLayout::make(deepest), doctest::Contains("use at most 20"));
    for (const int side : {512, 7300, 16384}) {
        gvexample::ExampleOptions o;
        o.width = o.height = side;
        const gv::VolumeDesc d = gvexample::volumeDescFor(o);
        CAPTURE(side);
        CHECK(double(d.tree.brickPoolBytes) <= gvexample::kMaxDefaultCacheMb * 1048576.0);
        CHECK_NOTHROW(gv::TreeLayout::make(d.tree));  // the GL minimum 2048^3 atlas holds it
    }
    // The pool limit make() applies is TreeLayout::maxBrickCount, which the examples' --cache-mb
    // check asks (tests/gl/test_viewer.cpp) and names in its fix.
    gv::TreeDesc atlas;
    CHECK(gv::TreeLayout::maxBrickCount(atlas, 2048) == 204ull * 204 * 204);
    gv::TreeDesc buffer;
    buffer.brickStorage = gv::BrickStorage::Buffer;
    buffer.brickPoolBytes = size_t(64) << 30;
    CHECK(gv::TreeLayout::maxBrickCount(buffer) == 2147483);
    CHECK_THROWS_WITH(gv::TreeLayout::make(buffer),
                      doctest::Contains("use at most 2147483 bricks (16383 MiB of 8000-byte bricks)"));
}
