// gv::MeshProducer's GLSL (src/gv/mesh_producer.hpp explains the oracle and the voxels): the
// gv_produce_node / gv_produce_voxel of a scene of mesh instances in the buffer at
// GV_BINDING_MESH (gv/mesh/mesh_layout.glsl).
//
// The C++ side prepends   #define GV_MESH_SDF 1   for MeshVoxelization::SignedDistance.
layout(std430, binding = GV_BINDING_MESH) buffer GvMeshScene { uint gv_mesh_words[]; };
#include "gv/mesh/mesh_query.glsl"

uniform float u_mesh_ramp_offset;    // coverage = clamp((rampOffset - sd / voxel) / rampWidth, 0, 1)
uniform float u_mesh_ramp_width;     // (SDF: the hook's, which makes the coverage)
uniform float u_mesh_winding_beta;
uniform int u_mesh_exact_rule;       // MeshProducerDesc::exactEmptyRule
uniform float u_mesh_surface_reach;  // SDF: tree distance the render hook may move the surface
uniform float u_mesh_sdf_band;       // SDF: R, the hook decodes d = stored + R (gv_produce_voxel)

// Reaches in voxels of the node, set from gv::MeshProducer's constants (src/gv/mesh_producer.hpp
// says why each is what it is): the band within which a voxel's nearest surface gives it
// distance, colour and normal; the oracle's reach for DATA from the node's own voxels; and for
// EMPTY, from the parent's voxels that samples inside the node read.
uniform float u_mesh_band_voxels;
uniform float u_mesh_data_reach_voxels;
uniform float u_mesh_empty_reach_voxels;
#define GV_MESH_BAND_VOXELS u_mesh_band_voxels
#define GV_MESH_DATA_REACH_VOXELS u_mesh_data_reach_voxels
#define GV_MESH_EMPTY_REACH_VOXELS u_mesh_empty_reach_voxels

uint gv_mesh_instance_(uint i) { return GV_MESH_SCENE_HEADER_WORDS + i * GV_MESH_INSTANCE_WORDS; }
uint gv_mesh_instance_count_() { return gv_mesh_words[GV_MESH_SCENE_INSTANCE_COUNT]; }

vec3 gv_mesh_to_local_(uint inst, vec3 p) {
    uint m = inst + GV_MESH_INSTANCE_TREE_TO_MESH;
    vec4 q = vec4(p, 1.0);
    return vec3(dot(vec4(gv_mesh_float_(m), gv_mesh_float_(m + 1u), gv_mesh_float_(m + 2u), gv_mesh_float_(m + 3u)), q),
                dot(vec4(gv_mesh_float_(m + 4u), gv_mesh_float_(m + 5u), gv_mesh_float_(m + 6u), gv_mesh_float_(m + 7u)), q),
                dot(vec4(gv_mesh_float_(m + 8u), gv_mesh_float_(m + 9u), gv_mesh_float_(m + 10u), gv_mesh_float_(m + 11u)), q));
}

// A mesh-space normal to tree space: the tree -> mesh linear part is R^T / s, so its transpose
// times n is R n / s; normalised, R n.
vec3 gv_mesh_normal_to_tree_(uint inst, vec3 n) {
    uint m = inst + GV_MESH_INSTANCE_TREE_TO_MESH;
    mat3 treeToMesh = mat3(gv_mesh_float_(m), gv_mesh_float_(m + 4u), gv_mesh_float_(m + 8u),
                           gv_mesh_float_(m + 1u), gv_mesh_float_(m + 5u), gv_mesh_float_(m + 9u),
                           gv_mesh_float_(m + 2u), gv_mesh_float_(m + 6u), gv_mesh_float_(m + 10u));
    return normalize(transpose(treeToMesh) * n);
}

// Squared tree distance from the box (lo, hi) to instance's tree-space box.
float gv_mesh_instance_box_gap_sq_(uint inst, vec3 lo, vec3 hi) {
    vec3 bmin = gv_mesh_vec3_(inst + GV_MESH_INSTANCE_BOX_MIN), bmax = gv_mesh_vec3_(inst + GV_MESH_INSTANCE_BOX_MAX);
    vec3 gap = max(max(bmin - hi, lo - bmax), vec3(0.0));
    return dot(gap, gap);
}

bool gv_mesh_instance_inside_(uint inst, vec3 p) {
    if (gv_mesh_instance_box_gap_sq_(inst, p, p) > 0.0) return false;
    return gv_mesh_winding_number(gv_mesh_words[inst + GV_MESH_INSTANCE_MESH], gv_mesh_to_local_(inst, p), u_mesh_winding_beta) >= 0.5;
}

