// Spatial queries on the tree (the seed's "querying the structure"): values at a point and a
// level, region averages, occupancy with a normal, and the first hit along a segment. Each goes
// through the same lazy cache as a ray: with `ask`, what a query misses is requested (seen by
// the next Volume::endFrame) and until it arrives the deepest loaded ancestor answers, flagged
// as not exact. Included by gv/gigavoxels.glsl; gv/query.comp runs batches of them for
// gv::Volume::query. Tree space throughout: the unit cube, level 0 = the root's voxels.
#ifndef GV_QUERY_GLSL
#define GV_QUERY_GLSL

#include "gv/camera.glsl"

// One answer. `value`: what the query returns (see each function). `level`: the level it was
// read at (the deepest loaded brick's, or the node's for empty and constant regions). `exact`:
// every node and brick the query needed at the level asked for was there; false means coarser
// data stood in (the answer of a cache that has not caught up yet).
struct GvQueryAnswer {
    vec4 value;
    uint level;
    bool exact;
};

// Internal: channel 0's scalar as the renderer reads it for gradients and occupancy (RGBA8: the
// opacity; scalar formats: the value).
float gv_query_scalar_(vec4 v) { return GV_CHANNEL0_FORMAT == GV_FORMAT_RGBA8 ? v.a : v.r; }

// Internal: the level a query asks for, clamped to the tree.
uint gv_query_level_(float level) { return uint(clamp(level, 0.0, float(gv_max_depth))); }

// Internal: whether descent d, made towards `target`, found everything it needed there: no child
// tile missing above the target, and a data node's own brick loaded. Empty and constant nodes
// are exact wherever the descent ends: their whole box has that value.
bool gv_query_exact_(GvDescent d, uint target) {
    bool leaf = (d.words.x & (GV_NODE_CONSTANT_BIT | GV_NODE_TERMINAL_BIT)) != 0u;
    bool stoppedShort = d.level < target && !leaf;
    bool data = (d.words.x & GV_NODE_CONSTANT_BIT) == 0u && (d.words.x & GV_NODE_HAS_DATA_BIT) != 0u;
    return !stoppedShort && !(data && (d.slot == 0u || d.slotLevel != d.level));
}

// Internal: the value of `channel` at p from descent d: a constant node's value (channel 0), 0 in
// empty nodes (the renderer crosses them without a sample), else the deepest loaded brick.
vec4 gv_query_sample_(GvDescent d, uint channel, vec3 p) {
    if ((d.words.x & GV_NODE_CONSTANT_BIT) != 0u) return channel == 0u ? gv_constant_value(d.words.y) : vec4(0.0);
    if ((d.words.x & GV_NODE_HAS_DATA_BIT) == 0u || d.slot == 0u) return vec4(0.0);
    return gv_sample_brick(channel, d.slot, gv_brick_coord(p, d.slotMin, d.slotSize));
}

uint gv_query_answer_level_(GvDescent d) {
    return (d.words.x & GV_NODE_HAS_DATA_BIT) != 0u && d.slot != 0u ? d.slotLevel : d.level;
}

// Public: `channel`'s stored value (trilinear, as the renderer's samples read it) at tree-space
// point p and `level` (an integer level: 0 the root's voxels). Outside the unit cube: 0, exact.
GvQueryAnswer gv_query_value(vec3 p, float level, uint channel, bool ask) {
    gv_note_ray_();  // a query counts as a ray of the frame (FrameStats::raysMade, raysOutsideFrame)
    GvQueryAnswer a = GvQueryAnswer(vec4(0.0), 0u, true);
    if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) return a;
    uint target = gv_query_level_(level);
    GvDescent d = gv_descend(p, target, 0.0, ask);
    a.value = gv_query_sample_(d, channel, p);
    a.level = gv_query_answer_level_(d);
    a.exact = gv_query_exact_(d, target);
    return a;
}

// Public: `channel` averaged over the cube of side `size` around `centre`: the levels whose voxels
// are that wide, blended linearly between the two around it (a mip-map read: a level's voxel is
// its children's average for the library's producers). Sizes above the root's voxel read level 0.
GvQueryAnswer gv_query_region(vec3 centre, float size, uint channel, bool ask) {
    gv_note_ray_();  // a query counts as a ray of the frame (FrameStats::raysMade, raysOutsideFrame)
    GvQueryAnswer a = GvQueryAnswer(vec4(0.0), 0u, true);
    if (any(lessThan(centre, vec3(0.0))) || any(greaterThan(centre, vec3(1.0)))) return a;
    float lod = clamp(log2(1.0 / (float(GV_BRICK_SIZE) * max(size, 1e-7))) / log2(float(GV_BRANCHING)), 0.0,
                      float(gv_max_depth));
    uint fine = uint(ceil(lod));
    float fineWeight = fine == 0u ? 1.0 : lod - float(fine - 1u);
    GvDescent d = gv_descend(centre, fine, 0.0, ask);
    a.value = gv_query_sample_(d, channel, centre);
    a.level = gv_query_answer_level_(d);
    a.exact = gv_query_exact_(d, fine);
    if (fineWeight < 1.0) {
        GvDescent c = gv_descend(centre, fine - 1u, 0.0, ask);
        a.value = mix(gv_query_sample_(c, channel, centre), a.value, fineWeight);
        a.exact = a.exact && gv_query_exact_(c, fine - 1u);
    }
    return a;
}

