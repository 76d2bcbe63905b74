// Writing bricks (producer and upload kernels; internal to the library's compute passes).
// Atlas storage: one image per channel on image unit GV_IMAGE_ATLAS + c, written per voxel.
#ifndef GV_BRICK_WRITE_GLSL
#define GV_BRICK_WRITE_GLSL

#include "gv/brick.glsl"

#ifdef GV_BRICK_ATLAS
layout(GV_CHANNEL0_IMAGE_FORMAT, binding = 0) uniform writeonly image3D gv_atlas_image0_;
layout(GV_CHANNEL1_IMAGE_FORMAT, binding = 1) uniform writeonly image3D gv_atlas_image1_;
layout(GV_CHANNEL2_IMAGE_FORMAT, binding = 2) uniform writeonly image3D gv_atlas_image2_;
layout(GV_CHANNEL3_IMAGE_FORMAT, binding = 3) uniform writeonly image3D gv_atlas_image3_;

// Internal: stores one voxel (index in the brick, border included) of channel c.
void gv_atlas_store_(uint c, uint slot, uint voxel, vec4 value) {
    // The callers check the job's slot once; what is left to check per store is the texel.
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_CHANNEL, c, GV_CHANNEL_COUNT, return)
    GV_BOUNDS_CHECK_(GV_BOUNDS_KIND_VOXEL, voxel, GV_BRICK_VOXELS, return)
    ivec3 p = gv_atlas_origin_(slot) + ivec3(voxel % GV_BRICK_SIDE, (voxel / GV_BRICK_SIDE) % GV_BRICK_SIDE,
                                             voxel / (GV_BRICK_SIDE * GV_BRICK_SIDE));
#ifdef GV_CHECK_BOUNDS
    if (!gv_atlas_texel_ok_(p)) return;
#endif
    if (c == 0u) imageStore(gv_atlas_image0_, p, value);
    else if (c == 1u) imageStore(gv_atlas_image1_, p, value);
    else if (c == 2u) imageStore(gv_atlas_image2_, p, value);
    else imageStore(gv_atlas_image3_, p, value);
}
#endif

#endif // GV_BRICK_WRITE_GLSL