// Whether some triangle of instance comes within `distance` (tree) of the tree box: tested in
// mesh space on the box around the transformed corners (conservative under rotation).
bool gv_mesh_instance_near_box_(uint inst, vec3 lo, vec3 hi, float distance) {
    if (gv_mesh_instance_box_gap_sq_(inst, lo, hi) > distance * distance) return false;
    vec3 localMin = vec3(1e30), localMax = vec3(-1e30);
    for (int k = 0; k < 8; ++k) {
        vec3 corner = vec3((k & 1) != 0 ? hi.x : lo.x, (k & 2) != 0 ? hi.y : lo.y, (k & 4) != 0 ? hi.z : lo.z);
        vec3 l = gv_mesh_to_local_(inst, corner);
        localMin = min(localMin, l);
        localMax = max(localMax, l);
    }
    float scale = gv_mesh_float_(inst + GV_MESH_INSTANCE_SCALE);
    return gv_mesh_any_within(gv_mesh_words[inst + GV_MESH_INSTANCE_MESH], localMin, localMax, distance / scale);
}

void gv_mesh_count_(uint level, uint answer) {
    atomicAdd(gv_mesh_words[GV_MESH_SCENE_COUNTERS + 3u * min(level, GV_MESH_COUNTER_LEVELS - 1u) + answer], 1u);
}

vec4 gv_mesh_interior_colour_(uint inst) {
    uint c = inst + GV_MESH_INSTANCE_INTERIOR_COLOR;
    return vec4(gv_mesh_float_(c), gv_mesh_float_(c + 1u), gv_mesh_float_(c + 2u), gv_mesh_float_(c + 3u));
}

// The band within which a voxel's nearest surface gives it distance, colour and normal (tree
// units): GV_MESH_BAND_VOXELS of the level, and for SDF the hook's reach beyond them.
float gv_mesh_band_(float voxelSize) {
#ifdef GV_MESH_SDF
    return GV_MESH_BAND_VOXELS * voxelSize + u_mesh_surface_reach;
#else
    return GV_MESH_BAND_VOXELS * voxelSize;
#endif
}

// SDF: the stored value of a voxel at signed distance sd (tree units, negative inside) of a level
// whose band is `band`: the distance offset by R, sd - R (the hook decodes d = stored + R),
// saturated at the band inside, where interior voxels and constant nodes hold -band - R;
// 0 (the empty word) outside beyond `zero`, where no sample the hook can show reads it.
float gv_mesh_sdf_stored_(float sd, float band, float zero) {
    return sd >= zero ? 0.0 : max(sd, -band) - u_mesh_sdf_band;
}

uint gv_mesh_interior_word_(uint inst, float voxelSize) {
#ifdef GV_MESH_SDF
    float band = gv_mesh_band_(voxelSize);
    return packHalf2x16(vec2(gv_mesh_sdf_stored_(-band, band, 0.0), 0.0)) & 0xFFFFu;
#else
    return packUnorm4x8(vec4(gv_mesh_interior_colour_(inst).rgb, 1.0));
#endif
}

// Extra tree distance every test keeps, for the SDF hook's moved surface and its stored band.
float gv_mesh_extra_reach_() {
#ifdef GV_MESH_SDF
    return u_mesh_surface_reach + u_mesh_sdf_band;
#else
    return 0.0;
#endif
}

// The distance (tree units) within which an outside voxel of this size stores something in
// channel 0 (gv_produce_voxel): coverage that packs to a non-zero alpha, at least half an 8-bit
// step, where sd <= (rampOffset - rampWidth / 510) voxels; SDF: the reach of the stored distances.
float gv_mesh_stored_reach_(float voxelSize) {
#ifdef GV_MESH_SDF
    return min(1.7321 * voxelSize + u_mesh_surface_reach, gv_mesh_band_(voxelSize));
#else
    return max(u_mesh_ramp_offset - u_mesh_ramp_width * (0.5 / 255.0), 0.0) * voxelSize;
#endif
}

// The distance (tree units) from p to the nearest surface of any instance, searched no farther
// than `bound` (beyond: GV_MESH_FAR); the voxel function's own arithmetic.
float gv_mesh_point_distance_(vec3 p, float bound) {
    uint count = gv_mesh_instance_count_();
    float best = GV_MESH_FAR;
    for (uint i = 0u; i < count; ++i) {
        uint inst = gv_mesh_instance_(i);
        float limit = min(bound, best);
        if (gv_mesh_instance_box_gap_sq_(inst, p, p) <= limit * limit) {
            float scale = gv_mesh_float_(inst + GV_MESH_INSTANCE_SCALE);
            GvMeshClosest c = gv_mesh_closest(gv_mesh_words[inst + GV_MESH_INSTANCE_MESH], gv_mesh_to_local_(inst, p), limit / scale);
            if (c.distance < GV_MESH_FAR) best = min(best, c.distance * scale);
        }
    }
    return best;
}

