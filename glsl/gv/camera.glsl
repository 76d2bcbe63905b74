// Primary rays from the per-frame camera (gv/frame.glsl): the same ray for a pixel whether the
// caller is the compute renderer or a user's fragment shader.
#ifndef GV_CAMERA_GLSL
#define GV_CAMERA_GLSL

#include "gv/cone_march.glsl"

// Internal: tree-space point of an NDC position.
vec3 gv_unproject_(vec2 ndcXY, float ndcZ) {
    vec4 h = gv_tree_from_ndc * vec4(ndcXY, ndcZ, 1.0);
    return h.xyz / h.w;
}

// Public: the cone through pixel centre `pixel` (window coordinates, +0.5 at centres), from the
// near to the far plane, clipped to the unit cube. The cone is the pixel's footprint, measured
// from the neighbouring pixel at both planes, so perspective and orthographic cameras both work.
// tMin >= tMax when the ray misses the volume.
GvRay gv_pixel_ray(vec2 pixel) {
    vec2 ndc = pixel * gv_viewport.zw * 2.0 - 1.0;
    vec2 ndcNext = ndc + vec2(2.0 * gv_viewport.z, 0.0);
    vec3 near0 = gv_unproject_(ndc, -1.0), far0 = gv_unproject_(ndc, 1.0);
    vec3 near1 = gv_unproject_(ndcNext, -1.0), far1 = gv_unproject_(ndcNext, 1.0);
    float length0 = length(far0 - near0);
    GvRay ray;
    ray.origin = near0;
    ray.dir = (far0 - near0) / length0;
    ray.dir = mix(ray.dir, vec3(1e-8), lessThan(abs(ray.dir), vec3(1e-8)));  // keep 1/dir finite
    ray.coneNear = distance(near0, near1);
    ray.coneSlope = (distance(far0, far1) - ray.coneNear) / length0;
    vec2 span = gv_unit_cube_span(ray.origin, 1.0 / ray.dir);
    ray.tMin = max(span.x, 0.0);
    ray.tMax = min(span.y, length0);
    return ray;
}

// Public: ends the ray at a GL window-space depth (e.g. from the scene's depth buffer).
void gv_clip_ray_to_depth(inout GvRay ray, vec2 pixel, float windowDepth) {
    vec2 ndc = pixel * gv_viewport.zw * 2.0 - 1.0;
    vec3 stop = gv_unproject_(ndc, windowDepth * 2.0 - 1.0);
    ray.tMax = min(ray.tMax, dot(stop - ray.origin, ray.dir));
}

// Public: GL window-space depth of the point at parameter t (1 when t < 0: nothing hit).
float gv_window_depth(GvRay ray, float t) {
    if (t < 0.0) return 1.0;
    vec4 clip = gv_clip_from_tree * vec4(ray.origin + t * ray.dir, 1.0);
    return clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
}

#endif // GV_CAMERA_GLSL
