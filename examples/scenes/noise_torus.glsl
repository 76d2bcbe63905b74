// GPU producer of the noise torus (examples/20-collision, the seed's collision demo): a ring in
// the tree's xz plane whose surface is displaced by fractal Perlin noise. C++ twin of the field:
// noiseTorusField in noise_torus.cpp (the particles' check evaluates it on the CPU).
//
//   D(p) = tube - |(|p.xz - c.xz| - ring, p.y - c.y)| + amplitude * fbm(p * frequency)   (> 0 inside)
//
// Coverage is a one-voxel ramp, clamp(D / voxel - 0.25): what the sphere does. Normals are the
// field's, -grad D by tetrahedral differences (stored in channel 1). Band limit: a level uses the
// octaves whose wavelength is at least two of its voxels, so coarse levels are the smooth torus.
#include "gv/noise.glsl"

uniform vec3 u_torus_centre;
uniform float u_torus_ring;
uniform float u_torus_tube;
uniform float u_torus_amplitude;
uniform float u_torus_frequency;
uniform int u_torus_octaves;
uniform vec3 u_torus_colour;

int torus_octaves_at(float voxelSize) {
    int n = 0;
    float wavelength = 1.0 / u_torus_frequency;
    while (n < u_torus_octaves && wavelength >= 2.0 * voxelSize) {
        ++n;
        wavelength *= 0.5;
    }
    return n;
}

float torus_distance(vec3 p) {
    vec3 q = p - u_torus_centre;
    return length(vec2(length(q.xz) - u_torus_ring, q.y));
}

float torus_field(vec3 p, int octaves) {
    return u_torus_tube - torus_distance(p) + u_torus_amplitude * gv_fbm(p * u_torus_frequency, octaves, 2.0, 0.5);
}

uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    float voxel = boxSize / float(GV_BRICK_SIZE);
    // D over the box grown by the brick border, for this level and every finer one (which add
    // octaves): the torus term is 1-Lipschitz, the noise bounded by all the octaves' amplitudes.
    float reach = 0.5 * sqrt(3.0) * (boxSize + 2.0 * voxel);
    float d = u_torus_tube - torus_distance(boxMin + 0.5 * boxSize);
    float noise = abs(u_torus_amplitude) * gv_fbm_bound(u_torus_octaves, 0.5);
    constantValue = 0u;
    if (d + reach + noise <= 0.25 * voxel) return GV_ANSWER_EMPTY;  // coverage 0 everywhere
    if (d - reach - noise >= 1.25 * voxel) {                         // coverage 1 everywhere
        constantValue = packUnorm4x8(vec4(u_torus_colour, 1.0));
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    int octaves = torus_octaves_at(voxelSize);
    float d = torus_field(p, octaves);
    float coverage = clamp(d / voxelSize - 0.25, 0.0, 1.0);
    vec3 normal = vec3(0.0, 1.0, 0.0);
    if (coverage > 0.0 || d > -2.0 * voxelSize) {
        // Tetrahedral differences of D at half a voxel: the outward normal is -grad D.
        float h = 0.5 * voxelSize;
        const vec3 k0 = vec3(1, -1, -1), k1 = vec3(-1, -1, 1), k2 = vec3(-1, 1, -1), k3 = vec3(1, 1, 1);
        vec3 g = k0 * torus_field(p + h * k0, octaves) + k1 * torus_field(p + h * k1, octaves) +
                 k2 * torus_field(p + h * k2, octaves) + k3 * torus_field(p + h * k3, octaves);
        if (dot(g, g) > 0.0) normal = -normalize(g);
    }
    channels[0] = vec4(u_torus_colour * coverage, coverage);  // premultiplied
    channels[1] = vec4(normal * 0.5 + 0.5, 1.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}
