// Spheres in bricks (19-sphere-ray-tracing): millions of spheres, one at most per cell of a
// u_grid^3 grid, inside a torus; each wholly inside its cell, so each lies in exactly one leaf
// node (2^3 cells) and the leaf's brick holds at most 8. The CPU mirror of gv_field_sphere
// (sphere_field.cpp) gives the tests their brute-force reference.
uniform uint u_grid;          // cells per axis, a power of two
uniform uint u_leaf_level;    // log2(u_grid) - 1: leaves of 2^3 cells
uniform float u_probability;  // share of the torus's cells holding a sphere

#include "gv/hash.glsl"  // gv_hash, which the CPU mirror shares (gv/hash.hpp)

float gv_field_torus(vec3 p) {
    vec2 q = vec2(length(p.xz - vec2(0.5)) - 0.3, p.y - 0.5);
    return length(q) - 0.13;
}

// Whether cell c holds a sphere, and its centre, radius (space units) and colour.
bool gv_field_sphere(uvec3 c, out vec3 centre, out float radius, out uint color) {
    float cell = 1.0 / float(u_grid);
    vec3 cellMin = vec3(c) * cell;
    centre = cellMin + 0.5 * cell;
    radius = 0.0;
    color = 0u;
    if (gv_field_torus(centre) > 0.0) return false;
    uint h = gv_hash(c.x + u_grid * (c.y + u_grid * c.z));
    if (float(h & 0xFFFFu) >= u_probability * 65536.0) return false;
    radius = cell * (0.22 + 0.25 * float((h >> 16) & 0xFFu) / 255.0);
    uint j = gv_hash(h);
    vec3 jitter = vec3(float(j & 0x3FFu), float((j >> 10) & 0x3FFu), float((j >> 20) & 0x3FFu)) / 511.5 - 1.0;
    centre += jitter * (0.5 * cell - radius);
    uint k = gv_hash(j);
    color = 0xFF000000u | (0x60u + (k & 0x9Fu)) | ((0x60u + ((k >> 8) & 0x9Fu)) << 8) | ((0x60u + ((k >> 16) & 0x9Fu)) << 16);
    return true;
}

uint gv_space_produce_node(vec3 boxMin, float boxSize, uint level) {
    if (gv_field_torus(boxMin + 0.5 * boxSize) > 0.8661 * boxSize + 1.0 / float(u_grid)) return GV_ANSWER_EMPTY;
    if (level < u_leaf_level) return GV_ANSWER_DATA | GV_SPACE_ANSWER_NO_BRICK;
    uvec3 first = uvec3(round(boxMin * float(u_grid)));
    for (uint i = 0u; i < 8u; ++i) {
        vec3 c;
        float r;
        uint color;
        if (gv_field_sphere(first + uvec3(i & 1u, (i >> 1) & 1u, i >> 2), c, r, color))
            return GV_ANSWER_DATA | GV_ANSWER_TERMINAL_FLAG;  // brick type 0: spheres
    }
    return GV_ANSWER_EMPTY;
}

void gv_space_produce_brick(vec3 boxMin, float boxSize, uint level, uint type, uint base) {
    uvec3 first = uvec3(round(boxMin * float(u_grid)));
    uint count = 0u;
    for (uint i = 0u; i < 8u; ++i) {
        uvec3 cell = first + uvec3(i & 1u, (i >> 1) & 1u, i >> 2);
        vec3 c;
        float r;
        uint color;
        if (!gv_field_sphere(cell, c, r, color)) continue;
        uint at = base + 1u + count * 6u;
        vec3 local = (c - boxMin) / boxSize;
        gv_space_bricks[at] = floatBitsToUint(local.x);
        gv_space_bricks[at + 1u] = floatBitsToUint(local.y);
        gv_space_bricks[at + 2u] = floatBitsToUint(local.z);
        gv_space_bricks[at + 3u] = floatBitsToUint(r / boxSize);
        gv_space_bricks[at + 4u] = color;
        gv_space_bricks[at + 5u] = cell.x + u_grid * (cell.y + u_grid * cell.z);
        ++count;
    }
    gv_space_bricks[base] = count;
}
