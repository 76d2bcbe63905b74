// Declarations of the GPU pools (layout in gv/layout.glsl). Define GV_USER_POOLS to declare
// them yourself (same block member names), e.g. with other bindings or qualifiers.
#ifndef GV_POOLS_GLSL
#define GV_POOLS_GLSL

#include "gv/config.glsl"
#include "gv/bounds.glsl"

// The pools are read only with the tree's own layout: never with config.glsl's defaults, nor with
// the layout's defines alone (gv::TreeLayout::glslDefines() lacks the shading and the hash).
#ifndef GV_DEFINES_HASH
#error "GV_DEFINES_HASH is not defined: compile this shader with gv::Volume::glslDefines() (docs/glsl-api.md, Defines), which gives the tree's layout, its shading and their hash"
#endif
#ifdef GV_LAYOUT_DEFAULTED_
#error "a pool layout macro (GV_BRANCHING, GV_BRICK_SIZE, GV_BRICK_BORDER, GV_CHANNEL_COUNT, GV_TILE_COUNT, GV_CHANNEL0_FORMAT/OFFSET, GV_ATLAS_BRICKS_X/Y/Z) is missing and config.glsl's default would misread the pools: compile with gv::Volume::glslDefines()"
#endif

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
#ifdef GV_BRICK_OCCUPANCY
layout(std430, binding = GV_BINDING_OCCUPANCY) buffer GvOccupancy { uint gv_occupancy[]; };  // occupancy.comp
#endif
#endif

#endif // GV_POOLS_GLSL
