// The members of the per-frame uniform block GvFrame, in order: the one list that both the GLSL
// block (gv/frame.glsl) and its C++ mirror (gv::FrameUniforms, src/gv/frame_uniforms.hpp)
// expand, so that neither can add, drop or reorder a member alone. The includer defines
//   GV_FRAME_FIELD(type, glslName, cppName)
//   GV_FRAME_ARRAY(type, glslName, cppName, count)
// std140 places each member at its own alignment, C++ at its type's: the order below keeps
// every vec4/mat4 on 16 bytes and the scalars in groups of four, so that both agree (checked by
// tests/gl/test_layout.cpp, member by member, against the GL's reported offsets).
GV_FRAME_FIELD(mat4, gv_tree_from_ndc, treeFromNdc)        // NDC (x,y,z in [-1,1]) -> tree space, homogeneous
GV_FRAME_FIELD(mat4, gv_clip_from_tree, clipFromTree)      // tree space -> clip space (depth output)
GV_FRAME_FIELD(vec4, gv_viewport, viewport)                // width, height, 1/width, 1/height
GV_FRAME_FIELD(vec4, gv_light_dir, lightDir)               // tree-space direction towards the light, w = ambient
GV_FRAME_FIELD(uint, gv_frame, frame)                      // frame number written into usage/request stamps
GV_FRAME_FIELD(uint, gv_max_depth, maxDepth)               // deepest level rays may ask for
GV_FRAME_FIELD(uint, gv_request_capacity, requestCapacity) // entries of the request buffer
GV_FRAME_FIELD(uint, gv_flags, flags)                      // GV_FRAME_FLAG_* bits
GV_FRAME_FIELD(float, gv_opacity_threshold, opacityThreshold)  // early ray termination (default 0.99)
GV_FRAME_FIELD(float, gv_lod_bias, lodBias)                // added to the level chosen from the cone (+1 = finer)
GV_FRAME_FIELD(float, gv_step_factor, stepFactor)          // march step in voxels of the current level (default 0.5)
GV_FRAME_FIELD(float, gv_aperture_scale, apertureScale)    // multiplies the pixel footprint (1 = one pixel)
GV_FRAME_FIELD(vec4, gv_shading, shading)                  // x specular strength, y Blinn-Phong exponent,
                                                           // z opacity-driven LOD strength (GV_OPACITY_LOD),
                                                           // w tan of the light's angular radius (GV_SHADOWS)
GV_FRAME_FIELD(vec4, gv_transfer, transfer)                // transfer function: x domain min, y 1 / (max - min),
                                                           // z tree-space length its opacities are given for, w reserved
GV_FRAME_FIELD(uvec4, gv_clip_info, clipInfo)              // x: clip planes in use (<= GV_MAX_CLIP_PLANES), yzw reserved
GV_FRAME_ARRAY(vec4, gv_clip_planes, clipPlanes, GV_MAX_CLIP_PLANES)  // world half-spaces cut away: dot(xyz, p) + w > 0
GV_FRAME_FIELD(mat4, gv_world_from_tree, worldFromTree)    // the camera's model (tree -> world): directions to shade in
GV_FRAME_FIELD(mat4, gv_normal_from_tree, normalFromTree)  // its inverse transpose (upper 3x3): normals to world
GV_FRAME_FIELD(uvec4, gv_defines_check, definesCheck)      // x: GV_DEFINES_HASH of the volume's glslDefines(), which
                                                           // every march compares with its own; yzw reserved
GV_FRAME_FIELD(vec4, gv_lens_plane, lensPlane)             // thin lens (GV_LENS): the focal plane, tree space,
                                                           // (n, w) with dot(n, p) + w = 0 on it
GV_FRAME_FIELD(vec4, gv_lens, lens)                        // x: lens radius in tree units (0: pinhole), yzw reserved
GV_FRAME_FIELD(mat4, gv_tree_from_eye, treeFromEye)        // inverse(view * model): eye space (the camera at the origin
                                                           // looking down -z) -> tree space, for lens maps' rays
GV_FRAME_FIELD(vec4, gv_ray_map, rayMap)                   // the lens map's parameters (GV_RAY_MAP): fisheye x = half the
                                                           // field of view (radians); magnifier xy = disc centre, z = its
                                                           // radius (NDC, x scaled by width / height), w = zoom
