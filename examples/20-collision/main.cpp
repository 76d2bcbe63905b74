// 20-collision: particles raining on a noise torus and bouncing off it (seed §8.3.1.2, collision
// detection; docs/tutorials/20-collision.md). The torus is a GPU producer (fractal Perlin noise on
// a ring, examples/scenes/noise_torus.*); the particles are a GL buffer advanced by a compute pass
// that asks the GigaVoxels tree where each step's segment first meets the surface and what the
// stored normal is there (gv/query.glsl), and drawn from the same buffer as GL points, depth-tested
// against the voxels. Queries feed the cache like rays: data is produced only where particles go,
// at the level they collide with, and until it arrives a coarser level answers.
//
// At the end the example checks every particle against the producer's own field evaluated on the
// CPU: none may be inside the solid by more than one voxel of the collision level (exit status 3
// if one is).
#include "gl_scene.hpp"
#include "harness.hpp"
#include "noise_torus.hpp"
#include "particles.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

namespace {

// How deep particles are inside the torus, in voxels of the collision level, by the producer's
// own field at that level's octaves: the largest depth and how many are deeper than one voxel.
struct Penetration {
    float deepestVoxels = 0.0f;
    uint32_t deeperThanOneVoxel = 0;
};

Penetration checkPenetration(const gvexample::Particles& particles, const gvexample::NoiseTorusParams& torus, uint32_t level,
                             uint32_t brickSize) {
    const float voxel = 1.0f / (float(brickSize) * float(1u << level));
    const int octaves = gvexample::noiseTorusOctavesAt(torus, voxel);
    Penetration p;
    for (const gvexample::Particle& q : particles.read()) {
        const float depth = gvexample::noiseTorusField(torus, glm::vec3(q.position), octaves) / voxel;
        p.deepestVoxels = std::max(p.deepestVoxels, depth);
        p.deeperThanOneVoxel += depth > 1.0f;
    }
    return p;
}

}  // namespace

