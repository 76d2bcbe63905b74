// gv-bench-cache: the CPU cache manager's benchmark workload alone (docs/performance.md), linked
// without GL, so that it runs on any machine (a GPU machine's host without GL libraries too) and
// can be built statically and copied. Prints ms per frame of plan(), its phases and the plan hash
// of each run.
#include "cache_workload.hpp"

#include <gv/cache_manager.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

bool parseCount(const char* option, const char* text, long min, long max, long& out) {
    char* end = nullptr;
    const long v = std::strtol(text, &end, 10);
    if (end == text || *end != '\0' || v < min || v > max) {
        std::fprintf(stderr, "gv-bench-cache: %s %s: give a whole number in [%ld, %ld]\n", option, text, min, max);
        return false;
    }
    out = v;
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    long runs = 5, frames = 300, requests = 10000;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto value = [&]() -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "gv-bench-cache: %s needs a value (see --help)\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--runs") {
            if (!parseCount("--runs", value(), 1, 1000, runs)) return 2;
        } else if (a == "--frames") {
            if (!parseCount("--frames", value(), 3, 100000, frames)) return 2;
        } else if (a == "--requests") {
            if (!parseCount("--requests", value(), 0, 1000000, requests)) return 2;
        } else if (a == "--portable") {
            gv::detail::portableScansForTests = true;
        } else if (a == "--help" || a == "-h") {
            std::printf("gv-bench-cache [--runs N] [--frames N] [--requests N] [--portable]\n"
                        "  plan() on a full cache of 65535 tiles and 131071 bricks, N requests a frame (default\n"
                        "  10000), 5 runs of 300 frames; the first third of each run is not timed (the cache fills).\n"
                        "  --portable  the portable usage scans and victim gathers instead of the AVX-512 ones\n"
                        "              (for comparisons: plans and plan hash are the same either way)\n");
            return 0;
        } else {
            std::fprintf(stderr, "gv-bench-cache: unknown option %s (see --help)\n", a.c_str());
            return 2;
        }
    }
    for (long run = 0; run < runs; ++run) {
        const gvbench::CacheWorkloadResult r = gvbench::runCacheWorkload(uint32_t(requests), int(frames));
        std::printf("cache manager, %ld requests: %.3f ms/frame (served %.0f, tiles evicted %.0f, bricks evicted %.0f a "
                    "frame; plan hash %016llx)\n",
                    requests, r.msPerFrame, r.servedPerFrame, r.tilesEvictedPerFrame, r.slotsEvictedPerFrame,
                    static_cast<unsigned long long>(r.planHash));
        std::printf("  phases, ms/frame: usage scan %.3f, classify %.3f, sort %.3f, serve %.3f (victim builds %.3f)\n",
                    r.phases.usageScan, r.phases.classify, r.phases.sort, r.phases.serve, r.phases.victimBuilds);
    }
    return 0;
}
