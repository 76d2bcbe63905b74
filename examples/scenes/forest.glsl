// GPU producer of examples/09-instancing: two different objects in one tree, so that every
// instance of either shares one cache (node pool, brick pool, LRU). Each object lives in its
// own cell of tree space (gvexample::forestCell); instances draw a cell through a proxy box.
//
//   tree  cell [0, 0.5] x [0, 1] x [0, 0.5]: a tapered trunk and a crown of blended spheres
//         displaced by fbm (gv/noise.glsl)
//   rock  cell [0.5, 1] x [0, 0.5] x [0, 0.5]: a flattened ball displaced by fbm, cut flat
//         where it meets the ground
//
// Distances are in tree units, < 0 inside. The base shapes are 1-Lipschitz, so the node oracle
// bounds them over a box from its centre, and the noise by its amplitude bound.
#include "gv/noise.glsl"

uniform vec4 u_forest_noise;  // crown amplitude, crown frequency, rock amplitude, rock frequency
uniform int u_forest_octaves; // octaves of the finest level
uniform float u_forest_ramp;  // coverage = clamp(ramp - d / voxel, 0, 1)
uniform vec3 u_forest_inside; // colour of nodes wholly inside an object (never seen)

float forest_smin(float a, float b, float k) {
    float h = clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
    return mix(b, a, h) - k * h * (1.0 - h);
}

float forest_trunk(vec3 p) {
    vec3 q = p - vec3(0.25, 0.0, 0.25);
    float r = mix(0.032, 0.018, clamp(q.y / 0.6, 0.0, 1.0));
    vec2 w = vec2(length(q.xz) - r, abs(q.y - 0.3) - 0.29);
    return min(max(w.x, w.y), 0.0) + length(max(w, vec2(0.0)));
}

float forest_crown_base(vec3 p) {
    vec3 q = p - vec3(0.25, 0.0, 0.25);
    float d = length(q - vec3(0.0, 0.62, 0.0)) - 0.17;
    d = forest_smin(d, length(q - vec3(0.07, 0.50, 0.04)) - 0.12, 0.05);
    d = forest_smin(d, length(q - vec3(-0.07, 0.52, -0.05)) - 0.115, 0.05);
    return forest_smin(d, length(q - vec3(0.02, 0.78, -0.01)) - 0.11, 0.05);
}

float forest_rock_base(vec3 p) {
    vec3 q = p - vec3(0.75, 0.09, 0.25);
    float ball = (length(vec3(q.x, q.y * 1.35, q.z)) - 0.16) / 1.35;  // / 1.35 keeps it 1-Lipschitz
    return max(ball, 0.012 - p.y);
}

// Octaves a level with voxels of side `voxel` resolves at frequency f (wavelength >= 2 voxels).
int forest_octaves(float voxel, float f) {
    return clamp(int(floor(log2(1.0 / (2.0 * voxel * f)))) + 1, 0, u_forest_octaves);
}

struct ForestValue {
    float d;
    vec3 colour;  // straight
};

ForestValue forest_eval(vec3 p, float voxel) {
    float trunk = forest_trunk(p);
    float crown = forest_crown_base(p);
    int oc = forest_octaves(voxel, u_forest_noise.y);
    if (oc > 0) crown += u_forest_noise.x * gv_fbm(p * u_forest_noise.y, oc, 2.0, 0.5);
    float rock = forest_rock_base(p);
    int orr = forest_octaves(voxel, u_forest_noise.w);
    if (orr > 0) rock += u_forest_noise.z * gv_fbm(p * u_forest_noise.w + 17.0, orr, 2.0, 0.5);

    ForestValue v;
    v.d = min(trunk, min(crown, rock));
    if (v.d == crown) {
        v.colour = mix(vec3(0.12, 0.32, 0.08), vec3(0.36, 0.60, 0.16), 0.5 + 0.5 * gv_noise(p * 37.0));
    } else if (v.d == trunk) {
        v.colour = vec3(0.36, 0.24, 0.14) * (0.8 + 0.2 * gv_noise(p * vec3(60.0, 8.0, 60.0)));
    } else {
        v.colour = mix(vec3(0.46, 0.44, 0.41), vec3(0.38, 0.40, 0.30), smoothstep(0.1, 0.4, gv_noise(p * 20.0)));
    }
    return v;
}

uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = packUnorm4x8(vec4(u_forest_inside, 1.0));
    float voxel = boxSize / float(GV_BRICK_SIZE);
    vec3 c = boxMin + 0.5 * boxSize;
    float spread = length(vec3(0.5 * boxSize + voxel));  // the box grown by its border voxel
    float crownBound = u_forest_noise.x * gv_fbm_bound(u_forest_octaves, 0.5);
    float rockBound = u_forest_noise.z * gv_fbm_bound(u_forest_octaves, 0.5);
    float trunk = forest_trunk(c), crown = forest_crown_base(c), rock = forest_rock_base(c);
    float lo = min(trunk, min(crown - crownBound, rock - rockBound)) - spread;
    float hi = min(trunk, min(crown + crownBound, rock + rockBound)) + spread;
    // Coverage is 0 where d >= ramp * voxel and 1 where d <= (ramp - 1) * voxel at this level's
    // voxel side, and so at every finer one.
    if (lo >= u_forest_ramp * voxel) return GV_ANSWER_EMPTY;
    if (hi <= (u_forest_ramp - 1.0) * voxel) return GV_ANSWER_CONSTANT;
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    ForestValue v = forest_eval(p, voxelSize);
    float coverage = clamp(u_forest_ramp - v.d / voxelSize, 0.0, 1.0);
    channels[0] = vec4(v.colour * coverage, coverage);  // premultiplied
    channels[1] = channels[2] = channels[3] = vec4(0.0);
}
