// Particles that collide with a GigaVoxels volume (examples/20-collision, gvexample::Particles).
// PARTICLES_STEP: the compute pass that advances them, querying the tree (gv/query.glsl) for the
// first hit along each step's segment and the surface normal there; else the GL points that draw
// them (GLS_VERTEX_STAGE for the vertex shader). Tree space throughout (y up, the volume's
// unit cube); the buffer is the vertex buffer the points are drawn from.
struct Particle {
    vec4 position;  // xyz, w: bounces so far
    vec4 velocity;  // xyz, w: respawns so far
};

#ifdef PARTICLES_STEP
#include "gv/gigavoxels.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = PARTICLES_BINDING) buffer ParticleBuffer { Particle particles[]; };

uniform uint u_count;
uniform float u_dt;            // seconds
uniform vec3 u_gravity;        // tree units / s^2
uniform float u_restitution;   // normal speed kept by a bounce
uniform float u_friction;      // tangential speed lost by a bounce
uniform float u_level;         // the level the particles collide with
uniform float u_threshold;     // coverage that counts as the surface
uniform uint u_collide;        // 0: fall through (a control run)
uniform uint u_step;           // step number (respawn positions)
uniform vec4 u_emitter;        // xz centre, y height, w outer radius
uniform float u_emitter_inner; // inner radius

float particles_hash(uint x) {
    x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
    return float(x >> 8) * (1.0 / 16777216.0);
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) return;
    Particle q = particles[i];
    vec3 p = q.position.xyz, v = q.velocity.xyz;
    float voxel = 1.0 / (float(GV_BRICK_SIZE) * exp2(u_level));
    v += u_gravity * u_dt;
    vec3 next = p + v * u_dt;
    if (u_collide != 0u) {
        // Already inside (it passed where a coarser level stood in for the collision level, whose
        // finer surface then arrived around it): out, a coarse voxel a step, along the normal of
        // a level three coarser. Not the collision level's own: inside the solid a noisy field has
        // local minima, where its normal leads in circles; the coarser, smoother surface says which
        // way is out (and coarser still where that one has no brick: a constant region).
        GvQueryAnswer here = gv_query_occupancy(p, u_level, true);
        if (here.value.w >= u_threshold) {
            vec3 n = vec3(0.0);
            float l = max(u_level - 3.0, 0.0);
            for (; l >= 0.0 && dot(n, n) < 0.5; l -= 1.0) n = gv_query_occupancy(p, l, true).value.xyz;
            if (dot(n, n) >= 0.5) {
                p += n * (8.0 * voxel);
                v -= min(dot(v, n), 0.0) * n;
                next = p + v * u_dt;
            }
        }
        GvQueryAnswer hit = gv_query_first_hit(p, next, u_level, u_threshold, true);
        if (hit.value.w >= 0.0) {
            vec3 n = gv_query_occupancy(hit.value.xyz, u_level, true).value.xyz;
            if (dot(n, n) < 0.5) n = normalize(p - next);  // no normal stored there: back where it came from
            float vn = dot(v, n);
            vec3 tangential = v - vn * n;
            if (vn < 0.0) v = (1.0 - u_friction) * tangential - u_restitution * vn * n;
            next = hit.value.xyz + n * (0.5 * voxel);  // stop just outside the surface
            q.position.w += 1.0;
        }
    }
    p = next;
    if (p.y < 0.0 || any(lessThan(p.xz, vec2(0.0))) || any(greaterThan(p.xz, vec2(1.0)))) {
        // Left the volume: born again at the emitter, a ring above the volume's centre.
        uint seed = i * 3u + u_step * 0x9E3779B9u;
        float a = 6.2831853 * particles_hash(seed);
        float r = sqrt(mix(u_emitter_inner * u_emitter_inner, u_emitter.w * u_emitter.w, particles_hash(seed + 1u)));
        p = vec3(u_emitter.x + r * cos(a), u_emitter.y, u_emitter.z + r * sin(a));
        v = vec3(0.0);
        q.velocity.w += 1.0;
    }
    particles[i] = Particle(vec4(p, q.position.w), vec4(v, q.velocity.w));
}

#elif defined(GLS_VERTEX_STAGE)
layout(location = 0) in vec4 a_position;  // the particle buffer as a vertex buffer
layout(location = 1) in vec4 a_velocity;
uniform mat4 u_clip_from_tree;
uniform float u_point_size;
out vec3 v_colour;

void main() {
    gl_Position = u_clip_from_tree * vec4(a_position.xyz, 1.0);
    gl_PointSize = u_point_size;
    // Colour by speed: slow ones blue, fast ones white.
    float speed = clamp(length(a_velocity.xyz) * 1.5, 0.0, 1.0);
    v_colour = mix(vec3(0.25, 0.5, 1.0), vec3(1.0, 0.97, 0.9), speed);
}

#else
in vec3 v_colour;
layout(location = 0) out vec4 o_colour;
void main() { o_colour = vec4(v_colour, 1.0); }
#endif
