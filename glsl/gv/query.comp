// A batch of spatial queries (gv::Volume::query): one invocation per query, the functions of
// gv/query.glsl. Inputs and answers are the caller's GL buffers; each workgroup adds its exact
// and coarser answers to the counters once (no per-query read back).
#include "gv/gigavoxels.glsl"

layout(local_size_x = 64) in;

layout(std430, binding = GV_BINDING_QUERY_INPUT) readonly buffer GvQueryInput { vec4 gv_query_in[]; };
layout(std430, binding = GV_BINDING_QUERY_ANSWERS) writeonly buffer GvQueryAnswers { vec4 gv_query_out[]; };
layout(std430, binding = GV_BINDING_QUERY_LEVELS) writeonly buffer GvQueryLevels { uint gv_query_levels[]; };
layout(std430, binding = GV_BINDING_QUERY_COUNTS) buffer GvQueryCounts { uint gv_query_counts[]; };

uniform uint u_kind;          // GV_QUERY_*
uniform uint u_count;         // queries in the batch
uniform uint u_channel;       // GV_QUERY_VALUE / GV_QUERY_REGION
uniform uint u_ask;           // 1: request what is missing
uniform uint u_write_levels;  // 1: a levels buffer is bound

shared uint s_exact, s_coarser;

void main() {
    if (gl_LocalInvocationIndex == 0u) {
        s_exact = 0u;
        s_coarser = 0u;
    }
    barrier();
    uint i = gl_GlobalInvocationID.x;
    if (i < u_count) {
        bool ask = u_ask != 0u;
        GvQueryAnswer a;
        if (u_kind == GV_QUERY_FIRST_HIT) {
            vec4 from = gv_query_in[2u * i], to = gv_query_in[2u * i + 1u];
            a = gv_query_first_hit(from.xyz, to.xyz, from.w, to.w, ask);
        } else {
            vec4 q = gv_query_in[i];
            if (u_kind == GV_QUERY_REGION) a = gv_query_region(q.xyz, q.w, u_channel, ask);
            else if (u_kind == GV_QUERY_OCCUPANCY) a = gv_query_occupancy(q.xyz, q.w, ask);
            else a = gv_query_value(q.xyz, q.w, u_channel, ask);
        }
        gv_query_out[i] = a.value;
        if (u_write_levels != 0u) gv_query_levels[i] = a.level | (a.exact ? GV_QUERY_EXACT_BIT : 0u);
        if (a.exact) atomicAdd(s_exact, 1u);
        else atomicAdd(s_coarser, 1u);
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        if (s_exact != 0u) atomicAdd(gv_query_counts[0], s_exact);
        if (s_coarser != 0u) atomicAdd(gv_query_counts[1], s_coarser);
    }
    GV_BOUNDS_FLUSH_
}