// The empty rule's voxels of one brick, evaluated without filling it: the voxels of the brick of
// (gridMin, gridSize) whose centres lie within `window` (per axis, open) of the box (lo, hi), as
// gv_voxel_holds_ picks them (gv/empty_rule.glsl). Every surface is known to lie farther than
// `clear` from the box (Euclidean: gv_mesh_instance_near_box_ finds every triangle that near)
// and the box's centre to be outside every instance. The box grown by a ball of `clear` is convex
// and crossed by no surface, so it is outside. A centre at distance `offset` from the box is
// outside and stores something only within `reach` of a surface: `clear - offset` bounds its
// distance from below (the triangle inequality), which skips most centres; the others take one
// bounded search. A centre beyond the grown box is outside too when no surface is within
// `offset - clear` of it (that ball meets the grown box); were one nearer, its side would not be
// known, and it counts as storing. True when some voxel may store something.
bool gv_mesh_rule_voxels_store_(vec3 gridMin, float gridSize, vec3 lo, vec3 hi, float window, float reach, float clear) {
    float voxel = gridSize / float(GV_BRICK_SIZE);
    bool stores = false;
    for (uint i = 0u; i < GV_BRICK_VOXELS && !stores; ++i) {
        uvec3 v = uvec3(i % GV_BRICK_SIDE, (i / GV_BRICK_SIDE) % GV_BRICK_SIDE, i / (GV_BRICK_SIDE * GV_BRICK_SIDE));
        vec3 p = gridMin + (vec3(v) - float(GV_BRICK_BORDER) + 0.5) * voxel;
        vec3 outside = max(max(lo - p, p - hi), vec3(0.0));
        if (all(lessThan(outside, vec3(window)))) {
            vec3 depth = min(p - lo, hi - p);
            float offset = any(greaterThan(outside, vec3(0.0))) ? length(outside) : -min(min(depth.x, depth.y), depth.z);
            if (clear - offset <= reach) {
                float unknownSide = offset - clear;  // a surface this near could put the centre inside
                float d = gv_mesh_point_distance_(p, max(reach, unknownSide));
                stores = d <= reach || d <= unknownSide;
            }
        }
    }
    return stores;
}

// Whether the node's brick or the parent's voxels near it store something (the empty rule's
// question, docs/architecture.md "Constant and empty nodes"), for a node whose centre is outside
// every instance and whose box no surface comes within `clear` of.
bool gv_mesh_rule_needs_data_(vec3 boxMin, float boxSize, float clear) {
    float voxel = boxSize / float(GV_BRICK_SIZE);
    vec3 lo = boxMin, hi = boxMin + boxSize;
    float ownReach = gv_mesh_stored_reach_(voxel);
    float parentSize = boxSize * float(GV_BRANCHING);
    vec3 parentMin = floor(boxMin / parentSize + 1e-3) * parentSize;  // as produce_brick.comp finds it
    float parentVoxel = parentSize / float(GV_BRICK_SIZE);
    float parentReach = gv_mesh_stored_reach_(parentVoxel);
    // The parent's centres first: fewer, and each sees farther.
    if (gv_mesh_rule_voxels_store_(parentMin, parentSize, lo, hi, parentVoxel, parentReach, clear)) return true;
    // In an octree of even bricks the node's box lies on the parent's voxel boundaries: each of its
    // centres is sqrt(3)/2 voxel from a parent centre the rule reads, so a surface within
    // ownReach of it is within ownReach + 0.87 voxel of that one, which stores something when
    // that is within parentReach (sharpened coverage: 1.86 against 1.99 voxels). None of those
    // did: neither does the node's brick, whose 1000 centres need no search.
    bool ownFollowsParent = GV_BRANCHING == 2u && (GV_BRICK_SIZE % 2u) == 0u && ownReach + 0.8661 * voxel <= parentReach;
    return !ownFollowsParent && gv_mesh_rule_voxels_store_(boxMin, boxSize, lo, hi, 1e30, ownReach, clear);
}

