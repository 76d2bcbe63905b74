// After a pass that made requests: each subdivision request's levels ahead, the largest any ray
// of the frame asked for, from the node's subdivision stamp ((frame << 2) | levels ahead, kept
// by the rays' atomicMax in gv_request_ahead_) into the request entry, which holds the wish of
// whichever ray won it. So the CPU's predicted subdivisions (gv::RenderOptions::levelsAhead) do
// not depend on the order rays ran in. One invocation per entry of the buffer's capacity.
#include "gv/pools.glsl"

layout(local_size_x = 64) in;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= min(gv_requests[0], gv_requests[1])) return;  // count, capacity
    uint at = GV_REQUEST_HEADER_WORDS + i * GV_REQUEST_ENTRY_WORDS;
    if (at >= uint(gv_requests.length())) return;
    uint w = gv_requests[at];
    if ((w >> GV_REQUEST_KIND_SHIFT) != GV_REQUEST_KIND_SUBDIVIDE) return;
    uint node = w & GV_REQUEST_NODE_MASK;
    if (2u * node >= uint(gv_request_stamps.length())) return;
    uint ahead = gv_request_stamps[2u * node] & GV_REQUEST_AHEAD_MASK;
    gv_requests[at] = node | (ahead << GV_REQUEST_AHEAD_SHIFT) | (GV_REQUEST_KIND_SUBDIVIDE << GV_REQUEST_KIND_SHIFT);
}
