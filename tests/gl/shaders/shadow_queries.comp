// Soft shadows from a compute shader (tests/gl/test_shadows.cpp): for each point, the visibility
// of a sphere light by one cone (gv_shadow_cone) and by the mean of 64 thin cones to points
// spread over the disc the light shows the point, rings of equal area, every other one turned
// half a step. Both ask for what they miss, so frames between beginFrame and endFrame converge.
#include "gv/gigavoxels.glsl"

layout(local_size_x = 1) in;
layout(std430, binding = 15) buffer Queries { vec4 q[]; };  // in: (point, -); out: (cone, brute force, thin cones run, -)

uniform vec4 u_light;          // tree-space centre, radius
uniform float u_start;         // start diameter of every cone

void main() {
    vec3 p = q[gl_GlobalInvocationID.x].xyz;
    float cone = gv_shadow_cone(p, u_light.xyz, u_light.w, u_start, true);
    vec3 dir = normalize(u_light.xyz - p);
    vec3 u = normalize(cross(dir, abs(dir.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
    vec3 v = cross(dir, u);
    float sum = 0.0;
    const int kRings = 8, kPerRing = 8;
    int taken = 0;
    for (int k = 0; k < kRings * kPerRing; ++k) {
        int i = k / kPerRing, j = k - i * kPerRing;
        float r = u_light.w * sqrt((float(i) + 0.5) / float(kRings));
        float a = 6.2831853 * (float(j) + 0.5 * float(i % 2)) / float(kPerRing);
        float vis = gv_shadow_cone(p, u_light.xyz + r * (cos(a) * u + sin(a) * v), 0.0, u_start, true);
        sum += vis;
        ++taken;
    }
    q[gl_GlobalInvocationID.x] = vec4(cone, sum / float(kRings * kPerRing), float(taken), 0.0);
}
