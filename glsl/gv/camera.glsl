// Primary rays from the per-frame camera (gv/frame.glsl): the same ray for a pixel whether the
// caller is the compute renderer or a user's fragment shader.
#ifndef GV_CAMERA_GLSL
#define GV_CAMERA_GLSL

#include "gv/cone_march.glsl"

// Internal: tree-space point of an NDC position.
vec3 gv_unproject_with_(mat4 treeFromNdc, vec2 ndcXY, float ndcZ) {
    vec4 h = treeFromNdc * vec4(ndcXY, ndcZ, 1.0);
    return h.xyz / h.w;
}
vec3 gv_unproject_(vec2 ndcXY, float ndcZ) { return gv_unproject_with_(gv_tree_from_ndc, ndcXY, ndcZ); }

// Public: a ray from a tree-space origin and direction; the cone's diameter is coneNear at t = 0
// and grows by coneSlope per unit t. Clipped to the unit cube (tMin >= tMax: it misses).
GvRay gv_ray(vec3 origin, vec3 dir, float coneNear, float coneSlope) {
#ifndef GV_NO_FEEDBACK
    // A draw outside beginFrame/endFrame (the frame block is closed, feedback off): each ray it
    // makes is counted, so that the next frame reports it (FrameStats::raysOutsideFrame) instead
    // of a silent image of stale or missing data. Shaders that mean it define GV_NO_FEEDBACK.
    if ((gv_flags & GV_FRAME_FLAG_CLOSED) != 0u) atomicAdd(gv_requests[GV_REQUEST_OUTSIDE_WORD], 1u);
    // In a frame: the frame made a ray (FrameStats::raysMade), so that a draw that covered no
    // pixel (a 0 x 0 viewport) is told from a frame that had nothing left to ask for. Read
    // first: one store per frame in the end, not one per ray.
    else if (gv_requests[GV_REQUEST_RAYS_WORD] == 0u) gv_requests[GV_REQUEST_RAYS_WORD] = 1u;
#endif
    GvRay ray;
    ray.origin = origin;
    ray.dir = normalize(dir);
    ray.dir = mix(ray.dir, vec3(1e-8), lessThan(abs(ray.dir), vec3(1e-8)));  // keep 1/dir finite
    ray.coneNear = coneNear;
    ray.coneSlope = coneSlope;
    vec2 span = gv_unit_cube_span(ray.origin, 1.0 / ray.dir);
    ray.tMin = max(span.x, 0.0);
    ray.tMax = span.y;
    return ray;
}

// Public: the cone through pixel centre `pixel` (window coordinates, +0.5 at centres) of a
// camera given by its NDC -> tree matrix (inverse of projection * view * model) and
// 1 / viewport size: per-instance rays (one model matrix per instance) in users' shaders.
// From the near to the far plane, clipped to the unit cube. The cone is the pixel's footprint,
// measured from the neighbouring pixel at both planes, so perspective and orthographic cameras
// both work. tMin >= tMax when the ray misses the volume.
GvRay gv_pixel_ray_with(vec2 pixel, mat4 treeFromNdc, vec2 invViewport) {
    vec2 ndc = pixel * invViewport * 2.0 - 1.0;
    vec2 ndcNext = ndc + vec2(2.0 * invViewport.x, 0.0);
    vec3 near0 = gv_unproject_with_(treeFromNdc, ndc, -1.0), far0 = gv_unproject_with_(treeFromNdc, ndc, 1.0);
    vec3 near1 = gv_unproject_with_(treeFromNdc, ndcNext, -1.0), far1 = gv_unproject_with_(treeFromNdc, ndcNext, 1.0);
    float length0 = length(far0 - near0);
    float coneNear = distance(near0, near1);
    GvRay ray = gv_ray(near0, far0 - near0, coneNear, (distance(far0, far1) - coneNear) / length0);
    ray.tMax = min(ray.tMax, length0);
    return ray;
}

// Public: restricts the ray to a tree-space box (one object of several sharing a tree, a
// proxy box, a clip box).
void gv_clip_ray_to_box(inout GvRay ray, vec3 boxMin, vec3 boxMax) {
    vec3 invDir = 1.0 / ray.dir;
    vec3 t0 = (boxMin - ray.origin) * invDir, t1 = (boxMax - ray.origin) * invDir;
    vec3 lo = min(t0, t1), hi = max(t0, t1);
    ray.tMin = max(ray.tMin, max(lo.x, max(lo.y, lo.z)));
    ray.tMax = min(ray.tMax, min(hi.x, min(hi.y, hi.z)));
}

