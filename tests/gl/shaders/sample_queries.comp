// Point and region queries of the GLSL API from a compute shader (tests/gl/test_fragment.cpp):
// the whole API through its one include, no renderer involved.
#include "gv/gigavoxels.glsl"

layout(local_size_x = 1) in;
layout(std430, binding = 15) buffer Queries { vec4 q[]; };  // in: (point, lod or size); out: colour

uniform int u_region;  // 0: q.w is a level of detail (gv_sample_lod), 1: a cube side (gv_sample_region)

void main() {
    vec4 query = q[gl_GlobalInvocationID.x];
    q[gl_GlobalInvocationID.x] = u_region == 0 ? gv_sample_lod(query.xyz, query.w, false)
                                               : gv_sample_region(query.xyz, query.w, false);
}
