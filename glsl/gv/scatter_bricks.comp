// Moves bricks made by CPU producers from the mapped staging ring into the brick pool:
// one workgroup per brick, all channels (staging holds a brick's channels back to back).
// One pass per frame instead of one copy call per brick (docs/architecture.md, "Pool placement": 2000 small
// copies cost 5.5 ms of GPU time on the H200).
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_SCATTER
#include "gv/brick_write.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = GV_BINDING_JOBS) readonly buffer GvJobs { uint gv_jobs[]; };
layout(std430, binding = GV_BINDING_STAGING) readonly buffer GvStaging { uint gv_staging[]; };

void main() {
    uint job = gl_WorkGroupID.x;
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_JOB, job * GV_JOB_WORDS + GV_JOB_WORDS - 1u, uint(gv_jobs.length()))
    uint slot = gv_jobs[job * GV_JOB_WORDS + GV_JOB_SLOT];
    uint source = gv_jobs[job * GV_JOB_WORDS + GV_JOB_EXTRA];
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_BRICK_SLOT, slot, GV_BRICK_COUNT)
    for (uint c = 0u; c < GV_CHANNEL_COUNT; ++c) {
        uint words = gv_channel_words_[c];
#ifdef GV_BRICK_ATLAS
        uint format = gv_channel_format_[c];
        for (uint v = gl_LocalInvocationID.x; v < GV_BRICK_VOXELS; v += 64u) {
            uint word = gv_staging[GV_BOUNDS_INDEX_(GV_BOUNDS_KIND_STAGING, source + (format == GV_FORMAT_R16F ? v >> 1u : v),
                                                    uint(gv_staging.length()))];
            gv_atlas_store_(c, slot, v, gv_unpack_voxel(format, word, v & 1u));
        }
#else
        uint target = gv_channel_offset_[c] + slot * words;
        for (uint i = gl_LocalInvocationID.x; i < words; i += 64u)
            gv_bricks[GV_BRICK_WORD_(c, target + i)] = gv_staging[GV_BOUNDS_INDEX_(GV_BOUNDS_KIND_STAGING, source + i, uint(gv_staging.length()))];
#endif
        source += words;
    }
    GV_BOUNDS_FLUSH_
}
