// gvexample::ProxyVolumeProgram (gl_scene.hpp): a volume traced by the fragments of a proxy box.
// The vertex stage rasterises the box; each fragment builds its pixel's cone from the draw's own
// matrices, restricts it to the box and traces it with the library's GLSL API. Compiled with the
// volume's defines (gv::Volume::glslDefines); GLS_VERTEX_STAGE selects the vertex shader.
//
// GVX_INSTANCED: one instanced draw of many boxes; each instance's matrices and parameters come
// from the GvxProxyInstance buffer (ProxyVolumeProgram::drawInstances) instead of uniforms.
// Shade hooks (ProxyProgramDesc::shadeHookGlsl, compiled with GV_CUSTOM_SHADE) read the
// fragment's instance through the globals gvx_instance_params and gvx_world_from_tree.
#ifdef GVX_INSTANCED
struct GvxProxyInstance {  // std430, gvexample::ProxyVolumeProgram's GpuInstance
    mat4 clipFromMesh;     // projection * view * boxModel * translate(0.5)
    mat4 treeFromNdc;      // inverse(projection * view * volumeModel)
    mat4 clipFromTree;     // projection * view * volumeModel
    mat4 boxFromTree;      // inverse(boxModel) * volumeModel
    mat4 worldFromTree;    // volumeModel
    vec4 params;           // ProxyInstance::params
};
layout(std430, binding = GVX_BINDING_INSTANCES) readonly buffer GvxInstances { GvxProxyInstance gvx_instances[]; };
#endif

#ifdef GLS_VERTEX_STAGE
layout(location = 0) in vec3 a_position;  // cube mesh, [-0.5, 0.5]^3
#ifdef GVX_INSTANCED
flat out int v_instance;
void main() {
    v_instance = gl_InstanceID;
    gl_Position = gvx_instances[gl_InstanceID].clipFromMesh * vec4(a_position, 1.0);
}
#else
uniform mat4 u_clip_from_mesh;            // projection * view * boxModel * translate(0.5)

void main() { gl_Position = u_clip_from_mesh * vec4(a_position, 1.0); }
#endif
#else
#include "gv/gigavoxels.glsl"

#ifdef GVX_INSTANCED
flat in int v_instance;
#else
uniform mat4 u_tree_from_ndc;   // inverse(projection * view * volumeModel)
uniform mat4 u_clip_from_tree;  // projection * view * volumeModel
uniform mat4 u_box_from_tree;   // inverse(boxModel) * volumeModel: tree space -> box [0,1]^3
uniform mat4 u_world_from_tree; // volumeModel
uniform vec4 u_instance_params; // ProxyVolumeProgram::draw's params
#endif
uniform vec2 u_inv_viewport;    // 1 / framebuffer size
layout(location = 0) out vec4 o_colour;

// What hooks may read: the drawn instance's parameters and placement.
vec4 gvx_instance_params;
mat4 gvx_world_from_tree;
mat4 gvx_box_from_tree;

// Restricts the ray to the proxy box. The box may be rotated against the tree: the ray is
// mapped into box coordinates by an affine map, under which origin + t * dir keeps its t, so
// the slab test's parameters are the tree-space ray's.
void clip_to_proxy_box(inout GvRay ray) {
    vec3 o = (gvx_box_from_tree * vec4(ray.origin, 1.0)).xyz;
    vec3 d = mat3(gvx_box_from_tree) * ray.dir;
    d = mix(d, vec3(1e-8), lessThan(abs(d), vec3(1e-8)));
    vec3 t0 = -o / d, t1 = (1.0 - o) / d;
    vec3 lo = min(t0, t1), hi = max(t0, t1);
    ray.tMin = max(ray.tMin, max(lo.x, max(lo.y, lo.z)));
    ray.tMax = min(ray.tMax, min(hi.x, min(hi.y, hi.z)));
}

void main() {
#ifdef GVX_INSTANCED
    mat4 treeFromNdc = gvx_instances[v_instance].treeFromNdc;
    mat4 clipFromTree = gvx_instances[v_instance].clipFromTree;
    gvx_box_from_tree = gvx_instances[v_instance].boxFromTree;
    gvx_world_from_tree = gvx_instances[v_instance].worldFromTree;
    gvx_instance_params = gvx_instances[v_instance].params;
#else
    mat4 treeFromNdc = u_tree_from_ndc;
    mat4 clipFromTree = u_clip_from_tree;
    gvx_box_from_tree = u_box_from_tree;
    gvx_world_from_tree = u_world_from_tree;
    gvx_instance_params = u_instance_params;
#endif
    GvRay ray = gv_pixel_ray_with(gl_FragCoord.xy, treeFromNdc, u_inv_viewport);
    clip_to_proxy_box(ray);
    gv_clip_ray_to_world_planes(ray, gvx_world_from_tree);  // RenderOptions::clipPlanes, per instance
    if (!(ray.tMin < ray.tMax)) discard;
    GvMarchResult r = gv_cone_trace(ray);
    if (r.color.a <= 0.0) discard;
    o_colour = r.color;
    gl_FragDepth = gv_window_depth_with(ray, r.hitT, clipFromTree);
}

#include "gvx_proxy_hook.glsl"  // ProxyProgramDesc::shadeHookGlsl (empty without a hook)
#endif
