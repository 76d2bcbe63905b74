#include "particles.hpp"

#include "gl_scene.hpp"

#include <gv/error.hpp>

#include <cmath>
#include <random>
#include <string>

namespace gvexample {

namespace {

const char* kParticlesGlsl =
#include "particles.glsl.inc"
    ;


std::vector<Particle> startingParticles(const ParticleParams& p) {
    std::mt19937 rng(p.seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Particle> out(p.count);
    for (Particle& q : out) {
        const float a = 6.2831853f * u(rng), r = std::sqrt(glm::mix(p.emitterInner * p.emitterInner, p.emitter.w * p.emitter.w, u(rng)));
        q.position = glm::vec4(p.emitter.x + r * std::cos(a), p.emitter.y - p.startSpread * u(rng), p.emitter.z + r * std::sin(a), 0.0f);
        q.velocity = glm::vec4(0.0f);
    }
    return out;
}

}  // namespace

Particles::Particles(const gv::Volume& volume, const ParticleParams& params, const gv::gl::ShaderAssembler* assembler)
    : params_(params) {
    if (params.count == 0) throw gv::Error(gv::ErrorCode::BadArgument, "Particles: ParticleParams::count must be at least 1");
    const std::vector<Particle> start = startingParticles(params);
    buffer_ = gv::gl::Buffer({start.size() * sizeof(Particle), gv::gl::BufferMapping::None, false, start.data(), true, "particles"});
    const gv::gl::ShaderAssembler& a = assembler ? *assembler : defaultAssembler();
    gv::gl::Defines step = volume.glslDefines();
    step.emplace_back("PARTICLES_STEP", "1");
    step.emplace_back("PARTICLES_BINDING", std::to_string(kBinding));
    stepProgram_ = gv::gl::buildComputeProgram(a.assembleText("particles_step.comp", kParticlesGlsl, step));
    drawProgram_ = buildStages(a, "particles", kParticlesGlsl, {});
    glCreateVertexArrays(1, &vao_);
    glVertexArrayVertexBuffer(vao_, 0, buffer_.id(), 0, sizeof(Particle));
    for (GLuint attrib = 0; attrib < 2; ++attrib) {
        glEnableVertexArrayAttrib(vao_, attrib);
        glVertexArrayAttribFormat(vao_, attrib, 4, GL_FLOAT, GL_FALSE, attrib * sizeof(glm::vec4));
        glVertexArrayAttribBinding(vao_, attrib, 0);
    }
    glGenQueries(1, &timer_);
}

Particles::~Particles() {
    if (vao_) glDeleteVertexArrays(1, &vao_);
    if (timer_) glDeleteQueries(1, &timer_);
}

double Particles::step(float dt, uint32_t level, bool collide, bool timed) {
    stepProgram_.use();
    glUniform1ui(stepProgram_.uniform("u_count"), params_.count);
    glUniform1f(stepProgram_.uniform("u_dt"), dt);
    glUniform3fv(stepProgram_.uniform("u_gravity"), 1, &params_.gravity.x);
    glUniform1f(stepProgram_.uniform("u_restitution"), params_.restitution);
    glUniform1f(stepProgram_.uniform("u_friction"), params_.friction);
    glUniform1f(stepProgram_.uniform("u_level"), float(level));
    glUniform1f(stepProgram_.uniform("u_threshold"), params_.threshold);
    glUniform1ui(stepProgram_.uniform("u_collide"), collide ? 1u : 0u);
    glUniform1ui(stepProgram_.uniform("u_step"), steps_++);
    glUniform4fv(stepProgram_.uniform("u_emitter"), 1, &params_.emitter.x);
    glUniform1f(stepProgram_.uniform("u_emitter_inner"), params_.emitterInner);
    buffer_.bindBase(GL_SHADER_STORAGE_BUFFER, kBinding);
    if (timed) glBeginQuery(GL_TIME_ELAPSED, timer_);
    glDispatchCompute((params_.count + 63) / 64, 1, 1);
    if (timed) glEndQuery(GL_TIME_ELAPSED);
    // The next step and the point draw read what this one wrote.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    if (!timed) return 0.0;
    GLuint64 ns = 0;
    glGetQueryObjectui64v(timer_, GL_QUERY_RESULT, &ns);
    return double(ns) * 1e-6;
}

void Particles::draw(const glm::mat4& clipFromTree, float pointSize) const {
    drawProgram_.use();
    glUniformMatrix4fv(drawProgram_.uniform("u_clip_from_tree"), 1, GL_FALSE, &clipFromTree[0][0]);
    glUniform1f(drawProgram_.uniform("u_point_size"), pointSize);
    glEnable(GL_PROGRAM_POINT_SIZE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glBindVertexArray(vao_);
    glDrawArrays(GL_POINTS, 0, GLsizei(params_.count));
    glBindVertexArray(0);
    glDisable(GL_PROGRAM_POINT_SIZE);
}

std::vector<Particle> Particles::read() const {
    std::vector<Particle> out(params_.count);
    buffer_.download(0, out.size() * sizeof(Particle), out.data());
    return out;
}

ParticleStats Particles::stats() const {
    const std::vector<Particle> all = read();
    ParticleStats s;
    const double g = glm::length(params_.gravity);
    for (const Particle& q : all) {
        s.bounces += uint64_t(q.position.w);
        s.respawns += uint64_t(q.velocity.w);
        const double speed = glm::length(glm::vec3(q.velocity));
        s.meanSpeed += speed;
        s.meanEnergy += 0.5 * speed * speed + g * double(q.position.y);
        s.resting += speed < 0.02 && q.position.y > 0.05f;
    }
    s.meanSpeed /= double(all.size());
    s.meanEnergy /= double(all.size());
    return s;
}

} // namespace gvexample
