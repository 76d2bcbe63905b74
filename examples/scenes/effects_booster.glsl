// GigaVoxels as an effects booster for OpenGL surfaces (examples/23-effects-booster; seed §7.6):
// rasterised quads whose fragment shaders cast cones into the voxel scene's tree. The floor
// receives a soft shadow (gv_shadow_cone towards a sphere light) and voxel-cone ambient occlusion
// (five wide cones over its hemisphere); the mirror reflects the scene through one cone whose
// aperture grows with the roughness (wider cones read coarser, cheaper levels); the glass slab's
// front face bends the view ray by Snell's law, carries it through the slab's thickness and traces
// it on from the back face, parallel to where it came in. GLS_VERTEX_STAGE: the quad's vertices.
uniform vec3 u_quad_centre, u_quad_u, u_quad_v;  // world: centre and half-axes; normal = normalize(cross(u, v))

#ifdef GLS_VERTEX_STAGE
uniform mat4 u_clip_from_world;
out vec3 v_world;
void main() {
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1) * 2.0 - 1.0;  // strip: (-,-) (+,-) (-,+) (+,+)
    v_world = u_quad_centre + corner.x * u_quad_u + corner.y * u_quad_v;
    gl_Position = u_clip_from_world * vec4(v_world, 1.0);
}

#else
#include "gv/gigavoxels.glsl"
in vec3 v_world;
uniform int u_material;           // 0 floor, 1 mirror, 2 glass slab
uniform int u_output;             // 0 colour, 1 the traced cone's opacity alone (tests)
uniform mat4 u_tree_from_world;
uniform float u_tree_per_world;
uniform vec3 u_eye;               // world
uniform float u_pixel_slope;      // the camera's cone: diameter per unit distance (world)
uniform vec4 u_tree_light;        // tree space: centre, radius
uniform vec3 u_light_dir;         // world, towards the light (the floor's diffuse term)
uniform vec3 u_environment;       // what a cone that meets nothing sees
uniform vec3 u_albedo;            // floor colour; mirror and glass tint
uniform float u_ambient;
uniform float u_roughness;        // mirror: 0 = a perfect mirror
uniform float u_ior, u_thickness; // glass slab: refractive index, thickness (world)
uniform float u_ao_distance;      // floor: reach of the occlusion cones (world)
layout(location = 0) out vec4 o_colour;

// One cone from world point p along world direction d, as wide as `diameter` there and growing by
// `slope` per unit length: the scene's premultiplied colour over the environment.
vec4 trace(vec3 p, vec3 d, float diameter, float slope) {
    vec3 origin = (u_tree_from_world * vec4(p, 1.0)).xyz;
    GvRay ray = gv_ray(origin, mat3(u_tree_from_world) * d, diameter * u_tree_per_world, slope);
    return gv_cone_trace(ray).color;
}

// What part of the hemisphere above p (world normal n) is open: five cones of 60 degrees.
float ambient_occlusion(vec3 p, vec3 n, float footprint) {
    vec3 t = normalize(cross(n, abs(n.y) < 0.9 ? vec3(0, 1, 0) : vec3(1, 0, 0))), b = cross(n, t);
    vec3 dirs[5] = vec3[5](n, normalize(n + t), normalize(n - t), normalize(n + b), normalize(n - b));
    vec3 tp = (u_tree_from_world * vec4(p, 1.0)).xyz;
    float reach = u_ao_distance * u_tree_per_world, open = 0.0;
    for (int i = 0; i < 5; ++i) {
        vec3 dir = normalize(mat3(u_tree_from_world) * dirs[i]);
        // A "light" as wide as the cone at its reach: gv_shadow_cone's visibility of it.
        open += gv_shadow_cone(tp, tp + reach * dir, reach * 0.577, footprint * u_tree_per_world, true);
    }
    return open / 5.0;
}

void main() {
    vec3 dx = dFdx(v_world), dy = dFdy(v_world);
    float footprint = max(sqrt(length(cross(dx, dy))), 1e-6);
    vec3 n = normalize(cross(u_quad_u, u_quad_v));
    vec3 view = normalize(v_world - u_eye);
    if (dot(n, view) > 0.0) n = -n;  // the side the camera sees
    vec3 colour;
    float opacity = 0.0;
    if (u_material == 0) {
        vec3 p = (u_tree_from_world * vec4(v_world, 1.0)).xyz;
        float visibility = gv_shadow_cone(p, u_tree_light.xyz, u_tree_light.w, footprint * u_tree_per_world, true);
        float diffuse = max(dot(n, u_light_dir), 0.0);
        float ao = ambient_occlusion(v_world, n, footprint);
        colour = u_albedo * (u_ambient * ao + (1.0 - u_ambient) * diffuse * visibility);
        opacity = 1.0 - visibility;
    } else {
        float distance = length(v_world - u_eye);
        vec4 c;
        if (u_material == 1) {
            // The reflected cone continues the camera's (the same footprint), opened by the roughness:
            // a lobe of half-angle roughness * 45 degrees.
            float slope = u_pixel_slope + 2.0 * tan(u_roughness * 0.7853982);
            c = trace(v_world, reflect(view, n), u_pixel_slope * distance, slope);
        } else {
            // In at the front face, bent towards the normal; out at the back face, parallel again.
            vec3 inside = refract(view, n, 1.0 / u_ior);
            vec3 exitPoint = v_world + inside * (u_thickness / max(dot(inside, -n), 1e-4));
            c = trace(exitPoint, view, u_pixel_slope * distance, u_pixel_slope);
        }
        colour = u_albedo * (c.rgb + (1.0 - c.a) * u_environment);
        opacity = c.a;
    }
    o_colour = u_output != 0 ? vec4(vec3(opacity), 1.0) : vec4(colour, 1.0);
}
#endif
