// The BVH node type of GigaSpace (SpaceNodeType::Bvh): each node has a box of its own
// (gv_space_boxes, written by the producer with the node's words), and a tile holds the up to
// GV_SPACE_NODES_PER_TILE children of one interior node, unused ones empty. Leaves carry a brick
// (triangles: gv/space/bricks/triangles.glsl); interior nodes have none.
//
// Rays walk it with a stack, nearest child first, and skip whatever lies beyond the nearest hit
// so far. What is missing (a leaf's brick, an interior node's children) is not asked for at
// once: each ray asks, at the end, for the nearest missing node it entered before its nearest
// hit. So a request is always for a node some ray reaches before what it finally hits: leaves
// hidden behind nearer surfaces, or outside the view, are never loaded
// (tests/gl/test_space.cpp counts them).
#ifndef GV_SPACE_BVH_GLSL
#define GV_SPACE_BVH_GLSL

#include "gv/space/space.glsl"
#include "gv/space/brick_types.glsl"  // gv_space_march_brick: written by gv::Space from SpaceDesc::brickTypes

layout(std430, binding = GV_BINDING_SPACE_BOXES) readonly buffer GvSpaceBoxes { vec4 gv_space_boxes[]; };

// Public: where the ray is in `node`'s box: (entry, exit), exit < entry when it misses (and for
// an empty child, GV_SPACE_BOX_EMPTY). The exit is pushed out by 16 ulps (Ize 2013, "Robust BVH
// ray traversal", with room for GLSL's 2.5-ulp reciprocal), so rounding never drops a box the
// ray only grazes.
vec2 gv_space_bvh_span(uint node, vec3 o, vec3 invDir) {
    vec4 lo = gv_space_boxes[node * GV_SPACE_BOX_VEC4S];
    if (lo.w != 0.0) return vec2(1.0, -1.0);
    vec3 hi = gv_space_boxes[node * GV_SPACE_BOX_VEC4S + 1u].xyz;
    vec3 t1 = (lo.xyz - o) * invDir, t2 = (hi - o) * invDir;
    vec3 tn = min(t1, t2), tf = max(t1, t2);
    return vec2(max(max(tn.x, tn.y), tn.z), min(min(tf.x, tf.y), tf.z) * 1.0000019);
}

// Marches the brick of `node` (words w, loaded) from tEnter; a hit nearer than `best` becomes
// the ray's.
void gv_space_bvh_march_leaf_(uint node, uint level, uvec2 w, float tEnter, float tMin, vec3 o, vec3 invDir, vec3 dir,
                              inout float best, inout GvSpaceHit hit) {
    uint slot = w.y & GV_SPACE_SLOT_MASK;
    gv_space_touch_brick(slot);
    vec3 lo = gv_space_boxes[node * GV_SPACE_BOX_VEC4S].xyz, hi = gv_space_boxes[node * GV_SPACE_BOX_VEC4S + 1u].xyz;
    vec3 extent = max(hi - lo, vec3(1e-30));
    vec2 span = gv_space_bvh_span(node, o, invDir);
    // A little wider than the box: what the brick holds lies in it exactly, the span only up to
    // rounding.
    float slack = 1e-5 * max(span.y, 1e-3);
    GvBrickRay b;
    b.tEnter = max(tEnter - slack, 0.0);  // not tMin: a triangle on the cube's face is hit at tMin, up to rounding
    b.tExit = min(span.y + slack, best);
    b.origin = (o + b.tEnter * dir - lo) / extent;
    b.dir = dir / extent;
    b.nodeSize = max(extent.x, max(extent.y, extent.z));
    b.spaceOrigin = o;
    b.spaceDir = dir;
    b.node = node;
    b.level = level;
    if (gv_space_march_brick(w.y >> GV_SPACE_TYPE_SHIFT, b, gv_space_brick_base(slot), hit)) {
        hit.level = level;
        best = hit.t;
    }
}

const uint GV_SPACE_BVH_STACK = 64u;

