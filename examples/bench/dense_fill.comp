// Dense baseline, step 1: fills RGBA8 colour and normal 3D textures at resolution R with the
// same producer function the sparse tree uses (gv_produce_voxel), voxel size 1/R.
#include "gv/config.glsl"  // the producer may read the configuration block (GV_BRANCHING, ...)
#include "gv_producer.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
layout(rgba8, binding = 0) uniform writeonly image3D u_colour;
layout(rgba8, binding = 1) uniform writeonly image3D u_normal;
uniform int u_resolution;

void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, ivec3(u_resolution)))) return;
    float voxel = 1.0 / float(u_resolution);
    vec4 channels[4];
    gv_produce_voxel((vec3(v) + 0.5) * voxel, voxel, 0u, channels);
    imageStore(u_colour, v, channels[0]);
    imageStore(u_normal, v, channels[1]);
}
