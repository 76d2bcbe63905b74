// The bounds checking mode (VolumeDesc::checkBounds, GV_CHECK_BOUNDS; issue #18, "GPU-side
// checks"): every pool index and brick address the GLSL computes from data it read is checked
// before use. The shipped producers must never trip it, through a cache small enough to evict,
// and checking must not change a pixel: the checked renderer's image of a cache equals the
// unchecked renderer's image of the same cache, and for buffer storage (whose image does not
// depend on the slots bricks got) a volume made without checks draws the same image. A node word
// pointing past the pools must be caught, named and survived, by the library's renderer and by a
// user's fragment shader alike. Off, the checks are compiled out.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/sphere_scene.hpp"
#include "common/volume_files.hpp"

#include "forest.hpp"
#include "harness.hpp"
#include "hypertexture_variants.hpp"
#include "scene_list.hpp"
#include "sphere.hpp"
#include "volume_scene.hpp"

#include <gv/data/brick_file.hpp>
#include <gv/data/brick_file_producer.hpp>
#include <gv/image.hpp>
#include <gv/volume.hpp>
#include <gv/data/volume_source.hpp>

#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr int kSize = 64;

// GV_CHECK_BOUNDS=1: every volume checks (Volume's constructor reads the same variable).
bool boundsEnvOn() {
    const char* v = std::getenv("GV_CHECK_BOUNDS");
    return v && std::string(v) == "1";
}

struct BoundsCase {
    std::string name;
    gvexample::Scene scene;
    // The cache: what one view needs (measured) and a little more, so that each view converges
    // alone and the second evicts what only the first used.
    uint32_t bricks = 0, tiles = 0;
    std::function<void(gv::VolumeDesc&)> tweak;  // after the scene's own configuration
    glm::mat4 model{0.0f};  // the camera's model when not the examples' default (0)
    // Also against a second volume made and rendered without checks (production included):
    // buffer storage only, whose image does not depend on which slot a brick got.
    bool wholePipeline = false;
};

struct CaseRun {
    std::vector<gv::Image> images;  // one per view
    std::vector<gv::Image> unchecked;  // the same cache drawn by render.comp without GV_CHECK_BOUNDS
    uint64_t slotsEvicted = 0, tilesEvicted = 0, bricks = 0, statsViolations = 0;
    bool converged = true;          // every view
    uint32_t mostSlots = 0, mostTiles = 0;
    gv::BoundsReport bounds;
};

gv::RenderOptions frozen() {
    gv::RenderOptions o;
    o.freezeCache = true;
    return o;
}

// What the last frozen renderFrame of `volume` drew (its frame block and pools, still bound),
// drawn again by gv/render.comp built here (once, into `program`) with the volume's defines less
// GV_CHECK_BOUNDS.
gv::Image renderUnchecked(gv::Volume& volume, const gv::Camera& camera, const gv::RenderOptions& ro,
                          std::unique_ptr<gv::gl::Program>& program) {
    const gv::ShadingDesc& shading = volume.shading();
    if (!program) {
        // The library's renderer's defines (the hook's among them), less the checks.
        gv::gl::Defines defines;
        for (const auto& d : volume.renderDefines())
            if (d.first != "GV_CHECK_BOUNDS" && d.first != "GV_BRICK_COUNT") defines.push_back(d);
        if (gv::modelStretches(camera.model)) defines.emplace_back("GV_STRETCHED_MODEL", "1");
        // And the render variants the scene's options select (Volume::render).
        if (ro.lensRadius > 0.0f) defines.emplace_back("GV_LENS", "1");
        if (ro.lensMap.kind != gv::LensMap::Kind::None)
            defines.emplace_back("GV_RAY_MAP", std::to_string(uint32_t(ro.lensMap.kind)) + "u");
        if (ro.shadows && !gv::modelStretches(camera.model)) defines.emplace_back("GV_SHADOWS", "1");
        gv::gl::ShaderAssembler assembler = gvtest::assembler();
        assembler.addVirtualFile("gv_render_hook.glsl", shading.hookGlsl);
        program = std::make_unique<gv::gl::Program>(gv::gl::buildComputeProgram(assembler.assembleFile("gv/render.comp", defines)));
    }
    gv::RenderTarget out(kSize, kSize);
    volume.bindPools();
    program->use();
    if (shading.setHookUniforms) shading.setHookUniforms(*program);
    out.color.bindImage(gv::layout::GV_IMAGE_COLOR, GL_WRITE_ONLY);
    out.depth.bindImage(gv::layout::GV_IMAGE_DEPTH, GL_WRITE_ONLY);
    glDispatchCompute(GLuint(kSize / 8), GLuint(kSize / 8), 1);
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    gv::gl::checkGlError("unchecked render");
    return gv::readTexture(out.color);
}

