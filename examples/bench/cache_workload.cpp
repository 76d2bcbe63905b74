#include "cache_workload.hpp"

#include <gv/cache_manager.hpp>

#include <algorithm>
#include <random>
#include <vector>

namespace gvbench {

namespace {

struct PlanHasher {
    uint64_t hash = 0xcbf29ce484222325ull;
    void mix(uint64_t v) { hash = (hash ^ v) * 0x100000001b3ull; }
    void add(const gv::Plan& plan) {
        for (gv::NodeId n : plan.unlinkChild) mix(n.index);
        mix(1);
        for (gv::NodeId n : plan.unlinkBrick) mix(n.index);
        mix(2);
        for (const gv::Subdivision& s : plan.subdivisions) {
            mix(s.parent.index);
            mix(s.tile.index);
            mix(s.level);
        }
        mix(3);
        for (const gv::BrickLoad& l : plan.loads) {
            mix(l.node.index);
            mix(l.slot.index);
            mix(l.level);
        }
    }
};

}  // namespace

CacheWorkloadResult runCacheWorkload(uint32_t requests, int frames) {
    gv::CacheDesc desc;
    desc.tileCapacity = 1u << 16;
    desc.slotCapacity = 1u << 17;
    gv::CacheManager cm(desc);
    std::vector<uint32_t> tileUsage(desc.tileCapacity, 0), slotUsage(desc.slotCapacity, 0);
    std::vector<gv::Request> req;
    std::vector<uint32_t> touched;
    std::mt19937 rng(1234);
    PlanHasher hasher;
    double total = 0.0, served = 0.0, tilesEvicted = 0.0, slotsEvicted = 0.0;
    gv::PlanTimings phases{};
    int measured = 0;
    for (int f = 1; f <= frames; ++f) {
        touched.clear();
        for (uint32_t t = 1; t < cm.tileEnd(); ++t) {
            if (!cm.isAllocated(gv::TileId{t}) || (rng() & 1)) continue;
            for (uint32_t x = t; x != 0 && tileUsage[x] != uint32_t(f); x = cm.tileParent(gv::TileId{x}).index / 8) {
                tileUsage[x] = uint32_t(f);
                touched.push_back(x);
            }
        }
        touched.push_back(0);  // the root's tile
        for (uint32_t tile : touched)
            for (uint32_t c = 0; c < 8 && tile != 0; ++c)
                if (const gv::SlotId s = cm.brickSlot(gv::NodeId{tile * 8 + c}); s.index != 0) slotUsage[s.index] = uint32_t(f);
        req.clear();
        for (uint32_t i = 0; i < requests; ++i) {
            const uint32_t tile = touched[rng() % touched.size()];
            const uint32_t node = tile == 0 ? 0 : tile * 8 + rng() % 8;
            req.push_back({gv::NodeId{node}, (rng() & 1) ? gv::RequestKind::Subdivide : gv::RequestKind::LoadBrick,
                           float(rng() % 1000)});
        }
        // The GPU deduplicates per node and kind.
        std::sort(req.begin(), req.end(), [](const gv::Request& a, const gv::Request& b) {
            return a.node.index != b.node.index ? a.node.index < b.node.index : a.kind < b.kind;
        });
        req.erase(std::unique(req.begin(), req.end(), [](const gv::Request& a, const gv::Request& b) {
                      return a.node == b.node && a.kind == b.kind;
                  }), req.end());
        const gv::FrameInput in{uint32_t(f), req.data(), req.size(), 0, tileUsage.data(), slotUsage.data()};
        hasher.add(cm.plan(in));
        if (f > frames / 3) {  // the cache is full after the first frames: measure steady state
            total += cm.timings().total;
            served += cm.stats().served;
            tilesEvicted += cm.stats().tilesEvicted;
            slotsEvicted += cm.stats().slotsEvicted;
            const gv::PlanTimings& t = cm.timings();
            phases.usageScan += t.usageScan;
            phases.classify += t.classify;
            phases.sort += t.sort;
            phases.serve += t.serve;
            phases.victimBuilds += t.victimBuilds;
            phases.total += t.total;
            ++measured;
        }
    }
    const double n = std::max(measured, 1);
    for (double* p : {&phases.usageScan, &phases.classify, &phases.sort, &phases.serve, &phases.victimBuilds, &phases.total})
        *p /= n;
    return {total / n, hasher.hash, served / n, tilesEvicted / n, slotsEvicted / n, phases};
}

}  // namespace gvbench
