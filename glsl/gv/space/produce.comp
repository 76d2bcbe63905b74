// A gv::Space's GPU producer passes (SpaceGpuProducer::glsl, included as gv/space/producer.glsl):
//   u_mode 0: node jobs, one invocation per child of a new tile: the oracle's answer for it
//             becomes its node words (gv/space/node_answer.glsl, which CPU producers share);
//   u_mode 1: brick jobs, one invocation per brick: the producer writes the slot's words, then
//             the node gets its slot (its type bits kept).
// Job words: gv/layout.glsl GV_JOB_* (node jobs: NODE = tile, BOX_MIN = the parent's box min,
// BOX_SIZE = the child side; brick jobs: NODE, SLOT, BOX_MIN, BOX_SIZE = the node's side).
#include "gv/space/space.glsl"
#include "gv/space/node_answer.glsl"

layout(std430, binding = GV_BINDING_JOBS) readonly buffer GvJobs { uint gv_jobs[]; };
uniform uint u_mode;
uniform uint u_count;  // jobs
uniform uint u_max_depth;

#include "gv/space/producer.glsl"

layout(local_size_x = 64) in;

vec3 gv_space_job_box_min_(uint at) {
    return vec3(uintBitsToFloat(gv_jobs[at + GV_JOB_BOX_MIN]), uintBitsToFloat(gv_jobs[at + GV_JOB_BOX_MIN + 1u]),
                uintBitsToFloat(gv_jobs[at + GV_JOB_BOX_MIN + 2u]));
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (u_mode == 0u) {
        uint job = i / GV_SPACE_NODES_PER_TILE, c = i % GV_SPACE_NODES_PER_TILE;
        if (job >= u_count) return;
        uint at = job * GV_JOB_WORDS;
        uint tile = gv_jobs[at + GV_JOB_NODE], level = gv_jobs[at + GV_JOB_LEVEL];
        float side = uintBitsToFloat(gv_jobs[at + GV_JOB_BOX_SIZE]);
        uvec3 xyz = uvec3(c % GV_SPACE_BRANCHING, (c / GV_SPACE_BRANCHING) % GV_SPACE_BRANCHING,
                          c / (GV_SPACE_BRANCHING * GV_SPACE_BRANCHING));
        vec3 boxMin = gv_space_job_box_min_(at) + vec3(xyz) * side;
        uint answer = gv_space_produce_node(boxMin, side, level);
        uint childWord, dataWord;
        gv_space_node_words_for_answer(answer, level, u_max_depth, childWord, dataWord);
        gv_nodes[tile * GV_SPACE_NODES_PER_TILE + c] = uvec2(childWord, dataWord);
    } else {
        if (i >= u_count) return;
        uint at = i * GV_JOB_WORDS;
        uint node = gv_jobs[at + GV_JOB_NODE], slot = gv_jobs[at + GV_JOB_SLOT], level = gv_jobs[at + GV_JOB_LEVEL];
        uint dataWord = gv_nodes[node].y;
        uint type = dataWord >> GV_SPACE_TYPE_SHIFT;
        gv_space_produce_brick(gv_space_job_box_min_(at), uintBitsToFloat(gv_jobs[at + GV_JOB_BOX_SIZE]), level, type,
                               gv_space_brick_base(slot));
        gv_nodes[node].y = (dataWord & ~GV_SPACE_SLOT_MASK) | slot;
    }
}
