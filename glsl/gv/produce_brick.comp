// GPU brick producer: one workgroup per brick. Calls the producer's
//   void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4])
// at every voxel centre, border included, packs each channel, and detects uniform bricks:
// a uniform brick turns its node CONSTANT (value = channel 0) and reports GV_BRICK_RESULT_CONSTANT
// so the CPU frees the slot (constant bricks are treated like empty ones: no slot kept).
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_BRICKS
#include "gv/brick_write.glsl"
#include "gv/node_words.glsl"
// The node being produced, for producers that need more than the voxel (gv/parent.glsl).
vec3 gv_brick_box_min = vec3(0.0);  // set first thing in main()
float gv_brick_box_size = 1.0;
#include "gv_producer.glsl"
#include "gv/empty_rule.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = GV_BINDING_JOBS) readonly buffer GvJobs { uint gv_jobs[]; };
layout(std430, binding = GV_BINDING_RESULTS) writeonly buffer GvResults { uint gv_results[]; };
uniform uint u_job_base;  // first job of this dispatch (batches and per-level passes)

shared uint s_uniform;
shared uint s_parent_empty;  // uniformly empty bricks: the parent's voxels around the node are empty too

vec3 gv_voxel_centre_(uint voxel, vec3 boxMin, float voxelSize) {
    uvec3 v = uvec3(voxel % GV_BRICK_SIDE, (voxel / GV_BRICK_SIDE) % GV_BRICK_SIDE, voxel / (GV_BRICK_SIDE * GV_BRICK_SIDE));
    return boxMin + (vec3(v) - float(GV_BRICK_BORDER) + 0.5) * voxelSize;
}

uint gv_pack_(uint format, vec4 a, vec4 b) {
    if (format == GV_FORMAT_R32F) return floatBitsToUint(a.x);
    if (format == GV_FORMAT_R16F) return packHalf2x16(vec2(a.x, b.x));
    return packUnorm4x8(a);
}

