// The N^3 tree node type of GigaSpace (regular trees and linked ones, whose child pointers may
// name a tile already in the tree: several parents share it, or it is its own child, as in a
// Menger sponge). Rays walk it node by node: descend to the node at the point the ray has
// reached, hand that node's brick to its brick type's marcher, step past the node's exit face.
//
// Precision. Node boxes, the point reached and the exit are doubles, and each brick marcher gets
// the ray in its node's own frame (GvBrickRay): a 27-tree node of level 24 is 3.5e-12 wide,
// far below a float's resolution near 1 (6e-8) and well above a double's (1.1e-16). Descents of
// points inside the anchor (the deepest node holding the eye with a margin, chosen by the CPU
// every frame) start there, not at the root, so a zoom 20 levels deep costs what one 5 levels
// deep does.
//
// Level of detail: a node is fine enough once its side / gv_space_lod_resolution is at most the
// cone's diameter (voxel bricks: their side in voxels). A node that has no brick of its own
// (GV_SPACE_ANSWER_NO_BRICK: spheres, triangles) is descended through whatever the cone.
#ifndef GV_SPACE_TREE_GLSL
#define GV_SPACE_TREE_GLSL

#include "gv/space/space.glsl"
#include "gv/space/brick_types.glsl"  // gv_space_march_brick: written by gv::Space from SpaceDesc::brickTypes

struct GvSpaceNode {
    uint node;
    uint level;
    dvec3 boxMin;
    double boxSize;
    uvec2 words;
    bool missing;       // something this node needs is not there yet (asked for when `ask`)
};

// Public: the node holding p at the level the cone asks for (`target`), from the anchor when p
// is inside it, else from the root.
GvSpaceNode gv_space_descend(dvec3 p, uint target, float distance, bool ask) {
    GvSpaceNode n;
    n.node = GV_ROOT_NODE;
    n.level = 0u;
    n.boxMin = dvec3(0.0);
    n.boxSize = 1.0;
    n.missing = false;
    dvec3 anchorMin = gv_space_anchor.xyz;
    if (gv_space_anchor_level > 0u && gv_space_anchor_level <= target && all(greaterThanEqual(p, anchorMin)) &&
        all(lessThan(p, anchorMin + dvec3(gv_space_anchor.w)))) {
        n.node = gv_space_anchor_node;
        n.level = gv_space_anchor_level;
        n.boxMin = anchorMin;
        n.boxSize = gv_space_anchor.w;
    }
    for (;;) {
        uvec2 w = gv_nodes[n.node];
        n.words = w;
        if ((w.x & GV_NODE_CONSTANT_BIT) != 0u) break;  // empty: nothing here at any level
        bool hasBrick = (w.x & GV_NODE_HAS_DATA_BIT) != 0u;
        uint slot = w.y & GV_SPACE_SLOT_MASK;
        bool terminal = (w.x & GV_NODE_TERMINAL_BIT) != 0u || n.level >= gv_space_max_depth;
        if (terminal || (n.level >= target && hasBrick)) {
            if (hasBrick && slot == GV_NULL_SLOT) {
                n.missing = true;
                if (ask) gv_space_request(n.node, GV_REQUEST_KIND_LOAD_BRICK, distance);
            }
            break;
        }
        uint child = w.x & GV_NODE_CHILD_MASK;
        if (child == GV_NULL_TILE) {
            n.missing = true;  // drawn from its own brick meanwhile, when it has one
            if (ask) gv_space_request(n.node, GV_REQUEST_KIND_SUBDIVIDE, distance);
            if (hasBrick && slot == GV_NULL_SLOT && ask) gv_space_request(n.node, GV_REQUEST_KIND_LOAD_BRICK, distance);
            break;
        }
        n.boxSize /= double(GV_SPACE_BRANCHING);
        uvec3 c = uvec3(clamp(ivec3(floor((p - n.boxMin) / n.boxSize)), ivec3(0), ivec3(int(GV_SPACE_BRANCHING) - 1)));
        n.boxMin += dvec3(c) * n.boxSize;
        n.node = child * GV_SPACE_NODES_PER_TILE + c.x + GV_SPACE_BRANCHING * (c.y + GV_SPACE_BRANCHING * c.z);
        n.level += 1u;
    }
    gv_space_touch_tile(n.node);
    uint slot = n.words.y & GV_SPACE_SLOT_MASK;
    if ((n.words.x & (GV_NODE_HAS_DATA_BIT | GV_NODE_CONSTANT_BIT)) == GV_NODE_HAS_DATA_BIT && slot != GV_NULL_SLOT)
        gv_space_touch_brick(slot);
    return n;
}

