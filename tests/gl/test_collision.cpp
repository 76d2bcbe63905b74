// 20-collision's claim (examples/20-collision): particles advanced by tree queries bounce off the
// noise torus and never end up inside it by more than one voxel of the collision level, checked
// against the producer's own field evaluated on the CPU for every particle; the same particles
// without collision fall through it, so the check can fail.
#include "common/gl_fixture.hpp"
#include "harness.hpp"
#include "noise_torus.hpp"
#include "particles.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <memory>
#include <string>

namespace {

struct Run {
    gvexample::ParticleStats stats;
    float deepestVoxels = 0.0f;
    uint32_t deeperThanOneVoxel = 0;
    uint64_t bricks = 0;
};

Run rain(bool collide, int steps) {
    const uint32_t level = 6;
    gv::VolumeDesc d;
    d.tree.maxDepth = level;
    d.tree.brickPoolBytes = size_t(192) << 20;
    d.tree.nodePoolBytes = size_t(4) << 20;
    d.workerThreads = 2;
    const gvexample::NoiseTorusParams torus;
    gv::Volume volume(d, std::make_shared<gvexample::NoiseTorusGpuProducer>(torus));
    gvexample::ParticleParams pp;
    pp.count = 100000;
    gvexample::Particles particles(volume, pp);
    const gv::Camera camera = gvexample::orbitCamera(30.0f, 32.0f, 3.0f, 1.0f);
    Run run;
    for (int i = 0; i < steps; ++i) {
        volume.beginFrame(camera, 64, 64);
        particles.step(1.0f / 60.0f, level, collide);
        run.bricks += volume.endFrame().bricksProduced;
    }
    run.stats = particles.stats();
    const float voxel = 1.0f / (8.0f * float(1u << level));
    const int octaves = gvexample::noiseTorusOctavesAt(torus, voxel);
    for (const gvexample::Particle& q : particles.read()) {
        const float depth = gvexample::noiseTorusField(torus, glm::vec3(q.position), octaves) / voxel;
        run.deepestVoxels = std::max(run.deepestVoxels, depth);
        run.deeperThanOneVoxel += depth > 1.0f;
    }
    MESSAGE(std::string(collide ? "colliding" : "falling through") << ", " << steps << " steps: " << run.stats.bounces << " bounces, "
                                                        << run.stats.respawns << " respawns, " << run.stats.resting
                                                        << " resting, mean energy " << run.stats.meanEnergy << "; "
                                                        << run.bricks << " bricks; deepest " << run.deepestVoxels
                                                        << " voxels, " << run.deeperThanOneVoxel << " deeper than one");
    return run;
}

}  // namespace

TEST_CASE("collision: particles bounce off the noise torus and none is inside it by more than a voxel") {
    GV_REQUIRE_CONTEXT();
    const Run colliding = rain(true, 150);
    CHECK(colliding.deeperThanOneVoxel == 0);
    CHECK(colliding.deepestVoxels <= 1.0f);
    CHECK(colliding.stats.bounces > 50000);  // most of the rain over the ring met it
    CHECK(colliding.stats.resting > 0);      // and some came to rest on it
    CHECK(colliding.bricks > 0);             // produced because the queries asked

    // The control: the same rain without collision passes through the solid.
    const Run falling = rain(false, 40);
    CHECK(falling.stats.bounces == 0);
    CHECK(falling.deeperThanOneVoxel > 1000);
    CHECK(falling.bricks == 0);              // nothing asked, nothing produced
}
