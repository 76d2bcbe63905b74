// The walk through a brick's S^3 voxels that the voxel brick types share (Amanatides-Woo, in the
// node's own frame, ray parameters relative to tEnter): the cell the ray starts in, the step
// direction, and where it leaves each axis's slab next.
#ifndef GV_SPACE_VOXEL_WALK_GLSL
#define GV_SPACE_VOXEL_WALK_GLSL

struct GvVoxelWalk {
    ivec3 cell;     // the voxel the ray is in
    ivec3 step;     // +1 / -1 per axis
    vec3 next;      // parameter (from tEnter) where the ray leaves the cell on each axis
    vec3 delta;     // parameter across one voxel on each axis
    vec3 tNear;     // parameter where the ray entered the node's slabs (its entry face is the largest)
};

GvVoxelWalk gv_voxel_walk_start(GvBrickRay ray, int S) {
    GvVoxelWalk w;
    vec3 o = ray.origin * float(S);
    vec3 d = ray.dir * float(S);  // voxels per unit t
    vec3 safe = mix(d, vec3(1e-30), equal(d, vec3(0.0)));
    vec3 inv = 1.0 / safe;
    w.tNear = min(-o * inv, (vec3(float(S)) - o) * inv);
    w.cell = clamp(ivec3(floor(o)), ivec3(0), ivec3(S - 1));
    w.step = ivec3(greaterThanEqual(safe, vec3(0.0))) * 2 - 1;
    w.next = (vec3(w.cell) + vec3(greaterThan(w.step, ivec3(0))) - o) * inv;
    w.delta = abs(inv);
    return w;
}

// The axis whose slab the ray leaves first.
int gv_voxel_walk_axis(GvVoxelWalk w) {
    return w.next.x < w.next.y ? (w.next.x < w.next.z ? 0 : 2) : (w.next.y < w.next.z ? 1 : 2);
}

// Steps into the next voxel along `axis`; false once the ray leaves the brick.
bool gv_voxel_walk_step(inout GvVoxelWalk w, int axis, int S) {
    w.cell[axis] += w.step[axis];
    if (w.cell[axis] < 0 || w.cell[axis] >= S) return false;
    w.next[axis] += w.delta[axis];
    return true;
}

#endif // GV_SPACE_VOXEL_WALK_GLSL
