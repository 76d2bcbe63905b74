// PNanoVDB baseline: the peer for shader-embeddable traversal. A ray march over a NanoVDB float
// grid (the sphere's coverage, same resolution as the dense baseline) read with PNanoVDB's
// ReadAccessor: 8 value reads per trilinear sample, inactive tiles and nodes skipped a whole
// node at a time (the accessor reports their size), normals from the trilinear gradient.
//
// With NANOVDB_HDDA: the empty space is crossed by PNanoVDB's own hierarchical DDA
// (pnanovdb_hdda_init / step / update, as pnanovdb_hdda_zero_crossing uses it): from an inactive
// tile or node the HDDA steps cell by cell, each cell the size the accessor reports at it, until
// it enters a leaf or an active tile; the march resumes a voxel before that, on the half-voxel
// grid of its start, so its samples in occupied space are those of a march without skipping.
#define PNANOVDB_GLSL
#define PNANOVDB_ADDRESS_32
layout(std430, binding = 0) readonly buffer PnanovdbGrid { uint pnanovdb_buf_data[]; };
#include "nanovdb/PNanoVDB.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform writeonly image2D u_out;
uniform mat4 u_tree_from_ndc;
uniform vec4 u_light;       // direction (tree space), ambient
uniform vec3 u_colour;
uniform float u_threshold;
uniform int u_resolution;

vec3 unproject(vec2 ndc, float z) {
    vec4 h = u_tree_from_ndc * vec4(ndc, z, 1.0);
    return h.xyz / h.w;
}

float voxel_value(pnanovdb_buf_t buf, inout pnanovdb_readaccessor_t acc, ivec3 ijk) {
    pnanovdb_address_t a = pnanovdb_readaccessor_get_value_address(PNANOVDB_GRID_TYPE_FLOAT, buf, acc, ijk);
    return pnanovdb_read_float(buf, a);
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
    // Index space: voxel ijk covers [ijk, ijk + 1), its centre at ijk + 0.5.
    float r = float(u_resolution);
    vec3 oi = o * r;
    float t = tMin * r, tEnd = tMax * r;
    float tStart = t;

    pnanovdb_buf_t buf;
    pnanovdb_grid_handle_t grid;
    grid.address.byte_offset = 0u;
    pnanovdb_root_handle_t root = pnanovdb_tree_get_root(buf, pnanovdb_grid_get_tree(buf, grid));
    pnanovdb_readaccessor_t acc;
    pnanovdb_readaccessor_init(acc, root);

    vec4 accum = vec4(0.0);
    for (uint guard = 0u; guard < 65536u && t < tEnd && accum.a < u_threshold; ++guard) {
        vec3 p = oi + t * d;
        ivec3 cell = ivec3(floor(p));
        uint dim = pnanovdb_readaccessor_get_dim(PNANOVDB_GRID_TYPE_FLOAT, buf, acc, cell);
        if (dim > 1u && !pnanovdb_readaccessor_is_active(PNANOVDB_GRID_TYPE_FLOAT, buf, acc, cell)) {
#ifdef NANOVDB_HDDA
            pnanovdb_hdda_t hdda;
            pnanovdb_hdda_init(hdda, oi, t, d, tEnd, int(dim));
            while (pnanovdb_hdda_step(hdda)) {
                ivec3 ijk = pnanovdb_hdda_pos_to_ijk(pnanovdb_hdda_ray_start(oi, hdda.tmin + 1e-3, d));
                int dimHere = int(pnanovdb_readaccessor_get_dim(PNANOVDB_GRID_TYPE_FLOAT, buf, acc, ijk));
                pnanovdb_hdda_update(hdda, oi, d, dimHere);
                if (dimHere == 1 || pnanovdb_readaccessor_is_active(PNANOVDB_GRID_TYPE_FLOAT, buf, acc, ijk)) break;
            }
            // Back on the half-voxel grid of the march's start, one voxel before the HDDA's
            // boundary (the trilinear taps of samples before it reach over it).
            t = max(t + 0.5, tStart + ceil((hdda.tmin - 1.0 - tStart) / 0.5) * 0.5);
#else
            // An inactive tile or node (background 0): leave its dim^3 box in one step.
            vec3 lo = vec3((max(cell, ivec3(0)) / int(dim)) * int(dim));
            vec3 far = mix(lo, lo + float(dim), greaterThan(d, vec3(0.0)));
            vec3 exitT = (far - oi) * inv;
            t = max(t + 0.5, min(exitT.x, min(exitT.y, exitT.z)) - 0.5);  // re-enter one half voxel early
#endif
            continue;
        }
        vec3 q = p - 0.5;
        ivec3 b = ivec3(floor(q));
        vec3 f = q - vec3(b);
        float c000 = voxel_value(buf, acc, b), c100 = voxel_value(buf, acc, b + ivec3(1, 0, 0));
        float c010 = voxel_value(buf, acc, b + ivec3(0, 1, 0)), c110 = voxel_value(buf, acc, b + ivec3(1, 1, 0));
        float c001 = voxel_value(buf, acc, b + ivec3(0, 0, 1)), c101 = voxel_value(buf, acc, b + ivec3(1, 0, 1));
        float c011 = voxel_value(buf, acc, b + ivec3(0, 1, 1)), c111 = voxel_value(buf, acc, b + ivec3(1, 1, 1));
        float x00 = mix(c000, c100, f.x), x10 = mix(c010, c110, f.x), x01 = mix(c001, c101, f.x), x11 = mix(c011, c111, f.x);
        float y0 = mix(x00, x10, f.y), y1 = mix(x01, x11, f.y);
        float density = mix(y0, y1, f.z);
        if (density > 1e-4) {
            // Gradient of the trilinear interpolant; coverage rises inwards, so the normal is -grad.
            vec3 g = vec3(mix(mix(c100 - c000, c110 - c010, f.y), mix(c101 - c001, c111 - c011, f.y), f.z),
                          mix(mix(c010 - c000, c110 - c100, f.x), mix(c011 - c001, c111 - c101, f.x), f.z),
                          y1 - y0);
            vec3 n = length(g) > 1e-8 ? -normalize(g) : vec3(0.0);
            float diffuse = max(dot(n, normalize(u_light.xyz)), 0.0);
            vec3 colour = u_colour * (u_light.w + (1.0 - u_light.w) * diffuse);
            float alpha = 1.0 - pow(max(1.0 - density, 0.0), 0.5);  // half-voxel step
            accum.rgb += (1.0 - accum.a) * alpha * colour;
            accum.a += (1.0 - accum.a) * alpha;
        }
        t += 0.5;
    }
    imageStore(u_out, pixel, accum);
}
