// The members of the GigaSpace frame block GvSpaceFrame (gv/space/space.glsl), in order: the one
// list that the GLSL block and its C++ mirror (gv::SpaceFrameUniforms, src/gv/space.cpp) expand,
// as gv/frame_fields.glsl does for voxel trees. std140: the two dvec4 first (32-byte aligned),
// then vec4s, then scalars in groups of four; tests/gl/test_space.cpp checks every offset.
//
// Space coordinates are doubles where a deep zoom needs them (the eye and the anchor): a float
// holds 24 bits, 3^15 for a 27-tree, while a Menger sponge renders to level 24 and beyond.
GV_FRAME_FIELD(dvec4, gv_space_eye, eye)                // xyz: the eye, space coordinates; w unused
GV_FRAME_FIELD(dvec4, gv_space_anchor, anchor)          // xyz: min corner of the anchor node, w: its side
GV_FRAME_FIELD(vec4, gv_space_right, right)             // unit right vector; w: tan(half the horizontal field of view)
GV_FRAME_FIELD(vec4, gv_space_up, up)                   // unit up vector; w: tan(half the vertical field of view)
GV_FRAME_FIELD(vec4, gv_space_forward, forward)         // unit view direction; w: cone diameter per unit distance (a pixel)
GV_FRAME_FIELD(vec4, gv_space_viewport, viewport)       // width, height, 1/width, 1/height
GV_FRAME_FIELD(vec4, gv_space_light, light)             // unit direction towards the light; w: ambient
GV_FRAME_FIELD(uint, gv_space_frame, frame)             // frame number written into usage/request stamps
GV_FRAME_FIELD(uint, gv_space_max_depth, maxDepth)      // deepest level rays descend to
GV_FRAME_FIELD(uint, gv_space_request_capacity, requestCapacity)  // entries of the request buffer
GV_FRAME_FIELD(uint, gv_space_flags, flags)             // GV_FRAME_FLAG_NO_FEEDBACK or 0
GV_FRAME_FIELD(uint, gv_space_anchor_node, anchorNode)  // node where descents of points inside the anchor start
GV_FRAME_FIELD(uint, gv_space_anchor_level, anchorLevel)// its level
GV_FRAME_FIELD(float, gv_space_lod_bias, lodBias)       // added to the level the cone asks for (+1 = finer)
GV_FRAME_FIELD(float, gv_space_lod_resolution, lodResolution)  // a node is fine enough once its side / this is below the cone
GV_FRAME_FIELD(uvec4, gv_space_reserved, reserved)     // pads the block to 192 bytes (a multiple of 32)
