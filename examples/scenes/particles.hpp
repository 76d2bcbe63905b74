// Particles that bounce off a GigaVoxels volume (examples/20-collision; the seed's collision demo,
// §8.3.1.2): a GL buffer of particles advanced by a compute pass that queries the tree
// (gv/query.glsl: the first hit along each step, the stored normal there), drawn as GL points
// from the same buffer. Tree space (the volume's unit cube, y up).
#pragma once

#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace gvexample {

struct ParticleParams {
    uint32_t count = 131072;
    glm::vec3 gravity{0.0f, -0.8f, 0.0f};   // tree units per s^2
    float restitution = 0.45f;              // normal speed kept by a bounce
    float friction = 0.15f;                 // tangential speed lost by a bounce
    float threshold = 0.25f;                // coverage that counts as the surface (the voxels' opacity)
    glm::vec4 emitter{0.5f, 0.96f, 0.5f, 0.40f};  // a ring: xz centre, height, outer radius
    float emitterInner = 0.16f;             // and inner radius (over the torus)
    float startSpread = 0.25f;              // the first particles start up to this far below the emitter (staggered)
    uint32_t seed = 1;
};

// One particle as the buffer holds it (std430, 32 bytes): the vertex layout of the point draw.
struct Particle {
    glm::vec4 position;  // xyz, w: bounces so far
    glm::vec4 velocity;  // xyz, w: respawns so far
};

struct ParticleStats {
    uint64_t bounces = 0, respawns = 0;
    double meanSpeed = 0.0;
    double meanEnergy = 0.0;    // per unit mass: |v|^2 / 2 + |g| y (tree units^2 / s^2)
    uint32_t resting = 0;       // slower than 0.02 tree units / s and above the floor: lying on the surface
};

class Particles {
public:
    static constexpr unsigned kBinding = 20;  // shader storage binding of the step (above the library's)

    // Compiles the step with the volume's defines. Needs the current GL context.
    Particles(const gv::Volume& volume, const ParticleParams& params, const gv::gl::ShaderAssembler* assembler = nullptr);
    ~Particles();
    Particles(const Particles&) = delete;
    Particles& operator=(const Particles&) = delete;

    // Advances every particle by dt seconds, colliding at tree level `level` (collide false: they
    // fall through, the control run). Call it between volume.beginFrame and endFrame so that what
    // the queries miss is produced. Returns the pass's GL_TIME_ELAPSED in ms (0 where the driver
    // reports none); waits for it only when `timed`.
    double step(float dt, uint32_t level, bool collide = true, bool timed = false);
    // GL points (depth-tested, depth written) into the bound framebuffer.
    void draw(const glm::mat4& clipFromTree, float pointSize) const;

    std::vector<Particle> read() const;
    ParticleStats stats() const;
    uint32_t count() const { return params_.count; }
    const ParticleParams& params() const { return params_; }

private:
    ParticleParams params_;
    gv::gl::Buffer buffer_;
    gv::gl::Program stepProgram_, drawProgram_;
    GLuint vao_ = 0, timer_ = 0;
    uint32_t steps_ = 0;
};

} // namespace gvexample
