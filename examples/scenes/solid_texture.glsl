// A cached solid texture (examples/22-solid-texture; seed §8.3.1.1): marble, fractal Perlin noise
// through a sine, defined everywhere in tree space. Compiled three ways from this one text:
//   (default)             the GPU producer: each voxel stores the marble band-limited for a
//                         footprint of two of its voxels (what a fragment reading it asks)
//   SOLID_MESH + GLS_VERTEX_STAGE / fragment   a lit GL mesh whose fragments read the marble
//                         from the tree at their footprint (gv_query_region: two levels blended),
//                         asking for what is missing; with SOLID_DIRECT they evaluate the marble
//                         themselves instead (the reference, and what caching saves)
// Band limit: octave o (wavelength 1 / (frequency 2^o)) is weighted by
// clamp(wavelength / (2 footprint) - 1, 0, 1): in full above two footprints per wavelength,
// faded out at one, so the texture changes continuously with the footprint.
#include "gv/noise.glsl"

uniform float u_solid_frequency;   // octave 0 per tree unit
uniform int u_solid_octaves;       // at most
uniform float u_solid_veins;       // veins per tree unit along the stripe direction
uniform float u_solid_warp;        // how far the noise bends the veins (radians per unit fbm)
uniform float u_solid_domain_warp; // how far three more fbm sums displace the point first (tree units)
uniform vec3 u_solid_light_colour;
uniform vec3 u_solid_dark_colour;

float solid_fbm(vec3 p, float footprint) {
    float sum = 0.0, amplitude = 1.0, frequency = u_solid_frequency;
    for (int o = 0; o < u_solid_octaves; ++o) {
        float weight = clamp(1.0 / (frequency * 2.0 * footprint) - 1.0, 0.0, 1.0);
        if (weight <= 0.0) break;
        sum += weight * amplitude * gv_noise(p * frequency);
        frequency *= 2.0;
        amplitude *= 0.5;
    }
    return sum;
}

vec3 solid_marble(vec3 p, float footprint) {
    // Domain warping (noise displacing the point the noise is read at): four fbm sums per point,
    // the kind of cost a cache is for.
    vec3 q = p + u_solid_domain_warp * vec3(solid_fbm(p + vec3(3.1, 7.7, 1.3), footprint),
                                            solid_fbm(p + vec3(8.3, 2.8, 5.9), footprint),
                                            solid_fbm(p + vec3(4.6, 9.2, 6.4), footprint));
    float phase = u_solid_veins * 6.2831853 * (q.x + 0.6 * q.y + 0.3 * q.z) + u_solid_warp * solid_fbm(q, footprint);
    float vein = pow(0.5 + 0.5 * sin(phase), 3.0);
    return mix(u_solid_light_colour, u_solid_dark_colour, vein);
}

#if !defined(SOLID_MESH)
// The producer: the marble is everywhere, so every node is data (only those that fragments
// reach are ever produced).
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    channels[0] = vec4(solid_marble(p, 2.0 * voxelSize), 1.0);
    channels[1] = vec4(0.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}

#elif defined(GLS_VERTEX_STAGE)
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_clip_from_object;
uniform mat4 u_tree_from_object;     // where the texture is: the solid's coordinates of the mesh
uniform mat3 u_normal_from_object;   // world normals
out vec3 v_tree;
out vec3 v_normal;

void main() {
    v_tree = (u_tree_from_object * vec4(a_position, 1.0)).xyz;
    v_normal = u_normal_from_object * a_normal;
    gl_Position = u_clip_from_object * vec4(a_position, 1.0);
}

#else
#ifndef SOLID_DIRECT
#include "gv/gigavoxels.glsl"
#endif
in vec3 v_tree;
in vec3 v_normal;
uniform vec3 u_light_dir;   // world, unit, towards the light
uniform float u_ambient;
uniform int u_unlit;        // 1: the texture's colour alone (image comparisons)
layout(location = 0) out vec4 o_colour;

void main() {
    // The pixel's footprint on the surface, in tree units (derivatives first: uniform control flow).
    float footprint = max(max(length(dFdx(v_tree)), length(dFdy(v_tree))), 1e-7);
#ifdef SOLID_DIRECT
    vec3 colour = solid_marble(v_tree, footprint);
#else
    // Two voxels per footprint: the level whose voxels are half the footprint, which stores the
    // marble band-limited for the footprint itself.
    vec3 colour = gv_query_region(clamp(v_tree, vec3(0.0), vec3(1.0)), 0.5 * footprint, 0u, true).value.rgb;
#endif
    float lambert = max(dot(normalize(v_normal), u_light_dir), 0.0);
    o_colour = vec4(u_unlit != 0 ? colour : colour * (u_ambient + (1.0 - u_ambient) * lambert), 1.0);
}
#endif