// Two views from different sides (other silhouettes) in Quality mode through the case's cache,
// with the checks on or off; or only view `onlyView`.
CaseRun runCase(const BoundsCase& c, bool check, int onlyView = -1) {
    gvexample::ExampleOptions options;
    options.width = options.height = kSize;
    options.maxDepth = 6;
    gv::VolumeDesc desc = gvexample::volumeDescFor(options);
    if (c.scene.configure) c.scene.configure(desc);
    desc.tree.brickCount = c.bricks;  // counts win over the byte sizes the scene set
    desc.tree.tileCount = c.tiles;
    desc.workerThreads = 2;
    if (c.tweak) c.tweak(desc);
    desc.checkBounds = check;
    gv::Volume volume(desc, c.scene.producer);
    if (c.scene.start) c.scene.start(volume);
    gv::RenderTarget target(kSize, kSize);
    CaseRun run;
    std::unique_ptr<gv::gl::Program> unchecked;
    const glm::vec2 views[2] = {{30.0f, 20.0f}, {140.0f, -35.0f}};  // azimuth, elevation
    for (int view = 0; view < 2; ++view) {
        if (onlyView >= 0 && view != onlyView) continue;
        gv::Camera camera = gvexample::orbitCamera(views[view].x, views[view].y, 3.2f, 1.0f);
        if (c.model[3][3] != 0.0f) camera = gvexample::withModel(camera, c.model);
        gv::RenderOptions ro;
        ro.mode = gv::RenderMode::Quality;
        if (c.scene.beforeFrame) c.scene.beforeFrame(volume, 0, 1, camera, ro);
        const gv::FrameStats s = volume.renderFrame(camera, target, ro);
        run.slotsEvicted += s.slotsEvicted;
        run.tilesEvicted += s.tilesEvicted;
        run.bricks += s.bricksProduced;
        run.statsViolations += s.boundsViolations;
        run.converged = run.converged && s.converged;
        run.mostSlots = std::max(run.mostSlots, s.slotsUsed);
        run.mostTiles = std::max(run.mostTiles, s.tilesUsed);
        run.images.push_back(gv::readTexture(target.color));
        if (check) {
            // The converged cache drawn again by the library's (checked) renderer, then by the
            // same renderer compiled without the checks: any difference is the checks' doing.
            gv::RenderOptions again = ro;
            again.freezeCache = true;
            const gv::FrameStats f = volume.renderFrame(camera, target, again);
            run.statsViolations += f.boundsViolations;
            CHECK_MESSAGE(gv::compareImages(gv::readTexture(target.color), run.images.back()).maxAbs == 0, c.name);
            // Spectral frames are drawn by a display pass after the march: compared as above only.
            if (ro.spectral.bands == 0) run.unchecked.push_back(renderUnchecked(volume, camera, ro, unchecked));
            else run.unchecked.push_back(run.images.back());
        }
    }
    gv::gl::checkGlError(c.name.c_str());
    run.bounds = volume.boundsReport();
    CHECK(volume.checksBounds() == (check || boundsEnvOn()));
    return run;
}

