// The library's compute renderer: a thin main() around gv_cone_march (gv/cone_march.glsl).
// Writes premultiplied RGBA and GL window-space depth (1 = nothing hit).
#include "gv/cone_march.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = GV_IMAGE_COLOR) uniform writeonly image2D gv_out_color;
layout(r32f, binding = GV_IMAGE_DEPTH) uniform writeonly image2D gv_out_depth;
layout(binding = GV_TEXTURE_INPUT_DEPTH) uniform sampler2D gv_in_depth;
#ifdef GV_RENDER_STATS
layout(std430, binding = GV_BINDING_RENDER_STATS) buffer GvRenderStats { uint gv_render_stats[]; };
#endif

vec3 gv_unproject_(vec2 ndcXY, float ndcZ) {
    vec4 h = gv_tree_from_ndc * vec4(ndcXY, ndcZ, 1.0);
    return h.xyz / h.w;
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(gv_viewport.xy)))) return;

    // Ray through the pixel centre from the near to the far plane; the cone is the pixel's
    // footprint, measured from the neighbouring pixel at both planes (perspective or ortho).
    vec2 ndc = (vec2(pixel) + 0.5) * gv_viewport.zw * 2.0 - 1.0;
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
    if ((gv_flags & GV_FRAME_FLAG_INPUT_DEPTH) != 0u) {
        // An OpenGL depth buffer ends the ray: opaque geometry hides what lies behind it.
        float windowDepth = texelFetch(gv_in_depth, pixel, 0).r;
        vec3 stop = gv_unproject_(ndc, windowDepth * 2.0 - 1.0);
        ray.tMax = min(ray.tMax, dot(stop - ray.origin, ray.dir));
    }

    GvMarchResult r;
    r.color = vec4(0.0);
    r.hitT = -1.0;
    if (ray.tMin < ray.tMax) r = gv_cone_march(ray);
#ifdef GV_RENDER_STATS
    if (ray.tMin < ray.tMax) {
        atomicAdd(gv_render_stats[0], 1u);
        atomicAdd(gv_render_stats[1], r.steps);
        atomicAdd(gv_render_stats[2], r.visits);
    }
#endif

    float depth = 1.0;
    if (r.hitT >= 0.0) {
        vec4 clip = gv_clip_from_tree * vec4(ray.origin + r.hitT * ray.dir, 1.0);
        depth = clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
    }
    imageStore(gv_out_color, pixel, r.color);
    imageStore(gv_out_depth, pixel, vec4(depth));
}
