// Dense baseline of a scalar volume with a transfer function (the MRI scene): the voxels in one
// R16F 3D texture with hardware trilinear filtering, half-voxel steps, and the shading of the
// library's renderer for such trees (gv_shade_default with GV_TRANSFER_FUNCTION and gradient
// normals): the LUT's colour, its opacity per u_transfer.z tree units corrected for the step,
// Lambert from central differences of the scalar one voxel each way (densities grow inwards),
// front-to-back compositing and early termination. No tree, no LOD, no empty-space skipping
// beyond the volume box clip. The volume fills [0, u_box] of tree space (the brick file's cube
// is larger than the volume; the rest is background).
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform writeonly image2D u_out;
layout(binding = 0) uniform sampler3D u_scalar;
layout(binding = 1) uniform sampler2D u_lut;
uniform mat4 u_tree_from_ndc;
uniform vec4 u_light;       // direction (tree space), ambient
uniform float u_threshold;
uniform int u_resolution;   // level-0 voxels per tree side
uniform vec3 u_box;         // the volume's extent in tree space
uniform vec3 u_transfer;    // domain min, 1 / (max - min), opacity length (tree units)

vec3 unproject(vec2 ndc, float z) {
    vec4 h = u_tree_from_ndc * vec4(ndc, z, 1.0);
    return h.xyz / h.w;
}

float scalarAt(vec3 p) { return texture(u_scalar, p / u_box).r; }

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(u_out);
    if (any(greaterThanEqual(pixel, size))) return;
    vec2 ndc = (vec2(pixel) + 0.5) / vec2(size) * 2.0 - 1.0;
    vec3 o = unproject(ndc, -1.0);
    vec3 d = normalize(unproject(ndc, 1.0) - o);
    d = mix(d, vec3(1e-8), lessThan(abs(d), vec3(1e-8)));
    vec3 inv = 1.0 / d;
    vec3 t1 = -o * inv, t2 = (u_box - o) * inv;
    float tMin = max(max(max(min(t1.x, t2.x), min(t1.y, t2.y)), min(t1.z, t2.z)), 0.0);
    float tMax = min(min(max(t1.x, t2.x), max(t1.y, t2.y)), max(t1.z, t2.z));
    float voxel = 1.0 / float(u_resolution);
    float dt = 0.5 * voxel;
    vec3 l = normalize(u_light.xyz);
    vec4 acc = vec4(0.0);
    for (float t = tMin; t < tMax && acc.a < u_threshold; t += dt) {
        vec3 p = o + t * d;
        float value = scalarAt(p);
        vec4 lut = textureLod(u_lut, vec2(clamp((value - u_transfer.x) * u_transfer.y, 0.0, 1.0), 0.5), 0.0);
        if (lut.a <= 0.0) continue;
        vec3 g = vec3(scalarAt(p + vec3(voxel, 0.0, 0.0)) - scalarAt(p - vec3(voxel, 0.0, 0.0)),
                      scalarAt(p + vec3(0.0, voxel, 0.0)) - scalarAt(p - vec3(0.0, voxel, 0.0)),
                      scalarAt(p + vec3(0.0, 0.0, voxel)) - scalarAt(p - vec3(0.0, 0.0, voxel)));
        float len = length(g);
        vec3 n = len > 1e-6 ? -g / len : vec3(0.0);
        vec3 colour = lut.rgb * (u_light.w + (1.0 - u_light.w) * max(dot(n, l), 0.0));
        float alpha = 1.0 - pow(max(1.0 - lut.a, 0.0), dt / u_transfer.z);
        acc.rgb += (1.0 - acc.a) * alpha * colour;
        acc.a += (1.0 - acc.a) * alpha;
    }
    imageStore(u_out, pixel, acc);
}
