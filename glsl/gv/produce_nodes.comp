// GPU node oracle: one invocation per node of the tiles made this frame. Calls the producer's
//   uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue)
// returning GV_ANSWER_EMPTY / CONSTANT / DATA (| GV_ANSWER_TERMINAL_FLAG), and writes both node words.
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_NODES
#include "gv/pools.glsl"
#include "gv/node_words.glsl"
// Set by produce_brick.comp for gv_produce_voxel; declared here too because both passes
// compile the same producer text.
vec3 gv_brick_box_min = vec3(0.0);  // set by the checking mode before it calls gv_produce_voxel
float gv_brick_box_size = 1.0;
#include "gv_producer.glsl"
#ifdef GV_VALIDATE_PRODUCERS
#include "gv/validate.glsl"
#endif

layout(local_size_x = 64) in;
layout(std430, binding = GV_BINDING_JOBS) readonly buffer GvJobs { uint gv_jobs[]; };
// Running totals of the answers (gv::Volume::producerTotals), e.g. the share of empty nodes.
layout(std430, binding = GV_BINDING_ORACLE_COUNTS) buffer GvOracleCounts { uint gv_oracle_counts[]; };
// Each node's child word, job by job: the CPU reads which children may be subdivided again in the
// same round (gv::RenderOptions::levelsAhead, the predicted subdivisions).
layout(std430, binding = GV_BINDING_RESULTS) writeonly buffer GvNodeAnswers { uint gv_node_answers[]; };
uniform uint u_job_count;
uniform uint u_max_depth;

void main() {
    uint job = gl_GlobalInvocationID.x / GV_NODES_PER_TILE;
    uint child = gl_GlobalInvocationID.x % GV_NODES_PER_TILE;
    if (job >= u_job_count) return;
    uint base = job * GV_JOB_WORDS;
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_JOB, base + GV_JOB_WORDS - 1u, uint(gv_jobs.length()))
    uint tile = gv_jobs[base + GV_JOB_NODE];
    GV_BOUNDS_CHECK_RETURN_(GV_BOUNDS_KIND_CHILD_TILE, tile, GV_TILE_COUNT)
    uint level = gv_jobs[base + GV_JOB_LEVEL];
    vec3 parentMin = uintBitsToFloat(uvec3(gv_jobs[base + GV_JOB_BOX_MIN], gv_jobs[base + GV_JOB_BOX_MIN + 1u], gv_jobs[base + GV_JOB_BOX_MIN + 2u]));
    float childSize = uintBitsToFloat(gv_jobs[base + GV_JOB_BOX_SIZE]);
    uvec3 c = uvec3(child % GV_BRANCHING, (child / GV_BRANCHING) % GV_BRANCHING, child / (GV_BRANCHING * GV_BRANCHING));
    vec3 boxMin = parentMin + vec3(c) * childSize;

    uint value = 0u;
    uint answer = gv_produce_node(boxMin, childSize, level, value);
    uint kind = gv_answer_kind(answer);
    if (tile != GV_NULL_TILE || child == 0u) atomicAdd(gv_oracle_counts[kind], 1u);  // tile 0: the root only
#ifdef GV_VALIDATE_PRODUCERS
    if (kind != GV_ANSWER_DATA && (tile != GV_NULL_TILE || child == 0u))
        gv_validate_answer(tile * GV_NODES_PER_TILE + child, level, kind, kind == GV_ANSWER_CONSTANT ? value : 0u, boxMin,
                           childSize, parentMin);
#endif
    uint childWord = 0u, dataWord = 0u;  // what the CPU writes for its producers' answers too
    gv_node_words_for_answer(answer, value, level, u_max_depth, childWord, dataWord);
    gv_nodes[tile * GV_NODES_PER_TILE + child] = uvec2(childWord, dataWord);
    if (gl_GlobalInvocationID.x < uint(gv_node_answers.length())) gv_node_answers[gl_GlobalInvocationID.x] = childWord;
    GV_BOUNDS_FLUSH_  // the producer's own reads (gv/parent.glsl)
}
