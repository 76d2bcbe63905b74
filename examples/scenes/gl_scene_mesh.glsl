// Meshes of gvexample::SceneRenderer (gl_scene.hpp): Lambert + ambient in world space, with an
// optional checkerboard. Compiled twice: GLS_VERTEX_STAGE for the vertex shader, else fragment.
#ifdef GLS_VERTEX_STAGE
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_clip_from_object;    // projection * view * model
uniform mat4 u_world_from_object;   // model
uniform mat3 u_normal_from_object;  // inverse transpose of the model's 3x3
out vec3 v_world_position;
out vec3 v_world_normal;

void main() {
    v_world_position = (u_world_from_object * vec4(a_position, 1.0)).xyz;
    v_world_normal = u_normal_from_object * a_normal;
    gl_Position = u_clip_from_object * vec4(a_position, 1.0);
}
#else
in vec3 v_world_position;
in vec3 v_world_normal;
uniform vec3 u_colour;
uniform vec3 u_light_dir;   // world space, unit, towards the light
uniform float u_ambient;
uniform float u_checker;    // squares per world unit in x and z; 0 = plain
uniform int u_unlit;
uniform int u_peel;                // 1: keep only fragments behind u_peel_after (depth peeling)
uniform sampler2D u_peel_after;    // the previous layer's window depth
layout(location = 0) out vec4 o_colour;

void main() {
    // The same triangle gives the same depth in every pass of one program, so "not behind"
    // discards exactly the surfaces of the layers already peeled.
    if (u_peel != 0 && gl_FragCoord.z <= texelFetch(u_peel_after, ivec2(gl_FragCoord.xy), 0).r) discard;
    vec3 albedo = u_colour;
    if (u_checker > 0.0) {
        vec2 cell = floor(v_world_position.xz * u_checker);
        albedo *= mod(cell.x + cell.y, 2.0) < 0.5 ? 1.0 : 0.72;
    }
    float diffuse = u_unlit != 0 ? 1.0 : max(dot(normalize(v_world_normal), u_light_dir), 0.0);
    float light = u_unlit != 0 ? 1.0 : u_ambient + (1.0 - u_ambient) * diffuse;
    o_colour = vec4(albedo * light, 1.0);
}
#endif
