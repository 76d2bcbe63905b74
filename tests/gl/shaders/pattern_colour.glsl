#ifndef PATTERN_COLOUR_GLSL
#define PATTERN_COLOUR_GLSL
// Must match patternColour() in test_shader_gl.cpp.
uvec4 pattern_colour(uvec2 p) {
    return uvec4((p.x * 7u) & 255u, (p.y * 13u) & 255u, ((p.x ^ p.y) * 3u) & 255u, 255u);
}
#endif
