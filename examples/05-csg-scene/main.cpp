// 05-csg-scene: a signed-distance CSG scene produced on the GPU, and editing it
// (docs/tutorials/05-csg-scene.md).
//
// The producer (examples/scenes/csg.glsl) evaluates a scene held in uniforms: five kinds of
// primitive combined by union, intersection, subtraction and smooth union. It stores the
// premultiplied colour (blended across smooth unions) in channel 0 and the field's analytic
// gradient as the normal in channel 1; its node oracle answers EMPTY or CONSTANT wherever the
// distance at a node's centre exceeds the node's half-diagonal, so empty space costs one node word.
//
// --edit moves one primitive a little every frame. The scene is uniforms, so nothing recompiles,
// but the cache holds bricks of the old scene: each edit invalidates what the move can have
// changed (gvexample::invalidateCsgEdit, built on gv::Volume::invalidate) and the frame
// re-produces only those bricks. --edit-clears drops the whole cache instead, for comparison.
#include "csg.hpp"
#include "harness.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

struct EditTarget {
    const char* name;
    uint32_t primitive;
    glm::vec3 amplitude;  // tree units: the path is base + amplitude * (sin, sin 2x, cos - 1)
};

const EditTarget kTargets[] = {
    {"pillar", gvexample::CsgDefaultScene::kPillar, {0.06f, 0.0f, 0.06f}},  // under plain unions
    {"torus", gvexample::CsgDefaultScene::kTorus, {0.06f, 0.03f, 0.04f}},   // both under the k = 0.08
    {"bite", gvexample::CsgDefaultScene::kBite, {0.04f, 0.03f, 0.03f}},     // smooth union
};

} // namespace

