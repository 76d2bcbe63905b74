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

// Public: marches voxel brick b from t until b.tExit, until the cone outgrows the brick's level
// (the renderer then descends again, to a coarser node) or until gv_stop(r). Leaves t where it
// stopped; lastNormal is the normal of the last lit sample (what constant regions are lit with).
void gv_march_voxel_brick(inout GvMarchResult r, GvRay ray, inout float t, GvBrickSegment b, inout vec3 lastNormal) {
#include "gv/bricks/voxels_march.glsl"
}

#endif // GV_BRICKS_VOXELS_GLSL