// A small synthetic volume (gvtest::testVolume: empty, constant and dense bricks) converted
// into a brick file once per process, streamed by gv::BrickFileProducer.
const std::string& syntheticBrickFile() {
    static const std::string path = [] {
        const glm::uvec3 dims(72, 64, 60);
        const std::vector<float> voxels = gvtest::testVolume(dims, true);
        gv::VolumeInfo info;
        info.path = "bounds test volume";
        info.dims = dims;
        auto source = gv::makeGeneratedVolume(info, [&](uint32_t z, float* slice) {
            std::copy_n(voxels.data() + size_t(z) * dims.x * dims.y, size_t(dims.x) * dims.y, slice);
        });
        const std::string file = gvtest::outputPath("bounds_synthetic_" + std::to_string(::getpid()) + ".gvb");
        gv::convertVolume(*source, file);
        return file;
    }();
    return path;
}


void deviceLocal(gv::VolumeDesc& d) {
    d.tree.brickStorage = gv::BrickStorage::Buffer;
    d.tree.placement = gv::PoolPlacement::DeviceLocal;
}

// A cache for `c` from its views' needs measured now, each view alone in a large cache: a tenth
// more than the larger view's slots and tiles (for scenes whose needs move with their producer's
// development, the mesh voxelizer's). Both views together must need more, or nothing evicts.
void measurePool(BoundsCase& c) {
    glm::uvec2 most(0);
    for (int view = 0; view < 2; ++view) {
        BoundsCase alone = c;
        alone.bricks = 4096;
        alone.tiles = 1024;
        const CaseRun r = runCase(alone, false, view);
        most = glm::max(most, glm::uvec2(r.mostSlots, r.mostTiles));
    }
    c.bricks = most.x + most.x / 10 + 2;
    c.tiles = most.y + most.y / 10 + 2;
    MESSAGE(c.name << ": the larger view needs " << most.x << " slots / " << most.y << " tiles; cache " << c.bricks << " / "
                   << c.tiles);
}

// The scene list's scenes (the examples 01 to 16).
std::vector<BoundsCase> sceneListCases() {
    std::vector<BoundsCase> cases;
    gvexample::ExampleOptions options;
    options.width = options.height = kSize;
    // Measured needs at 64^2 (slots / tiles of the larger view), times about 1.15; {0, 0}:
    // measured by each run (measurePool).
    const std::vector<std::pair<std::string, glm::uvec2>> pools = {
        {"01-simple-sphere", {640, 180}}, {"02-simple-sphere-cpu", {640, 180}}, {"03-mandelbulb", {600, 230}},
        {"04-hypertexture", {330, 190}},  {"04-hypertexture-dynamic", {1450, 250}}, {"05-csg-scene", {810, 175}},
        {"08-density-ball", {790, 190}}, {"10-soft-shadows", {700, 200}}, {"11-depth-of-field", {330, 110}},
        {"12-lens-effects", {28, 8}}, {"13-spectral", {800, 200}},
        {"14-simple-bunny", {0, 0}}, {"15-amplified-bunny", {900, 240}}, {"16-scene-graph", {0, 0}},
    };
    for (const gvexample::SceneEntry& entry : gvexample::sceneList()) {
        if (entry.name == "06-volume-viewer") continue;  // real data: the synthetic brick file below instead
        glm::uvec2 pool(0);
        bool listed = false;
        for (const auto& p : pools)
            if (p.first == entry.name) {
                pool = p.second;
                listed = true;
            }
        REQUIRE_MESSAGE(listed, "no cache size for the scene " << entry.name << ": add it to the table");
        // The spheres take the other storage and placement: buffer bricks in device-local pools
        // (node_ops.comp; for the CPU producer the staging ring and scatter_bricks.comp), against
        // volumes without checks too. The other scenes run the defaults (atlas bricks, mapped
        // pools on llvmpipe; the brick file's CPU producer goes through the scatter's image stores).
        const bool sphere = entry.name == "01-simple-sphere" || entry.name == "02-simple-sphere-cpu";
        std::function<void(gv::VolumeDesc&)> tweak;
        if (sphere) tweak = deviceLocal;
        // The bunny's bricks cost the voxelizer's nearest-point searches (10 ms each on llvmpipe):
        // a tree of depth 3 makes 430 of them instead of 1000 at depth 6, the same code paths.
        if (entry.name == "14-simple-bunny") tweak = [](gv::VolumeDesc& d) { d.tree.maxDepth = 3; };
        cases.push_back({entry.name + std::string(sphere ? ", buffer bricks, device-local" : ""), entry.make(options).scene,
                         pool.x, pool.y, tweak, glm::mat4(0.0f), sphere});
        if (pool.x == 0) measurePool(cases.back());
    }
    return cases;
}