// Public: marches one ray through the BVH; the nearest hit of any brick type.
GvSpaceHit gv_space_march(GvSpaceRay ray, out uint visits) {
    GvSpaceHit hit = gv_space_no_hit();
    visits = 0u;
    vec3 o = vec3(ray.origin);
    vec3 safeDir = mix(ray.dir, vec3(1e-30), equal(ray.dir, vec3(0.0)));
    vec3 invDir = 1.0 / safeDir;
    float tMin = float(ray.tMin);
    float best = float(ray.tMax) * 1.000002 + 1e-7;  // nothing beyond the space's cube (its far faces included)
    uint missNode = 0xFFFFFFFFu, missKind = 0u;
    float missT = 3.4e38;
    bool gaveUp = false;

    uint stackNode[GV_SPACE_BVH_STACK];
    float stackT[GV_SPACE_BVH_STACK];
    uint stackLevel[GV_SPACE_BVH_STACK];
    int top = 0;
    vec2 rootSpan = gv_space_bvh_span(GV_ROOT_NODE, o, invDir);
    if (max(rootSpan.x, tMin) <= rootSpan.y) {
        stackNode[0] = GV_ROOT_NODE;
        stackT[0] = max(rootSpan.x, tMin);
        stackLevel[0] = 0u;
        top = 1;
    }
    const uint kMaxNodes = 4096u;
    while (top > 0) {
        --top;
        uint node = stackNode[top], level = stackLevel[top];
        float tEnter = stackT[top];
        if (tEnter > best) continue;
        if (++visits > kMaxNodes) {
            gaveUp = true;
            break;
        }
        uvec2 w = gv_nodes[node];
        gv_space_touch_tile(node);
        if ((w.x & GV_NODE_CONSTANT_BIT) != 0u) continue;
        uint slot = w.y & GV_SPACE_SLOT_MASK;
        if ((w.x & GV_NODE_TERMINAL_BIT) != 0u) {
            if ((w.x & GV_NODE_HAS_DATA_BIT) == 0u) continue;
            if (slot == GV_NULL_SLOT) {
                if (tEnter < missT) {
                    missT = tEnter;
                    missNode = node;
                    missKind = GV_REQUEST_KIND_LOAD_BRICK;
                }
                continue;
            }
            gv_space_bvh_march_leaf_(node, level, w, tEnter, tMin, o, invDir, ray.dir, best, hit);
            continue;
        }
        uint child = w.x & GV_NODE_CHILD_MASK;
        // An interior node with a brick of its own (a voxel aggregate of what is below it) stands
        // for its subtree once it is fine enough for the cone: its largest side, over
        // gv_space_lod_resolution, at most the cone's diameter where the ray enters it.
        if ((w.x & GV_NODE_HAS_DATA_BIT) != 0u) {
            vec3 extent = gv_space_boxes[node * GV_SPACE_BOX_VEC4S + 1u].xyz - gv_space_boxes[node * GV_SPACE_BOX_VEC4S].xyz;
            float side = max(extent.x, max(extent.y, extent.z));
            if (side / gv_space_lod_resolution <= max(tEnter, 0.0) * ray.coneSlope * exp2(-gv_space_lod_bias)) {
                if (slot != GV_NULL_SLOT) {
                    gv_space_bvh_march_leaf_(node, level, w, tEnter, tMin, o, invDir, ray.dir, best, hit);
                    continue;
                }
                if (tEnter < missT) {  // draw the children meanwhile, when there are any
                    missT = tEnter;
                    missNode = node;
                    missKind = GV_REQUEST_KIND_LOAD_BRICK;
                }
                if (child == GV_NULL_TILE) continue;
            }
        }
        if (child == GV_NULL_TILE) {
            if (tEnter < missT) {
                missT = tEnter;
                missNode = node;
                missKind = GV_REQUEST_KIND_SUBDIVIDE;
            }
            // Its aggregate, too coarse for the cone, is drawn meanwhile rather than nothing.
            if ((w.x & GV_NODE_HAS_DATA_BIT) != 0u && slot != GV_NULL_SLOT)
                gv_space_bvh_march_leaf_(node, level, w, tEnter, tMin, o, invDir, ray.dir, best, hit);
            continue;
        }
        // The children the ray enters before `best`, farthest first on the stack so the nearest
        // is walked first (insertion sort of at most GV_SPACE_NODES_PER_TILE).
        uint first = child * GV_SPACE_NODES_PER_TILE;
        uint order[GV_SPACE_NODES_PER_TILE];
        float orderT[GV_SPACE_NODES_PER_TILE];
        uint count = 0u;
        for (uint c = 0u; c < GV_SPACE_NODES_PER_TILE; ++c) {
            vec2 s = gv_space_bvh_span(first + c, o, invDir);
            float e = max(s.x, tMin);
            if (e > s.y || e > best) continue;
            uint k = count++;
            while (k > 0u && orderT[k - 1u] < e) {
                order[k] = order[k - 1u];
                orderT[k] = orderT[k - 1u];
                --k;
            }
            order[k] = first + c;
            orderT[k] = e;
        }
        // Short of room, the farthest children go (order[] is farthest first): the nearest hit
        // stays exact, and the ray counts as one that gave up.
        uint room = GV_SPACE_BVH_STACK - uint(top);
        uint start = count > room ? count - room : 0u;
        if (start > 0u) gaveUp = true;
        for (uint k = start; k < count; ++k) {
            stackNode[top] = order[k];
            stackT[top] = orderT[k];
            stackLevel[top] = level + 1u;
            ++top;
        }
    }
    if (gaveUp && (gv_space_flags & GV_FRAME_FLAG_NO_FEEDBACK) == 0u) atomicAdd(gv_requests[GV_REQUEST_TRUNCATED_WORD], 1u);
    if (missNode != 0xFFFFFFFFu && missT <= best) gv_space_request(missNode, missKind, missT);
    return hit;
}

#endif // GV_SPACE_BVH_GLSL
