// Brick occupancy (TreeLayout::occupancy, GV_BRICK_OCCUPANCY): for each brick slot just produced,
// one bit per sub-block of GV_BRICK_SIZE / 4 voxels per axis: set when some voxel of channel 0
// that a sample inside the sub-block reads is not 0 in any component. Where a bit is clear, a
// trilinear sample of the sub-block is vec4(0) exactly, so the march skips its fetch
// (gv/bricks/voxels_march.glsl) and draws the same image.
//
// Which voxels a sample reads: at brick coordinates c (gv_brick_coord: voxel centres at integer
// c) the taps are floor(c) and floor(c) + 1 on each axis (hardware trilinear and the buffer
// storage's own alike). Sub-block j on an axis holds the c of [b - 0.5 + j s, b - 0.5 + (j+1) s)
// (b the border, s the sub-block side), so its taps run from b - 1 + j s to b + (j+1) s. One voxel
// more on the far side covers the march's half-voxel overshoot past a node's exit face, which
// gv_occupancy_empty_ maps into the last sub-block (it treats anything further out as occupied).
//
// One work group of 64 invocations per slot: the voxels read once into a bit per voxel in shared
// memory, then one invocation per sub-block.
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_OCCUPANCY
#include "gv/brick.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = GV_BINDING_JOBS) readonly buffer GvOccupancyJobs { uint gv_occupancy_slots[]; };
uniform uint u_first;  // the dispatch's first slot in the list (65535 work groups per dispatch)

shared uint gv_bits_[GV_OCCUPANCY_WORDS];
shared uint gv_nonzero_[(GV_BRICK_VOXELS + 31u) / 32u];  // one bit per voxel: some component is not 0

void main() {
    uint slot = gv_occupancy_slots[u_first + gl_WorkGroupID.x];
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_BRICK_SLOT, slot, GV_BRICK_COUNT)  // the same for the whole group
    uint cell = gl_LocalInvocationIndex;
    if (cell < GV_OCCUPANCY_WORDS) gv_bits_[cell] = 0u;
    for (uint w = cell; w < (GV_BRICK_VOXELS + 31u) / 32u; w += 64u) gv_nonzero_[w] = 0u;
    barrier();
    // Each voxel is read once (not once per sub-block whose samples reach it).
    for (uint v = cell; v < GV_BRICK_VOXELS; v += 64u) {
        uvec3 c = uvec3(v % GV_BRICK_SIDE, (v / GV_BRICK_SIDE) % GV_BRICK_SIDE, v / (GV_BRICK_SIDE * GV_BRICK_SIDE));
        if (any(notEqual(gv_fetch_voxel(0u, slot, c), vec4(0.0)))) atomicOr(gv_nonzero_[v / 32u], 1u << (v % 32u));
    }
    barrier();
    const uint side = GV_BRICK_SIZE / GV_OCCUPANCY_CELLS;
    uvec3 j = uvec3(cell % 4u, (cell / 4u) % 4u, cell / 16u);
    ivec3 lo = max(ivec3(j * side + GV_BRICK_BORDER) - 1, ivec3(0));
    ivec3 hi = min(ivec3((j + 1u) * side + GV_BRICK_BORDER) + 1, ivec3(int(GV_BRICK_SIDE) - 1));
    bool occupied = false;
    for (int z = lo.z; z <= hi.z && !occupied; ++z)
        for (int y = lo.y; y <= hi.y && !occupied; ++y)
            for (int x = lo.x; x <= hi.x && !occupied; ++x) {
                uint v = uint(x) + GV_BRICK_SIDE * (uint(y) + GV_BRICK_SIDE * uint(z));
                occupied = ((gv_nonzero_[v / 32u] >> (v % 32u)) & 1u) != 0u;
            }
    if (occupied) atomicOr(gv_bits_[cell / 32u], 1u << (cell % 32u));
    barrier();
    if (cell < GV_OCCUPANCY_WORDS) gv_occupancy[GV_OCCUPANCY_WORDS * slot + cell] = gv_bits_[cell];
    GV_BOUNDS_FLUSH_
}