// The hypertexture variants the scene list leaves out, example 09's forest, and a brick file.
std::vector<BoundsCase> otherCases() {
    std::vector<BoundsCase> cases;
    const std::pair<gvexample::HyperVariant, glm::uvec2> hyper[] = {{gvexample::HyperVariant::Density, {325, 100}},
                                                                     {gvexample::HyperVariant::Lazy, {330, 125}},
                                                                     {gvexample::HyperVariant::Inherit, {330, 190}}};
    for (const auto& [variant, pool] : hyper) {
        gvexample::Scene scene;
        auto live = std::make_shared<gvexample::HyperParams>();
        scene.producer = std::make_shared<gvexample::HyperProducer>(variant, *live);
        const gvexample::HyperVariant v = variant;
        scene.configure = [v, live](gv::VolumeDesc& d) { gvexample::configureHyperTree(d, v, live); };
        cases.push_back({std::string("04-hypertexture ") + gvexample::hyperVariantName(variant), scene, pool.x, pool.y,
                         {}, glm::mat4(0.0f), false});
    }
    gvexample::Scene forest;
    forest.producer = std::make_shared<gvexample::ForestProducer>();
    forest.configure = [](gv::VolumeDesc& d) { d = gvexample::forestTree(d); };
    cases.push_back({"09-instancing forest", forest, 285, 120, {}, glm::mat4(0.0f), false});

    auto file = std::make_shared<gv::BrickFile>(syntheticBrickFile());
    auto producer = std::make_shared<gv::BrickFileProducer>(file);
    gvexample::Scene volumeFile;
    volumeFile.producer = producer;
    volumeFile.configure = [producer](gv::VolumeDesc& d) { d = producer->treeDesc(d, true); };
    volumeFile.start = [](gv::Volume& v) { v.setTransferFunction(gvexample::viewerTransferFunction("fire")); };
    cases.push_back({"brick file (synthetic volume)", volumeFile, 210, 75, {}, gvexample::viewerModel(*producer), false});
    return cases;
}

// A tree whose root has children, converged at 64^2 with checking on (the case to corrupt).
gv::VolumeDesc corruptibleDesc() {
    gv::VolumeDesc desc = gvtest::treeDesc(6);
    desc.checkBounds = true;
    return desc;
}

// Rewrites one word of the node pool through the GL buffer itself (mapped or device-local).
void pokeNodeWord(const gv::Volume& volume, size_t word, uint32_t value) {
    glFinish();
    if (uint32_t* mapped = volume.nodePool().mappedAs<uint32_t>()) mapped[word] = value;
    else volume.nodePool().upload(word * 4, 4, &value);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
}

size_t covered(const gv::Image& image) {
    size_t n = 0;
    for (size_t i = 3; i < image.rgba.size(); i += 4) n += image.rgba[i] > 128;
    return n;
}

