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
// Internal: the frame's bookkeeping of one ray (or query, gv/query.glsl).
void gv_note_ray_() {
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
}

GvRay gv_ray(vec3 origin, vec3 dir, float coneNear, float coneSlope) {
    gv_note_ray_();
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

#ifdef GV_RAY_MAP
// ---- Lens maps (seed §6.3.3): GV_RAY_MAP is one of the GV_RAY_MAP_* kinds (gv::LensMap) -----
// Declared for every kind (unused ones cost nothing): the kinds are GLSL constants, which the
// branches below compare like every other compile-time choice of the library, folded away.
layout(binding = GV_TEXTURE_RAY_MAP) uniform sampler2D gv_ray_map_directions;
layout(binding = GV_TEXTURE_RAY_ORIGINS) uniform sampler2D gv_ray_map_origins;

// Internal: the tree-space origin and direction (any length) of the ray the lens sends through
// window position `pixel`; false where it sends none (outside a fisheye's image circle, a zero
// direction in a ray map). `farEnd`: the magnifier's rays end at the far plane, dir reaching it.
bool gv_lens_ray_at_(vec2 pixel, out vec3 origin, out vec3 dir, out bool farEnd) {
    farEnd = GV_RAY_MAP == GV_RAY_MAP_MAGNIFIER;
    if (GV_RAY_MAP == GV_RAY_MAP_MAGNIFIER) {
        // Inside the disc, window positions move towards its centre by 1 / zoom: the
        // projection's rays of a smaller region spread over the disc.
        vec2 aspect = vec2(gv_viewport.x * gv_viewport.w, 1.0);
        vec2 q = (pixel * gv_viewport.zw * 2.0 - 1.0) * aspect;
        vec2 off = q - gv_ray_map.xy;
        if (dot(off, off) < gv_ray_map.z * gv_ray_map.z) q = gv_ray_map.xy + off / gv_ray_map.w;
        vec2 ndc = q / aspect;
        origin = gv_unproject_(ndc, -1.0);
        dir = gv_unproject_(ndc, 1.0) - origin;
        return true;
    }
    vec3 eyeOrigin = vec3(0.0), eyeDir;
    if (GV_RAY_MAP == GV_RAY_MAP_FISHEYE) {
        // Equidistant: the angle from the view axis is the radius times the half field of view,
        // over the largest circle that fits the image.
        vec2 u = (pixel - 0.5 * gv_viewport.xy) / (0.5 * min(gv_viewport.x, gv_viewport.y));
        float r = length(u);
        float theta = r * gv_ray_map.x;
        eyeDir = r > 1.0 ? vec3(0.0) : vec3(r > 0.0 ? sin(theta) * (u / r) : vec2(0.0), -cos(theta));
    } else if (GV_RAY_MAP == GV_RAY_MAP_PANORAMA) {
        // Longitude across the width (-180..180 degrees, 0 ahead), latitude up the height.
        vec2 a = (pixel * gv_viewport.zw * 2.0 - 1.0) * vec2(3.14159265, 1.57079633);
        eyeDir = vec3(cos(a.y) * sin(a.x), sin(a.y), -cos(a.y) * cos(a.x));
    } else {  // GV_RAY_MAP_TEXTURE
        vec2 uv = pixel * gv_viewport.zw;  // the map covers the viewport whatever its size
        eyeDir = textureLod(gv_ray_map_directions, uv, 0.0).xyz;
        if ((gv_flags & GV_FRAME_FLAG_RAY_ORIGINS) != 0u) eyeOrigin = textureLod(gv_ray_map_origins, uv, 0.0).xyz;
    }
    origin = (gv_tree_from_eye * vec4(eyeOrigin, 1.0)).xyz;
    dir = mat3(gv_tree_from_eye) * eyeDir;
    return dot(eyeDir, eyeDir) > 0.0;
}

// Internal: how far apart the rays of `pixel` and of its neighbour `pixel + step` are: x at
// their origins, y per unit of distance along them (unit directions). -1 where the neighbour
// has no ray.
vec2 gv_lens_spread_(vec2 pixel, vec2 step, vec3 origin, vec3 unitDir) {
    vec3 o, d;
    bool farEnd;
    if (!gv_lens_ray_at_(pixel + step, o, d, farEnd)) return vec2(-1.0);
    return vec2(distance(o, origin), distance(normalize(d), unitDir));
}

// Public (GV_RAY_MAP): the cone through window position `pixel` for the frame block's lens map
// (gv::RenderOptions::lensMap): the ray the map gives, and a cone as wide as the map's local
// footprint, measured against the neighbouring pixels on each axis (the nearer of the two sides,
// so that a seam or the magnifier's rim does not widen it): magnified regions read finer levels,
// compressed ones coarser. tMin >= tMax where the lens sends no ray. With GV_CLIP_PLANES, clipped
// to the frame block's planes too.
GvRay gv_lens_ray(vec2 pixel) {
    vec3 origin, dir;
    bool farEnd;
    bool made = gv_lens_ray_at_(pixel, origin, dir, farEnd);
    GvRay ray = gv_ray(origin, made ? dir : vec3(0.0, 0.0, 1.0), 0.0, 0.0);
    if (!made) {
        ray.tMax = ray.tMin - 1.0;
        return ray;
    }
    vec2 widest = vec2(0.0);
    for (int axis = 0; axis < 2; ++axis) {
        vec2 step = axis == 0 ? vec2(1.0, 0.0) : vec2(0.0, 1.0);
        vec2 ahead = gv_lens_spread_(pixel, step, ray.origin, ray.dir);
        vec2 behind = gv_lens_spread_(pixel, -step, ray.origin, ray.dir);
        vec2 nearer = ahead.y < 0.0 ? behind : behind.y < 0.0 ? ahead : (ahead.y < behind.y ? ahead : behind);
        widest = max(widest, nearer);
    }
    ray.coneNear = widest.x;
    ray.coneSlope = widest.y;
    if (GV_RAY_MAP == GV_RAY_MAP_TEXTURE) {
        // The map's own cone angle, where it gives one, instead of the neighbours' spread.
        float angle = textureLod(gv_ray_map_directions, pixel * gv_viewport.zw, 0.0).w;
        if (angle > 0.0) ray.coneSlope = angle;
    }
    if (farEnd) ray.tMax = min(ray.tMax, length(dir));
#ifdef GV_CLIP_PLANES
    gv_clip_ray_to_frame_planes(ray);
#endif
    return ray;
}
#endif // GV_RAY_MAP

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