int main(int argc, char** argv) {
    bool edit = false, clears = false;
    const EditTarget* target = &kTargets[0];
    gvexample::CsgInvalidation invalidation = gvexample::CsgInvalidation::Finest;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--edit", "", "move one primitive every frame, invalidating what it changed (default 24 edits)",
         [&](const std::string&) {
             edit = true;
             return std::string();
         }},
        {"--edit-clears", "", "like --edit, but each edit clears the whole cache (Volume::clearCache)",
         [&](const std::string&) {
             edit = clears = true;
             return std::string();
         }},
        {"--edit-target", "NAME", "primitive that --edit moves: pillar (default), torus, bite",
         [&](const std::string& v) {
             for (const EditTarget& t : kTargets)
                 if (v == t.name) {
                     target = &t;
                     return std::string();
                 }
             return v + ": use pillar, torus or bite";
         }},
        {"--invalidate", "MODE", "finest (default: one call, the deepest level's margin) or all-levels (exact at every level)",
         [&](const std::string& v) {
             if (v == "finest") invalidation = gvexample::CsgInvalidation::Finest;
             else if (v == "all-levels") invalidation = gvexample::CsgInvalidation::AllLevels;
             else return v + ": use finest or all-levels";
             return std::string();
         }},
    };
    gvexample::ExampleOptions defaults;
    defaults.elevation = 28.0f;  // see the plinth's top
    defaults.distance = 2.7f;
    gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "05-csg-scene", "a CSG scene of signed-distance primitives, GPU producer, edits by invalidation",
        extras, defaults);
    // Headless (or no display to open a window on): the first frame, then 24 edits.
    if (edit && options.frames == 0 && (options.headless || !std::getenv("DISPLAY"))) options.frames = 25;

    auto producer = std::make_shared<gvexample::CsgGpuProducer>();
    const gvexample::CsgScene base = producer->scene();
    const gvexample::CsgPrimitive origin = base.primitives[target->primitive];

    // Per-run statistics of the edit frames.
    uint64_t firstBricks = 0, editBricks = 0, edits = 0, invalidateCalls = 0, editRounds = 0;
    uint32_t firstRounds = 0;
    double firstMs = 0.0, editMs = 0.0, editProduceMs = 0.0, invalidateMs = 0.0, firstProduceMs = 0.0;
    bool editedThisFrame = false;

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = producer;
        scene.start = [&](gv::Volume&) {
            const gvexample::CsgScene& s = producer->scene();
            const gvexample::CsgBox b = gvexample::csgSceneBounds(s);
            std::printf("gv-05-csg-scene: %zu primitives, %zu operations, surface inside [%.3f %.3f %.3f]-[%.3f %.3f %.3f]%s\n",
                        s.primitives.size(), s.operations.size(), double(b.min.x), double(b.min.y), double(b.min.z),
                        double(b.max.x), double(b.max.y), double(b.max.z),
                        edit ? (clears ? ", edits clear the cache" : ", edits invalidate") : "");
            if (edit)
                std::printf("gv-05-csg-scene: --edit moves the %s%s\n", target->name,
                            clears ? "" : invalidation == gvexample::CsgInvalidation::Finest ? ", --invalidate finest"
                                                                                             : ", --invalidate all-levels");
        };
        scene.beforeFrame = [&](gv::Volume& volume, int frame, int frames, gv::Camera&, gv::RenderOptions& ro) {
            ro.specular = 0.25f;
            ro.shininess = 40.0f;
            editedThisFrame = false;
            if (!edit || frame == 0) return;
            // One period over the run, or every 240 frames in a window that runs until closed.
            const int period = frames < 100000 ? std::max(1, frames - 1) : 240;
            const float phase = 6.2831853f * float((frame - 1) % period + 1) / float(period);
            const gvexample::CsgScene before = producer->scene();
            gvexample::CsgScene after = before;
            after.primitives[target->primitive].centre =
                origin.centre + target->amplitude * glm::vec3(std::sin(phase), std::sin(2.0f * phase), std::cos(phase) - 1.0f);
            producer->setScene(after);
            const auto t0 = std::chrono::steady_clock::now();
            uint32_t calls = 1;
            if (clears)
                volume.clearCache();
            else
                calls = gvexample::invalidateCsgEdit(volume, before, after, target->primitive, invalidation);
            invalidateMs += msSince(t0);
            invalidateCalls += calls;
            editedThisFrame = true;
        };
        scene.afterFrame = [&](gv::Volume&, int frame, const gv::FrameStats& s) {
            if (frame == 0) {
                firstBricks = s.bricksProduced;
                firstMs = s.totalMs;
                firstProduceMs = s.productionMs;
                firstRounds = s.rounds;
            } else if (editedThisFrame) {
                ++edits;
                editBricks += s.bricksProduced;
                editMs += s.totalMs;
                editProduceMs += s.productionMs;
                editRounds += s.rounds;
                if (options.headless)
                    std::printf("  edit %llu: %llu bricks re-produced (%.1f %% of the first frame's %llu), %u rounds, "
                                "%.1f ms (render %.1f, produce %.1f)\n",
                                (unsigned long long)edits, (unsigned long long)s.bricksProduced,
                                firstBricks ? 100.0 * double(s.bricksProduced) / double(firstBricks) : 0.0,
                                (unsigned long long)firstBricks, s.rounds, s.totalMs, s.renderMs, s.productionMs);
            }
        };
        scene.finish = [&](gv::Volume& volume) {
            const gv::ProducerTotals t = volume.producerTotals();
            const uint64_t answers = t.nodesEmpty + t.nodesConstant + t.nodesData;
            std::printf("gv-05-csg-scene: node oracle: %llu answers (%llu empty, %llu constant, %llu data: %.1f %% "
                        "empty or constant)\n",
                        (unsigned long long)answers, (unsigned long long)t.nodesEmpty, (unsigned long long)t.nodesConstant,
                        (unsigned long long)t.nodesData,
                        answers ? 100.0 * double(t.nodesEmpty + t.nodesConstant) / double(answers) : 0.0);
            std::printf("gv-05-csg-scene: bricks produced %llu: kept %llu, uniform (slot freed) %llu; resident now %u\n",
                        (unsigned long long)(t.bricksData + t.bricksUniform), (unsigned long long)t.bricksData,
                        (unsigned long long)t.bricksUniform, volume.cache().stats().slotsUsed);
            if (edits > 0 && options.mode != gv::RenderMode::Quality)
                std::printf("gv-05-csg-scene: %llu edits: %.1f bricks per frame (frames do not converge in this mode; "
                            "--mode quality compares edits with a full production)\n",
                            (unsigned long long)edits, double(editBricks) / double(edits));
            else if (edits > 0) {
                const double n = double(edits), perEdit = double(editBricks) / n;
                std::printf("gv-05-csg-scene: %llu edits (%s): per edit %.1f bricks, %.1f rounds, %.1f ms (%.1f producing, "
                            "%.2f in %s, %.1f calls); the first frame: %llu bricks, %u rounds, %.1f ms (%.1f producing); "
                            "bricks per edit %.1f %% of it\n",
                            (unsigned long long)edits, clears ? "clearCache" : "invalidate", perEdit,
                            double(editRounds) / n, editMs / n, editProduceMs / n, invalidateMs / n,
                            clears ? "clearCache" : "invalidateCsgEdit", double(invalidateCalls) / n,
                            (unsigned long long)firstBricks, firstRounds, firstMs, firstProduceMs,
                            firstBricks ? 100.0 * perEdit / double(firstBricks) : 0.0);
            }
        };
        return scene;
    });
}
