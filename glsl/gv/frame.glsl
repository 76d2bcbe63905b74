// Per-frame renderer parameters (std140 uniform block GvFrame). Its members and what each holds:
// gv/frame_fields.glsl, the list that the C++ mirror gv::FrameUniforms (src/gv/frame_uniforms.hpp)
// expands too; tests/gl/test_layout.cpp checks every member's offset against the GL's.
#ifndef GV_FRAME_GLSL
#define GV_FRAME_GLSL

#include "gv/layout.glsl"

#define GV_FRAME_FIELD(type, glslName, cppName) type glslName;
#define GV_FRAME_ARRAY(type, glslName, cppName, count) type glslName[count];
layout(std140, binding = GV_BINDING_FRAME_UBO) uniform GvFrame {
#include "gv/frame_fields.glsl"
};
#undef GV_FRAME_FIELD
#undef GV_FRAME_ARRAY

#endif // GV_FRAME_GLSL
