// The members of the GigaSpace frame block GvSpaceFrame (gv/space/space.glsl), in order: the one
// list that the GLSL block and its C++ mirror (gv::SpaceFrameUniforms, src/gv/space_frame.hpp)
// expand, as gv/frame_fields.glsl does for voxel trees. std140: the dvec4 first (32-byte
// aligned), then vec4s, then scalars in groups of four, then the uvec4 arrays;
// tests/gl/test_space.cpp checks every offset against the C++ mirror.
//
// Space coordinates are doubles where a deep zoom needs them (the eye and the anchor's chain):
// a float holds 24 bits, 3^15 for a 27-tree, while a Menger sponge renders to level 26.
GV_FRAME_FIELD(dvec4, gv_space_eye, eye)                // xyz: the eye, space coordinates; w unused
// The anchor's chain: the anchor (the deepest cached node holding the eye, chosen by the CPU
// every frame) and its ancestors, level l at [l] for l <= gv_space_anchor_level. The CPU works
// their boxes out with the descent's own operations (gv_space_child_box), which round alike
// on every IEEE machine, so they are the very boxes descents compute. A descent starts at the
// deepest of them that holds its point.
GV_FRAME_ARRAY(dvec4, gv_space_chain_box, chainBox, GV_SPACE_CHAIN_LEVELS)  // min corner xyz, side w
GV_FRAME_FIELD(vec4, gv_space_right, right)             // unit right vector; w: tan(half the horizontal field of view)
GV_FRAME_FIELD(vec4, gv_space_up, up)                   // unit up vector; w: tan(half the vertical field of view)
GV_FRAME_FIELD(vec4, gv_space_forward, forward)         // unit view direction; w: cone diameter per unit distance (a pixel)
GV_FRAME_FIELD(vec4, gv_space_viewport, viewport)       // width, height, 1/width, 1/height
GV_FRAME_FIELD(vec4, gv_space_light, light)             // unit direction towards the light; w: ambient
GV_FRAME_FIELD(uint, gv_space_frame, frame)             // frame number written into usage/request stamps
GV_FRAME_FIELD(uint, gv_space_max_depth, maxDepth)      // deepest level rays descend to
GV_FRAME_FIELD(uint, gv_space_request_capacity, requestCapacity)  // entries of the request buffer
GV_FRAME_FIELD(uint, gv_space_flags, flags)             // GV_FRAME_FLAG_NO_FEEDBACK or 0
GV_FRAME_FIELD(uint, gv_space_anchor_level, anchorLevel)// level of the anchor: the chain's last entry
GV_FRAME_FIELD(float, gv_space_lod_bias, lodBias)       // added to the level the cone asks for (+1 = finer)
GV_FRAME_FIELD(float, gv_space_lod_resolution, lodResolution)  // a node is fine enough once its side / this is below the cone
GV_FRAME_FIELD(uint, gv_space_reserved, reserved)       // pads the scalars to 16 bytes
GV_FRAME_ARRAY(uvec4, gv_space_chain_node, chainNode, GV_SPACE_CHAIN_LEVELS / 4u)  // the chain's nodes: level l at [l / 4][l % 4]
