// gvexample::ProxyVolumeProgram (gl_scene.hpp): a volume traced by the fragments of a proxy box.
// The vertex stage rasterises the box; each fragment builds its pixel's cone from the draw's own
// matrices, restricts it to the box and traces it with the library's GLSL API. Compiled with the
// volume's defines (gvexample::volumeDefines); GLS_VERTEX_STAGE selects the vertex shader.
#ifdef GLS_VERTEX_STAGE
layout(location = 0) in vec3 a_position;  // cube mesh, [-0.5, 0.5]^3
uniform mat4 u_clip_from_mesh;            // projection * view * boxModel * translate(0.5)

void main() { gl_Position = u_clip_from_mesh * vec4(a_position, 1.0); }
#else
#include "gv/gigavoxels.glsl"

uniform mat4 u_tree_from_ndc;   // inverse(projection * view * volumeModel)
uniform mat4 u_clip_from_tree;  // projection * view * volumeModel
uniform mat4 u_box_from_tree;   // inverse(boxModel) * volumeModel: tree space -> box [0,1]^3
uniform vec2 u_inv_viewport;    // 1 / framebuffer size
layout(location = 0) out vec4 o_colour;

// Restricts the ray to the proxy box. The box may be rotated against the tree: the ray is
// mapped into box coordinates by an affine map, under which origin + t * dir keeps its t, so
// the slab test's parameters are the tree-space ray's.
void clip_to_proxy_box(inout GvRay ray) {
    vec3 o = (u_box_from_tree * vec4(ray.origin, 1.0)).xyz;
    vec3 d = mat3(u_box_from_tree) * ray.dir;
    d = mix(d, vec3(1e-8), lessThan(abs(d), vec3(1e-8)));
    vec3 t0 = -o / d, t1 = (1.0 - o) / d;
    vec3 lo = min(t0, t1), hi = max(t0, t1);
    ray.tMin = max(ray.tMin, max(lo.x, max(lo.y, lo.z)));
    ray.tMax = min(ray.tMax, min(hi.x, min(hi.y, hi.z)));
}

void main() {
    GvRay ray = gv_pixel_ray_with(gl_FragCoord.xy, u_tree_from_ndc, u_inv_viewport);
    clip_to_proxy_box(ray);
    if (!(ray.tMin < ray.tMax)) discard;
    GvMarchResult r = gv_cone_trace(ray);
    if (r.color.a <= 0.0) discard;
    o_colour = r.color;
    gl_FragDepth = gv_window_depth_with(ray, r.hitT, u_clip_from_tree);
}
#endif
