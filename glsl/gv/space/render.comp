// The GigaSpace renderer: one ray per pixel through the space's node type (tree or BVH),
// each node's brick marched by its brick type; the nearest hit lit with a Lambert term.
// Writes premultiplied colour (transparent where nothing was hit) and, for tests and tools, the
// hit: (t, id bits, level, 1) or (-1, 0, 0, 0).
#include "gv/space/node_type.glsl"  // tree.glsl or bvh.glsl: written by gv::Space from SpaceDesc::nodeType

layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = GV_SPACE_IMAGE_COLOR) writeonly uniform image2D u_color;
layout(rgba32f, binding = GV_SPACE_IMAGE_HIT) writeonly uniform image2D u_hit;

// Entry and exit parameters of the ray with the unit cube (exit < entry: missed).
dvec2 gv_space_unit_cube_span(dvec3 o, dvec3 invDir) {
    dvec3 t1 = (dvec3(0.0) - o) * invDir;
    dvec3 t2 = (dvec3(1.0) - o) * invDir;
    dvec3 tn = min(t1, t2), tf = max(t1, t2);
    return dvec2(max(max(tn.x, tn.y), tn.z), min(min(tf.x, tf.y), tf.z));
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (pixel.x >= int(gv_space_viewport.x) || pixel.y >= int(gv_space_viewport.y)) return;
    vec2 ndc = (vec2(pixel) + 0.5) * gv_space_viewport.zw * 2.0 - 1.0;
    GvSpaceRay ray;
    ray.origin = gv_space_eye.xyz;
    ray.dir = normalize(gv_space_forward.xyz + ndc.x * gv_space_right.w * gv_space_right.xyz +
                        ndc.y * gv_space_up.w * gv_space_up.xyz);
    ray.coneSlope = gv_space_forward.w;
    vec3 safeDir = mix(ray.dir, vec3(1e-30), equal(ray.dir, vec3(0.0)));
    dvec2 span = gv_space_unit_cube_span(ray.origin, 1.0 / dvec3(safeDir));
    ray.tMin = max(span.x, 0.0);
    ray.tMax = span.y;
    vec4 color = vec4(0.0);
    vec4 hitOut = vec4(-1.0, 0.0, 0.0, 0.0);
    if (ray.tMin < ray.tMax) {
        uint visits;
        GvSpaceHit hit = gv_space_march(ray, visits);
        if ((gv_space_flags & GV_FRAME_FLAG_NO_FEEDBACK) == 0u) atomicAdd(gv_requests[GV_SPACE_FEEDBACK_VISITS_WORD], visits);
        if (hit.t >= 0.0) {
            vec3 l = gv_space_light.xyz;
            float ambient = gv_space_light.w;
            float diffuse = max(dot(hit.normal, l), 0.0);
            color = vec4(hit.color * (ambient + (1.0 - ambient) * diffuse), 1.0);
            hitOut = vec4(hit.t, uintBitsToFloat(hit.id), float(hit.level), 1.0);
        }
        // Translucent matter in front of the hit (or of the background), front to back.
        color = hit.accum + (1.0 - hit.accum.a) * color;
    }
    imageStore(u_color, pixel, color);
    imageStore(u_hit, pixel, hitOut);
}