// Each case with the checks on: no violation, views that fit and evict, and the pixels of the
// unchecked renderer on the same cache (and of a volume without checks, for whole-pipeline cases).
void checkCases(const std::vector<BoundsCase>& cases) {
    const gvtest::Stopwatch total;
    for (const BoundsCase& c : cases) {
        const gvtest::Stopwatch watch;
        const CaseRun on = runCase(c, true);
        MESSAGE(c.name << ": " << on.bricks << " bricks, " << on.slotsEvicted << " slots and " << on.tilesEvicted
                       << " tiles evicted, at most " << on.mostSlots << " slots / " << on.mostTiles << " tiles used, "
                       << on.bounds.violations << " bounds violations"
                       << (on.bounds.hasFirst ? ", first: " + on.bounds.first.describe() : std::string()) << " ("
                       << watch.wallMs() << " ms, cpu " << watch.cpuMs() << " ms)");
        CHECK_MESSAGE(on.bounds.enabled, c.name);
        CHECK_MESSAGE(on.bounds.violations == 0, c.name);
        CHECK_MESSAGE(on.statsViolations == 0, c.name);
        CHECK_MESSAGE(!on.bounds.hasFirst, c.name);
        // Each view fits the cache alone (else what the cache keeps depends on the order requests
        // came in), and the second evicted what only the first used.
        CHECK_MESSAGE(on.converged, c.name << ": a view does not fit the case's cache, raise its size");
        CHECK_MESSAGE(on.slotsEvicted > 0, c.name << ": nothing evicted, lower the case's cache size");
        REQUIRE(on.unchecked.size() == on.images.size());
        for (size_t v = 0; v < on.images.size(); ++v) {
            const gv::ImageDiff d = gv::compareImages(on.images[v], on.unchecked[v]);
            CHECK_MESSAGE(d.maxAbs == 0, c.name << ", view " << v << ": the checks changed the image of the same cache (max "
                                                << d.maxAbs << ", mean " << d.meanAbs << ")");
            CHECK_MESSAGE(covered(on.images[v]) > 0, c.name << ", view " << v << " shows nothing");
        }
        if (!c.wholePipeline) continue;
        const CaseRun off = runCase(c, false);
        CHECK_MESSAGE(on.bricks == off.bricks, c.name);
        for (size_t v = 0; v < on.images.size(); ++v) {
            const gv::ImageDiff d = gv::compareImages(on.images[v], off.images[v]);
            CHECK_MESSAGE(d.maxAbs == 0, c.name << ", view " << v << ": a volume without checks drew another image (max "
                                                << d.maxAbs << ", mean " << d.meanAbs << ")");
        }
    }
    MESSAGE("all cases: " << total.wallMs() << " ms, cpu " << total.cpuMs() << " ms");
}

} // namespace

TEST_CASE("bounds check: the examples' scenes, evicting in Quality mode, find nothing and change no pixel") {
    GV_REQUIRE_CONTEXT();
    checkCases(sceneListCases());
}

TEST_CASE("bounds check: the other hypertextures, the forest and a brick file, evicting, find nothing and change no pixel") {
    GV_REQUIRE_CONTEXT();
    checkCases(otherCases());
}

