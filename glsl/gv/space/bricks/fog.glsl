// Brick type "fog" (gv::fogBrickType): GV_FOG_BRICK_SIDE^3 RGBA8 voxels of translucent matter,
// x fastest: colour rgb, and in a the opacity of one voxel side's worth of it. The marcher walks
// the voxels the ray crosses (Amanatides-Woo, in the node's own frame) and composites each
// voxel's exact segment, front to back: a segment of s voxel sides lets 1 - (1 - a)^s through
// (Beer-Lambert). It reports a hit only once the ray is opaque (GV_SPACE_OPAQUE).
#ifndef GV_FOG_BRICK_SIDE
#error "gv/space/bricks/fog.glsl needs GV_FOG_BRICK_SIDE (gv::fogBrickType defines it)"
#endif

#include "gv/space/bricks/voxel_walk.glsl"

bool gv_brick_march_fog(GvBrickRay ray, uint base, inout GvSpaceHit hit) {
    const int S = int(GV_FOG_BRICK_SIDE);
    GvVoxelWalk w = gv_voxel_walk_start(ray, S);
    float sEnd = ray.tExit - ray.tEnter;
    float voxelsPerT = length(ray.dir) * float(S);  // voxel sides per unit t (the node is a cube)
    float s = 0.0;
    for (int i = 0; i < 3 * S; ++i) {
        int axis = gv_voxel_walk_axis(w);
        float sOut = min(w.next[axis], sEnd);
        uint index = uint(w.cell.x + S * (w.cell.y + S * w.cell.z));
        vec4 v = unpackUnorm4x8(gv_space_bricks[base + index]);
        if (v.a > 0.0 && sOut > s) {
            float alpha = 1.0 - pow(1.0 - min(v.a, 0.9999), (sOut - s) * voxelsPerT);
            if (gv_space_accumulate(hit, v.rgb, alpha)) {
                hit.t = ray.tEnter + sOut;
                hit.id = index;
                return true;
            }
        }
        s = sOut;
        if (s >= sEnd || !gv_voxel_walk_step(w, axis, S)) break;
    }
    return false;
}
