// Independent reference for tests/gl/test_mandelbulb.cpp: sphere tracing of the Mandelbulb's
// distance estimate per pixel, no tree, no voxels, no cone march. The estimate is the producer's
// (mb_estimate of examples/common/mandelbulb.glsl, registered as "gv_producer.glsl"), the rays
// are gv_pixel_ray's (pixel centres unprojected through inverse(P V M), clipped to the unit cube).
// A hit is the first point where DE < u_epsilon * the pixel's cone diameter there.
#include "gv/config.glsl"
#include "gv_producer.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
// Per pixel (row 0 = bottom, like GL textures): x hit (0/1), y ray parameter of the hit (tree
// units from the near plane), z cone diameter there, w sphere-tracing steps.
layout(std430, binding = 6) writeonly buffer TraceOut { vec4 trace_out[]; };
uniform mat4 u_tree_from_ndc;
uniform ivec2 u_size;
uniform float u_epsilon;
uniform int u_max_steps;

vec3 trace_unproject(vec2 ndc, float z) {
    vec4 h = u_tree_from_ndc * vec4(ndc, z, 1.0);
    return h.xyz / h.w;
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, u_size))) return;
    vec2 ndc = (vec2(pixel) + 0.5) / vec2(u_size) * 2.0 - 1.0;
    vec2 ndcNext = ndc + vec2(2.0 / float(u_size.x), 0.0);
    vec3 near0 = trace_unproject(ndc, -1.0), far0 = trace_unproject(ndc, 1.0);
    vec3 near1 = trace_unproject(ndcNext, -1.0), far1 = trace_unproject(ndcNext, 1.0);
    float len = length(far0 - near0);
    vec3 dir = (far0 - near0) / len;
    dir = mix(dir, vec3(1e-8), lessThan(abs(dir), vec3(1e-8)));
    float coneNear = distance(near0, near1);
    float coneSlope = (distance(far0, far1) - coneNear) / len;
    vec3 inv = 1.0 / dir;
    vec3 a = -near0 * inv, b = (1.0 - near0) * inv;
    vec3 lo = min(a, b), hi = max(a, b);
    float t0 = max(max(lo.x, lo.y), max(lo.z, 0.0));
    float t1 = min(min(hi.x, hi.y), min(hi.z, len));
    vec4 result = vec4(0.0, -1.0, 0.0, 0.0);
    float t = t0;
    for (int i = 0; i < u_max_steps && t < t1; ++i) {
        float trap;
        float de = mb_estimate(near0 + t * dir, trap);
        float cone = coneNear + coneSlope * t;
        if (de < u_epsilon * cone) {
            result = vec4(1.0, t, cone, float(i));
            break;
        }
        t += de;
    }
    trace_out[pixel.y * u_size.x + pixel.x] = result;
}