TEST_CASE("bounds check: a node word pointing past the pools is caught, named, and survived by the renderer and a user's shader") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(corruptibleDesc(), gvtest::gpuSphere());
    gv::RenderTarget target(kSize, kSize);
    const gv::Camera camera = gvtest::camera();
    REQUIRE(volume.renderFrame(camera, target, gvtest::quality()).converged);
    const gv::Image good = gv::readTexture(target.color);
    REQUIRE(volume.boundsReport().violations == 0);
    const uint32_t tiles = volume.layout().tileCount, slots = volume.layout().brickCount;
    const std::vector<uint32_t> nodes = volume.readNodes();
    const uint32_t rootChild = nodes[0], rootData = nodes[1];
    REQUIRE((rootChild & gv::layout::GV_NODE_CHILD_MASK) != 0u);  // converged: the root has children
    REQUIRE((rootChild & gv::layout::GV_NODE_HAS_DATA_BIT) != 0u);

    // 1. The root's child pointer past the node pool: every descent would read past it.
    const uint32_t badTile = tiles + 1000;
    pokeNodeWord(volume, 0, (rootChild & gv::layout::GV_NODE_FLAGS_MASK) | badTile);
    gv::FrameStats s = volume.renderFrame(camera, target, frozen());
    gv::gl::checkGlError("render over a corrupt child pointer");
    const gv::Image coarse = gv::readTexture(target.color);
    gv::BoundsReport r = volume.boundsReport();
    MESSAGE("child pointer " << badTile << " (" << tiles << " tiles): " << s.boundsViolations << " violations; "
                             << (r.hasFirst ? r.first.describe() : std::string("none")));
    CHECK(s.boundsViolations > 0);
    CHECK(s.boundsFirstKind == gv::BoundsKind::ChildTile);
    CHECK(s.boundsFirstValue == badTile);
    REQUIRE(r.hasFirst);
    CHECK(r.first.kind == gv::BoundsKind::ChildTile);
    CHECK(r.first.value == badTile);
    CHECK(r.first.limit == tiles);
    CHECK(r.first.pass == gv::BoundsPass::Render);
    CHECK(r.perKind[uint32_t(gv::BoundsKind::ChildTile)] > 0);  // rays that met it
    CHECK(r.perKind[uint32_t(gv::BoundsKind::ChildTile)] <= r.violations);
    CHECK(r.first.describe().find("child tile " + std::to_string(badTile)) != std::string::npos);
    CHECK(gv::boundsKindName(r.first.kind) == "child tile");
    // Skipped, the root is a leaf: rays draw its brick, the sphere still shows.
    CHECK(covered(coarse) > covered(good) / 2);

    // 2. The root's brick slot past the brick pool, drawn by a user's fragment shader compiled
    // with the volume's defines (GV_CHECK_BOUNDS): endFrame reads the counters.
    pokeNodeWord(volume, 0, rootChild);
    pokeNodeWord(volume, 1, slots + 77);
    const gv::gl::Defines defines = volume.glslDefines();
    bool hasDefine = false;
    for (const auto& d : defines) hasDefine = hasDefine || d.first == "GV_CHECK_BOUNDS";
    CHECK(hasDefine);
    gv::gl::ShaderAssembler& assembler = gvtest::assembler();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(assembler.assembleFile("fullscreen.vert"),
                                                           assembler.assembleFile("user_volume_feedback.frag", defines));
    gvtest::FullScreenPass pass(kSize, kSize);
    volume.beginFrame(camera, kSize, kSize);
    pass.draw(program);
    s = volume.endFrame();
    const gv::Image fragment = pass.image();
    const gv::BoundsReport after = volume.boundsReport();
    MESSAGE("brick slot " << slots + 77 << " (" << slots << " slots), user's draw: " << s.boundsViolations
                          << " violations, " << after.perKind[uint32_t(gv::BoundsKind::BrickSlot)] << " of them brick slots");
    CHECK(s.boundsViolations > 0);
    CHECK(after.perKind[uint32_t(gv::BoundsKind::BrickSlot)] > 0);
    CHECK(after.first.kind == gv::BoundsKind::ChildTile);  // the first stays the first
    CHECK(covered(fragment) > covered(good) / 2);

    // 3. Repaired, the next render finds nothing new and draws the converged image again.
    pokeNodeWord(volume, 1, rootData);
    s = volume.renderFrame(camera, target, gvtest::quality());
    CHECK(s.boundsViolations == 0);
    const gv::ImageDiff d = gv::compareImages(gv::readTexture(target.color), good);
    CHECK(d.maxAbs <= 2);
}

TEST_CASE("bounds check: a user's shader calling the low-level functions with bad indices is checked once it flushes") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(corruptibleDesc(), gvtest::gpuSphere());
    const std::string text = R"(#include "gv/gigavoxels.glsl"