int main(int argc, char** argv) {
    gvexample::ParticleParams particleParams;
    gvexample::NoiseTorusParams torus;
    float dt = 1.0f / 60.0f;
    double warmupSteps = 240, stepsPerFrame = 1, count = particleParams.count, pointSize = 1.0;
    bool collide = true;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--particles", "N", "particles (default 131072)",
         [&](const std::string& v) { return gvexample::parseWholeNumber(v, 1, 16777216, count); }},
        {"--warmup-steps", "S", "simulation steps before the first frame is drawn (default 240: four seconds)",
         [&](const std::string& v) { return gvexample::parseWholeNumber(v, 0, 100000, warmupSteps); }},
        {"--steps-per-frame", "S", "simulation steps per drawn frame (default 1)",
         [&](const std::string& v) { return gvexample::parseWholeNumber(v, 0, 1000, stepsPerFrame); }},
        {"--dt", "SECONDS", "simulated time per step (default 1/60)", gvexample::numberInto(dt, 1e-4, 0.1)},
        {"--amplitude", "A", "noise displacement of the torus surface, tree units (default 0.035)",
         gvexample::numberInto(torus.amplitude, 0.0, 0.08)},
        {"--point-size", "PIXELS", "size of the drawn points (default 1)",
         [&](const std::string& v) { return gvexample::parseNumber(v, 1, 16, pointSize); }},
        {"--no-collide", "", "the particles fall through the torus (a control run: the check then fails, exit status 3)",
         [&](const std::string&) {
             collide = false;
             return std::string();
         }},
    };
    gvexample::ExampleOptions defaults;
    defaults.maxDepth = 6;        // the collision level too: voxels of 1/512 of the tree
    defaults.elevation = 32.0f;
    defaults.distance = 3.0f;
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "20-collision", "particles bouncing off a noise torus through GigaVoxels queries", extras, defaults);
    particleParams.count = uint32_t(count);

    std::unique_ptr<gvexample::Particles> particles;
    std::unique_ptr<gvexample::SceneRenderer> renderer;
    std::unique_ptr<gvexample::Framebuffer> framebuffer;
    std::unique_ptr<gv::RenderTarget> target;
    const uint32_t level = options.maxDepth;
    uint64_t steps = 0;
    double stepGpuMs = 0.0;
    uint64_t stepBricks = 0;
    bool checkFailed = false;

    // One simulation step in a frame of its own: what the particles' queries miss is produced by
    // its endFrame (after the step: the next step finds it).
    const auto simulate = [&](gv::Volume& volume, const gv::Camera& camera, uint64_t n) {
        for (uint64_t i = 0; i < n; ++i) {
            volume.beginFrame(camera, options.width, options.height);
            const bool timed = (steps + 1) % 60 == 0;
            const double ms = particles->step(dt, level, collide, timed);
            if (timed) stepGpuMs = ms;
            const gv::FrameStats s = volume.endFrame();
            stepBricks += s.bricksProduced;
            ++steps;
        }
    };
    const auto report = [&](const char* when) {
        const gvexample::ParticleStats s = particles->stats();
        std::printf("gv-20-collision: %s: step %llu (%.2f s simulated), %llu bounces, %llu respawns, %u resting, "
                    "mean speed %.3f, mean energy %.4f; bricks for the particles %llu; last timed step %.3f ms GPU\n",
                    when, static_cast<unsigned long long>(steps), double(steps) * double(dt),
                    static_cast<unsigned long long>(s.bounces), static_cast<unsigned long long>(s.respawns), s.resting,
                    s.meanSpeed, s.meanEnergy, static_cast<unsigned long long>(stepBricks), stepGpuMs);
    };

    const int status = gvexample::runExample(options, [&] {
        gvexample::Scene scene;
        scene.producer = std::make_shared<gvexample::NoiseTorusGpuProducer>(torus);
        scene.start = [&](gv::Volume& volume) {
            particles = std::make_unique<gvexample::Particles>(volume, particleParams);
            renderer = std::make_unique<gvexample::SceneRenderer>();
            framebuffer = std::make_unique<gvexample::Framebuffer>(options.width, options.height);
            target = std::make_unique<gv::RenderTarget>(options.width, options.height);
            std::printf("gv-20-collision: %u particles, collision level %u, %s\n", particles->count(), level,
                        collide ? "colliding" : "not colliding (--no-collide)");
        };
        scene.draw = [&](gv::Volume& volume, gv::Camera& camera, const gv::RenderOptions& ro, const gvexample::DrawInfo& info,
                         gv::FrameStats& stats) -> const gv::gl::Texture& {
            simulate(volume, camera, info.frame == 0 ? uint64_t(warmupSteps) : uint64_t(stepsPerFrame));
            if (info.frame == 0 || info.frame % 120 == 0) report(info.frame == 0 ? "first frame" : "frame");
            gvexample::accumulate(stats, volume.renderFrame(camera, *target, ro));
            framebuffer->bind();
            framebuffer->clear(glm::vec4(0.08f, 0.09f, 0.11f, 1.0f));
            renderer->composite(*target, gvexample::Composite::DepthTested);
            particles->draw(gvexample::clipFromWorld(camera) * camera.model, float(pointSize));
            return framebuffer->color();
        };
        scene.finish = [&](gv::Volume& volume) {
            report("end");
            const Penetration p = checkPenetration(*particles, torus, level, volume.layout().desc.brickSize);
            std::printf("gv-20-collision: check against the producer's field on the CPU: deepest particle %.2f voxels "
                        "inside the solid, %u deeper than one voxel (%s)\n",
                        double(p.deepestVoxels), p.deeperThanOneVoxel, p.deeperThanOneVoxel == 0 ? "pass" : "FAIL");
            checkFailed = p.deeperThanOneVoxel != 0;
        };
        return scene;
    });
    return status == 0 && checkFailed ? 3 : status;  // 3: a particle ended inside the torus
}
