// Brick type "fog" (gv::fogBrickType): GV_FOG_BRICK_SIDE^3 RGBA8 voxels of translucent matter,
// x fastest: colour rgb, and in a the opacity of one voxel side's worth of it. The marcher walks
// the voxels the ray crosses (Amanatides-Woo, in the node's own frame) and composites each
// voxel's exact segment, front to back: a segment of s voxel sides lets 1 - (1 - a)^s through
// (Beer-Lambert). It reports a hit only once the ray is opaque (GV_SPACE_OPAQUE).
#ifndef GV_FOG_BRICK_SIDE
#error "gv/space/bricks/fog.glsl needs GV_FOG_BRICK_SIDE (gv::fogBrickType defines it)"
#endif

bool gv_brick_march_fog(GvBrickRay ray, uint base, inout GvSpaceHit hit) {
    const int S = int(GV_FOG_BRICK_SIDE);
    vec3 o = ray.origin * float(S);
    vec3 d = ray.dir * float(S);  // voxels per unit t
    vec3 safe = mix(d, vec3(1e-30), equal(d, vec3(0.0)));
    vec3 inv = 1.0 / safe;
    float sEnd = ray.tExit - ray.tEnter;
    float voxelsPerT = length(d);  // voxel sides per unit t (the node is a cube)
    ivec3 cell = clamp(ivec3(floor(o)), ivec3(0), ivec3(S - 1));
    ivec3 stepDir = ivec3(greaterThanEqual(safe, vec3(0.0))) * 2 - 1;
    vec3 next = (vec3(cell) + vec3(greaterThan(stepDir, ivec3(0))) - o) * inv;
    vec3 delta = abs(inv);
    float s = 0.0;
    for (int i = 0; i < 3 * S; ++i) {
        int axis = next.x < next.y ? (next.x < next.z ? 0 : 2) : (next.y < next.z ? 1 : 2);
        float sOut = min(next[axis], sEnd);
        vec4 v = unpackUnorm4x8(gv_space_bricks[base + uint(cell.x + S * (cell.y + S * cell.z))]);
        if (v.a > 0.0 && sOut > s) {
            float alpha = 1.0 - pow(1.0 - min(v.a, 0.9999), (sOut - s) * voxelsPerT);
            if (gv_space_accumulate(hit, v.rgb, alpha)) {
                hit.t = ray.tEnter + sOut;
                hit.id = uint(cell.x + S * (cell.y + S * cell.z));
                return true;
            }
        }
        s = sOut;
        if (s >= sEnd) break;
        cell[axis] += stepDir[axis];
        if (cell[axis] < 0 || cell[axis] >= S) break;
        next[axis] += delta[axis];
    }
    return false;
}