// Public: restricts the ray to the side of a tree-space plane where dot(plane.xyz, p) + plane.w
// <= 0 (the other side is cut away: tMin >= tMax when nothing is left).
void gv_clip_ray_to_plane(inout GvRay ray, vec4 plane) {
    float at0 = dot(plane.xyz, ray.origin) + plane.w, slope = dot(plane.xyz, ray.dir);
    if (abs(slope) < 1e-12) {
        if (at0 > 0.0) ray.tMax = ray.tMin;  // parallel, on the removed side
        return;
    }
    float t = -at0 / slope;
    if (slope > 0.0) ray.tMax = min(ray.tMax, t);
    else ray.tMin = max(ray.tMin, t);
}

// Public: the frame block's clip planes (gv::RenderOptions::clipPlanes, world space) applied to
// a ray of the tree space that `worldFromTree` places in the world (an instance's model). A point
// x_w = M x_t is cut where dot(plane, M (x_t, 1)) > 0, so the tree-space plane is transpose(M) plane.
void gv_clip_ray_to_world_planes(inout GvRay ray, mat4 worldFromTree) {
#ifdef GV_CHECK_BOUNDS
    gv_in_bounds_(GV_BOUNDS_KIND_CLIP_PLANES, gv_clip_info.x, GV_MAX_CLIP_PLANES + 1u);  // counted only: the loop clamps
#endif
    for (uint i = 0u; i < min(gv_clip_info.x, GV_MAX_CLIP_PLANES); ++i)
        gv_clip_ray_to_plane(ray, transpose(worldFromTree) * gv_clip_planes[i]);
}

// Public: the same for the frame block's camera (its model, gv_world_from_tree).
void gv_clip_ray_to_frame_planes(inout GvRay ray) { gv_clip_ray_to_world_planes(ray, gv_world_from_tree); }

// Public: the same for the frame block's camera (gv::Volume::renderFrame / beginFrame); with
// GV_CLIP_PLANES defined, clipped to the frame block's planes too. A compile-time choice: the
// plane loop, even run zero times, costs 5 % of a converged llvmpipe sphere frame, so the
// library's renderer compiles it in only for renders that have planes.
GvRay gv_pixel_ray(vec2 pixel) {
    GvRay ray = gv_pixel_ray_with(pixel, gv_tree_from_ndc, gv_viewport.zw);
#ifdef GV_CLIP_PLANES
    gv_clip_ray_to_frame_planes(ray);
#endif
    return ray;
}

// Public: ends the ray at a GL window-space depth (e.g. from the scene's depth buffer), for a
// camera given by its NDC -> tree matrix and 1 / viewport size (per-instance rays).
void gv_clip_ray_to_depth_with(inout GvRay ray, vec2 pixel, float windowDepth, mat4 treeFromNdc, vec2 invViewport) {
    vec2 ndc = pixel * invViewport * 2.0 - 1.0;
    vec3 stop = gv_unproject_with_(treeFromNdc, ndc, windowDepth * 2.0 - 1.0);
    ray.tMax = min(ray.tMax, dot(stop - ray.origin, ray.dir));
}

// Public: starts the ray at a GL window-space depth (the front layer of a proxy or clip pair).
void gv_start_ray_at_depth_with(inout GvRay ray, vec2 pixel, float windowDepth, mat4 treeFromNdc, vec2 invViewport) {
    vec2 ndc = pixel * invViewport * 2.0 - 1.0;
    vec3 start = gv_unproject_with_(treeFromNdc, ndc, windowDepth * 2.0 - 1.0);
    ray.tMin = max(ray.tMin, dot(start - ray.origin, ray.dir));
}

// Public: the same two for the frame block's camera.
void gv_clip_ray_to_depth(inout GvRay ray, vec2 pixel, float windowDepth) {
    gv_clip_ray_to_depth_with(ray, pixel, windowDepth, gv_tree_from_ndc, gv_viewport.zw);
}
void gv_start_ray_at_depth(inout GvRay ray, vec2 pixel, float windowDepth) {
    gv_start_ray_at_depth_with(ray, pixel, windowDepth, gv_tree_from_ndc, gv_viewport.zw);
}

// Public: GL window-space depth of the point at parameter t for a tree -> clip matrix
// (projection * view * model); 1 when t < 0: nothing hit.
float gv_window_depth_with(GvRay ray, float t, mat4 clipFromTree) {
    if (t < 0.0) return 1.0;
    vec4 clip = clipFromTree * vec4(ray.origin + t * ray.dir, 1.0);
    return clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
}

// Public: the same for the frame block's camera.
float gv_window_depth(GvRay ray, float t) { return gv_window_depth_with(ray, t, gv_clip_from_tree); }

#endif // GV_CAMERA_GLSL