// Public: ray parameter where the ray leaves the box (double: exact for the deepest nodes).
double gv_space_box_exit(dvec3 o, dvec3 invDir, dvec3 boxMin, double boxSize) {
    dvec3 t1 = (boxMin - o) * invDir;
    dvec3 t2 = (boxMin + dvec3(boxSize) - o) * invDir;
    dvec3 tFar = max(t1, t2);
    return min(tFar.x, min(tFar.y, tFar.z));
}

// Public: marches one ray through the tree; the nearest hit of any brick type.
GvSpaceHit gv_space_march(GvSpaceRay ray, out uint visits) {
    GvSpaceHit hit;
    hit.t = -1.0;
    hit.color = vec3(0.0);
    hit.normal = vec3(0.0);
    hit.id = 0u;
    hit.level = 0u;
    visits = 0u;
    // Avoids dividing by zero: a direction component of 0 leaves every box through another face.
    vec3 safeDir = mix(ray.dir, vec3(1e-30), equal(ray.dir, vec3(0.0)));
    dvec3 invDir = 1.0 / dvec3(safeDir);
    double t = ray.tMin;
    // Pay only for what you see: once this ray met missing data it stops asking (what is behind
    // might be hidden by it), and draws the rest from what is cached.
    bool ask = true;
    const uint kMaxNodes = 8192u;
    for (; visits < kMaxNodes && t < ray.tMax; ++visits) {
        dvec3 p = ray.origin + t * dvec3(ray.dir);
        float diameter = max(float(t) * ray.coneSlope, 1e-30);
        float lod = log2(1.0 / (gv_space_lod_resolution * diameter)) / log2(float(GV_SPACE_BRANCHING)) + gv_space_lod_bias;
        uint target = uint(clamp(ceil(lod), 0.0, float(gv_space_max_depth)));
        GvSpaceNode n = gv_space_descend(p, target, float(t), ask);
        if (n.missing) ask = false;
        double tExit = min(max(gv_space_box_exit(ray.origin, invDir, n.boxMin, n.boxSize), t), ray.tMax);
        uint slot = n.words.y & GV_SPACE_SLOT_MASK;
        if ((n.words.x & (GV_NODE_HAS_DATA_BIT | GV_NODE_CONSTANT_BIT)) == GV_NODE_HAS_DATA_BIT && slot != GV_NULL_SLOT) {
            GvBrickRay b;
            b.origin = vec3((p - n.boxMin) / n.boxSize);
            b.dir = vec3(dvec3(ray.dir) / n.boxSize);
            b.tEnter = float(t);
            b.tExit = float(tExit);
            b.nodeSize = float(n.boxSize);
            b.spaceOrigin = vec3(ray.origin);
            b.spaceDir = ray.dir;
            b.node = n.node;
            b.level = n.level;
            if (gv_space_march_brick(n.words.y >> GV_SPACE_TYPE_SHIFT, b, gv_space_brick_base(slot), hit)) {
                hit.level = n.level;
                return hit;
            }
        }
        // Past the exit face by a few ulps of the coordinates (or a millionth of the node): the
        // next point lies in the next node, however deep.
        dvec3 a = abs(ray.origin + tExit * dvec3(ray.dir));
        double magnitude = max(max(a.x, a.y), max(a.z, abs(tExit)));
        t = tExit + max(n.boxSize * 1e-6, magnitude * 4.5e-16);
    }
    if (visits >= kMaxNodes && (gv_space_flags & GV_FRAME_FLAG_NO_FEEDBACK) == 0u)
        atomicAdd(gv_requests[GV_REQUEST_TRUNCATED_WORD], 1u);
    return hit;
}

#endif // GV_SPACE_TREE_GLSL