uint gv_mesh_answer_(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    float voxel = boxSize / float(GV_BRICK_SIZE);
    vec3 lo = boxMin, hi = boxMin + boxSize;
    float extra = gv_mesh_extra_reach_();
    float dataReach = GV_MESH_DATA_REACH_VOXELS * voxel + extra;
    float emptyReach = GV_MESH_EMPTY_REACH_VOXELS * voxel + extra;
    constantValue = 0u;
    uint count = gv_mesh_instance_count_();
    // 1. The instances' boxes: most of space is rejected here, before any triangle.
    bool anyBox = false;
    for (uint i = 0u; i < count; ++i) anyBox = anyBox || gv_mesh_instance_box_gap_sq_(gv_mesh_instance_(i), lo, hi) <= emptyReach * emptyReach;
    if (!anyBox) return GV_ANSWER_EMPTY;
    // The node's voxel centres (border included) lie within half a voxel of the box along each
    // axis, a voxel apart: where they store something within `ownReach` of a surface, their balls
    // of that radius cover the box grown by `covered` along each axis (a corner of the grid's cube
    // is the last point covered), so a triangle meeting that box (what gv_mesh_instance_near_box_
    // finds true) surely makes the brick store something, and when none is found no surface
    // comes within `covered` of the box.
    // Without such a cover (a ramp starting within sqrt(3)/2 voxel of the surface) the exact rule
    // below is not used: the reaches alone decide, and may give data whose brick turns out empty.
    float ownReach = gv_mesh_stored_reach_(voxel);
    float covered = u_mesh_exact_rule != 0 && ownReach >= 0.8661 * voxel ? 0.5 * voxel + ownReach * 0.57735 : 0.0;
    // 2. The surface within reach of the node's own voxels: data, unless the rule's voxels all
    //    turn out to store nothing (then the brick would be found empty: answered EMPTY now).
    bool near = false;
    for (uint i = 0u; i < count && !near; ++i) near = gv_mesh_instance_near_box_(gv_mesh_instance_(i), lo, hi, dataReach);
    vec3 centre = boxMin + 0.5 * boxSize;
    if (near) {
        if (covered <= 0.0) return GV_ANSWER_DATA;
        for (uint i = 0u; i < count; ++i)
            if (gv_mesh_instance_near_box_(gv_mesh_instance_(i), lo, hi, covered)) return GV_ANSWER_DATA;
        for (uint i = 0u; i < count; ++i)
            if (gv_mesh_instance_inside_(gv_mesh_instance_(i), centre)) return GV_ANSWER_DATA;  // inside voxels store the colour
        return gv_mesh_rule_needs_data_(boxMin, boxSize, covered) ? GV_ANSWER_DATA : GV_ANSWER_EMPTY;
    }
    // 3. Far from every surface: inside or outside for the whole node (no surface crossed).
    for (uint i = 0u; i < count; ++i) {
        uint inst = gv_mesh_instance_(i);
        if (gv_mesh_instance_inside_(inst, centre)) {
            constantValue = gv_mesh_interior_word_(inst, voxel);
            return GV_ANSWER_CONSTANT;
        }
    }
    // 4. Outside: empty only where the parent's voxels near the node see no surface either.
    near = false;
    for (uint i = 0u; i < count && !near; ++i) near = gv_mesh_instance_near_box_(gv_mesh_instance_(i), lo, hi, emptyReach);
    if (!near) return GV_ANSWER_EMPTY;
    if (covered <= 0.0) return GV_ANSWER_DATA;
    return gv_mesh_rule_needs_data_(boxMin, boxSize, dataReach) ? GV_ANSWER_DATA : GV_ANSWER_EMPTY;
}

uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    uint answer = gv_mesh_answer_(boxMin, boxSize, level, constantValue);
    gv_mesh_count_(level, answer);
    return answer;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    float band = gv_mesh_band_(voxelSize);
    uint count = gv_mesh_instance_count_();
    // The union's signed distance: the least over the instances, each signed from its nearest
    // point (gv_mesh_inside_by_nearest: a winding number only on a hole's rim), so one nearest
    // point search per instance decides distance, side, colour and normal.
    GvMeshClosest nearest;
    nearest.distance = GV_MESH_FAR;
    float sdBest = GV_MESH_FAR;
    uint nearestInstance = 0u;
    for (uint i = 0u; i < count; ++i) {
        uint inst = gv_mesh_instance_(i);
        float gap2 = gv_mesh_instance_box_gap_sq_(inst, p, p);
        // Outside an instance's box p is outside it, at least the gap away: it cannot beat a
        // nearer surface, and beyond the band it only says "outside", which the default says.
        if (gap2 > 0.0 && (gap2 > band * band || sdBest <= 0.0 || gap2 >= sdBest * sdBest)) continue;
        float scale = gv_mesh_float_(inst + GV_MESH_INSTANCE_SCALE);
        uint mesh = gv_mesh_words[inst + GV_MESH_INSTANCE_MESH];
        vec3 local = gv_mesh_to_local_(inst, p);
        // Inside the box the side is needed whatever the distance: search without bound there.
        float search = gap2 > 0.0 ? min(band, sdBest) : GV_MESH_FAR;
        GvMeshClosest c = gv_mesh_closest(mesh, local, search / scale);
        if (!(c.distance < GV_MESH_FAR)) continue;
        bool insideThis = gv_mesh_inside_by_nearest(mesh, local, c, u_mesh_winding_beta);
        c.distance *= scale;
        float sd = insideThis ? -c.distance : c.distance;
        if (sd < sdBest) {
            sdBest = sd;
            nearest = c;
            nearestInstance = inst;
        }
    }
    bool inside = sdBest < 0.0;
    int insideInstance = inside ? int(nearestInstance) : -1;
    channels[0] = vec4(0.0);
    channels[1] = vec4(0.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
    bool near = nearest.distance <= band;
    vec4 colour = vec4(0.0);
    vec3 normal = vec3(0.0);
    float sd;
    if (near) {
        uint mesh = gv_mesh_words[nearestInstance + GV_MESH_INSTANCE_MESH];
        sd = inside ? -nearest.distance : nearest.distance;
        colour = gv_mesh_vertex_color(mesh, nearest);
        // Vertex normals when the mesh has them; else the distance field's gradient, continuous
        // across edges where the nearest face (and its normal) switches from voxel to voxel.
        bool vertexNormals = (gv_mesh_words[mesh + GV_MESH_HEADER_FLAGS] & GV_MESH_FLAG_NORMALS) != 0u;
        vec3 away = gv_mesh_to_local_(nearestInstance, p) - nearest.point;  // mesh space, as the nearest point
        if (!vertexNormals && nearest.distance > 1e-3 * voxelSize)
            normal = gv_mesh_normal_to_tree_(nearestInstance, inside ? -away : away);
        else
            normal = gv_mesh_normal_to_tree_(nearestInstance, gv_mesh_surface_normal(mesh, nearest));
    } else {
        sd = inside ? -band : band;
        // Inside beyond the band: the surface's colour as deep as no constant node lies (their
        // voxels, border included, are farther than the oracle's DATA reach less half a voxel
        // diagonal; the nearest point is known, the search inside a box being unbounded), the
        // mean beyond, as constant nodes hold it. Samples of partial coverage blend voxels a
        // voxel or more deeper, fully covered, so the mean took a visible share of the colour
        // (the torus at rampOffset 0.1: 0.93 / 255 with this).
        float colourReach = (GV_MESH_DATA_REACH_VOXELS - 0.8661) * voxelSize + gv_mesh_extra_reach_();
        if (inside)
            colour = nearest.distance < colourReach
                         ? gv_mesh_vertex_color(gv_mesh_words[nearestInstance + GV_MESH_INSTANCE_MESH], nearest)
                         : gv_mesh_interior_colour_(uint(insideInstance));
    }
    // Samples the renderer shows have coverage > 0: sd < rampOffset voxels (for SDF the hook's
    // ramp, which starts at most at the surface moved by the hook's reach); their trilinear taps
    // lie within sqrt(3) voxels of them, and the level blend reads the parent's, whose ramp starts
    // 2 rampOffset of these voxels out. Beyond that an outside voxel is read by no such sample: it
    // stores nothing (zeros, so that bricks and nodes wholly there stay empty). Within it the
    // normal is stored outside the surface too: trilinear samples at the surface blend both
    // sides, and a zero word there decodes as (-1, -1, -1) (ring-shaped shading bands).
#ifdef GV_MESH_SDF
    float reached = min(1.7321 * voxelSize + u_mesh_surface_reach, band);
    bool read = near && sd < reached;
    channels[0] = vec4(inside || read ? gv_mesh_sdf_stored_(sd, band, reached) : 0.0);
    if (read) channels[1] = vec4(normal * 0.5 + 0.5, 1.0);
    channels[2] = inside || read ? vec4(colour.rgb, 1.0) : vec4(0.0);
#else
    float reached = (max(u_mesh_ramp_offset, 2.0 * u_mesh_ramp_offset) + 1.7321) * voxelSize;
    float coverage = near ? clamp((u_mesh_ramp_offset - sd / voxelSize) / u_mesh_ramp_width, 0.0, 1.0) : (inside ? 1.0 : 0.0);
    channels[0] = vec4(colour.rgb * coverage, coverage);  // premultiplied
    if (near && sd < reached) channels[1] = vec4(normal * 0.5 + 0.5, 1.0);
#endif
}
