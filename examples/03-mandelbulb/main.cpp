// 03-mandelbulb: a fractal produced on the GPU from its distance estimate
// (docs/tutorials/03-mandelbulb.md).
//
// The producer (examples/scenes/mandelbulb.glsl) stores one RGBA8 channel: orbit-trap colour and
// an opacity that ramps from 1 on the surface to 0 one voxel outside. Its node oracle answers
// EMPTY wherever the distance estimate proves that no surface is near, so the space around the
// bulb costs one node word per region. Normals are not stored: the renderer takes central
// differences of the opacity (gv::NormalSource::Gradient) and adds a Blinn-Phong highlight.
// --zoom flies from the orbit towards a surface point found by sphere tracing the same estimate
// on the CPU, down to where rays ask for level 13 (voxels of 1/65536 of the bulb's box).
#include "harness.hpp"
#include "mandelbulb.hpp"
#include "scene_list.hpp"

#include <gv/error.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>

int main(int argc, char** argv) {
    gvexample::MandelbulbParams params;
    bool zoom = false;
    float specular = 0.3f;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--power", "P", "exponent of z -> z^P + c (default 8; 2-16)",
         [&](const std::string& v) {
             double d = 0.0;
             const std::string e = gvexample::parseNumber(v, 2.0, 16.0, d);
             params.power = float(d);
             return e;
         }},
        {"--safety", "F", "node oracle: EMPTY when DE > F * (half-diagonal + voxel) (default 1)",
         [&](const std::string& v) {
             double d = 0.0;
             const std::string e = gvexample::parseNumber(v, 0.01, 100.0, d);
             params.emptySafety = float(d);
             return e;
         }},
        {"--specular", "S", "Blinn-Phong highlight strength (default 0.3; shininess 32)",
         [&](const std::string& v) {
             double d = 0.0;
             const std::string e = gvexample::parseNumber(v, 0.0, 4.0, d);
             specular = float(d);
             return e;
         }},
        {"--zoom", "", "fly from the orbit to a surface point, down to level 13 (default 120 frames, progressive)",
         [&](const std::string&) {
             zoom = true;
             return std::string();
         }},
    };
    gvexample::ExampleOptions defaults;
    defaults.maxDepth = 14;  // 131072^3 virtual voxels
    gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "03-mandelbulb", "the Mandelbulb from its distance estimate, GPU producer, gradient normals", extras,
        defaults);
    if (zoom && options.frames == 0) options.frames = 120;
    // A fly-in is an animation: one render and one production round per frame, missing detail
    // drawn from coarser levels meanwhile (--mode quality converges every frame instead).
    if (zoom && !options.modeGiven) options.mode = gv::RenderMode::Progressive;

    auto producer = std::make_shared<gvexample::MandelbulbGpuProducer>(params);
    const uint32_t endLevel = std::min<uint32_t>(13u, options.maxDepth);
    std::unique_ptr<gvexample::ZoomPath> path;
    if (zoom) {
        try {
            path = std::make_unique<gvexample::ZoomPath>(
                gvexample::makeZoomPath(params, options.azimuth, options.elevation, options.distance,
                                        gvexample::defaultZoomAim(), options.height, endLevel));
        } catch (const gv::Error& e) {
            std::fprintf(stderr, "gv-03-mandelbulb: --zoom: %s\n", e.what());
            return 2;
        }
    }
    uint32_t deepest = 0;
    double totalMs = 0.0;

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = producer;
        scene.configure = [](gv::VolumeDesc& desc) {
            gvexample::configureMandelbulbTree(desc);
            // The harness sizes the node pool at 1/64 of the brick pool: one 64-byte tile per
            // brick slot with one RGBA8 channel (4000 bytes). The fly-in keeps more tiles than
            // that (the oracle leaves many nodes DATA whose brick comes out uniform: 24675 tiles
            // for 20970 bricks at 256^2), and a full node pool evicts whole subtrees: two per slot.
            desc.tree.nodePoolBytes = std::max(desc.tree.nodePoolBytes, desc.tree.brickPoolBytes / 32);
        };
        scene.parameters = {gvexample::mandelbulbPowerParameter(producer)};  // PageUp / PageDown in a window
        scene.start = [&](gv::Volume&) {
            std::printf("gv-03-mandelbulb: power %.2f, %d iterations, oracle safety %.2f, specular %.2f%s\n",
                        double(params.power), params.iterations, double(params.emptySafety), double(specular),
                        zoom ? ", zoom" : "");
            if (path)
                std::printf("gv-03-mandelbulb: zoom target (world) %.5f %.5f %.5f, distance %.4f -> %.6f\n",
                            double(path->target.x), double(path->target.y), double(path->target.z),
                            double(path->startDistance), double(path->endDistance));
        };
        scene.beforeFrame = [&](gv::Volume&, int frame, int frames, gv::Camera& camera, gv::RenderOptions& ro) {
            ro.specular = specular;
            ro.shininess = 32.0f;
            if (path) {
                const float s = frames > 1 ? float(frame) / float(frames - 1) : 1.0f;
                camera = path->camera(s, float(options.width) / float(options.height));
            }
        };
        scene.afterFrame = [&](gv::Volume& volume, int, const gv::FrameStats& s) {
            deepest = std::max(deepest, gvexample::deepestBrickLevel(volume));
            totalMs += s.totalMs;
        };
        scene.finish = [&](gv::Volume& volume) {
            const gv::ProducerTotals t = volume.producerTotals();
            const uint64_t answers = t.nodesEmpty + t.nodesConstant + t.nodesData;
            const double emptyShare = answers ? double(t.nodesEmpty) / double(answers) : 0.0;
            std::printf("gv-03-mandelbulb: node oracle: %llu answers, %.1f %% empty (%llu empty, %llu constant, "
                        "%llu data)\n",
                        (unsigned long long)answers, 100.0 * emptyShare, (unsigned long long)t.nodesEmpty,
                        (unsigned long long)t.nodesConstant, (unsigned long long)t.nodesData);
            std::printf("gv-03-mandelbulb: bricks produced %llu, kept %llu (%llu of them empty, kept for the parent's "
                        "blend), uniform (slot freed) %llu; resident now %u\n",
                        (unsigned long long)(t.bricksData + t.bricksUniform), (unsigned long long)t.bricksData,
                        (unsigned long long)t.bricksKeptEmpty, (unsigned long long)t.bricksUniform,
                        volume.cache().stats().slotsUsed);
            std::printf("gv-03-mandelbulb: deepest level with a brick %u (now %u), tree max depth %u; %.1f ms over all "
                        "frames\n",
                        deepest, gvexample::deepestBrickLevel(volume), volume.layout().desc.maxDepth, totalMs);
        };
        return scene;
    });
}
