// Brick type "voxels", the renderer's default (gv_march_brick without GV_CUSTOM_BRICK_MARCH):
// the tree's channels as S^3 voxels with a border (gv/brick.glsl), sampled trilinearly at the
// cone's step, blended with the level above by the segment's fineWeight, shaded by gv_shade and
// composited front to back (docs/architecture.md, "Brick types of a volume").
//
// A brick type of a volume is three things: its data chunk (the channels of one brick slot:
// VolumeDesc::tree, the same words or texels in every slot), its producer writer (the
// producer's gv_produce_voxel, or a CPU producer's words), and its marcher, a function of the
// signature of gv_march_voxel_brick. Included by gv/cone_march.glsl.
#ifndef GV_BRICKS_VOXELS_GLSL
#define GV_BRICKS_VOXELS_GLSL

#ifndef GV_CONE_MARCH_GLSL
#error "gv/bricks/voxels.glsl is part of gv/cone_march.glsl: include that (or gv/gigavoxels.glsl)"
#endif

#if defined(GV_BRICK_OCCUPANCY) && !defined(GV_USER_POOLS)
#define GV_MARCH_OCCUPANCY_ 1
// Internal: brick `slot`'s sub-block bits (occupancy.comp).
uvec2 gv_occupancy_bits_(uint slot) {
    return uvec2(gv_occupancy[GV_OCCUPANCY_WORDS * slot], gv_occupancy[GV_OCCUPANCY_WORDS * slot + 1u]);
}
// Internal: false when a sample at brick coordinates c reads only voxels that are 0 (so it is
// vec4(0) exactly): c's sub-block has its bit clear. Beyond the voxel past each face that the
// bits cover (the march's half-voxel overshoot), true.
bool gv_occupied_(uvec2 bits, vec3 c) {
    const float border = float(GV_BRICK_BORDER);
    if (any(lessThan(c, vec3(border - 1.0))) || any(greaterThan(c, vec3(border + float(GV_BRICK_SIZE))))) return true;
    const float side = float(GV_BRICK_SIZE / GV_OCCUPANCY_CELLS);
    uvec3 j = uvec3(clamp(ivec3(floor((c - (border - 0.5)) / side)), ivec3(0), ivec3(int(GV_OCCUPANCY_CELLS) - 1)));
    uint cell = j.x + GV_OCCUPANCY_CELLS * (j.y + GV_OCCUPANCY_CELLS * j.z);
    return (((cell < 32u ? bits.x : bits.y) >> (cell & 31u)) & 1u) != 0u;
}
#endif

// Public: marches voxel brick b from t until b.tExit, until the cone outgrows the brick's level
// (the renderer then descends again, to a coarser node) or until gv_stop(r). Leaves t where it
// stopped; lastNormal is the normal of the last lit sample (what constant regions are lit with).
void gv_march_voxel_brick(inout GvMarchResult r, GvRay ray, inout float t, GvBrickSegment b, inout vec3 lastNormal) {
#include "gv/bricks/voxels_march.glsl"
}

#endif // GV_BRICKS_VOXELS_GLSL
