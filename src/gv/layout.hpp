// C++ view of glsl/gv/layout.glsl (the single source of truth for the data layout).
#pragma once

#include <cstdint>

namespace gv::layout {
#include "gv/layout.glsl"

static_assert(GV_NODE_CHILD_MASK + 1u == GV_NODE_HAS_DATA_BIT, "child index bits end below the flags");
static_assert((GV_NODE_CHILD_MASK & GV_NODE_FLAGS_MASK) == 0u, "flags and child index overlap");
static_assert(GV_NODE_WORDS * 4u == 8u, "a node is 8 bytes (uvec2, std430)");
static_assert(GV_JOB_BOX_SIZE + 1u == GV_JOB_WORDS && GV_JOB_BOX_MIN + 3u == GV_JOB_BOX_SIZE, "job words: the box ends the job");
static_assert(GV_REQUEST_HEADER_WORDS * 4u == 32u, "request header is 32 bytes");
static_assert(GV_REQUEST_RESET_WORDS <= GV_REQUEST_OUTSIDE_WORD && GV_REQUEST_RESET_WORDS <= GV_REQUEST_DEFINES_WORD,
              "a pass resets the words before the ones that outlive it");
static_assert(GV_BOUNDS_PER_KIND + GV_BOUNDS_KINDS == GV_BOUNDS_WORDS, "bounds buffer: per-kind counts end it");
static_assert(GV_BOUNDS_FIRST_PASS < GV_BOUNDS_PER_KIND, "bounds buffer: the first violation's words come before the counts");
static_assert(GV_BOUNDS_KIND_IMAGE_TEXEL < GV_BOUNDS_KINDS, "every bounds kind has a count");
}  // namespace gv::layout