void main() {
    uint base = (u_job_base + gl_WorkGroupID.x) * GV_JOB_WORDS;
    // The job is the whole workgroup's: a check that fails returns every invocation, before any barrier.
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_JOB, base + GV_JOB_WORDS - 1u, uint(gv_jobs.length()))
    uint node = gv_jobs[base + GV_JOB_NODE];
    uint slot = gv_jobs[base + GV_JOB_SLOT];
    uint level = gv_jobs[base + GV_JOB_LEVEL];
    uint resultIndex = gv_jobs[base + GV_JOB_EXTRA];
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_NODE, node, GV_NODE_COUNT_)
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_BRICK_SLOT, slot, GV_BRICK_COUNT)
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_RESULT, resultIndex, uint(gv_results.length()))
    vec3 boxMin = uintBitsToFloat(uvec3(gv_jobs[base + GV_JOB_BOX_MIN], gv_jobs[base + GV_JOB_BOX_MIN + 1u], gv_jobs[base + GV_JOB_BOX_MIN + 2u]));
    float voxelSize = uintBitsToFloat(gv_jobs[base + GV_JOB_BOX_SIZE]) / float(GV_BRICK_SIZE);
    gv_brick_box_min = boxMin;
    gv_brick_box_size = uintBitsToFloat(gv_jobs[base + GV_JOB_BOX_SIZE]);
    if (gl_LocalInvocationID.x == 0u) {
        s_uniform = 1u;
        s_parent_empty = 1u;
    }
    barrier();

    // Every invocation evaluates voxel 0 itself: the reference for uniformity, no extra barrier.
    vec4 first[4];
    gv_produce_voxel(gv_voxel_centre_(0u, boxMin, voxelSize), voxelSize, level, first);
    bool uniformHere = true;
    // Pairs of voxels, so an R16F word (two voxels) is written by one invocation.
    uint pairs = (GV_BRICK_VOXELS + 1u) / 2u;
    for (uint k = gl_LocalInvocationID.x; k < pairs; k += 64u) {
        uint v0 = 2u * k, v1 = min(2u * k + 1u, GV_BRICK_VOXELS - 1u);
        vec4 a[4], b[4];
        gv_produce_voxel(gv_voxel_centre_(v0, boxMin, voxelSize), voxelSize, level, a);
        gv_produce_voxel(gv_voxel_centre_(v1, boxMin, voxelSize), voxelSize, level, b);
        for (uint c = 0u; c < GV_CHANNEL_COUNT; ++c) {
            uint format = gv_channel_format_[c];
#ifdef GV_BRICK_ATLAS
            gv_atlas_store_(c, slot, v0, a[c]);
            gv_atlas_store_(c, slot, v1, b[c]);
            uint ref = gv_pack_(format, first[c], first[c]);
            uniformHere = uniformHere && gv_pack_(format, a[c], a[c]) == ref && gv_pack_(format, b[c], b[c]) == ref;
#else
            uint target = gv_channel_offset_[c] + slot * gv_channel_words_[c];
            if (format == GV_FORMAT_R16F) {
                uint w = gv_pack_(format, a[c], b[c]);
                gv_bricks[GV_BRICK_WORD_(c, target + k)] = w;
                uniformHere = uniformHere && w == gv_pack_(format, first[c], first[c]);
            } else {
                uint wa = gv_pack_(format, a[c], a[c]);
                uint wb = gv_pack_(format, b[c], b[c]);
                gv_bricks[GV_BRICK_WORD_(c, target + v0)] = wa;
                gv_bricks[GV_BRICK_WORD_(c, target + v1)] = wb;
                uint ref = gv_pack_(format, first[c], first[c]);
                uniformHere = uniformHere && wa == ref && wb == ref;
            }
#endif
        }
    }
    if (!uniformHere) atomicAnd(s_uniform, 0u);
    barrier();
    uint value = gv_channel0_word_(first[0]);
    // An empty node is skipped by the renderer without the level blend (cone_march.glsl), so a
    // brick that is uniformly empty becomes an empty node only where the parent's brick is empty
    // too over the voxels that samples inside the node read (one parent voxel around it); else
    // it stays a brick of zeros, which blends with the parent as the data says.
    // (docs/architecture.md, "Constant and empty nodes".)
    if (s_uniform != 0u && gv_empty_word_(value) && level > 0u) {  // uniform across the group: s_uniform is shared
        float parentSize = gv_brick_box_size * float(GV_BRANCHING);
        vec3 parentMin = floor(boxMin / parentSize + 1e-3) * parentSize;
        float boxSize = gv_brick_box_size;
        gv_brick_box_min = parentMin;  // parent-reading producers (gv/parent.glsl) look above it
        gv_brick_box_size = parentSize;
        bool parentEmpty = true;
        uint word;
        vec3 p;
        for (uint v = gl_LocalInvocationID.x; v < GV_BRICK_VOXELS && parentEmpty; v += 64u)
            parentEmpty = gv_voxel_holds_(v, parentMin, parentSize, level - 1u, boxMin, boxSize, parentSize / float(GV_BRICK_SIZE),
                                          0u, true, word, p);
        if (!parentEmpty) atomicAnd(s_parent_empty, 0u);
        barrier();
    }
    GV_BOUNDS_FLUSH_  // the stores' checks and the producer's own reads (gv/parent.glsl)
    if (gl_LocalInvocationID.x != 0u) return;
    if (s_uniform != 0u && s_parent_empty != 0u) {
        uint childWord = gv_nodes[node].x, dataWord = 0u;  // the node op the CPU sends for uniform CPU bricks
        gv_apply_node_op(GV_OP_MAKE_CONSTANT, value, 0u, childWord, dataWord);
        gv_nodes[node] = uvec2(childWord, dataWord);
        gv_results[resultIndex] = gv_empty_word_(value) ? GV_BRICK_RESULT_EMPTY : GV_BRICK_RESULT_CONSTANT;
    } else {
        gv_nodes[node].y = slot;
        gv_results[resultIndex] = s_uniform != 0u ? GV_BRICK_RESULT_KEPT_EMPTY : GV_BRICK_RESULT_DATA;
    }
}
