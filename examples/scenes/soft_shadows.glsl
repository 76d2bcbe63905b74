// gvexample::SoftShadowScene (soft_shadows.hpp): an OpenGL floor that receives the soft shadow
// of a GigaVoxels volume from a spherical light, and the shadow-map pass over that floor.
// Compiled with the volume's defines (gv::Volume::glslDefines) wherever it calls the GLSL API.
// One stage per compilation:
//   GLS_VERTEX_STAGE      the floor rectangle, from gl_VertexID (a triangle strip of 4)
//   GVX_SHADOW_MAP_PASS   compute: one floor point per texel of the visibility texture
//   (neither)             the floor's fragment shader; GVX_FLOOR_SHADOWS picks where its
//                         visibility comes from: 0 none, 1 its own cone, 2 the shadow map
// GVX_LIGHT_SAMPLES (cone passes): 1 = one cone as wide as the light; more = the brute-force
// reference, that many thin cones to points spread over the light's disc. Every stage gets both
// macros (GLSL refuses an undefined name in #if).
//
// Frames: world space is the camera's; the volume's tree space is u_tree_from_world of it (the
// inverse of gv::Camera::model, a uniform scale: u_tree_per_world converts lengths).
uniform vec4 u_floor;  // world: centre x, height y, centre z, half size (the square |x - cx|, |z - cz| <= h)

#if !defined(GLS_VERTEX_STAGE) && (GVX_FLOOR_SHADOWS == 1 || defined(GVX_SHADOW_MAP_PASS))
#include "gv/gigavoxels.glsl"

uniform mat4 u_tree_from_world;
uniform float u_tree_per_world;
uniform vec4 u_tree_light;  // tree space: the light's centre, radius

// How much of the light the floor point `world` sees, in [0, 1]; `footprint` is the size of what
// it stands for (a pixel's or a texel's patch of floor, world units): the cone starts that wide,
// so a hard shadow (radius 0) is antialiased over one patch. `ask`: what the cones miss is
// requested, so the draw or pass must run between Volume::beginFrame and endFrame.
float gvx_light_visibility(vec3 world, float footprint, bool ask) {
    vec3 p = (u_tree_from_world * vec4(world, 1.0)).xyz;
    float start = footprint * u_tree_per_world;
#if GVX_LIGHT_SAMPLES <= 1
    return gv_shadow_cone(p, u_tree_light.xyz, u_tree_light.w, start, ask);
#else
    // The disc the light shows p, in rings of equal area, every other ring turned half a step:
    // each thin cone stands for an equal share of the disc.
    vec3 dir = normalize(u_tree_light.xyz - p);
    vec3 u = normalize(cross(dir, abs(dir.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
    vec3 v = cross(dir, u);
    const int kPerRing = 8, kRings = (GVX_LIGHT_SAMPLES + kPerRing - 1) / kPerRing;
    float sum = 0.0;
    for (int k = 0; k < kRings * kPerRing; ++k) {
        int ring = k / kPerRing, j = k - ring * kPerRing;
        float r = u_tree_light.w * sqrt((float(ring) + 0.5) / float(kRings));
        float a = 6.2831853 * (float(j) + 0.5 * float(ring % 2)) / float(kPerRing);
        sum += gv_shadow_cone(p, u_tree_light.xyz + r * (cos(a) * u + sin(a) * v), 0.0, start, ask);
    }
    return sum / float(kRings * kPerRing);
#endif
}
#endif

#ifdef GLS_VERTEX_STAGE
uniform mat4 u_clip_from_world;
out vec3 v_world_position;

void main() {
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1) * 2.0 - 1.0;  // strip: (-,-) (+,-) (-,+) (+,+)
    v_world_position = vec3(u_floor.x + u_floor.w * corner.x, u_floor.y, u_floor.z - u_floor.w * corner.y);
    gl_Position = u_clip_from_world * vec4(v_world_position, 1.0);
}

#elif defined(GVX_SHADOW_MAP_PASS)
// Texel (i, j) is the floor point at x = cx - h + (i + 0.5) 2h / size, z = cz - h + (j + 0.5) 2h / size.
layout(local_size_x = 8, local_size_y = 8) in;
layout(r16f, binding = GVX_SHADOW_MAP_IMAGE) uniform writeonly image2D u_visibility;

void main() {
    ivec2 texel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(u_visibility);
    if (any(greaterThanEqual(texel, size))) return;
    float side = 2.0 * u_floor.w / float(size.x);
    vec3 world = vec3(u_floor.x - u_floor.w, u_floor.y, u_floor.z - u_floor.w) + vec3(vec2(texel) + 0.5, 0.0).xzy * side;
    imageStore(u_visibility, texel, vec4(gvx_light_visibility(world, side, true)));
}

#else
in vec3 v_world_position;
uniform vec3 u_light_centre;  // world
uniform vec3 u_albedo;
uniform float u_ambient;
uniform int u_output_visibility;  // 1: write the visibility itself (tests), not the lit colour
#if GVX_FLOOR_SHADOWS == 2
uniform sampler2D u_shadow_map;   // GVX_SHADOW_MAP_PASS's texture, linear filtering
#endif
layout(location = 0) out vec4 o_colour;

void main() {
    // The patch of floor this pixel covers, as the side of a square of the same area: taken
    // before any branch (derivatives need the whole 2 x 2 quad), stretched at grazing angles.
    vec3 dx = dFdx(v_world_position), dy = dFdy(v_world_position);
    float footprint = sqrt(length(cross(dx, dy)));
    vec3 toLight = normalize(u_light_centre - v_world_position);
    float diffuse = max(toLight.y, 0.0);  // the floor's normal is +y
    float visibility = 1.0;
#if GVX_FLOOR_SHADOWS == 1
    visibility = gvx_light_visibility(v_world_position, footprint, true);
#elif GVX_FLOOR_SHADOWS == 2
    vec2 uv = (v_world_position.xz - (u_floor.xz - u_floor.w)) / (2.0 * u_floor.w);
    visibility = texture(u_shadow_map, uv).r;
#endif
    o_colour = u_output_visibility != 0 ? vec4(vec3(visibility), 1.0)
                                        : vec4(u_albedo * (u_ambient + (1.0 - u_ambient) * diffuse * visibility), 1.0);
}
#endif
