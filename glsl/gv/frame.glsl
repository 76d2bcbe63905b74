// Per-frame renderer parameters (std140 uniform block). C++ mirror: gv::FrameUniforms in
// src/gv/frame_uniforms.hpp, checked against this block by tests/gl/test_layout.cpp.
//
//   offset  size  member
//        0    64  gv_tree_from_ndc     NDC (x,y,z in [-1,1]) -> tree space, homogeneous
//       64    64  gv_clip_from_tree    tree space -> clip space (depth output)
//      128    16  gv_viewport          width, height, 1/width, 1/height
//      144    16  gv_light_dir         tree-space direction towards the light, w = ambient
//      160     4  gv_frame             frame number written into usage/request stamps
//      164     4  gv_max_depth         deepest level rays may ask for
//      168     4  gv_request_capacity  entries of the request buffer
//      172     4  gv_flags             GV_FRAME_FLAG_* bits
//      176     4  gv_opacity_threshold early ray termination (default 0.99)
//      180     4  gv_lod_bias          added to the level chosen from the cone (+1 = finer)
//      184     4  gv_step_factor       march step in voxels of the current level (default 0.5)
//      188     4  gv_aperture_scale    multiplies the pixel footprint (1 = one pixel)
//      192    16  gv_shading           x specular strength, y Blinn-Phong exponent, zw reserved
//      208    16  gv_transfer          transfer function: x domain min, y 1 / (max - min),
//                                      z tree-space length its opacities are given for, w reserved
//      224    16  gv_clip_info         x: clip planes in use (<= GV_MAX_CLIP_PLANES), yzw reserved
//      240    96  gv_clip_planes[6]    world half-spaces cut away: dot(xyz, p) + w > 0
//      336    64  gv_world_from_tree   the camera's model (tree -> world): directions to shade in
//      400    64  gv_normal_from_tree  its inverse transpose (upper 3x3): normals to world
//      464    16  gv_defines_check     x: GV_DEFINES_HASH of the volume's glslDefines(), which
//                                      every march compares with its own; yzw reserved
//      480        (end)
#ifndef GV_FRAME_GLSL
#define GV_FRAME_GLSL

#include "gv/layout.glsl"

layout(std140, binding = GV_BINDING_FRAME_UBO) uniform GvFrame {
    mat4 gv_tree_from_ndc;
    mat4 gv_clip_from_tree;
    vec4 gv_viewport;
    vec4 gv_light_dir;
    uint gv_frame;
    uint gv_max_depth;
    uint gv_request_capacity;
    uint gv_flags;
    float gv_opacity_threshold;
    float gv_lod_bias;
    float gv_step_factor;
    float gv_aperture_scale;
    vec4 gv_shading;
    vec4 gv_transfer;
    uvec4 gv_clip_info;
    vec4 gv_clip_planes[GV_MAX_CLIP_PLANES];
    mat4 gv_world_from_tree;
    mat4 gv_normal_from_tree;
    uvec4 gv_defines_check;
};

#endif // GV_FRAME_GLSL
