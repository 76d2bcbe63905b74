// Brick type "voxels" (gv::voxelBrickType): GV_VOXEL_BRICK_SIDE^3 RGBA8 voxels, x fastest,
// opaque where alpha >= 0.5. The marcher walks the voxels the ray crosses (Amanatides-Woo, in
// the node's own frame) and stops at the first opaque one, lit with the normal of the face the
// ray entered it by.
#ifndef GV_VOXEL_BRICK_SIDE
#error "gv/space/bricks/voxels.glsl needs GV_VOXEL_BRICK_SIDE (gv::voxelBrickType defines it)"
#endif

bool gv_brick_march_voxels(GvBrickRay ray, uint base, inout GvSpaceHit hit) {
    const int S = int(GV_VOXEL_BRICK_SIDE);
    vec3 o = ray.origin * float(S);
    vec3 d = ray.dir * float(S);  // voxels per unit t
    vec3 safe = mix(d, vec3(1e-30), equal(d, vec3(0.0)));
    vec3 inv = 1.0 / safe;
    float sEnd = ray.tExit - ray.tEnter;
    // The face the ray entered the node by (the last of the three slabs' entries).
    vec3 tNear = min(-o * inv, (vec3(float(S)) - o) * inv);
    int axis = tNear.x > tNear.y ? (tNear.x > tNear.z ? 0 : 2) : (tNear.y > tNear.z ? 1 : 2);
    ivec3 cell = clamp(ivec3(floor(o)), ivec3(0), ivec3(S - 1));
    ivec3 stepDir = ivec3(greaterThanEqual(safe, vec3(0.0))) * 2 - 1;
    vec3 next = (vec3(cell) + vec3(greaterThan(stepDir, ivec3(0))) - o) * inv;
    vec3 delta = abs(inv);
    float s = 0.0;
    for (int i = 0; i < 3 * S; ++i) {
        uint index = uint(cell.x + S * (cell.y + S * cell.z));
        vec4 v = unpackUnorm4x8(gv_space_bricks[base + index]);
        if (v.a >= 0.5) {
            hit.t = ray.tEnter + s;
            hit.color = v.rgb;
            vec3 n = vec3(0.0);
            n[axis] = -float(stepDir[axis]);
            hit.normal = n;
            hit.id = index;
            return true;
        }
        axis = next.x < next.y ? (next.x < next.z ? 0 : 2) : (next.y < next.z ? 1 : 2);
        s = next[axis];
        if (s > sEnd) break;
        cell[axis] += stepDir[axis];
        if (cell[axis] < 0 || cell[axis] >= S) break;
        next[axis] += delta[axis];
    }
    return false;
}
