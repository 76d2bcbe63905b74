// Brick type "voxels" (gv::voxelBrickType): GV_VOXEL_BRICK_SIDE^3 RGBA8 voxels, x fastest,
// opaque where alpha >= 0.5. The marcher walks the voxels the ray crosses (Amanatides-Woo, in
// the node's own frame) and stops at the first opaque one, lit with the normal of the face the
// ray entered it by.
#ifndef GV_VOXEL_BRICK_SIDE
#error "gv/space/bricks/voxels.glsl needs GV_VOXEL_BRICK_SIDE (gv::voxelBrickType defines it)"
#endif

#include "gv/space/bricks/voxel_walk.glsl"

bool gv_brick_march_voxels(GvBrickRay ray, uint base, inout GvSpaceHit hit) {
    const int S = int(GV_VOXEL_BRICK_SIDE);
    GvVoxelWalk w = gv_voxel_walk_start(ray, S);
    float sEnd = ray.tExit - ray.tEnter;
    // The face the ray entered the node by (the last of the three slabs' entries).
    int axis = w.tNear.x > w.tNear.y ? (w.tNear.x > w.tNear.z ? 0 : 2) : (w.tNear.y > w.tNear.z ? 1 : 2);
    float s = 0.0;
    for (int i = 0; i < 3 * S; ++i) {
        uint index = uint(w.cell.x + S * (w.cell.y + S * w.cell.z));
        vec4 v = unpackUnorm4x8(gv_space_bricks[base + index]);
        if (v.a >= 0.5) {
            hit.t = ray.tEnter + s;
            hit.color = v.rgb;
            vec3 n = vec3(0.0);
            n[axis] = -float(w.step[axis]);
            hit.normal = n;
            hit.id = index;
            return true;
        }
        axis = gv_voxel_walk_axis(w);
        s = w.next[axis];
        if (s > sEnd || !gv_voxel_walk_step(w, axis, S)) break;
    }
    return false;
}
