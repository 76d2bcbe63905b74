// Dense baseline, the macrocell grid (dense_march.comp with DENSE_MACROCELLS): one texel per
// macrocell of u_cell_voxels^3 voxels, 1 when any voxel a sample inside the macrocell can read is
// not empty: the macrocell's voxels and one more on each side, the taps trilinear filtering
// reaches from its faces. Conservative, so skipping an empty macrocell changes no sample.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
layout(binding = 0) uniform sampler3D u_colour;
layout(r8ui, binding = 0) uniform writeonly uimage3D u_cells;
uniform int u_resolution;
uniform int u_cell_voxels;

void main() {
    int cells = u_resolution / u_cell_voxels;
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(c, ivec3(cells)))) return;
    ivec3 lo = max(c * u_cell_voxels - 1, ivec3(0));
    ivec3 hi = min(c * u_cell_voxels + u_cell_voxels, ivec3(u_resolution - 1));
    uint occupied = 0u;
    for (int z = lo.z; z <= hi.z && occupied == 0u; ++z)
        for (int y = lo.y; y <= hi.y; ++y)
            for (int x = lo.x; x <= hi.x; ++x)
                if (texelFetch(u_colour, ivec3(x, y, z), 0).a > 0.0) occupied = 1u;
    imageStore(u_cells, c, uvec4(occupied));
}
