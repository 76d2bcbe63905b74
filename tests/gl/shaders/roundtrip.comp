// out[i] = in[i] * 3 + i: proves CPU writes reach the GPU and GPU writes reach the CPU.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { uint in_values[]; };
layout(std430, binding = 1) writeonly buffer Out { uint out_values[]; };
uniform uint u_count;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i < u_count) out_values[i] = in_values[i] * 3u + i;
}
