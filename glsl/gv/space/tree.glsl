// The N^3 tree node type of GigaSpace (regular trees and linked ones, whose child pointers may
// name a tile already in the tree: several parents share it, or it is its own child, as in a
// Menger sponge). Rays walk it node by node: descend to the node at the point the ray has
// reached, hand that node's brick to its brick type's marcher, step past the node's exit face.
//
// Precision. Node boxes, the point reached and the exit are doubles, and each brick marcher gets
// the ray in its node's own frame (GvBrickRay): a 27-tree node of level 24 is 3.5e-12 wide,
// far below a float's resolution near 1 (6e-8) and well above a double's (1.1e-16). Descents
// start at the deepest node of the anchor's chain (the deepest cached node holding the eye,
// chosen by the CPU every frame, and its ancestors) that holds their point, not at the root, so
// a zoom 20 levels deep costs about what one 5 levels deep does.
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

// Public: the side and min corner of child c of the node (boxMin, boxSize): a product with one
// exact constant and a sum, `precise` so that no compiler fuses them. No division: the CPU
// computes the anchor's chain boxes with these same operations (gv::Space::chooseAnchor), and
// IEEE products and sums round alike everywhere, while GPU double division need not.
void gv_space_child_box(inout dvec3 boxMin, inout double boxSize, uvec3 c) {
    precise double size = boxSize * GV_SPACE_CHILD_SCALE;
    precise dvec3 m = boxMin + dvec3(c) * size;
    boxMin = m;
    boxSize = size;
}

// Whether p is in the chain's box of `level`. A box whose far face is the cube's holds what lies
// beyond it too, as the descent's clamp puts such points in the last child: rays from outside
// enter on the cube's far faces, and the rounded sum min + side can fall an ulp short of 1.
bool gv_space_chain_holds_(uint level, dvec3 p) {
    dvec4 box = gv_space_chain_box[level];
    uint far = gv_space_chain_node[level / 4u][level % 4u] >> GV_SPACE_CHAIN_FAR_SHIFT;
    dvec3 upper = mix(box.xyz + dvec3(box.w), dvec3(1e300LF), notEqual(uvec3(far) & uvec3(1u, 2u, 4u), uvec3(0u)));
    return all(greaterThanEqual(p, box.xyz)) && all(lessThan(p, upper));
}

// Public: the node holding p at the level the cone asks for (`target`), from the deepest node of
// the anchor's chain that holds p (the chain's boxes are nested: a binary search finds it).
GvSpaceNode gv_space_descend(dvec3 p, uint target, float distance, bool ask) {
    uint lo = 0u, hi = min(min(gv_space_anchor_level, GV_SPACE_CHAIN_LEVELS - 1u), target);
    // Points just before the cube's near faces belong to the first child at every level, as the
    // descent's clamp puts them (boxes there start at exactly 0).
    dvec3 q = max(p, dvec3(0.0LF));
    while (lo < hi) {
        uint mid = (lo + hi + 1u) / 2u;
        if (gv_space_chain_holds_(mid, q)) lo = mid;
        else hi = mid - 1u;
    }
    GvSpaceNode n;
    n.node = gv_space_chain_node[lo / 4u][lo % 4u] & GV_SPACE_CHAIN_NODE_MASK;
    n.level = lo;
    n.boxMin = gv_space_chain_box[lo].xyz;
    n.boxSize = gv_space_chain_box[lo].w;
    n.missing = false;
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
        double childSize = n.boxSize * GV_SPACE_CHILD_SCALE;
        uvec3 c = uvec3(clamp(ivec3(floor((p - n.boxMin) / childSize)), ivec3(0), ivec3(int(GV_SPACE_BRANCHING) - 1)));
        gv_space_child_box(n.boxMin, n.boxSize, c);
        n.node = child * GV_SPACE_NODES_PER_TILE + c.x + GV_SPACE_BRANCHING * (c.y + GV_SPACE_BRANCHING * c.z);
        n.level += 1u;
    }
    // The words of the node reached, read once more (a cache hit) rather than kept from the
    // loop: on llvmpipe (Mesa 22.3, LLVM 15) the loop's copy came out wrong for some descents
    // that start inside the chain, and rays missed bricks (tests/gl/test_space.cpp's Menger
    // depths caught it; we have not found why).
    n.words = gv_nodes[n.node];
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
    GvSpaceHit hit = gv_space_no_hit();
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
