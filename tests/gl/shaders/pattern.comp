// Writes an integer pattern that the test recomputes on the CPU: exact on every driver.
#include "pattern_colour.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform writeonly image2D u_out;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, imageSize(u_out)))) return;
    imageStore(u_out, p, vec4(pattern_colour(uvec2(p))) / 255.0);
}
