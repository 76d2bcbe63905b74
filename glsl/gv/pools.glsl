// Declarations of the GPU pools (layout in gv/layout.glsl). Define GV_USER_POOLS to declare
// them yourself (same block member names), e.g. with other bindings or qualifiers.
#ifndef GV_POOLS_GLSL
#define GV_POOLS_GLSL

#include "gv/config.glsl"
#include "gv/bounds.glsl"

#ifndef GV_USER_POOLS
layout(std430, binding = GV_BINDING_NODES) buffer GvNodePool { uvec2 gv_nodes[]; };
layout(std430, binding = GV_BINDING_USAGE) buffer GvUsage { uint gv_usage[]; };
layout(std430, binding = GV_BINDING_REQUESTS) buffer GvRequests { uint gv_requests[]; };
layout(std430, binding = GV_BINDING_REQUEST_STAMPS) buffer GvRequestStamps { uint gv_request_stamps[]; };
#ifdef GV_BRICK_ATLAS
layout(binding = GV_TEXTURE_ATLAS) uniform sampler3D gv_atlas[GV_CHANNEL_COUNT];
#else
layout(std430, binding = GV_BINDING_BRICKS) buffer GvBrickPool { uint gv_bricks[]; };
#endif
#endif

#endif // GV_POOLS_GLSL