// Internal: the unit normal at p from descent d: channel 1 where the tree stores normals, else
// the gradient of channel 0's scalar (GV_GRADIENT_SIGN), 0 where there is no brick.
vec3 gv_query_normal_(GvDescent d, vec3 p) {
    if ((d.words.x & GV_NODE_CONSTANT_BIT) != 0u || (d.words.x & GV_NODE_HAS_DATA_BIT) == 0u || d.slot == 0u)
        return vec3(0.0);
    vec3 u = gv_brick_coord(p, d.slotMin, d.slotSize);
    if (GV_NORMALS == GV_NORMALS_STORED) {
        vec3 n = gv_sample_brick(GV_CHANNEL_COUNT >= 2u ? 1u : 0u, d.slot, u).xyz * 2.0 - 1.0;
        float len = length(n);
        return len > 1e-6 ? n / len : vec3(0.0);
    }
    return gv_gradient_normal(d.slot, u);
}

// Public: occupancy and normal at p and `level`: value = (unit normal, occupancy), the occupancy
// channel 0's scalar (an RGBA8 tree's opacity, a scalar tree's value) and the normal pointing out
// of the matter (stored normals, else the scalar's gradient; 0 in empty and constant regions).
GvQueryAnswer gv_query_occupancy(vec3 p, float level, bool ask) {
    gv_note_ray_();  // a query counts as a ray of the frame (FrameStats::raysMade, raysOutsideFrame)
    GvQueryAnswer a = GvQueryAnswer(vec4(0.0), 0u, true);
    if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) return a;
    uint target = gv_query_level_(level);
    GvDescent d = gv_descend(p, target, 0.0, ask);
    a.value = vec4(gv_query_normal_(d, p), gv_query_scalar_(gv_query_sample_(d, 0u, p)));
    a.level = gv_query_answer_level_(d);
    a.exact = gv_query_exact_(d, target);
    return a;
}

#ifndef GV_QUERY_MAX_STEPS
#define GV_QUERY_MAX_STEPS 4096u  // bound on a segment's samples and node crossings
#endif

// Public: the first point of segment a -> b (tree space) where channel 0's scalar at `level`
// reaches `threshold`: value = (the point, its distance from a), or (b, -1) when the segment
// meets none. Empty and constant-below-threshold nodes are crossed in one step; inside bricks
// the segment samples every half voxel of the brick's level and places the crossing between the
// last two samples by linear interpolation. `level` says the resolution: a coarser one finds a
// blurred surface sooner and cheaper. answer.level is the finest level read.
GvQueryAnswer gv_query_first_hit(vec3 a, vec3 b, float level, float threshold, bool ask) {
    gv_note_ray_();  // a query counts as a ray of the frame (FrameStats::raysMade, raysOutsideFrame)
    GvQueryAnswer answer = GvQueryAnswer(vec4(b, -1.0), 0u, true);
    vec3 dir = b - a;
    float len = length(dir);
    if (len <= 0.0) return answer;
    dir /= len;
    dir = mix(dir, vec3(1e-8), lessThan(abs(dir), vec3(1e-8)));  // keep 1/dir finite
    vec3 invDir = 1.0 / dir;
    vec2 span = gv_unit_cube_span(a, invDir);
    float t = max(span.x, 0.0);
    float tEnd = min(span.y, len);
    uint target = gv_query_level_(level);
    float previous = -1.0, tPrevious = t;  // the last sample's scalar (< 0: none yet) and where
    for (uint i = 0u; i < GV_QUERY_MAX_STEPS && t < tEnd; ++i) {
        vec3 p = a + t * dir;
        GvDescent d = gv_descend(p, target, t, ask);
        answer.exact = answer.exact && gv_query_exact_(d, target);
        answer.level = max(answer.level, gv_query_answer_level_(d));
        bool constant = (d.words.x & GV_NODE_CONSTANT_BIT) != 0u;
        bool brick = !constant && (d.words.x & GV_NODE_HAS_DATA_BIT) != 0u && d.slot != 0u;
        if (constant && gv_query_scalar_(gv_constant_value(d.words.y)) >= threshold) {
            answer.value = vec4(p, t);  // entering uniform matter above the threshold
            break;
        }
        float tExit = min(max(gv_box_exit(a, invDir, d.boxMin, d.boxSize), t), tEnd);
        if (!brick) {
            previous = 0.0;  // empty (or uniform below the threshold): nothing to cross here
            tPrevious = tExit;
            t = tExit + gv_exit_nudge_(a + tExit * dir, tExit, d.boxSize);
            continue;
        }
        float dt = 0.5 * d.slotSize / float(GV_BRICK_SIZE);
        bool hit = false;
        for (; i < GV_QUERY_MAX_STEPS; ++i) {
            float s = gv_query_scalar_(gv_sample_brick(0u, d.slot, gv_brick_coord(a + t * dir, d.slotMin, d.slotSize)));
            if (s >= threshold) {
                // Between the last sample below the threshold and this one.
                float th = previous >= 0.0 && s > previous ? mix(tPrevious, t, (threshold - previous) / (s - previous)) : t;
                answer.value = vec4(a + th * dir, th);
                hit = true;
                break;
            }
            previous = s;
            tPrevious = t;
            if (t >= tExit) break;
            t = min(t + dt, tExit);  // the node's (or the segment's) end is sampled too
        }
        if (hit) break;
        t = tExit + gv_exit_nudge_(a + tExit * dir, tExit, d.boxSize);
    }
    return answer;
}

#endif // GV_QUERY_GLSL