layout(local_size_x = 1) in;
layout(std430, binding = 15) buffer Out { vec4 o[]; };
uniform uint u_channel, u_slot;
void main() {
    o[0] = gv_sample_brick(u_channel, u_slot, vec3(uintBitsToFloat(0x7FC00000u)));  // NaN coordinate
    o[1] = gv_fetch_voxel(0u, 1u, uvec3(GV_BRICK_SIDE + 5u));
    gv_bounds_flush();
}
)";
    const gv::gl::Program program =
        gv::gl::buildComputeProgram(gvtest::assembler().assembleText("bounds_probe.comp", text, volume.glslDefines()));
    gv::gl::Buffer out({2 * 16, gv::gl::BufferMapping::None, false, nullptr, true, "bounds-probe"});
    out.bindBase(GL_SHADER_STORAGE_BUFFER, 15);
    volume.bindPools();
    program.use();
    glUniform1ui(program.uniform("u_channel"), 9u);
    glUniform1ui(program.uniform("u_slot"), volume.layout().brickCount + 3u);
    glDispatchCompute(1, 1, 1);
    gv::gl::checkGlError("bounds probe");
    const gv::BoundsReport r = volume.boundsReport();
    MESSAGE(r.violations << " violations; first: " << (r.hasFirst ? r.first.describe() : std::string("none")));
    CHECK(r.violations == 4);  // the coordinate, the channel, the slot, the voxel
    for (gv::BoundsKind k : {gv::BoundsKind::SampleCoord, gv::BoundsKind::Channel, gv::BoundsKind::BrickSlot, gv::BoundsKind::Voxel})
        CHECK_MESSAGE(r.perKind[uint32_t(k)] == 1, gv::boundsKindName(k));
    REQUIRE(r.hasFirst);
    CHECK(r.first.kind == gv::BoundsKind::SampleCoord);
    CHECK(r.first.value == 0x7FC00000u);
    CHECK(r.first.pass == gv::BoundsPass::Draw);
}

TEST_CASE("bounds check: off by default, and then compiled out of the shaders") {
    GV_REQUIRE_CONTEXT();
    const gv::VolumeDesc desc = gvtest::treeDesc(6);
    CHECK_FALSE(desc.checkBounds);
    gv::Volume volume(desc, gvtest::gpuSphere());
    if (boundsEnvOn()) return;  // turned on for every volume
    CHECK_FALSE(volume.checksBounds());
    gv::RenderTarget target(32, 32);
    const gv::FrameStats s = volume.renderFrame(gvtest::camera(), target, gvtest::quality());
    CHECK(s.boundsViolations == 0);
    CHECK(s.boundsFirstKind == gv::BoundsKind::None);
    CHECK_FALSE(volume.boundsReport().enabled);
    const gv::gl::Defines off = volume.glslDefines();
    for (const auto& d : off) CHECK(d.first != "GV_CHECK_BOUNDS");

    // Every check writes the bounds buffer: a program without it has no check left in it.
    gv::gl::Defines on = off;
    on.emplace_back("GV_CHECK_BOUNDS", "1");
    on.emplace_back("GV_BRICK_COUNT", std::to_string(volume.layout().brickCount) + "u");
    gv::gl::ShaderAssembler assembler = gvtest::assembler();
    assembler.addVirtualFile("gv_render_hook.glsl", "");  // what a Volume registers for render.comp
    gv::gl::ProgramCache cache(assembler);
    for (const char* file : {"gv/render.comp", "gv/node_ops.comp", "gv/scatter_bricks.comp"}) {
        INFO(file);
        const GLuint unchecked = cache.compute(file, off).id(), checked = cache.compute(file, on).id();
        CHECK(glGetProgramResourceIndex(unchecked, GL_SHADER_STORAGE_BLOCK, "GvBounds") == GL_INVALID_INDEX);
        CHECK(glGetProgramResourceIndex(checked, GL_SHADER_STORAGE_BLOCK, "GvBounds") != GL_INVALID_INDEX);
    }
    // Checking without the pool sizes is a compile error that says what to do.
    gv::gl::Defines incomplete = off;  // the volume's defines, GV_DEFINES_HASH included
    incomplete.emplace_back("GV_CHECK_BOUNDS", "1");
    try {
        cache.compute("gv/render.comp", incomplete);
        FAIL("GV_CHECK_BOUNDS without GV_BRICK_COUNT compiled");
    } catch (const std::exception& e) {
        MESSAGE(std::string(e.what()));
        CHECK(std::string(e.what()).find("GV_BRICK_COUNT") != std::string::npos);
        CHECK(std::string(e.what()).find("Volume::glslDefines") != std::string::npos);
    }
}
