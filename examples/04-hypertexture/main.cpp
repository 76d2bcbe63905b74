// 04-hypertexture: a sphere with Perlin noise on it (glsl/gv/noise.glsl), five ways of sharing the
// work between the producer and the renderer (docs/tutorials/04-hypertexture.md):
//   --variant density   sphere x fbm, a semi-transparent cloud-like ball
//   --variant skin      D = R - |p - c| + s * fbm: noise displaces the surface (Perlin & Hoffert);
//                       the node oracle knows only the noise's full amplitude bound
//   --variant lazy      same image; the oracle bounds the noise over each node box, so the empty
//                       and solid parts of the skin cost no brick
//   --variant inherit   same field; each level adds its octave to the sum its parent stored
//   --variant dynamic   the producer stores the plain sphere; a renderer hook adds the noise, so
//                       --animate moves the noise every frame without producing a brick
// Band limit everywhere: a level keeps the octaves whose wavelength is at least 2 of its voxels.
#include "harness.hpp"
#include "hypertexture_variants.hpp"
#include "scene_list.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

int main(int argc, char** argv) {
    using gvexample::HyperVariant;
    gvexample::HyperParams params;
    HyperVariant variant = HyperVariant::Skin;
    bool animate = false;
    float speed = 0.05f;  // --animate: noise-space offset per frame
    float specular = 0.25f;
    std::string variantList;
    for (const std::string& n : gvexample::hyperVariantNames()) variantList += (variantList.empty() ? "" : "|") + n;
    const auto number = gvexample::numberInto;  // the harness's float option parser
    const std::vector<gvexample::ExtraOption> extras = {
        {"--variant", "NAME", variantList + " (default skin)",
         [&](const std::string& v) {
             return gvexample::parseHyperVariant(v, variant) ? std::string() : v + ": use one of " + variantList;
         }},
        {"--amplitude", "S", "skin thickness: displacement scale of the fbm (density: rim width) (default 0.1)",
         number(params.amplitude, 0.001, 0.2)},
        {"--frequency", "F", "octave 0 per tree unit (default 3)", number(params.frequency, 0.25, 64.0)},
        {"--octaves", "O", "octaves of the finest level (default 6; 1-12)",
         [&](const std::string& v) {
             double d = 0.0;
             const std::string e = gvexample::parseWholeNumber(v, 1.0, 12.0, d);
             params.octaves = int(d);
             return e;
         }},
        {"--gain", "G", "amplitude ratio of successive octaves (default 0.5)", number(params.gain, 0.1, 0.9)},
        {"--radius", "R", "sphere radius in tree units (default 0.3)", number(params.radius, 0.05, 0.45)},
        {"--lazy-depth", "L", "lazy oracle: bisect a box the interval bound leaves open up to L times (default 4; 0-5, 0: interval only)",
         [&](const std::string& v) {
             double d = 0.0;
             const std::string e = gvexample::parseNumber(v, 0.0, 5.0, d);
             params.lazyDepth = int(d);
             return e;
         }},
        {"--inherit-band", "W", "inherit: keep the sum within W voxels (in D) of the soft edge (default 0; -1: everywhere)",
         number(params.inheritBand, -1.0, 1e6)},
        {"--count-sums", "", "inherit: count inherited and fresh sums (one atomic each; slower)",
         [&](const std::string&) {
             params.countSums = true;
             return std::string();
         }},
        {"--normals", "stored|gradient", "skin, lazy, inherit: normals from the producer (default) or the renderer",
         [&](const std::string& v) {
             if (v != "stored" && v != "gradient") return v + ": use stored or gradient";
             params.storedNormals = v == "stored";
             return std::string();
         }},
        {"--specular", "S", "Blinn-Phong highlight strength (default 0.25; shininess 32)", number(specular, 0.0, 4.0)},
        {"--animate", "", "move the noise every frame (dynamic: in the renderer; others: clear the cache and produce again)",
         [&](const std::string&) {
             animate = true;
             return std::string();
         }},
        {"--speed", "V", "--animate: noise-space offset per frame (default 0.05)", number(speed, 0.0, 10.0)},
    };
    gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "04-hypertexture", "procedural hypertextures on gv_fbm: density, skin, lazy, inherit, dynamic", extras);
    if (animate && options.frames == 0 && options.headless) options.frames = 30;

    params.maxAmplitude = params.amplitude;
    auto live = std::make_shared<gvexample::HyperParams>(params);  // the hook's uniforms
    // Made in the scene, so it (and the GL buffer of inherit's counters) goes before the context.
    gvexample::HyperProducer* producer = nullptr;
    const char* name = gvexample::hyperVariantName(variant);
    double renderMs = 0.0, productionMs = 0.0, totalMs = 0.0;
    uint64_t rounds = 0, subdivisions = 0;
    uint64_t lastFrameBricks = 0;

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        auto made = std::make_shared<gvexample::HyperProducer>(variant, params);
        producer = made.get();
        scene.producer = made;
        scene.configure = [&](gv::VolumeDesc& desc) { gvexample::configureHyperTree(desc, variant, live); };
        scene.parameters = gvexample::hyperParameters(made, live, variant);  // PageUp / PageDown in a window
        scene.start = [&](gv::Volume&) {
            std::printf("gv-04-hypertexture: variant %s, radius %.3f, amplitude %.3f, frequency %.2f, %d octaves "
                        "(gain %.2f, lacunarity %.1f)%s\n",
                        name, double(params.radius), double(params.amplitude), double(params.frequency), params.octaves,
                        double(params.gain), double(params.lacunarity), animate ? ", animated" : "");
        };
        scene.beforeFrame = [&](gv::Volume& volume, int frame, int, gv::Camera&, gv::RenderOptions& ro) {
            ro.specular = specular;
            ro.shininess = 32.0f;
            if (!animate || frame == 0) return;
            gvexample::HyperParams p = producer->params();
            p.offset = glm::vec3(1.0f, 0.4f, 0.7f) * (speed * float(frame));
            if (variant == HyperVariant::Dynamic) {
                *live = p;  // read by the hook's uniform setter before the render
            } else {
                producer->setParams(p);
                volume.clearCache();  // bricks hold the old noise
            }
        };
        scene.afterFrame = [&](gv::Volume&, int, const gv::FrameStats& s) {
            renderMs += s.renderMs;
            productionMs += s.productionMs;
            totalMs += s.totalMs;
            rounds += s.rounds;
            subdivisions += s.subdivisions;
            lastFrameBricks = s.bricksProduced;
        };
        scene.finish = [&](gv::Volume& volume) {
            const gv::ProducerTotals t = volume.producerTotals();
            std::printf("gv-04-hypertexture: node oracle: %llu empty, %llu constant, %llu data\n",
                        (unsigned long long)t.nodesEmpty, (unsigned long long)t.nodesConstant,
                        (unsigned long long)t.nodesData);
            std::printf("gv-04-hypertexture: bricks produced %llu, kept %llu, found uniform %llu; resident now %u "
                        "(%zu bytes each)\n",
                        (unsigned long long)(t.bricksData + t.bricksUniform), (unsigned long long)t.bricksData,
                        (unsigned long long)t.bricksUniform, volume.cache().stats().slotsUsed,
                        volume.layout().bytesPerBrick());
            if (variant == HyperVariant::Inherit) {
                const auto c = producer->inheritCounts();
                std::printf("gv-04-hypertexture: inherit: %llu bricks with their parent's brick resident, %llu without\n",
                            (unsigned long long)c.inherited, (unsigned long long)c.afresh);
                if (params.countSums)
                    std::printf("gv-04-hypertexture: inherit: sums (voxels and normal taps): %llu added octaves to the "
                                "parent's, %llu computed every octave (%.1f %% inherited)\n",
                                (unsigned long long)c.voxelsInherited, (unsigned long long)c.voxelsAfresh,
                                100.0 * double(c.voxelsInherited) / double(std::max<uint64_t>(1, c.voxelsInherited + c.voxelsAfresh)));
            }
            std::printf("gv-04-hypertexture: %llu rounds, %llu subdivisions, %llu bricks in the last frame; %.1f ms "
                        "(render %.1f, production %.1f) over all frames\n",
                        (unsigned long long)rounds, (unsigned long long)subdivisions,
                        (unsigned long long)lastFrameBricks, totalMs, renderMs, productionMs);
        };
        return scene;
    });
}
