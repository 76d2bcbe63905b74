// The CPU cache manager's benchmark workload (docs/performance.md), shared by gv-bench's "cache"
// section, the GL-free gv-bench-cache program and a test that pins its plans.
#pragma once

#include <gv/cache_manager.hpp>

#include <cstdint>

namespace gvbench {

struct CacheWorkloadResult {
    double msPerFrame;  // plan() alone (its timings().total), mean over the steady-state frames (after the first third)
    uint64_t planHash;  // FNV-1a over every plan's lists, in order: equal hashes = equal plans
    double servedPerFrame, tilesEvictedPerFrame, slotsEvictedPerFrame;  // steady-state means
    gv::PlanTimings phases;  // steady-state means of CacheManager::timings()
};

// plan() for `requests` requests per frame on a full cache of 65 535 tiles and 131 071 brick slots,
// fed the way the renderer feeds it: a random half of the allocated tiles is stamped with its
// ancestor chain (rays walk from the root), the bricks of those tiles' nodes are stamped, and the
// requests come from nodes of stamped tiles (a ray asks where it went), deduplicated per node and
// kind and in node order, as the GPU hands them over. Every served request evicts once the cache
// is full. The same seed every call, so the plans and their hash are the same every run.
CacheWorkloadResult runCacheWorkload(uint32_t requests, int frames);

}  // namespace gvbench
