// GigaSpace: the pools, frame block and feedback of a gv::Space, whose node and brick types are
// the user's (docs/adding-a-node-or-brick-type.md). The node pool, usage stamps, requests and
// request stamps are those of voxel trees (gv/layout.glsl, "Data layout"); the brick pool is one
// array of words, GV_SPACE_BRICK_WORDS per slot, whatever type the slot holds (the node's data
// word says: GV_SPACE_TYPE_SHIFT).
//
// Defines (gv::Space::glslDefines): GV_SPACE_BRANCHING, GV_SPACE_NODES_PER_TILE,
// GV_SPACE_TILE_COUNT, GV_SPACE_BRICK_COUNT, GV_SPACE_BRICK_WORDS.
#ifndef GV_SPACE_GLSL
#define GV_SPACE_GLSL

#include "gv/layout.glsl"

#if !defined(GV_SPACE_BRANCHING) || !defined(GV_SPACE_BRICK_WORDS)
#error "gv/space/space.glsl needs gv::Space::glslDefines() (GV_SPACE_BRANCHING, GV_SPACE_BRICK_WORDS, ...)"
#endif

layout(std430, binding = GV_BINDING_NODES) buffer GvNodes { uvec2 gv_nodes[]; };
layout(std430, binding = GV_BINDING_USAGE) buffer GvUsage { uint gv_usage[]; };
layout(std430, binding = GV_BINDING_REQUESTS) buffer GvRequests { uint gv_requests[]; };
layout(std430, binding = GV_BINDING_REQUEST_STAMPS) buffer GvRequestStamps { uint gv_request_stamps[]; };
layout(std430, binding = GV_BINDING_BRICKS) buffer GvSpaceBricks { uint gv_space_bricks[]; };

#define GV_FRAME_FIELD(type, glslName, cppName) type glslName;
#define GV_FRAME_ARRAY(type, glslName, cppName, count) type glslName[count];
layout(std140, binding = GV_BINDING_FRAME_UBO) uniform GvSpaceFrame {
#include "gv/space/frame_fields.glsl"
};
#undef GV_FRAME_FIELD
#undef GV_FRAME_ARRAY

// Public: the first word of brick slot `slot` in gv_space_bricks.
uint gv_space_brick_base(uint slot) { return slot * GV_SPACE_BRICK_WORDS; }

// Public: a brick word read as a float (producers store floats with floatBitsToUint).
float gv_space_brick_float(uint word) { return uintBitsToFloat(gv_space_bricks[word]); }

// Public: stamps the tile holding `node` / the brick slot as used this frame.
void gv_space_touch_tile(uint node) {
    if ((gv_space_flags & GV_FRAME_FLAG_NO_FEEDBACK) != 0u) return;
    uint tile = node / GV_SPACE_NODES_PER_TILE;
    if (gv_usage[tile] != gv_space_frame) gv_usage[tile] = gv_space_frame;
}
void gv_space_touch_brick(uint slot) {
    if ((gv_space_flags & GV_FRAME_FLAG_NO_FEEDBACK) != 0u) return;
    if (gv_usage[GV_SPACE_TILE_COUNT + slot] != gv_space_frame) gv_usage[GV_SPACE_TILE_COUNT + slot] = gv_space_frame;
}

// Public: asks the cache for a subdivision or a brick of `node` (once per node and kind a frame).
void gv_space_request(uint node, uint kind, float distance) {
    if ((gv_space_flags & GV_FRAME_FLAG_NO_FEEDBACK) != 0u) return;
    if (atomicExchange(gv_request_stamps[2u * node + kind], gv_space_frame) == gv_space_frame) return;
    uint i = atomicAdd(gv_requests[0], 1u);
    if (i < gv_space_request_capacity) {  // beyond: counted as overflowed by the CPU
        uint at = GV_REQUEST_HEADER_WORDS + i * GV_REQUEST_ENTRY_WORDS;
        gv_requests[at] = node | (kind << GV_REQUEST_KIND_SHIFT);
        gv_requests[at + 1u] = floatBitsToUint(distance);
    }
}

// A ray of the renderer, handed to the node type's gv_space_march.
struct GvSpaceRay {
    dvec3 origin;       // space coordinates
    vec3 dir;           // unit
    double tMin, tMax;  // range to march
    float coneSlope;    // cone diameter per unit t
};

// What a brick type's marcher gets: the ray in the node's own frame, where the node's box is
// [0,1]^3. Computed from double-precision space coordinates, so a node 3^-24 wide is as exact
// for its marcher as the root is: local(t) = origin + (t - tEnter) * dir.
// Node types with boxes of their own (a BVH's, not cubes) map the box to [0,1]^3 axis by axis.
// Bricks whose data is in space coordinates (triangles, shared by neighbouring leaves' edges
// exactly) use spaceOrigin and spaceDir instead: the same ray parameter t, in floats.
struct GvBrickRay {
    vec3 origin;        // node-local position at t = tEnter
    vec3 dir;           // node-local change per unit t (the space direction divided by the side)
    float tEnter;       // space ray parameters (distance from the eye): report hits in [tEnter, tExit]
    float tExit;
    float nodeSize;     // the node's side in space units (a normal or a length back to space)
    vec3 spaceOrigin;   // the eye, space coordinates (floats: exact enough at shallow levels)
    vec3 spaceDir;      // the unit ray direction, space coordinates
    uint node;
    uint level;
};

// What a marcher reports, in space terms: the nearest opaque hit in [tEnter, tExit], and what
// translucent matter in front of it adds (front to back, premultiplied). A marcher of
// translucent matter composites its samples into `accum` and returns false, so the ray goes on;
// once accum.a reaches GV_SPACE_OPAQUE it sets t (where that happened) and returns true.
struct GvSpaceHit {
    float t;            // ray parameter of the hit, -1 = none yet
    vec3 color;         // straight colour, lit by the renderer with `normal`
    vec3 normal;        // unit, space coordinates
    uint id;            // the brick type's own name for what was hit (a sphere, a triangle, a voxel)
    uint level;         // level of the node whose brick was hit
    vec4 accum;         // translucent matter in front of the hit: premultiplied colour, opacity
};

// Accumulated opacity beyond which the rest of a ray cannot show.
const float GV_SPACE_OPAQUE = 0.995;

// Public: a hit that is none yet (t = -1, nothing accumulated).
GvSpaceHit gv_space_no_hit() { return GvSpaceHit(-1.0, vec3(0.0), vec3(0.0), 0u, 0u, vec4(0.0)); }

// Public: composites a sample of straight colour `rgb` and opacity `alpha` behind what `hit`
// has accumulated; true once the ray is opaque.
bool gv_space_accumulate(inout GvSpaceHit hit, vec3 rgb, float alpha) {
    hit.accum += (1.0 - hit.accum.a) * vec4(rgb * alpha, alpha);
    return hit.accum.a >= GV_SPACE_OPAQUE;
}

#endif // GV_SPACE_GLSL
