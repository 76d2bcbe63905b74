// GPU producer of the density ball; C++ twin: densityBallDensity in density_ball.cpp.
#include "gv/noise.glsl"

uniform vec3 u_db_centre;
uniform float u_db_radius;
uniform float u_db_noise;
uniform float u_db_frequency;
uniform int u_db_octaves;

float db_density(vec3 p) {
    float d = 1.0 - length(p - u_db_centre) / u_db_radius;
    if (u_db_noise > 0.0) d += u_db_noise * gv_fbm(p * u_db_frequency, u_db_octaves, 2.0, 0.5);
    return clamp(d, 0.0, 1.0);
}

// Density can be > 0 only within radius * (1 + noise * fbm bound) of the centre. Nothing is
// constant (the density changes everywhere inside), so the oracle answers EMPTY or DATA.
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    float voxel = boxSize / float(GV_BRICK_SIZE);
    vec3 nearest = clamp(u_db_centre, boxMin - voxel, boxMin + boxSize + voxel);
    float reach = u_db_radius * (1.0 + u_db_noise * gv_fbm_bound(u_db_octaves, 0.5));
    return length(nearest - u_db_centre) > reach ? GV_ANSWER_EMPTY : GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    channels[0] = vec4(db_density(p));
    channels[1] = channels[2] = channels[3] = vec4(0.0);
}
