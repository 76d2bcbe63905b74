// Dense baseline, step 2: what users pick for small volumes: a ray march through one 3D texture
// with hardware trilinear filtering, half-voxel steps, the same premultiplied compositing,
// opacity correction, Lambert shading and early termination as gv_cone_march. No tree, no LOD,
// no empty-space skipping beyond the unit-cube clip.
//
// With DENSE_MACROCELLS: the same march with the standard empty-space skip of volume renderers
// (VTK's and others'): an occupancy grid of macrocells of u_cell_voxels^3 voxels, each 1 where a
// sample inside it can read a voxel that is not empty (dense_macrocells.comp). A ray crosses an
// empty macrocell in one step to the first half-voxel step beyond it: the samples it takes are
// the plain march's, so the image is the plain march's.
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform writeonly image2D u_out;
layout(binding = 0) uniform sampler3D u_colour;
layout(binding = 1) uniform sampler3D u_normal;
uniform mat4 u_tree_from_ndc;
uniform vec4 u_light;       // direction (tree space), ambient
uniform float u_threshold;
uniform int u_resolution;
#ifdef DENSE_MACROCELLS
layout(binding = 2) uniform usampler3D u_cells;
uniform int u_cell_voxels;
#endif

vec3 unproject(vec2 ndc, float z) {
    vec4 h = u_tree_from_ndc * vec4(ndc, z, 1.0);
    return h.xyz / h.w;
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(u_out);
    if (any(greaterThanEqual(pixel, size))) return;
    vec2 ndc = (vec2(pixel) + 0.5) / vec2(size) * 2.0 - 1.0;
    vec3 o = unproject(ndc, -1.0);
    vec3 d = normalize(unproject(ndc, 1.0) - o);
    d = mix(d, vec3(1e-8), lessThan(abs(d), vec3(1e-8)));
    vec3 inv = 1.0 / d;
    vec3 t1 = -o * inv, t2 = (1.0 - o) * inv;
    float tMin = max(max(max(min(t1.x, t2.x), min(t1.y, t2.y)), min(t1.z, t2.z)), 0.0);
    float tMax = min(min(max(t1.x, t2.x), max(t1.y, t2.y)), max(t1.z, t2.z));
    float voxel = 1.0 / float(u_resolution);
    float dt = 0.5 * voxel;
    vec4 acc = vec4(0.0);
#ifdef DENSE_MACROCELLS
    int cells = u_resolution / u_cell_voxels;
    float cellSide = float(u_cell_voxels) * voxel;
    // Step k samples at tMin + k dt, as the plain march (within rounding).
    for (uint k = 0u;;) {
        float t = tMin + float(k) * dt;
        if (t >= tMax || acc.a >= u_threshold) break;
        vec3 p = o + t * d;
        ivec3 c = clamp(ivec3(floor(p / cellSide)), ivec3(0), ivec3(cells - 1));
        if (texelFetch(u_cells, c, 0).r == 0u) {
            vec3 lo = vec3(c) * cellSide;
            vec3 f1 = (lo - o) * inv, f2 = (lo + cellSide - o) * inv;
            float exit = min(min(max(f1.x, f2.x), max(f1.y, f2.y)), max(f1.z, f2.z));
            k = max(k + 1u, uint(floor((exit - tMin) / dt)) + 1u);
            continue;
        }
        ++k;
#else
    for (float t = tMin; t < tMax && acc.a < u_threshold; t += dt) {
        vec3 p = o + t * d;
#endif
        vec4 premul = texture(u_colour, p);
        if (premul.a > 1e-4) {
            vec3 n = texture(u_normal, p).xyz * 2.0 - 1.0;
            float len = length(n);
            n = len > 1e-6 ? n / len : vec3(0.0);
            vec3 colour = premul.rgb / premul.a;
            float diffuse = max(dot(n, normalize(u_light.xyz)), 0.0);
            colour *= u_light.w + (1.0 - u_light.w) * diffuse;
            float alpha = 1.0 - pow(max(1.0 - premul.a, 0.0), dt / voxel);
            acc.rgb += (1.0 - acc.a) * alpha * colour;
            acc.a += (1.0 - acc.a) * alpha;
        }
    }
    imageStore(u_out, pixel, acc);
}
