// Tests of the CPU cache manager (src/gv/cache_manager.hpp). Hand-built scenarios first, then a
// randomized run checked frame by frame against a deliberately simple reference model.
#include "gv/cache_manager.hpp"
#include "gv/error.hpp"

#include "cache_workload.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <ostream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace gv {
// Internal linkage, found by ADL, so doctest prints handles and other test files may do the same.
static std::ostream& operator<<(std::ostream& os, NodeId n) { return os << "node " << n.index; }
static std::ostream& operator<<(std::ostream& os, TileId t) { return os << "tile " << t.index; }
static std::ostream& operator<<(std::ostream& os, SlotId s) { return os << "slot " << s.index; }
}  // namespace gv

using namespace gv;

namespace {

// Owns the buffers a FrameInput points into. Stamps start at 0, i.e. "not used" for frames >= 1.
struct FrameBuilder {
    uint32_t frame;
    std::vector<Request> requests;
    std::vector<uint32_t> tileUsage, slotUsage;
    uint32_t overflowed = 0;

    FrameBuilder(const CacheManager& cm, uint32_t f)
        : frame(f), tileUsage(cm.desc().tileCapacity, 0), slotUsage(cm.desc().slotCapacity, 0) {}

    FrameBuilder& subdivide(NodeId n, float distance = 1.0f) {
        requests.push_back(Request{n, RequestKind::Subdivide, distance});
        return *this;
    }
    FrameBuilder& load(NodeId n, float distance = 1.0f) {
        requests.push_back(Request{n, RequestKind::LoadBrick, distance});
        return *this;
    }
    FrameBuilder& useTile(TileId t) {
        tileUsage[t.index] = frame;
        return *this;
    }
    FrameBuilder& useSlot(SlotId s) {
        slotUsage[s.index] = frame;
        return *this;
    }
    FrameInput input() const {
        return FrameInput{frame, requests.data(), requests.size(), overflowed, tileUsage.data(), slotUsage.data()};
    }
};

NodeId nodeIn(const CacheManager& cm, TileId tile, uint32_t child) {
    return NodeId{tile.index * cm.nodesPerTile() + child};
}

// What a ray through `node` does: stamp every tile from the node's up to the root, and the brick
// it samples if asked.
void visit(const CacheManager& cm, FrameBuilder& f, NodeId node, bool withBrick = false) {
    if (withBrick && cm.brickSlot(node) != kNoSlot) f.useSlot(cm.brickSlot(node));
    for (uint32_t tile = node.index / cm.nodesPerTile(); tile != 0;
         tile = cm.tileParent(TileId{tile}).index / cm.nodesPerTile())
        f.useTile(TileId{tile});
}

// One frame in which rays reach `parent` and ask for its subdivision.
TileId grow(CacheManager& cm, uint32_t frame, NodeId parent) {
    FrameBuilder f(cm, frame);
    visit(cm, f, parent);
    f.subdivide(parent);
    const Plan& p = cm.plan(f.input());
    REQUIRE(p.subdivisions.size() == 1);
    return p.subdivisions[0].tile;
}

SlotId loadBrick(CacheManager& cm, uint32_t frame, NodeId node) {
    FrameBuilder f(cm, frame);
    visit(cm, f, node);
    f.load(node);
    const Plan& p = cm.plan(f.input());
    REQUIRE(p.loads.size() == 1);
    return p.loads[0].slot;
}

std::vector<uint32_t> loadOrder(const Plan& p) {
    std::vector<uint32_t> nodes;
    for (const BrickLoad& l : p.loads) nodes.push_back(l.node.index);
    return nodes;
}

std::vector<uint32_t> subdivisionOrder(const Plan& p) {
    std::vector<uint32_t> nodes;
    for (const Subdivision& s : p.subdivisions) nodes.push_back(s.parent.index);
    return nodes;
}

std::vector<uint32_t> indices(const std::vector<TileId>& v) {
    std::vector<uint32_t> out;
    for (TileId t : v) out.push_back(t.index);
    return out;
}

std::vector<uint32_t> indices(const std::vector<SlotId>& v) {
    std::vector<uint32_t> out;
    for (SlotId s : v) out.push_back(s.index);
    return out;
}

void checkBucketsAddUp(const CacheStats& s) {
    CHECK(s.requests == s.served + s.starved + s.deferred + s.invalid + s.stale);
    CHECK(s.served == s.subdivisions + s.loads);
}

}  // namespace

TEST_CASE("cache: descriptions out of range are rejected, naming the field") {
    const auto rejects = [](CacheDesc d, const char* field) {
        CHECK_THROWS_WITH_AS(CacheManager{d}, doctest::Contains(field), gv::Error);
    };
    CacheDesc d;
    d.branching = 1;
    rejects(d, "branching");
    d.branching = 9;
    rejects(d, "branching");
    d = CacheDesc{};
    d.tileCapacity = 1;
    rejects(d, "tileCapacity");
    d.tileCapacity = 0;
    rejects(d, "tileCapacity");
    d = CacheDesc{};
    d.slotCapacity = 1;
    rejects(d, "slotCapacity");
    d.slotCapacity = (1u << 30) + 1;  // 32-bit recency stamps (checked before any pool is sized)
    rejects(d, "at most 2^30");
    d = CacheDesc{};
    d.tileCapacity = (1u << 26) + 1;  // 8 nodes a tile: one tile past 2^29 nodes
    rejects(d, "2^29");
    d.branching = 8;
    d.tileCapacity = (1u << 20) + 1;  // 512 nodes a tile
    rejects(d, "at most 1048576");
    d = CacheDesc{};
    d.policy = static_cast<PriorityPolicy>(7);
    rejects(d, "policy");

    d = CacheDesc{};
    d.tileCapacity = 2;
    d.slotCapacity = 2;
    CacheManager smallest(d);
    CHECK(smallest.stats().tilesUsed == 0);
    CHECK(smallest.nodesPerTile() == 8);
}

TEST_CASE("cache: malformed frame inputs are rejected") {
    CacheManager cm(CacheDesc{});
    FrameBuilder f(cm, 5);
    FrameInput in = f.input();
    in.tileUsage = nullptr;
    CHECK_THROWS_WITH_AS(cm.plan(in), doctest::Contains("tileUsage"), gv::Error);
    in = f.input();
    in.requests = nullptr;
    in.requestCount = 3;
    CHECK_THROWS_WITH_AS(cm.plan(in), doctest::Contains("requests"), gv::Error);
    cm.plan(f.input());
    FrameBuilder older(cm, 4);
    CHECK_THROWS_WITH_AS(cm.plan(older.input()), doctest::Contains("must not decrease"), gv::Error);
    FrameBuilder same(cm, 5);
    CHECK_NOTHROW(cm.plan(same.input()));
}

TEST_CASE("cache: LRU order follows the frame's touches, in index order") {
    CacheDesc d;
    d.tileCapacity = 6;
    d.slotCapacity = 6;
    CacheManager cm(d);
    const TileId t1 = grow(cm, 1, kRootNode);
    CHECK(t1 == TileId{1});

    FrameBuilder f2(cm, 2);
    visit(cm, f2, nodeIn(cm, t1, 0));
    f2.subdivide(nodeIn(cm, t1, 2)).subdivide(nodeIn(cm, t1, 0)).subdivide(nodeIn(cm, t1, 1));
    const Plan& p2 = cm.plan(f2.input());
    REQUIRE(p2.subdivisions.size() == 3);
    // Free tiles go lowest first, to requests in priority order (same level and distance: node index).
    CHECK(cm.childTile(nodeIn(cm, t1, 0)) == TileId{2});
    CHECK(cm.childTile(nodeIn(cm, t1, 1)) == TileId{3});
    CHECK(cm.childTile(nodeIn(cm, t1, 2)) == TileId{4});
    // Tile 1 was touched before the new tiles were appended at the MRU end.
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{1, 2, 3, 4});

    FrameBuilder f3(cm, 3);
    visit(cm, f3, nodeIn(cm, TileId{3}, 5));  // stamps 3 and 1
    cm.plan(f3.input());
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{2, 4, 1, 3});

    FrameBuilder f4(cm, 4);
    visit(cm, f4, nodeIn(cm, TileId{4}, 0));  // stamps 4 and 1
    cm.plan(f4.input());
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{2, 3, 1, 4});

    // A stamp without its ancestors' stamps still makes the ancestors used: tile 1 follows tile 2.
    FrameBuilder f5(cm, 5);
    f5.useTile(TileId{2});
    cm.plan(f5.input());
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{3, 4, 2, 1});

    FrameBuilder f6(cm, 6);
    f6.load(nodeIn(cm, TileId{2}, 0)).load(nodeIn(cm, TileId{3}, 0)).load(nodeIn(cm, TileId{4}, 0));
    cm.plan(f6.input());
    CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{1, 2, 3});
    FrameBuilder f7(cm, 7);
    f7.useSlot(SlotId{2}).useSlot(SlotId{1});
    cm.plan(f7.input());
    CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{3, 1, 2});
    // A used brick keeps its owner's tile chain in use too: tile 3 and tile 1 move to the MRU end.
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{4, 2, 1, 3});
}

TEST_CASE("cache: the root brick is pinned even when it is the least recently used") {
    CacheDesc d;
    d.tileCapacity = 4;
    d.slotCapacity = 3;  // slots 1 and 2
    CacheManager cm(d);
    FrameBuilder f1(cm, 1);
    f1.load(kRootNode).subdivide(kRootNode);
    cm.plan(f1.input());
    const SlotId rootSlot = cm.brickSlot(kRootNode);
    REQUIRE(rootSlot == SlotId{1});
    const TileId t1 = cm.childTile(kRootNode);
    const NodeId a = nodeIn(cm, t1, 0);
    const NodeId b = nodeIn(cm, t1, 1);
    CHECK(loadBrick(cm, 2, a) == SlotId{2});
    CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{2});

    // The root's brick is the oldest, yet the other slot is recycled.
    FrameBuilder f3(cm, 3);
    visit(cm, f3, b);
    f3.load(b);
    const Plan& p3 = cm.plan(f3.input());
    REQUIRE(p3.loads.size() == 1);
    CHECK(p3.loads[0].slot == SlotId{2});
    CHECK(p3.unlinkBrick == std::vector<NodeId>{a});
    CHECK(cm.brickSlot(kRootNode) == rootSlot);
    CHECK(cm.slotOwner(rootSlot) == kRootNode);
    CHECK(cm.brickSlot(a) == kNoSlot);
    CHECK(cm.stats().slotsEvicted == 1);

    // With the root's brick as the only slot, nothing can be loaded.
    d.slotCapacity = 2;
    CacheManager tiny(d);
    FrameBuilder g1(tiny, 1);
    g1.load(kRootNode).subdivide(kRootNode);
    tiny.plan(g1.input());
    FrameBuilder g2(tiny, 2);
    g2.load(nodeIn(tiny, TileId{1}, 3));
    const Plan& q = tiny.plan(g2.input());
    CHECK(q.loads.empty());
    CHECK(q.unlinkBrick.empty());
    CHECK(tiny.stats().starved == 1);
    CHECK(tiny.brickSlot(kRootNode) == SlotId{1});
    CHECK(tiny.lruSlots().empty());
}

TEST_CASE("cache: evicting a tile drops its subtree and unlinks only the subtree root") {
    CacheDesc d;
    d.tileCapacity = 5;  // tiles 1..4
    d.slotCapacity = 8;
    CacheManager cm(d);
    const TileId t1 = grow(cm, 1, kRootNode);
    const NodeId a = nodeIn(cm, t1, 0);
    const NodeId b = nodeIn(cm, t1, 1);
    FrameBuilder f2(cm, 2);
    visit(cm, f2, a);
    f2.subdivide(a).subdivide(b);
    cm.plan(f2.input());
    const TileId t2 = cm.childTile(a);
    const TileId t3 = cm.childTile(b);
    const NodeId c = nodeIn(cm, t2, 0);
    const TileId t4 = grow(cm, 3, c);
    REQUIRE(cm.stats().tilesUsed == 4);

    const NodeId keep = nodeIn(cm, t1, 2);
    const NodeId inT2 = nodeIn(cm, t2, 7);  // the last node of a tile, to catch bound errors
    const NodeId inT4 = nodeIn(cm, t4, 0);
    FrameBuilder f4(cm, 4);
    visit(cm, f4, inT4);
    f4.load(keep).load(inT2).load(inT4);
    cm.plan(f4.input());
    const SlotId sInT2 = cm.brickSlot(inT2);
    const SlotId sInT4 = cm.brickSlot(inT4);
    REQUIRE(sInT2 != kNoSlot);
    REQUIRE(sInT4 != kNoSlot);
    CHECK(cm.nodeLevel(inT4) == 3);

    // Rays now only go through tile 3: tile 2 is the least recently used tile.
    FrameBuilder f5(cm, 5);
    const NodeId e = nodeIn(cm, t3, 0);
    visit(cm, f5, e);
    f5.useSlot(cm.brickSlot(keep));
    f5.subdivide(e);
    const Plan& p = cm.plan(f5.input());
    REQUIRE(p.subdivisions.size() == 1);
    CHECK(p.subdivisions[0].tile == t2);  // the victim itself is reused
    CHECK(p.subdivisions[0].parent == e);
    CHECK(p.subdivisions[0].level == 3);
    CHECK(p.unlinkChild == std::vector<NodeId>{a});
    CHECK(p.unlinkBrick.empty());  // the freed bricks' owners are unreachable
    CHECK(cm.childTile(a) == kNoTile);
    CHECK(cm.childTile(c) == kNoTile);
    CHECK_FALSE(cm.isAllocated(t4));
    CHECK(cm.tileParent(t4) == kNoNode);
    CHECK(cm.tileParent(t2) == e);
    CHECK(cm.slotOwner(sInT2) == kNoNode);
    CHECK(cm.slotOwner(sInT4) == kNoNode);
    CHECK(cm.brickSlot(inT2) == kNoSlot);
    CHECK(cm.brickSlot(keep) != kNoSlot);
    CHECK(cm.stats().tilesEvicted == 2);
    CHECK(cm.stats().slotsEvicted == 2);
    CHECK(cm.stats().tilesUsed == 3);
    CHECK(cm.stats().slotsUsed == 1);
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{t1.index, t3.index, t2.index});

    // The dropped descendant is free again and taken before any recycling.
    const TileId next = grow(cm, 6, nodeIn(cm, t3, 1));
    CHECK(next == t4);
    CHECK(cm.stats().tilesEvicted == 0);
}

TEST_CASE("cache: what the current frame used is never recycled, a full cache starves") {
    CacheDesc d;
    d.tileCapacity = 3;  // tiles 1, 2
    d.slotCapacity = 3;  // slots 1, 2
    CacheManager cm(d);
    FrameBuilder f1(cm, 1);
    f1.subdivide(kRootNode).load(kRootNode);
    cm.plan(f1.input());
    const NodeId a = nodeIn(cm, TileId{1}, 0);
    FrameBuilder f2(cm, 2);
    visit(cm, f2, a);
    f2.subdivide(a).load(a);
    cm.plan(f2.input());
    const TileId t2 = cm.childTile(a);
    REQUIRE(cm.stats().tilesUsed == 2);
    REQUIRE(cm.stats().slotsUsed == 2);

    SUBCASE("everything used this frame: nothing is served, no thrash") {
        FrameBuilder f(cm, 3);
        visit(cm, f, nodeIn(cm, t2, 0));
        f.useSlot(cm.brickSlot(a));
        f.subdivide(nodeIn(cm, t2, 0)).subdivide(nodeIn(cm, t2, 1));
        f.load(nodeIn(cm, t2, 0)).load(nodeIn(cm, t2, 1));
        const Plan& p = cm.plan(f.input());
        CHECK(p.subdivisions.empty());
        CHECK(p.loads.empty());
        CHECK(p.unlinkChild.empty());
        CHECK(p.unlinkBrick.empty());
        CHECK(cm.stats().starved == 4);
        CHECK(cm.stats().served == 0);
        CHECK(cm.stats().tilesEvicted == 0);
        CHECK(cm.childTile(a) == t2);
        checkBucketsAddUp(cm.stats());
    }
    SUBCASE("what this frame allocates is not recycled again in the same frame") {
        FrameBuilder f(cm, 3);
        const NodeId x = nodeIn(cm, TileId{1}, 1);
        const NodeId y = nodeIn(cm, TileId{1}, 2);
        visit(cm, f, x);
        f.subdivide(x).subdivide(y).load(x).load(y);
        const Plan& p = cm.plan(f.input());
        REQUIRE(p.subdivisions.size() == 1);
        CHECK(p.subdivisions[0].parent == x);
        CHECK(p.subdivisions[0].tile == t2);
        CHECK(p.unlinkChild == std::vector<NodeId>{a});
        REQUIRE(p.loads.size() == 1);
        CHECK(p.loads[0].node == x);
        CHECK(p.unlinkBrick == std::vector<NodeId>{a});
        CHECK(cm.stats().starved == 2);
        CHECK(cm.childTile(y) == kNoTile);
        checkBucketsAddUp(cm.stats());
    }
    SUBCASE("a re-plan of the same frame (quality mode) protects the previous plan's allocations") {
        const NodeId x = nodeIn(cm, TileId{1}, 1);
        FrameBuilder f(cm, 3);
        f.subdivide(x);
        CHECK(cm.plan(f.input()).subdivisions.size() == 1);
        FrameBuilder again(cm, 3);
        again.subdivide(nodeIn(cm, TileId{1}, 2));
        CHECK(cm.plan(again.input()).subdivisions.empty());
        CHECK(cm.stats().starved == 1);
        CHECK(cm.childTile(x) == t2);
    }
}

TEST_CASE("cache: predicted subdivisions re-plan the frame without its usage, from free tiles only") {
    CacheDesc d;
    d.tileCapacity = 3;  // tiles 1, 2
    CacheManager cm(d);
    // A ray's levels ahead go through to the subdivision that serves it (capped at 3).
    FrameBuilder f1(cm, 1);
    f1.requests.push_back(Request{kRootNode, RequestKind::Subdivide, 1.0f, 7});
    f1.load(kRootNode);
    const Plan& p1 = cm.plan(f1.input());
    REQUIRE(p1.subdivisions.size() == 1);
    REQUIRE(p1.loads.size() == 1);
    CHECK(p1.subdivisions[0].levelsAhead == 3);
    const TileId t1 = p1.subdivisions[0].tile;
    const BrickLoad rootLoad = p1.loads[0];
    // The prediction: the same frame again, no usage buffers (the scan stands), free tiles only.
    const NodeId a = nodeIn(cm, t1, 0), b = nodeIn(cm, t1, 1);
    const Request predicted{a, RequestKind::Subdivide, 0.0f, 2};
    const Plan& p1b = cm.plan(FrameInput{1, &predicted, 1, 0, nullptr, nullptr, true});
    REQUIRE(p1b.subdivisions.size() == 1);
    CHECK(p1b.subdivisions[0].parent == a);
    CHECK(p1b.subdivisions[0].levelsAhead == 2);
    const TileId t2 = p1b.subdivisions[0].tile;
    checkBucketsAddUp(cm.stats());
    // The first plan's jobs stay cancellable after it (their bricks may be produced after the
    // predicted levels); cancelling one twice still throws.
    cm.cancel(rootLoad);
    CHECK(cm.brickSlot(kRootNode) == kNoSlot);
    CHECK_THROWS_AS(cm.cancel(rootLoad), Error);

    // Frame 2: rays reach b only, so tile t2 (under a) is unused and the LRU victim. A predicted
    // plan finds no free tile and defers; it recycles nothing.
    FrameBuilder f2(cm, 2);
    visit(cm, f2, b);
    f2.subdivide(b);
    FrameInput speculative = f2.input();
    speculative.freeObjectsOnly = true;
    const Plan& p2 = cm.plan(speculative);
    CHECK(p2.subdivisions.empty());
    CHECK(p2.unlinkChild.empty());
    CHECK(cm.stats().deferred == 1);
    CHECK(cm.stats().starved == 0);
    CHECK(cm.stats().tilesEvicted == 0);
    CHECK(cm.childTile(a) == t2);
    checkBucketsAddUp(cm.stats());
    // The rays' own request recycles it.
    const Plan& p2b = cm.plan(f2.input());
    REQUIRE(p2b.subdivisions.size() == 1);
    CHECK(p2b.subdivisions[0].tile == t2);
    CHECK(p2b.unlinkChild == std::vector<NodeId>{a});

    // Only a re-plan of the same frame may leave the usage out.
    CHECK_THROWS_AS(cm.plan(FrameInput{3, &predicted, 1, 0, nullptr, nullptr, true}), Error);
    FrameBuilder f3(cm, 3);
    FrameInput halfUsage = f3.input();
    halfUsage.slotUsage = nullptr;
    CHECK_THROWS_AS(cm.plan(halfUsage), Error);
}

TEST_CASE("cache: per-frame budgets defer the rest, they do not starve it") {
    CacheDesc d;
    d.tileCapacity = 16;
    d.slotCapacity = 16;
    d.maxSubdivisionsPerFrame = 2;
    d.maxLoadsPerFrame = 1;
    CacheManager cm(d);
    grow(cm, 1, kRootNode);
    const auto requestAll = [&](uint32_t frame) -> const Plan& {
        FrameBuilder f(cm, frame);
        for (uint32_t i = 0; i < 5; ++i) f.subdivide(nodeIn(cm, TileId{1}, i));
        for (uint32_t i = 0; i < 3; ++i) f.load(nodeIn(cm, TileId{1}, i));
        return cm.plan(f.input());
    };
    const Plan& p2 = requestAll(2);
    CHECK(subdivisionOrder(p2) == std::vector<uint32_t>{8, 9});
    CHECK(loadOrder(p2) == std::vector<uint32_t>{8});
    CHECK(cm.stats().deferred == 5);
    CHECK(cm.stats().starved == 0);
    CHECK(cm.stats().served == 3);
    checkBucketsAddUp(cm.stats());

    const Plan& p3 = requestAll(3);
    CHECK(subdivisionOrder(p3) == std::vector<uint32_t>{10, 11});
    CHECK(loadOrder(p3) == std::vector<uint32_t>{9});
    CHECK(cm.stats().stale == 3);
    CHECK(cm.stats().deferred == 2);
    checkBucketsAddUp(cm.stats());
}

TEST_CASE("cache: each priority policy orders the plan as documented") {
    // Tree: root (brick) -> tile 1 (level 1) ; node (1,0) (no brick) -> tile 2 (level 2).
    const auto build = [](PriorityPolicy policy) {
        CacheDesc d;
        d.tileCapacity = 8;
        d.slotCapacity = 16;
        d.policy = policy;
        CacheManager cm(d);
        FrameBuilder f1(cm, 1);
        f1.subdivide(kRootNode).load(kRootNode);
        cm.plan(f1.input());
        grow(cm, 2, NodeId{8});
        REQUIRE(cm.childTile(NodeId{8}) == TileId{2});
        return cm;
    };
    // node: level 1 = 8..15, level 2 = 16..23. Loads of level 2 have no parent brick.
    const std::vector<Request> requests = {
        {NodeId{19}, RequestKind::LoadBrick, 2.0f},   // L2, parent missing
        {NodeId{13}, RequestKind::LoadBrick, 5.0f},   // L1
        {NodeId{10}, RequestKind::LoadBrick, 0.5f},   // L1
        {NodeId{11}, RequestKind::LoadBrick, 5.0f},   // L1, ties node 13: node index decides
        {NodeId{17}, RequestKind::LoadBrick, 0.25f},  // L2, parent missing
        {NodeId{15}, RequestKind::LoadBrick, 2.0f},   // L1, ties node 19 on distance: level decides
        {NodeId{12}, RequestKind::Subdivide, 3.0f},
        {NodeId{16}, RequestKind::Subdivide, 0.1f},
        {NodeId{18}, RequestKind::Subdivide, 9.0f},
    };
    struct Expected {
        PriorityPolicy policy;
        std::vector<uint32_t> loads, subdivisions;
    };
    const Expected cases[] = {
        {PriorityPolicy::CoarseFirst, {10, 15, 11, 13, 17, 19}, {12, 16, 18}},
        {PriorityPolicy::NearestFirst, {17, 10, 15, 19, 11, 13}, {16, 12, 18}},
        {PriorityPolicy::ParentMissingFirst, {17, 19, 10, 15, 11, 13}, {16, 18, 12}},
    };
    for (const Expected& e : cases) {
        for (bool reversed : {false, true}) {
            CAPTURE(static_cast<int>(e.policy));
            CAPTURE(reversed);
            CacheManager cm = build(e.policy);
            FrameBuilder f(cm, 3);
            f.requests = requests;
            if (reversed) std::reverse(f.requests.begin(), f.requests.end());
            const Plan& p = cm.plan(f.input());
            CHECK(loadOrder(p) == e.loads);
            CHECK(subdivisionOrder(p) == e.subdivisions);
            for (const BrickLoad& l : p.loads) CHECK(l.level == cm.nodeLevel(l.node));
        }
    }
}

TEST_CASE("cache: ParentMissingFirst treats the root as having no parent brick") {
    CacheDesc d;
    d.tileCapacity = 8;
    d.slotCapacity = 8;
    d.policy = PriorityPolicy::ParentMissingFirst;
    CacheManager cm(d);
    grow(cm, 1, kRootNode);
    grow(cm, 2, NodeId{8});
    loadBrick(cm, 3, NodeId{8});  // level-2 nodes now have a parent brick, level-1 nodes do not
    FrameBuilder f(cm, 4);
    f.load(NodeId{17}, 0.1f).load(NodeId{10}, 3.0f).load(kRootNode, 9.0f);
    // If the root counted as "parent present" it would come after node 10.
    CHECK(loadOrder(cm.plan(f.input())) == std::vector<uint32_t>{0, 10, 17});
}

TEST_CASE("cache: duplicate, stale and invalid requests are counted and ignored") {
    CacheDesc d;
    d.tileCapacity = 4;  // 32 nodes
    d.slotCapacity = 4;
    CacheManager cm(d);
    grow(cm, 1, kRootNode);
    const NodeId a{8};
    FrameBuilder f(cm, 2);
    f.subdivide(a, 1.0f).subdivide(a, 2.0f);
    f.load(a, 3.0f).load(a, 1.0f).load(a, 1.0f);
    f.subdivide(kRootNode);                           // root already subdivided
    f.load(NodeId{32});                               // out of range
    f.load(NodeId{0xFFFFFFFFu});                      // out of range
    f.load(NodeId{24});                               // tile 3 is free
    f.load(NodeId{3});                                // tile 0 holds only the root
    f.load(a, std::numeric_limits<float>::quiet_NaN());
    f.requests.push_back(Request{a, static_cast<RequestKind>(7), 1.0f});
    f.overflowed = 5;
    const Plan& p = cm.plan(f.input());
    CHECK(p.subdivisions.size() == 1);
    CHECK(p.loads.size() == 1);
    const CacheStats& s = cm.stats();
    CHECK(s.requests == 12);
    CHECK(s.served == 2);
    CHECK(s.stale == 4);
    CHECK(s.invalid == 6);
    CHECK(s.overflowed == 5);
    checkBucketsAddUp(s);
    // The new tile's nodes may ask once the plan that made it ran; a free tile's nodes may not.
    FrameBuilder g(cm, 3);
    g.load(NodeId{cm.childTile(a).index * 8 + 1});
    g.load(NodeId{28});
    cm.plan(g.input());
    CHECK(cm.stats().loads == 1);
    CHECK(cm.stats().invalid == 1);
}

TEST_CASE("cache: cancel gives tiles and slots back and restores the mirrors") {
    CacheDesc d;
    d.tileCapacity = 3;
    d.slotCapacity = 4;
    CacheManager cm(d);
    FrameBuilder f1(cm, 1);
    f1.subdivide(kRootNode).load(kRootNode);
    const Plan& p1 = cm.plan(f1.input());
    const Subdivision sub = p1.subdivisions.at(0);
    const BrickLoad load = p1.loads.at(0);
    cm.cancel(sub);
    CHECK(cm.childTile(kRootNode) == kNoTile);
    CHECK_FALSE(cm.isAllocated(sub.tile));
    CHECK(cm.lruTiles().empty());
    cm.cancel(load);
    CHECK(cm.brickSlot(kRootNode) == kNoSlot);
    CHECK(cm.slotOwner(load.slot) == kNoNode);
    CHECK(cm.stats().cancelled == 2);
    CHECK(cm.stats().tilesUsed == 0);
    CHECK(cm.stats().slotsUsed == 0);
    CHECK_THROWS_AS(cm.cancel(sub), gv::Error);
    CHECK_THROWS_AS(cm.cancel(load), gv::Error);

    const TileId t1 = grow(cm, 2, kRootNode);
    CHECK(t1 == sub.tile);
    const NodeId a = nodeIn(cm, t1, 0);
    const TileId t2 = grow(cm, 3, a);
    const Subdivision older{a, t2, 2};
    // A cancelled job whose tile was recycled: the eviction stands, only the new link is undone.
    FrameBuilder f4(cm, 4);
    const NodeId b = nodeIn(cm, t1, 1);
    f4.subdivide(b);
    const Plan& p4 = cm.plan(f4.input());
    REQUIRE(p4.subdivisions.size() == 1);
    CHECK(p4.subdivisions[0].tile == t2);
    CHECK_THROWS_WITH_AS(cm.cancel(older), doctest::Contains("not a live job"), gv::Error);
    cm.cancel(p4.subdivisions[0]);
    CHECK(cm.childTile(a) == kNoTile);
    CHECK(cm.childTile(b) == kNoTile);
    CHECK(cm.isAllocated(t1));
    CHECK_FALSE(cm.isAllocated(t2));
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{t1.index});
    // Jobs of an older plan cannot be cancelled once a new plan ran.
    FrameBuilder f5(cm, 5);
    f5.load(b);
    const BrickLoad l5 = cm.plan(f5.input()).loads.at(0);
    FrameBuilder f6(cm, 6);
    cm.plan(f6.input());
    CHECK_THROWS_AS(cm.cancel(l5), gv::Error);
}

TEST_CASE("cache: a batch cancel gives back what the single cancels give back") {
    CacheDesc d;
    d.tileCapacity = 4;
    d.slotCapacity = 6;
    auto play = [&](bool batch) {
        CacheManager cm(d);
        const TileId t1 = grow(cm, 1, kRootNode);
        FrameBuilder f2(cm, 2);
        visit(cm, f2, nodeIn(cm, t1, 0));
        f2.subdivide(nodeIn(cm, t1, 0)).subdivide(nodeIn(cm, t1, 1)).load(kRootNode).load(nodeIn(cm, t1, 2)).load(
            nodeIn(cm, t1, 3));
        const Plan& p2 = cm.plan(f2.input());
        REQUIRE(p2.subdivisions.size() == 2);
        REQUIRE(p2.loads.size() == 3);
        // What an executor that ran out of time hands back: the second subdivision, two loads.
        const std::vector<Subdivision> subs{p2.subdivisions[1]};
        const std::vector<BrickLoad> loads{p2.loads[0], p2.loads[2]};
        if (batch) {
            cm.cancel(subs, loads);
        } else {
            for (const Subdivision& s : subs) cm.cancel(s);
            for (const BrickLoad& l : loads) cm.cancel(l);
        }
        CHECK(cm.childTile(p2.subdivisions[1].parent) == kNoTile);
        CHECK(cm.childTile(p2.subdivisions[0].parent) == p2.subdivisions[0].tile);
        CHECK(cm.brickSlot(p2.loads[0].node) == kNoSlot);
        CHECK(cm.brickSlot(p2.loads[1].node) == p2.loads[1].slot);
        CHECK(cm.brickSlot(p2.loads[2].node) == kNoSlot);
        CHECK(cm.stats().cancelled == 3);
        // Every job given back is no longer live, as after a single cancel.
        CHECK_THROWS_WITH_AS(cm.cancel(subs, {}), doctest::Contains("not a live job"), gv::Error);
        CHECK_THROWS_WITH_AS(cm.cancel({}, {loads[1]}), doctest::Contains("not a live job"), gv::Error);
        CHECK(cm.stats().cancelled == 3);
        // The freed tile and slots are taken again lowest index first.
        FrameBuilder f3(cm, 3);
        visit(cm, f3, nodeIn(cm, t1, 1));
        f3.subdivide(nodeIn(cm, t1, 1)).load(nodeIn(cm, t1, 3));
        const Plan& p3 = cm.plan(f3.input());
        REQUIRE(p3.subdivisions.size() == 1);
        REQUIRE(p3.loads.size() == 1);
        return std::make_tuple(p3.subdivisions[0].tile.index, p3.loads[0].slot.index, cm.stats().tilesUsed,
                               cm.stats().slotsUsed, indices(cm.lruTiles()), indices(cm.lruSlots()));
    };
    CHECK(play(true) == play(false));
    // An empty batch does nothing.
    CacheManager cm(d);
    grow(cm, 1, kRootNode);
    cm.cancel({}, {});
    CHECK(cm.stats().cancelled == 0);
    CHECK(cm.stats().tilesUsed == 1);
}

TEST_CASE("cache: a batch cancel throws at a job not from the latest plan, keeping the jobs before it cancelled") {
    CacheDesc d;
    d.tileCapacity = 4;
    d.slotCapacity = 6;
    CacheManager cm(d);
    FrameBuilder f1(cm, 1);
    f1.subdivide(kRootNode).load(kRootNode);
    const Plan& p1 = cm.plan(f1.input());
    const Subdivision oldSub = p1.subdivisions.at(0);
    const BrickLoad oldLoad = p1.loads.at(0);
    const TileId t1 = oldSub.tile;
    FrameBuilder f2(cm, 2);
    visit(cm, f2, nodeIn(cm, t1, 0));
    f2.subdivide(nodeIn(cm, t1, 0)).load(nodeIn(cm, t1, 1)).load(nodeIn(cm, t1, 2));
    const Plan& p2 = cm.plan(f2.input());
    REQUIRE(p2.subdivisions.size() == 1);
    REQUIRE(p2.loads.size() == 2);
    const Subdivision sub = p2.subdivisions[0];
    const BrickLoad first = p2.loads[0], second = p2.loads[1];
    // A subdivision of the previous plan: nothing before it in the batch, so nothing is cancelled.
    CHECK_THROWS_WITH_AS(cm.cancel({oldSub, sub}, {first}), doctest::Contains("not a live job"), gv::Error);
    CHECK(cm.stats().cancelled == 0);
    CHECK(cm.childTile(sub.parent) == sub.tile);
    CHECK(cm.brickSlot(first.node) == first.slot);
    // A load of the previous plan after live jobs: those are cancelled, the rest are not.
    REQUIRE(oldLoad.node == kRootNode);
    CHECK_THROWS_WITH_AS(cm.cancel({sub}, {first, oldLoad, second}), doctest::Contains("BrickLoad{node 0, slot"),
                         gv::Error);
    CHECK(cm.stats().cancelled == 2);
    CHECK(cm.childTile(sub.parent) == kNoTile);
    CHECK_FALSE(cm.isAllocated(sub.tile));
    CHECK(cm.brickSlot(first.node) == kNoSlot);
    CHECK(cm.brickSlot(second.node) == second.slot);
    CHECK(cm.brickSlot(oldLoad.node) == oldLoad.slot);  // the older load's brick stays
    // The same job twice in one batch: the second is no longer live.
    CHECK_THROWS_WITH_AS(cm.cancel({}, {second, second}), doctest::Contains("not a live job"), gv::Error);
    CHECK(cm.stats().cancelled == 3);
    CHECK(cm.brickSlot(second.node) == kNoSlot);
}

TEST_CASE("cache: releaseBrick frees the slot of a brick found empty") {
    CacheDesc d;
    d.tileCapacity = 4;
    d.slotCapacity = 4;
    CacheManager cm(d);
    FrameBuilder f1(cm, 1);
    f1.subdivide(kRootNode).load(kRootNode);
    cm.plan(f1.input());
    const NodeId a{8}, b{9};
    FrameBuilder f2(cm, 2);
    f2.load(a).load(b);
    cm.plan(f2.input());
    const SlotId sa = cm.brickSlot(a);
    cm.releaseBrick(a);
    CHECK(cm.brickSlot(a) == kNoSlot);
    CHECK(cm.slotOwner(sa) == kNoNode);
    CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{cm.brickSlot(b).index});
    CHECK(cm.stats().released == 1);
    CHECK(cm.stats().slotsUsed == 2);
    CHECK_THROWS_WITH_AS(cm.releaseBrick(a), doctest::Contains("no brick"), gv::Error);
    CHECK_THROWS_AS(cm.releaseBrick(NodeId{24}), gv::Error);
    CHECK_THROWS_AS(cm.releaseBrick(NodeId{1}), gv::Error);

    // The root's brick can be released too; it is pinned again once reloaded.
    cm.releaseBrick(kRootNode);
    CHECK(cm.brickSlot(kRootNode) == kNoSlot);
    FrameBuilder f3(cm, 3);
    f3.load(kRootNode).load(a);
    const Plan& p3 = cm.plan(f3.input());
    CHECK(loadOrder(p3) == std::vector<uint32_t>{0, 8});
    CHECK(cm.brickSlot(kRootNode) == SlotId{1});
    CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{cm.brickSlot(b).index, cm.brickSlot(a).index});
}

TEST_CASE("cache: clear keeps only the root and its pinned brick") {
    CacheDesc d;
    d.tileCapacity = 6;
    d.slotCapacity = 6;
    CacheManager cm(d);
    CHECK(cm.clear().unlinkChild.empty());
    FrameBuilder f1(cm, 1);
    f1.subdivide(kRootNode).load(kRootNode);
    cm.plan(f1.input());
    FrameBuilder f2(cm, 2);
    f2.subdivide(NodeId{8}).subdivide(NodeId{9}).load(NodeId{8}).load(NodeId{10});
    const Plan& p2 = cm.plan(f2.input());
    const Subdivision pending = p2.subdivisions.at(0);
    const SlotId rootSlot = cm.brickSlot(kRootNode);

    const Plan c = cm.clear();
    CHECK(c.unlinkChild == std::vector<NodeId>{kRootNode});
    CHECK(c.unlinkBrick.empty());
    CHECK(c.subdivisions.empty());
    CHECK(c.loads.empty());
    CHECK(cm.childTile(kRootNode) == kNoTile);
    CHECK(cm.brickSlot(kRootNode) == rootSlot);
    CHECK(cm.slotOwner(rootSlot) == kRootNode);
    CHECK(cm.lruTiles().empty());
    CHECK(cm.lruSlots().empty());
    CHECK(cm.stats().tilesUsed == 0);
    CHECK(cm.stats().slotsUsed == 1);
    for (uint32_t t = 1; t < 6; ++t) CHECK_FALSE(cm.isAllocated(TileId{t}));
    CHECK(cm.brickSlot(NodeId{8}) == kNoSlot);
    CHECK_THROWS_AS(cm.cancel(pending), gv::Error);

    CHECK(grow(cm, 3, kRootNode) == TileId{1});
    CHECK(loadBrick(cm, 4, NodeId{8}) == SlotId{2});  // slot 1 still belongs to the root
}

TEST_CASE("cache: scattered tiles are each handed out once, out of index order, and come back on clear") {
    CacheDesc d;
    d.tileCapacity = 64;
    d.slotCapacity = 4;
    d.scatterTiles = true;
    CacheManager cm(d);
    // Subdivide the root, then the first child of each new tile: one new tile per frame.
    const auto growChain = [&](uint32_t firstFrame) {
        std::vector<uint32_t> order;
        NodeId parent = kRootNode;
        for (uint32_t frame = firstFrame; frame < firstFrame + d.tileCapacity - 1; ++frame) {
            const TileId t = grow(cm, frame, parent);
            order.push_back(t.index);
            parent = nodeIn(cm, t, 0);
        }
        return order;
    };
    std::vector<uint32_t> order = growChain(1);
    std::vector<uint32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    std::vector<uint32_t> all(d.tileCapacity - 1);
    for (uint32_t i = 0; i < all.size(); ++i) all[i] = i + 1;
    CHECK(sorted == all);     // every usable tile, each once, never the null tile
    CHECK(order != all);      // and not lowest first
    CHECK(cm.stats().tilesUsed == d.tileCapacity - 1);
    cm.clear();
    CHECK(growChain(1000) == order);  // the same fixed order after a clear
}

TEST_CASE("cache: branching 3 and 4 index, level and drop whole tiles") {
    for (uint32_t n : {3u, 4u}) {
        CAPTURE(n);
        CacheDesc d;
        d.branching = n;
        d.tileCapacity = 3;
        d.slotCapacity = 8;
        CacheManager cm(d);
        const uint32_t npt = n * n * n;
        REQUIRE(cm.nodesPerTile() == npt);
        const TileId t1 = grow(cm, 1, kRootNode);
        const NodeId last = nodeIn(cm, t1, npt - 1);
        CHECK(last.index == 2 * npt - 1);
        CHECK(cm.nodeLevel(last) == 1);
        const TileId t2 = grow(cm, 2, last);
        CHECK(cm.tileParent(t2) == last);
        const NodeId deepFirst = nodeIn(cm, t2, 0);
        const NodeId deepLast = nodeIn(cm, t2, npt - 1);
        CHECK(cm.nodeLevel(deepLast) == 2);
        FrameBuilder f3(cm, 3);
        visit(cm, f3, deepLast);
        f3.load(deepFirst).load(deepLast).load(NodeId{3 * npt});  // the last is out of range
        cm.plan(f3.input());
        CHECK(cm.stats().loads == 2);
        CHECK(cm.stats().invalid == 1);

        // Rays leave tile 2: a subdivision elsewhere recycles it with both its bricks.
        FrameBuilder f4(cm, 4);
        const NodeId other = nodeIn(cm, t1, 1);
        visit(cm, f4, other);
        f4.subdivide(other);
        const Plan& p = cm.plan(f4.input());
        REQUIRE(p.subdivisions.size() == 1);
        CHECK(p.subdivisions[0].tile == t2);
        CHECK(p.unlinkChild == std::vector<NodeId>{last});
        CHECK(cm.stats().slotsEvicted == 2);
        CHECK(cm.stats().slotsUsed == 0);
        CHECK(cm.brickSlot(deepLast) == kNoSlot);
    }
}

// [SECTION] Randomized comparison against a reference model

namespace {

// The same rules as the header states them, written the obvious way: maps keyed by index,
// children and bricks found by scanning, LRU found by the smallest recency sequence number.
class Reference {
public:
    struct Tile {
        uint32_t parent, level, lastUsed;
        uint64_t seq;
    };
    struct Slot {
        uint32_t owner, lastUsed;
        uint64_t seq;
    };

    explicit Reference(const CacheDesc& d) : desc(d), npt(d.branching * d.branching * d.branching) {}

    CacheDesc desc;
    uint32_t npt;
    std::map<uint32_t, Tile> tiles;
    std::map<uint32_t, Slot> slots;
    std::set<uint32_t> freshTiles, freshSlots;  // made by the latest plan and not cancelled
    Plan plan;
    CacheStats stats{};
    uint32_t frame = 0;
    uint64_t clock = 0;

    uint32_t nodeCount() const { return desc.tileCapacity * npt; }
    uint32_t childOf(uint32_t node) const {
        for (const auto& [i, t] : tiles)
            if (t.parent == node) return i;
        return 0;
    }
    uint32_t slotOf(uint32_t node) const {
        for (const auto& [i, s] : slots)
            if (s.owner == node) return i;
        return 0;
    }
    bool live(uint32_t node) const {
        if (node >= nodeCount()) return false;
        return node < npt ? node == 0 : tiles.count(node / npt) != 0;
    }
    uint32_t level(uint32_t node) const { return node < npt ? 0 : tiles.at(node / npt).level; }

    void touch(uint32_t t) {
        tiles.at(t).lastUsed = frame;
        tiles.at(t).seq = ++clock;
    }
    void touchChain(uint32_t t) {
        while (t != 0 && tiles.at(t).lastUsed != frame) {
            touch(t);
            t = tiles.at(t).parent / npt;
        }
    }

    uint32_t takeTile() {
        for (uint32_t i = 1; i < desc.tileCapacity; ++i)
            if (!tiles.count(i)) return i;
        uint32_t victim = 0;
        for (const auto& [i, t] : tiles)
            if (victim == 0 || t.seq < tiles.at(victim).seq) victim = i;
        if (tiles.at(victim).lastUsed == frame) return 0;
        plan.unlinkChild.push_back(NodeId{tiles.at(victim).parent});
        std::set<uint32_t> drop{victim};
        for (bool grew = true; grew;) {
            grew = false;
            for (const auto& [i, t] : tiles)
                if (!drop.count(i) && drop.count(t.parent / npt)) grew = drop.insert(i).second;
        }
        for (auto it = slots.begin(); it != slots.end();) {
            if (drop.count(it->second.owner / npt)) {
                it = slots.erase(it);
                ++stats.slotsEvicted;
            } else {
                ++it;
            }
        }
        for (uint32_t t : drop) tiles.erase(t);
        stats.tilesEvicted += static_cast<uint32_t>(drop.size());
        return victim;
    }

    uint32_t takeSlot() {
        for (uint32_t i = 1; i < desc.slotCapacity; ++i)
            if (!slots.count(i)) return i;
        uint32_t victim = 0;
        for (const auto& [i, s] : slots)
            if (s.owner != 0 && (victim == 0 || s.seq < slots.at(victim).seq)) victim = i;
        if (victim == 0 || slots.at(victim).lastUsed == frame) return 0;
        plan.unlinkBrick.push_back(NodeId{slots.at(victim).owner});
        slots.erase(victim);
        ++stats.slotsEvicted;
        return victim;
    }

    void runPlan(const FrameInput& in) {
        frame = in.frame;
        plan = Plan{};
        stats = CacheStats{};
        stats.frame = in.frame;
        stats.requests = static_cast<uint32_t>(in.requestCount);
        stats.overflowed = in.overflowed;
        freshTiles.clear();
        freshSlots.clear();

        const uint32_t pinned = slotOf(0);
        std::vector<uint32_t> usedTiles, usedSlots;
        for (const auto& [i, t] : tiles)
            if (in.tileUsage[i] == frame) usedTiles.push_back(i);
        for (const auto& [i, s] : slots)
            if (i != pinned && in.slotUsage[i] == frame) usedSlots.push_back(i);
        for (uint32_t t : usedTiles) touch(t);
        for (uint32_t s : usedSlots) {
            slots.at(s).lastUsed = frame;
            slots.at(s).seq = ++clock;
        }
        for (uint32_t t : usedTiles) touchChain(tiles.at(t).parent / npt);
        for (uint32_t s : usedSlots) touchChain(slots.at(s).owner / npt);

        struct Item {
            std::tuple<int, double, double, uint32_t, uint32_t> key;
            uint32_t node;
            bool subdivide;
        };
        std::vector<Item> items;
        for (size_t i = 0; i < in.requestCount; ++i) {
            const Request& r = in.requests[i];
            const auto kind = static_cast<uint32_t>(r.kind);
            if (kind > 1 || std::isnan(r.distance) || !live(r.node.index)) {
                ++stats.invalid;
                continue;
            }
            const uint32_t node = r.node.index;
            touchChain(node / npt);
            const bool subdivide = kind == 0;
            if (subdivide ? childOf(node) != 0 : slotOf(node) != 0) {
                ++stats.stale;
                continue;
            }
            const bool parentHasBrick = node >= npt && slotOf(tiles.at(node / npt).parent) != 0;
            const double lv = level(node), dist = r.distance;
            Item item{{}, node, subdivide};
            switch (desc.policy) {
                case PriorityPolicy::CoarseFirst: item.key = {0, lv, dist, node, kind}; break;
                case PriorityPolicy::NearestFirst: item.key = {0, dist, lv, node, kind}; break;
                case PriorityPolicy::ParentMissingFirst:
                    item.key = {parentHasBrick ? 1 : 0, lv, dist, node, kind};
                    break;
            }
            items.push_back(item);
        }
        std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.key < b.key; });

        bool starved[2] = {false, false};
        uint32_t served[2] = {0, 0};
        const uint32_t budget[2] = {desc.maxSubdivisionsPerFrame, desc.maxLoadsPerFrame};
        for (const Item& item : items) {
            const int k = item.subdivide ? 0 : 1;
            if (item.subdivide ? childOf(item.node) != 0 : slotOf(item.node) != 0) {
                ++stats.stale;
            } else if (starved[k]) {
                ++stats.starved;
            } else if (budget[k] != 0 && served[k] >= budget[k]) {
                ++stats.deferred;
            } else if (item.subdivide) {
                const uint32_t t = takeTile();
                if (t == 0) {
                    starved[k] = true;
                    ++stats.starved;
                    continue;
                }
                const uint32_t lv = level(item.node) + 1;
                tiles[t] = Tile{item.node, lv, frame, ++clock};
                freshTiles.insert(t);
                plan.subdivisions.push_back(Subdivision{NodeId{item.node}, TileId{t}, lv});
                ++stats.subdivisions;
                ++stats.served;
                ++served[k];
            } else {
                const uint32_t s = takeSlot();
                if (s == 0) {
                    starved[k] = true;
                    ++stats.starved;
                    continue;
                }
                slots[s] = Slot{item.node, frame, ++clock};
                freshSlots.insert(s);
                plan.loads.push_back(BrickLoad{NodeId{item.node}, SlotId{s}, level(item.node)});
                ++stats.loads;
                ++stats.served;
                ++served[k];
            }
        }
        const auto gone = [this](NodeId n) {
            const uint32_t t = n.index / npt;
            return t != 0 && (!tiles.count(t) || freshTiles.count(t));
        };
        plan.unlinkChild.erase(std::remove_if(plan.unlinkChild.begin(), plan.unlinkChild.end(), gone),
                               plan.unlinkChild.end());
        plan.unlinkBrick.erase(std::remove_if(plan.unlinkBrick.begin(), plan.unlinkBrick.end(), gone),
                               plan.unlinkBrick.end());
        updateOccupancy();
    }

    bool cancel(const Subdivision& job) {
        const auto it = tiles.find(job.tile.index);
        if (it == tiles.end() || it->second.parent != job.parent.index || !freshTiles.count(job.tile.index))
            return false;
        tiles.erase(it);
        freshTiles.erase(job.tile.index);
        ++stats.cancelled;
        updateOccupancy();
        return true;
    }
    bool cancel(const BrickLoad& job) {
        const auto it = slots.find(job.slot.index);
        if (it == slots.end() || it->second.owner != job.node.index || !freshSlots.count(job.slot.index))
            return false;
        slots.erase(it);
        freshSlots.erase(job.slot.index);
        ++stats.cancelled;
        updateOccupancy();
        return true;
    }
    void releaseBrick(uint32_t node) {
        slots.erase(slotOf(node));
        ++stats.released;
        updateOccupancy();
    }
    Plan clear() {
        Plan out;
        if (childOf(0) != 0) out.unlinkChild.push_back(kRootNode);
        tiles.clear();
        for (auto it = slots.begin(); it != slots.end();) it = it->second.owner == 0 ? std::next(it) : slots.erase(it);
        updateOccupancy();
        return out;
    }
    // Callers pass live nodes only.
    Plan dropChildren(uint32_t node) {
        Plan out;
        const uint32_t child = childOf(node);
        if (child == 0) return out;
        out.unlinkChild.push_back(NodeId{node});
        std::set<uint32_t> drop{child};
        for (bool grew = true; grew;) {
            grew = false;
            for (const auto& [i, t] : tiles)
                if (!drop.count(i) && drop.count(t.parent / npt)) grew = drop.insert(i).second;
        }
        for (auto it = slots.begin(); it != slots.end();) {
            if (drop.count(it->second.owner / npt) && it->second.owner >= npt) {
                it = slots.erase(it);
                ++stats.slotsEvicted;
            } else {
                ++it;
            }
        }
        for (uint32_t t : drop) tiles.erase(t);
        stats.tilesEvicted += static_cast<uint32_t>(drop.size());
        updateOccupancy();
        return out;
    }
    Plan dropBrick(uint32_t node) {
        Plan out;
        const uint32_t slot = slotOf(node);
        if (slot == 0) return out;
        slots.erase(slot);
        out.unlinkBrick.push_back(NodeId{node});
        ++stats.slotsEvicted;
        updateOccupancy();
        return out;
    }
    void updateOccupancy() {
        stats.tilesUsed = static_cast<uint32_t>(tiles.size());
        stats.slotsUsed = static_cast<uint32_t>(slots.size());
    }

    std::vector<uint32_t> lruTiles() const {
        std::vector<std::pair<uint64_t, uint32_t>> v;
        for (const auto& [i, t] : tiles) v.push_back({t.seq, i});
        std::sort(v.begin(), v.end());
        std::vector<uint32_t> out;
        for (const auto& e : v) out.push_back(e.second);
        return out;
    }
    std::vector<uint32_t> lruSlots() const {
        std::vector<std::pair<uint64_t, uint32_t>> v;
        for (const auto& [i, s] : slots)
            if (s.owner != 0) v.push_back({s.seq, i});
        std::sort(v.begin(), v.end());
        std::vector<uint32_t> out;
        for (const auto& e : v) out.push_back(e.second);
        return out;
    }
};

struct StatField {
    const char* name;
    uint32_t CacheStats::*field;
};
const StatField kStatFields[] = {
    {"frame", &CacheStats::frame},           {"requests", &CacheStats::requests},
    {"served", &CacheStats::served},         {"subdivisions", &CacheStats::subdivisions},
    {"loads", &CacheStats::loads},           {"starved", &CacheStats::starved},
    {"deferred", &CacheStats::deferred},     {"overflowed", &CacheStats::overflowed},
    {"invalid", &CacheStats::invalid},       {"stale", &CacheStats::stale},
    {"cancelled", &CacheStats::cancelled},   {"released", &CacheStats::released},
    {"tilesEvicted", &CacheStats::tilesEvicted}, {"slotsEvicted", &CacheStats::slotsEvicted},
    {"tilesUsed", &CacheStats::tilesUsed},   {"slotsUsed", &CacheStats::slotsUsed},
};

std::string list(const std::vector<uint32_t>& v) {
    std::ostringstream os;
    for (uint32_t x : v) os << x << ' ';
    return os.str();
}

// Each returns an empty string when everything agrees, else the first difference found.
std::string comparePlans(const Plan& a, const Plan& b) {
    std::ostringstream os;
    if (a.unlinkChild != b.unlinkChild) os << "unlinkChild differs; ";
    if (a.unlinkBrick != b.unlinkBrick) os << "unlinkBrick differs; ";
    if (a.subdivisions.size() != b.subdivisions.size()) {
        os << "subdivision count " << a.subdivisions.size() << " vs " << b.subdivisions.size() << "; ";
    } else {
        for (size_t i = 0; i < a.subdivisions.size(); ++i) {
            const Subdivision &x = a.subdivisions[i], &y = b.subdivisions[i];
            if (x.parent != y.parent || x.tile != y.tile || x.level != y.level)
                os << "subdivision " << i << ": parent " << x.parent.index << " tile " << x.tile.index << " vs parent "
                   << y.parent.index << " tile " << y.tile.index << "; ";
        }
    }
    if (a.loads.size() != b.loads.size()) {
        os << "load count " << a.loads.size() << " vs " << b.loads.size() << "; ";
    } else {
        for (size_t i = 0; i < a.loads.size(); ++i) {
            const BrickLoad &x = a.loads[i], &y = b.loads[i];
            if (x.node != y.node || x.slot != y.slot || x.level != y.level)
                os << "load " << i << ": node " << x.node.index << " slot " << x.slot.index << " vs node "
                   << y.node.index << " slot " << y.slot.index << "; ";
        }
    }
    return os.str();
}

std::string compareState(const CacheManager& cm, const Reference& ref) {
    std::ostringstream os;
    const uint32_t nodeCount = ref.nodeCount();
    std::vector<uint32_t> child(nodeCount, 0), brick(nodeCount, 0);
    for (const auto& [i, t] : ref.tiles) child[t.parent] = i;
    for (const auto& [i, s] : ref.slots) brick[s.owner] = i;
    for (uint32_t t = 0; t < ref.desc.tileCapacity; ++t) {
        const auto it = ref.tiles.find(t);
        const bool allocated = it != ref.tiles.end();
        if (cm.isAllocated(TileId{t}) != allocated) os << "tile " << t << " allocation differs; ";
        const uint32_t parent = allocated ? it->second.parent : kNoNode.index;
        if (cm.tileParent(TileId{t}).index != parent) os << "tile " << t << " parent differs; ";
        if (allocated && cm.nodeLevel(NodeId{t * ref.npt}) != it->second.level)
            os << "tile " << t << " level differs; ";
    }
    for (uint32_t n = 0; n < nodeCount; ++n) {
        if (cm.childTile(NodeId{n}).index != child[n]) os << "node " << n << " child differs; ";
        if (cm.brickSlot(NodeId{n}).index != brick[n]) os << "node " << n << " brick differs; ";
    }
    for (uint32_t s = 0; s < ref.desc.slotCapacity; ++s) {
        const auto it = ref.slots.find(s);
        const uint32_t owner = it != ref.slots.end() ? it->second.owner : kNoNode.index;
        if (cm.slotOwner(SlotId{s}).index != owner) os << "slot " << s << " owner differs; ";
    }
    if (indices(cm.lruTiles()) != ref.lruTiles())
        os << "tile LRU " << list(indices(cm.lruTiles())) << "vs " << list(ref.lruTiles()) << "; ";
    if (indices(cm.lruSlots()) != ref.lruSlots())
        os << "slot LRU " << list(indices(cm.lruSlots())) << "vs " << list(ref.lruSlots()) << "; ";
    for (const StatField& f : kStatFields)
        if (cm.stats().*f.field != ref.stats.*f.field)
            os << "stats." << f.name << " " << cm.stats().*f.field << " vs " << ref.stats.*f.field << "; ";
    return os.str();
}

// Structure the manager must keep whatever happened, checked on the manager alone.
std::string checkInvariants(const CacheManager& cm) {
    std::ostringstream os;
    const CacheDesc& d = cm.desc();
    const uint32_t npt = cm.nodesPerTile();
    const uint32_t nodeCount = d.tileCapacity * npt;
    uint32_t allocatedTiles = 0, ownedSlots = 0;
    std::vector<uint32_t> tileRefs(d.tileCapacity, 0), slotRefs(d.slotCapacity, 0);
    for (uint32_t n = 0; n < nodeCount; ++n) {
        ++tileRefs[cm.childTile(NodeId{n}).index];
        ++slotRefs[cm.brickSlot(NodeId{n}).index];
    }
    for (uint32_t t = 1; t < d.tileCapacity; ++t) {
        if (!cm.isAllocated(TileId{t})) {
            if (tileRefs[t] != 0) os << "free tile " << t << " is linked; ";
            for (uint32_t n = t * npt; n < (t + 1) * npt; ++n)
                if (cm.childTile(NodeId{n}) != kNoTile || cm.brickSlot(NodeId{n}) != kNoSlot)
                    os << "free tile " << t << " holds links; ";
            continue;
        }
        ++allocatedTiles;
        if (tileRefs[t] != 1) os << "tile " << t << " linked " << tileRefs[t] << " times; ";
        // Reachable: parent links lead back to the root within capacity steps.
        uint32_t tile = t, steps = 0;
        while (tile != 0 && steps++ < d.tileCapacity) {
            const NodeId parent = cm.tileParent(TileId{tile});
            if (parent == kNoNode || cm.childTile(parent).index != tile) {
                os << "tile " << t << " unreachable; ";
                break;
            }
            const uint32_t up = parent.index / npt;
            if (up != 0 && !cm.isAllocated(TileId{up})) {
                os << "tile " << t << " has a free ancestor; ";
                break;
            }
            const uint32_t upLevel = up == 0 ? 0 : cm.nodeLevel(NodeId{up * npt});
            if (cm.nodeLevel(NodeId{tile * npt}) != upLevel + 1) os << "tile " << tile << " level; ";
            tile = up;
        }
        if (tile != 0) os << "tile " << t << " chain does not end at the root; ";
    }
    for (uint32_t s = 1; s < d.slotCapacity; ++s) {
        const NodeId owner = cm.slotOwner(SlotId{s});
        if (owner == kNoNode) {
            if (slotRefs[s] != 0) os << "free slot " << s << " is linked; ";
            continue;
        }
        ++ownedSlots;
        if (slotRefs[s] != 1) os << "slot " << s << " used " << slotRefs[s] << " times; ";
        if (cm.brickSlot(owner).index != s) os << "slot " << s << " owner mirror; ";
        const uint32_t tile = owner.index / npt;
        if (tile == 0 ? owner != kRootNode : !cm.isAllocated(TileId{tile}))
            os << "slot " << s << " owner unreachable; ";
    }
    const std::vector<TileId> lt = cm.lruTiles();
    const std::vector<SlotId> ls = cm.lruSlots();
    const bool rootHasBrick = cm.brickSlot(kRootNode) != kNoSlot;
    if (cm.stats().tilesUsed != allocatedTiles || lt.size() != allocatedTiles) os << "tile occupancy; ";
    if (cm.stats().slotsUsed != ownedSlots || ls.size() != ownedSlots - (rootHasBrick ? 1u : 0u))
        os << "slot occupancy; ";
    for (TileId t : lt)
        if (!cm.isAllocated(t)) os << "free tile " << t.index << " in the LRU; ";
    for (SlotId s : ls)
        if (cm.slotOwner(s) == kNoNode || cm.slotOwner(s) == kRootNode)
            os << "slot " << s.index << " wrongly in the LRU; ";
    return os.str();
}

struct RandomConfig {
    const char* name;
    CacheDesc desc;
};

// Plays random frames on both models; returns the number of operations done (requests, cancels,
// releases, clears).
uint64_t playRandom(const RandomConfig& config, uint64_t seed, uint64_t operations) {
    INFO("randomized cache test: config " << std::string(config.name) << ", seed " << seed);
    std::mt19937_64 rng(seed);  // fully specified engine: same sequence on every platform
    const auto below = [&rng](uint64_t n) { return static_cast<uint32_t>(rng() % n); };
    const auto percent = [&below](uint32_t p) { return below(100) < p; };
    const float distances[] = {0.5f, 1.0f, 2.0f, 4.0f};

    CacheManager cm(config.desc);
    Reference ref(config.desc);
    const uint32_t npt = cm.nodesPerTile();
    const uint32_t nodeCount = config.desc.tileCapacity * npt;
    uint32_t frame = 0;
    uint64_t done = 0;
    std::vector<Subdivision> oldSubdivisions;
    std::vector<BrickLoad> oldLoads;

    while (done < operations) {
        // Frame 0 would make every zero stamp "used"; a repeated frame is a quality-mode re-plan.
        frame = frame == 0 ? 1 : frame + (percent(5) ? 0 : 1 + below(2));
        std::vector<uint32_t> liveNodes{0};
        for (const auto& entry : ref.tiles)
            for (uint32_t c = 0; c < npt; ++c) liveNodes.push_back(entry.first * npt + c);
        const auto anyLive = [&]() { return liveNodes[below(liveNodes.size())]; };

        FrameBuilder f(cm, frame);
        for (uint32_t& u : f.tileUsage) u = below(frame);  // older stamps only
        for (uint32_t& u : f.slotUsage) u = below(frame);
        const uint32_t visits = below(6);
        for (uint32_t v = 0; v < visits; ++v) {
            const NodeId n{anyLive()};
            visit(cm, f, n, percent(50));
            // Rays also sample ancestor bricks as a fallback.
            for (uint32_t t = n.index / npt; t != 0 && percent(30); t = cm.tileParent(TileId{t}).index / npt) {
                const SlotId s = cm.brickSlot(cm.tileParent(TileId{t}));
                if (s != kNoSlot) f.useSlot(s);
            }
        }
        // Stamps that break the ancestor rule or hit free objects: the manager must cope.
        if (percent(5)) f.tileUsage[below(config.desc.tileCapacity)] = frame;
        if (percent(5)) f.slotUsage[below(config.desc.slotCapacity)] = frame;

        const uint32_t requestCount = percent(10) ? below(40) : below(12);
        for (uint32_t r = 0; r < requestCount; ++r) {
            const RequestKind kind = percent(50) ? RequestKind::Subdivide : RequestKind::LoadBrick;
            const float distance = percent(70) ? distances[below(4)] : static_cast<float>(below(1000)) / 64.0f;
            const uint32_t roll = below(100);
            Request q{NodeId{anyLive()}, kind, distance};
            if (roll < 8 && !f.requests.empty()) q = f.requests[below(f.requests.size())];
            else if (roll < 14) q.node = NodeId{below(nodeCount)};
            else if (roll < 17) q.node = NodeId{percent(50) ? nodeCount + below(100) : 0xFFFFFFFFu};
            else if (roll < 19) q.distance = std::numeric_limits<float>::quiet_NaN();
            else if (roll < 21) q.kind = static_cast<RequestKind>(2 + below(3));
            else if (roll < 25) q.node = kRootNode;
            f.requests.push_back(q);
        }
        f.overflowed = below(3);
        done += requestCount;

        // What this frame's stamps protect must come out of the plan untouched.
        std::vector<std::pair<uint32_t, NodeId>> usedTiles, usedSlots;
        for (uint32_t t = 1; t < config.desc.tileCapacity; ++t)
            if (f.tileUsage[t] == frame && cm.isAllocated(TileId{t}))
                usedTiles.push_back({t, cm.tileParent(TileId{t})});
        for (uint32_t s = 1; s < config.desc.slotCapacity; ++s)
            if (f.slotUsage[s] == frame && cm.slotOwner(SlotId{s}) != kNoNode)
                usedSlots.push_back({s, cm.slotOwner(SlotId{s})});

        const Plan& plan = cm.plan(f.input());
        ref.runPlan(f.input());
        std::string diff = comparePlans(plan, ref.plan) + compareState(cm, ref) + checkInvariants(cm);
        for (const auto& [t, parent] : usedTiles)
            if (cm.tileParent(TileId{t}) != parent) diff += "used tile " + std::to_string(t) + " was recycled; ";
        for (const auto& [s, owner] : usedSlots)
            if (cm.slotOwner(SlotId{s}) != owner) diff += "used slot " + std::to_string(s) + " was recycled; ";
        REQUIRE_MESSAGE(diff.empty(), "after plan of frame " << frame << ": " << diff);
        if (cm.stats().requests != cm.stats().served + cm.stats().starved + cm.stats().deferred +
                                       cm.stats().invalid + cm.stats().stale)
            REQUIRE_MESSAGE(false, "frame " << frame << ": request buckets do not add up");

        // The executor runs out of time on some jobs; sometimes it retries an old or cancelled one.
        const std::vector<Subdivision> subdivisions = plan.subdivisions;
        const std::vector<BrickLoad> loads = plan.loads;
        if (percent(30)) {
            std::vector<size_t> order(subdivisions.size() + loads.size());
            for (size_t i = 0; i < order.size(); ++i) order[i] = i;
            std::shuffle(order.begin(), order.end(), rng);
            for (size_t i : order) {
                if (!percent(40)) continue;
                ++done;
                if (i < subdivisions.size()) {
                    CHECK(ref.cancel(subdivisions[i]));
                    cm.cancel(subdivisions[i]);
                } else {
                    CHECK(ref.cancel(loads[i - subdivisions.size()]));
                    cm.cancel(loads[i - subdivisions.size()]);
                }
            }
        }
        if (percent(5)) {
            const bool pickOld = percent(50);
            const std::vector<Subdivision>& subs = pickOld ? oldSubdivisions : subdivisions;
            const std::vector<BrickLoad>& lds = pickOld ? oldLoads : loads;
            // A cancel must throw exactly when the reference says the job is not live.
            auto checkCancel = [&](const auto& job, const char* what) {
                bool threw = false;
                const bool liveInRef = ref.cancel(job);
                try {
                    cm.cancel(job);
                } catch (const gv::Error&) {
                    threw = true;
                }
                REQUIRE_MESSAGE(threw != liveInRef, "frame " << frame << ": cancel(" << what << ") validity differs");
                ++done;
            };
            if (!subs.empty()) checkCancel(subs[below(subs.size())], "Subdivision");
            if (!lds.empty()) checkCancel(lds[below(lds.size())], "BrickLoad");
        }
        oldSubdivisions = subdivisions;
        oldLoads = loads;

        if (percent(20) && !ref.slots.empty()) {
            auto it = ref.slots.begin();
            std::advance(it, below(ref.slots.size()));
            const uint32_t owner = it->second.owner;
            ref.releaseBrick(owner);
            cm.releaseBrick(NodeId{owner});
            ++done;
        }
        if (percent(1)) {
            const Plan expected = ref.clear();
            const Plan got = cm.clear();
            const std::string planDiff = comparePlans(got, expected);
            REQUIRE_MESSAGE(planDiff.empty(), "clear at frame " << frame << ": " << planDiff);
            ++done;
        }
        diff = compareState(cm, ref) + checkInvariants(cm);
        REQUIRE_MESSAGE(diff.empty(), "after cancels/releases of frame " << frame << ": " << diff);
    }
    return done;
}

CacheDesc makeDesc(uint32_t n, uint32_t tiles, uint32_t slots, PriorityPolicy policy, uint32_t maxSub,
                   uint32_t maxLoads) {
    CacheDesc d;
    d.branching = n;
    d.tileCapacity = tiles;
    d.slotCapacity = slots;
    d.policy = policy;
    d.maxSubdivisionsPerFrame = maxSub;
    d.maxLoadsPerFrame = maxLoads;
    return d;
}

}  // namespace

TEST_CASE("cache: randomized operations agree with a simple reference model") {
    constexpr uint64_t kSeed = 0x6756C0FFEE2024ull;
    const RandomConfig configs[] = {
        {"octree, roomy, coarse-first", makeDesc(2, 200, 280, PriorityPolicy::CoarseFirst, 0, 0)},
        {"octree, tiny", makeDesc(2, 3, 3, PriorityPolicy::NearestFirst, 0, 0)},
        {"27-tree, parent-missing, subdivision budget", makeDesc(3, 12, 24, PriorityPolicy::ParentMissingFirst, 3, 0)},
        {"64-tree, nearest, load budget", makeDesc(4, 8, 12, PriorityPolicy::NearestFirst, 0, 2)},
        {"octree, large, both budgets", makeDesc(2, 48, 40, PriorityPolicy::ParentMissingFirst, 4, 4)},
        // Victim queues longer than the chunk their stale entries are filtered in (64), than the
        // size the stamp sort switches to radix passes at (256) and than what a build keeps once
        // it has served a few (64 here): builds that keep only the oldest.
        {"octree, pools of hundreds", makeDesc(2, 200, 280, PriorityPolicy::CoarseFirst, 0, 0)},
    };
    // Both ways of scanning: the AVX-512 one (taken where the CPU has it, the usage scan for
    // branching 2 and 4; elsewhere both runs take the portable one) and the portable one.
    // And once more with the stamps' ceiling low enough that the clocks are renumbered every few
    // plans (a pool of 280 may advance them by 562 a plan).
    struct Run {
        bool portable;
        gv::detail::Stamp ceiling;
    };
    for (const Run run : {Run{false, ~gv::detail::Stamp{0}}, Run{true, ~gv::detail::Stamp{0}}, Run{false, 2000}}) {
        INFO("portable scans forced: " << run.portable << ", stamp ceiling " << run.ceiling);
        gv::detail::portableScansForTests = run.portable;
        gv::detail::stampCeilingForTests = run.ceiling;
        uint64_t total = 0;
        for (size_t i = 0; i < std::size(configs); ++i) total += playRandom(configs[i], kSeed + i, 24000);
        gv::detail::portableScansForTests = false;
        gv::detail::stampCeilingForTests = ~gv::detail::Stamp{0};
        CHECK(total >= 100000);
    }
}

// The victim queue alone: a build that keeps only the oldest candidates must keep every one older
// than any it leaves out, so popping it dry gives a prefix of the stamp order.
TEST_CASE("cache: a victim queue keeps only its oldest candidates and pops them oldest first") {
    constexpr uint32_t kCapacity = 6000;
    gv::detail::RecencyQueue queue(kCapacity);
    std::mt19937 rng(99);
    std::vector<uint32_t> items(kCapacity - 1);
    for (uint32_t i = 0; i < items.size(); ++i) items[i] = i + 1;
    std::shuffle(items.begin(), items.end(), rng);
    for (const uint32_t i : items) {
        if (rng() % 8 == 0) queue.setClock(queue.clock() + static_cast<gv::detail::Stamp>(rng() % 50000));  // gaps: stamps span many digits
        queue.touch(i);
    }
    const auto byStamp = [&queue](std::vector<uint32_t> v) {
        std::sort(v.begin(), v.end(), [&queue](uint32_t a, uint32_t b) { return queue.stamp(a) < queue.stamp(b); });
        return v;
    };
    const auto build = [&queue](std::vector<uint32_t> candidates) {  // candidates come in index order
        std::sort(candidates.begin(), candidates.end());
        std::copy(candidates.begin(), candidates.end(), queue.candidates());
        gv::detail::Stamp lo = ~gv::detail::Stamp{0}, hi = 0;
        for (const uint32_t i : candidates) {
            lo = std::min(lo, queue.stamp(i));
            hi = std::max(hi, queue.stamp(i));
        }
        queue.build(candidates.size(), lo, hi);
    };

    // The first build keeps every candidate.
    std::vector<uint32_t> order = byStamp(items);
    build(items);
    for (size_t k = 0; k < 100; ++k) REQUIRE(queue.popUnstamped() == order[k]);
    // Having served 100, the next keeps at least 200 (and a 64th of the pool): the oldest of the
    // rest, popped in order until the queue is dry.
    order.erase(order.begin(), order.begin() + 100);
    build(order);
    size_t popped = 0;
    for (uint32_t i = queue.popUnstamped(); i != 0; i = queue.popUnstamped(), ++popped) REQUIRE(i == order[popped]);
    CHECK(popped >= 200);
    CHECK(popped < order.size() / 2);
    // Entries stamped after the build are skipped: the oldest few of the rest are used again.
    order.erase(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(popped));
    build(order);
    for (size_t k = 0; k < 10; ++k) queue.touch(order[2 * k]);
    for (size_t k = 0; k < 10; ++k) REQUIRE(queue.popUnstamped() == order[2 * k + 1]);
    REQUIRE(queue.popUnstamped() == order[20]);
}

// The request sort alone, against std::stable_sort: keys whose differing bits span a few bits to
// the whole word, few keys to many (the digit width depends on both), low words in order or not.
TEST_CASE("cache: the request sort orders keys like a stable comparison sort") {
    std::mt19937_64 rng(2024);
    for (const size_t n : {size_t{2}, size_t{3}, size_t{17}, size_t{300}, size_t{5000}}) {
        for (const unsigned highBits : {1u, 9u, 24u, 40u, 64u}) {
            for (const bool lowInOrder : {true, false}) {
                INFO("n " << n << ", bits of high " << highBits << ", low in order " << lowInOrder);
                std::vector<detail::RequestKey> keys(n), scratch;
                const uint64_t highMask = highBits == 64 ? ~uint64_t{0} : (uint64_t{1} << highBits) - 1;
                for (size_t i = 0; i < n; ++i) {
                    // Few distinct high values, so ties (kept in input order) are common.
                    keys[i].high = ((rng() % 7) * 0x9E3779B97F4A7C15ull) & highMask;
                    keys[i].low = lowInOrder ? i / 2 : rng() % (4 * n);
                }
                std::vector<detail::RequestKey> expected = keys;
                std::stable_sort(expected.begin(), expected.end(), [](const detail::RequestKey& a, const detail::RequestKey& b) {
                    return a.high != b.high ? a.high < b.high : a.low < b.low;
                });
                detail::radixSort(keys, scratch, n);
                bool same = true;
                for (size_t i = 0; i < n; ++i) same &= keys[i].high == expected[i].high && keys[i].low == expected[i].low;
                CHECK(same);
            }
        }
    }
}

// Renumbering alone, both ways, on stamps from 2^31 to near 2^32 (their low 31 bits all differ
// somewhere): moved down when that makes room, ranks when it does not. Either way the order, the
// frame's start and free objects' 0 must come out right.
TEST_CASE("cache: renumbering the stamps keeps their order and the frame's start") {
    constexpr uint32_t kCapacity = 5000;
    for (const bool ranks : {false, true}) {
        INFO("renumbered to ranks: " << ranks);
        gv::detail::RecencyQueue queue(kCapacity);
        std::mt19937 rng(7);
        std::vector<uint32_t> link(kCapacity, gv::kNoNode.index);
        std::vector<uint32_t> order;  // allocated objects, in touch order
        queue.setClock(0x80000000u);
        std::vector<uint32_t> items(kCapacity - 1);
        for (uint32_t i = 0; i < items.size(); ++i) items[i] = i + 1;
        std::shuffle(items.begin(), items.end(), rng);
        size_t usedFrom = 0;
        for (size_t k = 0; k < items.size(); ++k) {
            if (k == items.size() - 300) {
                queue.beginFrame();  // the last 300 touches are this frame's
                usedFrom = order.size();
            }
            queue.setClock(queue.clock() + static_cast<gv::detail::Stamp>(rng() % 600000));
            queue.touch(items[k]);
            if (rng() % 5 != 0) {  // a fifth stays free
                link[items[k]] = 1;
                order.push_back(items[k]);
            }
        }
        REQUIRE(queue.clock() > 0xC0000000u);
        queue.renumberIfNeeded(link.data(), 0);  // the ceiling is not near: nothing changes
        CHECK(queue.stamp(order[0]) > 0x80000000u);
        // Moving down leaves the stamps spanning more than 2^30; a ceiling of 2^30 forces ranks.
        gv::detail::stampCeilingForTests = ranks ? 0x40000000u : queue.clock() + 10;
        queue.renumberIfNeeded(link.data(), 11);
        CHECK(uint64_t{queue.clock()} + 11 <= gv::detail::stampCeilingForTests);
        gv::detail::stampCeilingForTests = ~gv::detail::Stamp{0};
        CHECK(queue.stamp(order[0]) == 1);
        CHECK(queue.clock() >= queue.stamp(order.back()));
        bool ordered = true, used = true, ranked = true;
        for (size_t r = 0; r < order.size(); ++r) {
            if (r > 0) ordered &= queue.stamp(order[r - 1]) < queue.stamp(order[r]);
            used &= queue.usedThisFrame(order[r]) == (r >= usedFrom);
            ranked &= queue.stamp(order[r]) == r + 1;
        }
        CHECK(ordered);
        CHECK(used);
        CHECK(ranked == ranks);
        for (uint32_t i = 1; i < kCapacity; ++i)
            if (link[i] == gv::kNoNode.index) REQUIRE(queue.stamp(i) == 0);
    }
}

// The benchmark's workload (examples/bench/cache_workload.hpp) at its full size, 65 535 tiles and
// 131 071 slots with every served request evicting: the AVX-512 and portable paths must plan the
// same, and the plans are pinned by their hash, so a change meant to make plan() faster cannot
// change what it plans unnoticed. (A change of the plans on purpose updates the hash here.)
TEST_CASE("cache: the benchmark workload plans the same on every path, as pinned") {
    constexpr uint64_t kPinnedHash = 0xb21c5e1259df8d57ull;
    const gvbench::CacheWorkloadResult wide = gvbench::runCacheWorkload(10000, 60);
    gv::detail::portableScansForTests = true;
    const gvbench::CacheWorkloadResult portable = gvbench::runCacheWorkload(10000, 60);
    gv::detail::portableScansForTests = false;
    // Renumbering the stamps every few frames (a plan may advance the slots' clock by 262 146)
    // changes no plan either.
    gv::detail::stampCeilingForTests = 1u << 20;
    const gvbench::CacheWorkloadResult renumbered = gvbench::runCacheWorkload(10000, 60);
    gv::detail::stampCeilingForTests = ~gv::detail::Stamp{0};
    CHECK(wide.planHash == portable.planHash);
    CHECK(wide.planHash == renumbered.planHash);
    CHECK(wide.planHash == kPinnedHash);
    // The workload is the hard case it is meant to be: thousands served, each evicting.
    CHECK(wide.servedPerFrame > 5000);
    CHECK(wide.tilesEvictedPerFrame > 2000);
    CHECK(wide.slotsEvictedPerFrame > 2000);
    // The phase timings add up: serving includes the victim builds, the whole plan every phase.
    const gv::PlanTimings& t = wide.phases;
    CHECK(t.victimBuilds > 0.0);
    CHECK(t.serve >= t.victimBuilds);
    CHECK(t.total + 1e-9 >= t.usageScan + t.classify + t.sort + t.serve);
}

// [SECTION] Cache invalidation: dropChildren and dropBrick

TEST_CASE("cache: dropChildren frees a subtree in the middle of the tree and it grows back") {
    CacheDesc d;
    d.tileCapacity = 8;  // tiles 1..7
    d.slotCapacity = 12;
    CacheManager cm(d);
    FrameBuilder f1(cm, 1);
    f1.subdivide(kRootNode).load(kRootNode);
    cm.plan(f1.input());
    const TileId t1 = cm.childTile(kRootNode);
    const NodeId a = nodeIn(cm, t1, 0);
    const NodeId b = nodeIn(cm, t1, 1);
    FrameBuilder f2(cm, 2);
    f2.subdivide(a).subdivide(b).load(a).load(b);
    cm.plan(f2.input());
    const TileId ta = cm.childTile(a);
    const TileId tb = cm.childTile(b);
    const NodeId c = nodeIn(cm, ta, 0);
    const NodeId e = nodeIn(cm, ta, 7);
    FrameBuilder f3(cm, 3);
    f3.subdivide(c).load(c).load(e);
    cm.plan(f3.input());
    const TileId tc = cm.childTile(c);
    const NodeId g = nodeIn(cm, tc, 2);
    const NodeId keep = nodeIn(cm, tb, 0);
    FrameBuilder f4(cm, 4);
    f4.load(g).load(keep);
    cm.plan(f4.input());
    REQUIRE(indices(std::vector<TileId>{t1, ta, tb, tc}) == std::vector<uint32_t>{1, 2, 3, 4});
    const SlotId sa = cm.brickSlot(a), sb = cm.brickSlot(b), sKeep = cm.brickSlot(keep);
    const SlotId sc = cm.brickSlot(c), se = cm.brickSlot(e), sg = cm.brickSlot(g);
    REQUIRE(cm.stats().tilesUsed == 4);
    REQUIRE(cm.stats().slotsUsed == 7);

    const Plan p = cm.dropChildren(a);
    CHECK(p.unlinkChild == std::vector<NodeId>{a});
    CHECK(p.unlinkBrick.empty());
    CHECK(p.subdivisions.empty());
    CHECK(p.loads.empty());
    // The subtree below a is gone: its tiles, their links and the bricks their nodes owned.
    CHECK(cm.childTile(a) == kNoTile);
    CHECK_FALSE(cm.isAllocated(ta));
    CHECK_FALSE(cm.isAllocated(tc));
    CHECK(cm.tileParent(ta) == kNoNode);
    CHECK(cm.tileParent(tc) == kNoNode);
    CHECK(cm.childTile(c) == kNoTile);
    for (const NodeId n : {c, e, g}) CHECK(cm.brickSlot(n) == kNoSlot);
    for (const SlotId s : {sc, se, sg}) CHECK(cm.slotOwner(s) == kNoNode);
    // a keeps its own brick; the sibling subtree and the root are untouched.
    CHECK(cm.brickSlot(a) == sa);
    CHECK(cm.slotOwner(sa) == a);
    CHECK(cm.isAllocated(t1));
    CHECK(cm.isAllocated(tb));
    CHECK(cm.childTile(b) == tb);
    CHECK(cm.tileParent(tb) == b);
    CHECK(cm.brickSlot(b) == sb);
    CHECK(cm.brickSlot(keep) == sKeep);
    CHECK(cm.slotOwner(sKeep) == keep);
    CHECK(cm.brickSlot(kRootNode) == SlotId{1});
    CHECK(cm.stats().tilesEvicted == 2);
    CHECK(cm.stats().slotsEvicted == 3);
    CHECK(cm.stats().tilesUsed == 2);
    CHECK(cm.stats().slotsUsed == 4);
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{t1.index, tb.index});
    CHECK(cm.lruSlots().size() == 3);
    CHECK(checkInvariants(cm).empty());
    // A node without children: nothing to do.
    const CacheStats before = cm.stats();
    const Plan none = cm.dropChildren(keep);
    CHECK(none.unlinkChild.empty());
    CHECK(none.unlinkBrick.empty());
    CHECK(cm.stats().tilesEvicted == before.tilesEvicted);
    CHECK(cm.stats().tilesUsed == before.tilesUsed);

    // Rays reach a again and ask for its children: the freed tiles and slots are reused lowest
    // index first, before anything is recycled.
    FrameBuilder f5(cm, 5);
    visit(cm, f5, a);
    f5.subdivide(a).subdivide(nodeIn(cm, tb, 1));  // level 1 before level 2 (coarse first)
    f5.load(nodeIn(cm, t1, 2)).load(nodeIn(cm, t1, 3));
    const Plan& p5 = cm.plan(f5.input());
    REQUIRE(p5.subdivisions.size() == 2);
    CHECK(p5.subdivisions[0].parent == a);
    CHECK(p5.subdivisions[0].tile == ta);
    CHECK(p5.subdivisions[0].level == 2);
    CHECK(p5.subdivisions[1].tile == tc);
    std::vector<uint32_t> freed = indices(std::vector<SlotId>{sc, se, sg});
    std::sort(freed.begin(), freed.end());
    REQUIRE(p5.loads.size() == 2);
    CHECK(p5.loads[0].slot.index == freed[0]);
    CHECK(p5.loads[1].slot.index == freed[1]);
    CHECK(p5.unlinkChild.empty());
    CHECK(p5.unlinkBrick.empty());
    CHECK(cm.stats().tilesEvicted == 0);
    CHECK(cm.stats().slotsEvicted == 0);
    // The new tile's nodes start without bricks and load again.
    const NodeId again = nodeIn(cm, ta, 0);
    CHECK(cm.brickSlot(again) == kNoSlot);
    CHECK(loadBrick(cm, 6, again).index == freed[2]);
    CHECK(cm.nodeLevel(again) == 2);
    CHECK(checkInvariants(cm).empty());
}

TEST_CASE("cache: a plan made before dropChildren is not live after it") {
    CacheDesc d;
    d.tileCapacity = 8;
    d.slotCapacity = 8;
    CacheManager cm(d);
    const TileId t1 = grow(cm, 1, kRootNode);
    const NodeId a = nodeIn(cm, t1, 0);
    FrameBuilder f2(cm, 2);
    f2.subdivide(a);
    const Plan& p2 = cm.plan(f2.input());
    const Subdivision job = p2.subdivisions.at(0);
    const NodeId inNew = nodeIn(cm, job.tile, 3);
    cm.dropChildren(a);
    CHECK_THROWS_WITH_AS(cm.cancel(job), doctest::Contains("not a live job"), gv::Error);
    CHECK_THROWS_AS(cm.dropBrick(inNew), gv::Error);  // its tile is free again
    CHECK(cm.stats().tilesEvicted == 1);
    CHECK(cm.stats().tilesUsed == 1);
}

TEST_CASE("cache: dropChildren of the root leaves what clear() leaves") {
    CacheDesc d;
    d.tileCapacity = 6;
    d.slotCapacity = 6;
    const auto build = [&d]() {
        CacheManager cm(d);
        FrameBuilder f1(cm, 1);
        f1.subdivide(kRootNode).load(kRootNode);
        cm.plan(f1.input());
        FrameBuilder f2(cm, 2);
        f2.subdivide(NodeId{8}).subdivide(NodeId{9}).load(NodeId{8}).load(NodeId{10});
        cm.plan(f2.input());
        return cm;
    };
    CacheManager dropped = build();
    CacheManager cleared = build();
    const Plan p = dropped.dropChildren(kRootNode);
    const Plan c = cleared.clear();
    CHECK(p.unlinkChild == std::vector<NodeId>{kRootNode});
    CHECK(p.unlinkChild == c.unlinkChild);
    CHECK(p.unlinkBrick.empty());
    CHECK(dropped.stats().tilesEvicted == 3);
    CHECK(dropped.stats().slotsEvicted == 2);
    CHECK(dropped.stats().tilesUsed == cleared.stats().tilesUsed);
    CHECK(dropped.stats().slotsUsed == cleared.stats().slotsUsed);
    CHECK(dropped.brickSlot(kRootNode) == cleared.brickSlot(kRootNode));
    for (uint32_t t = 0; t < d.tileCapacity; ++t) CHECK(dropped.tileParent(TileId{t}) == cleared.tileParent(TileId{t}));
    for (uint32_t s = 0; s < d.slotCapacity; ++s) CHECK(dropped.slotOwner(SlotId{s}) == cleared.slotOwner(SlotId{s}));
    for (uint32_t n = 0; n < d.tileCapacity * 8; ++n) {
        CHECK(dropped.childTile(NodeId{n}) == cleared.childTile(NodeId{n}));
        CHECK(dropped.brickSlot(NodeId{n}) == cleared.brickSlot(NodeId{n}));
    }
    CHECK(dropped.lruTiles().empty());
    CHECK(dropped.lruSlots().empty());
    // From here on both serve the same frames the same way.
    for (CacheManager* cm : {&dropped, &cleared}) {
        CHECK(grow(*cm, 3, kRootNode) == TileId{1});
        CHECK(loadBrick(*cm, 4, NodeId{8}) == SlotId{2});
    }
    CHECK(dropped.dropChildren(kRootNode).unlinkChild == std::vector<NodeId>{kRootNode});
    CHECK(dropped.dropChildren(kRootNode).unlinkChild.empty());
}

TEST_CASE("cache: dropBrick frees a node's brick, which then loads again, the root's too") {
    CacheDesc d;
    d.tileCapacity = 4;
    d.slotCapacity = 4;  // slots 1..3
    CacheManager cm(d);
    FrameBuilder f1(cm, 1);
    f1.subdivide(kRootNode).load(kRootNode);
    cm.plan(f1.input());
    const NodeId a{8}, b{9};
    FrameBuilder f2(cm, 2);
    f2.load(a).load(b);
    cm.plan(f2.input());
    const SlotId sa = cm.brickSlot(a), sb = cm.brickSlot(b);
    REQUIRE(sa == SlotId{2});
    REQUIRE(cm.stats().slotsUsed == 3);

    const Plan p = cm.dropBrick(a);
    CHECK(p.unlinkBrick == std::vector<NodeId>{a});
    CHECK(p.unlinkChild.empty());
    CHECK(p.subdivisions.empty());
    CHECK(p.loads.empty());
    CHECK(cm.brickSlot(a) == kNoSlot);
    CHECK(cm.slotOwner(sa) == kNoNode);
    CHECK(cm.brickSlot(b) == sb);
    CHECK(cm.stats().slotsEvicted == 1);
    CHECK(cm.stats().slotsUsed == 2);
    CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{sb.index});
    // No brick, nothing to do.
    CHECK(cm.dropBrick(a).unlinkBrick.empty());
    CHECK(cm.stats().slotsEvicted == 1);

    // The node asks again and is served, with the freed slot.
    CHECK(loadBrick(cm, 3, a) == sa);
    CHECK(cm.stats().slotsEvicted == 0);

    // The root's brick: dropping it unpins it, reloading pins it again.
    const SlotId rootSlot = cm.brickSlot(kRootNode);
    REQUIRE(rootSlot == SlotId{1});
    const Plan r = cm.dropBrick(kRootNode);
    CHECK(r.unlinkBrick == std::vector<NodeId>{kRootNode});
    CHECK(cm.brickSlot(kRootNode) == kNoSlot);
    CHECK(cm.slotOwner(rootSlot) == kNoNode);
    CHECK(cm.stats().slotsUsed == 2);
    FrameBuilder f4(cm, 4);
    f4.load(kRootNode);
    const Plan& p4 = cm.plan(f4.input());
    REQUIRE(p4.loads.size() == 1);
    CHECK(p4.loads[0].node == kRootNode);
    CHECK(p4.loads[0].slot == rootSlot);
    CHECK(cm.slotOwner(rootSlot) == kRootNode);
    CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{sb.index, sa.index});  // pinned again: not listed
    // Pinned: a full cache recycles the others, never the root's brick.
    FrameBuilder f5(cm, 5);
    f5.load(NodeId{10}).load(NodeId{11});
    const Plan& p5 = cm.plan(f5.input());
    CHECK(p5.loads.size() == 2);
    CHECK(cm.brickSlot(kRootNode) == rootSlot);
    CHECK(checkInvariants(cm).empty());
}

TEST_CASE("cache: dropChildren and dropBrick reject nodes that are not live") {
    CacheDesc d;
    d.tileCapacity = 4;  // 32 nodes
    d.slotCapacity = 4;
    CacheManager cm(d);
    const TileId t1 = grow(cm, 1, kRootNode);
    const TileId t2 = grow(cm, 2, nodeIn(cm, t1, 0));
    const NodeId deep = nodeIn(cm, t2, 5);
    cm.dropChildren(nodeIn(cm, t1, 0));  // t2 is free now
    for (const NodeId bad : {NodeId{32}, NodeId{0xFFFFFFFFu}, NodeId{3}, NodeId{24}, deep}) {
        CAPTURE(bad.index);
        CHECK_THROWS_WITH_AS(cm.dropChildren(bad), doctest::Contains("dropChildren: node"), gv::Error);
        CHECK_THROWS_WITH_AS(cm.dropBrick(bad), doctest::Contains("is not live"), gv::Error);
        try {
            cm.dropBrick(bad);
        } catch (const gv::Error& e) {
            CHECK(e.code() == ErrorCode::BadArgument);
        }
    }
    CHECK(cm.isAllocated(t1));
    CHECK(cm.stats().tilesUsed == 1);
}

namespace {

// Random frames with drops in between, checked against the reference model like playRandom.
// Returns how many drops freed something.
uint32_t playRandomDrops(const CacheDesc& desc, uint64_t seed, uint32_t frames) {
    INFO("randomized drop test: seed " << seed);
    std::mt19937_64 rng(seed);
    const auto below = [&rng](uint64_t n) { return static_cast<uint32_t>(rng() % n); };
    CacheManager cm(desc);
    Reference ref(desc);
    const uint32_t npt = cm.nodesPerTile();
    uint32_t effective = 0;
    for (uint32_t frame = 1; frame <= frames; ++frame) {
        std::vector<uint32_t> live{0};
        for (const auto& entry : ref.tiles)
            for (uint32_t c = 0; c < npt; ++c) live.push_back(entry.first * npt + c);
        FrameBuilder f(cm, frame);
        for (uint32_t& u : f.tileUsage) u = below(frame);
        for (uint32_t& u : f.slotUsage) u = below(frame);
        for (uint32_t v = below(4); v > 0; --v) visit(cm, f, NodeId{live[below(live.size())]}, below(2) == 0);
        for (uint32_t r = below(10); r > 0; --r)
            f.requests.push_back(Request{NodeId{live[below(live.size())]},
                                         below(2) ? RequestKind::Subdivide : RequestKind::LoadBrick,
                                         static_cast<float>(below(8))});
        const Plan& plan = cm.plan(f.input());
        ref.runPlan(f.input());
        std::string diff = comparePlans(plan, ref.plan) + compareState(cm, ref) + checkInvariants(cm);
        REQUIRE_MESSAGE(diff.empty(), "after plan of frame " << frame << ": " << diff);

        live.assign(1, 0);
        for (const auto& entry : ref.tiles)
            for (uint32_t c = 0; c < npt; ++c) live.push_back(entry.first * npt + c);
        for (uint32_t k = below(3); k > 0; --k) {
            // Mostly nodes that have something to drop, sometimes any live node.
            const bool children = below(2) == 0;
            std::vector<uint32_t> holders;
            if (children)
                for (const auto& entry : ref.tiles) holders.push_back(entry.second.parent);
            else
                for (const auto& entry : ref.slots) holders.push_back(entry.second.owner);
            const uint32_t node =
                below(4) == 0 || holders.empty() ? live[below(live.size())] : holders[below(holders.size())];
            if (!ref.live(node)) continue;  // dropped by the previous drop of this frame
            const Plan got = children ? cm.dropChildren(NodeId{node}) : cm.dropBrick(NodeId{node});
            const Plan expected = children ? ref.dropChildren(node) : ref.dropBrick(node);
            effective += !got.unlinkChild.empty() || !got.unlinkBrick.empty();
            diff = comparePlans(got, expected) + compareState(cm, ref) + checkInvariants(cm);
            REQUIRE_MESSAGE(diff.empty(), "after " << (children ? "dropChildren" : "dropBrick") << "(" << node
                                                   << ") of frame " << frame << ": " << diff);
        }
    }
    return effective;
}

}  // namespace

TEST_CASE("cache: randomized drops agree with the reference model") {
    CHECK(playRandomDrops(makeDesc(2, 24, 20, PriorityPolicy::CoarseFirst, 0, 0), 0xD120Bull, 3000) > 1000);
    CHECK(playRandomDrops(makeDesc(2, 6, 5, PriorityPolicy::NearestFirst, 0, 0), 0xD120Cull, 3000) > 1000);
    CHECK(playRandomDrops(makeDesc(3, 10, 16, PriorityPolicy::ParentMissingFirst, 2, 3), 0xD120Dull, 2000) > 500);
}

// [SECTION] Pinned structure: pinTile, linkTile, pinSlot, linkSlot

namespace {

// Everything a plan and its counts say, for comparing the AVX-512 and portable paths.
std::string describePlan(const Plan& p, const CacheStats& s) {
    std::ostringstream os;
    os << "uc";
    for (NodeId n : p.unlinkChild) os << ' ' << n.index;
    os << " ub";
    for (NodeId n : p.unlinkBrick) os << ' ' << n.index;
    os << " sub";
    for (const Subdivision& j : p.subdivisions) os << ' ' << j.parent.index << '>' << j.tile.index << '@' << j.level;
    os << " load";
    for (const BrickLoad& j : p.loads) os << ' ' << j.node.index << '>' << j.slot.index << '@' << j.level;
    os << " | " << s.requests << ' ' << s.served << ' ' << s.starved << ' ' << s.deferred << ' ' << s.invalid << ' '
       << s.stale << ' ' << s.tilesEvicted << ' ' << s.slotsEvicted << ' ' << s.tilesUsed << ' ' << s.slotsUsed << ' '
       << s.tilesPinned << ' ' << s.slotsPinned << '\n';
    return os.str();
}

// A Menger-sponge child: one of the 7 holes (the centre and the face centres) of a 3^3 tile.
bool mengerHole(uint32_t child) {
    const uint32_t x = child % 3, y = child / 3 % 3, z = child / 9;
    return (x == 1) + (y == 1) + (z == 1) >= 2;
}

}  // namespace

TEST_CASE("cache: pinned tiles and slots take free objects lowest first, count in occupancy, stay out of the LRU") {
    CacheDesc d;
    d.tileCapacity = 6;
    d.slotCapacity = 6;
    CacheManager cm(d);
    const TileId t1 = grow(cm, 1, kRootNode);
    const SlotId rootBrick = loadBrick(cm, 2, kRootNode);
    const NodeId a = nodeIn(cm, t1, 0);
    const TileId p = cm.pinTile(a);
    CHECK(p == TileId{2});
    CHECK(cm.isPinned(p));
    CHECK(cm.isAllocated(p));
    CHECK(cm.childTile(a) == p);
    CHECK(cm.tileParent(p) == a);
    CHECK(cm.nodeLevel(nodeIn(cm, p, 7)) == 2);
    CHECK_FALSE(cm.isPinned(t1));
    CHECK_FALSE(cm.isPinned(TileId{0}));
    CHECK_FALSE(cm.isPinned(TileId{3}));
    CHECK_FALSE(cm.isPinned(TileId{99}));
    const NodeId owner = nodeIn(cm, p, 1);
    const SlotId s = cm.pinSlot(owner);
    CHECK(s == SlotId{2});  // slot 1 is the root's brick
    CHECK(cm.isPinned(s));
    CHECK(cm.slotOwner(s) == owner);
    CHECK(cm.brickSlot(owner) == s);
    CHECK_FALSE(cm.isPinned(rootBrick));  // kept, but not pinned in pinSlot's sense
    CHECK_FALSE(cm.isPinned(SlotId{0}));
    CHECK_FALSE(cm.isPinned(SlotId{99}));
    CHECK(cm.tileEnd() == 3);
    CHECK(cm.slotEnd() == 3);
    CHECK(cm.stats().tilesUsed == 2);
    CHECK(cm.stats().tilesPinned == 1);
    CHECK(cm.stats().slotsUsed == 2);
    CHECK(cm.stats().slotsPinned == 1);
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{1});
    CHECK(cm.lruSlots().empty());

    // A plan keeps the counts; requests for the pinned tile's nodes are served with ordinary objects.
    FrameBuilder f3(cm, 3);
    f3.useTile(p).useSlot(s);
    f3.subdivide(nodeIn(cm, p, 2)).load(nodeIn(cm, p, 3));
    const Plan& p3 = cm.plan(f3.input());
    REQUIRE(p3.subdivisions.size() == 1);
    REQUIRE(p3.loads.size() == 1);
    CHECK(p3.subdivisions[0].tile == TileId{3});
    CHECK(p3.subdivisions[0].level == 3);
    CHECK(p3.loads[0].slot == SlotId{3});
    CHECK(p3.loads[0].level == 2);
    CHECK_FALSE(cm.isPinned(TileId{3}));
    CHECK_FALSE(cm.isPinned(SlotId{3}));
    checkBucketsAddUp(cm.stats());
    CHECK(cm.stats().tilesUsed == 3);
    CHECK(cm.stats().tilesPinned == 1);
    CHECK(cm.stats().slotsUsed == 3);
    CHECK(cm.stats().slotsPinned == 1);
    CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{1, 3});
    CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{3});
}

TEST_CASE("cache: pinTile, linkTile, pinSlot and linkSlot reject bad arguments, naming the problem") {
    CacheDesc d;
    d.tileCapacity = 3;  // tiles 1 and 2, 16 nodes
    d.slotCapacity = 3;  // slots 1 and 2
    CacheManager cm(d);
    const TileId t1 = grow(cm, 1, kRootNode);
    const TileId p = cm.pinTile(nodeIn(cm, t1, 0));
    REQUIRE(p == TileId{2});
    const auto badArgument = [](auto&& call, const char* text) {
        CAPTURE(text);
        bool threw = false;
        try {
            call();
        } catch (const gv::Error& e) {
            threw = true;
            CHECK(e.code() == ErrorCode::BadArgument);
            CHECK(std::string(e.what()).find(text) != std::string::npos);
        }
        CHECK(threw);
    };
    // Nodes that are not live: out of range, in tile 0 but not the root.
    for (const NodeId bad : {NodeId{24}, NodeId{3}, NodeId{0xFFFFFFFFu}}) {
        CAPTURE(bad.index);
        badArgument([&] { cm.pinTile(bad); }, "pinTile: node");
        badArgument([&] { cm.pinTile(bad); }, "is not live");
        badArgument([&] { cm.linkTile(bad, p); }, "linkTile: node");
        badArgument([&] { cm.pinSlot(bad); }, "pinSlot: node");
        badArgument([&] { cm.linkSlot(bad, SlotId{1}); }, "is not pinned");  // the slot is checked first
    }
    // Nodes that already have what is asked for.
    badArgument([&] { cm.pinTile(kRootNode); }, "node 0 already has a child (tile 1)");
    badArgument([&] { cm.linkTile(nodeIn(cm, t1, 0), p); }, "linkTile: node 8 already has a child (tile 2)");
    // Tiles that are not pinned.
    badArgument([&] { cm.linkTile(nodeIn(cm, t1, 1), t1); }, "linkTile: tile 1 is not pinned");
    badArgument([&] { cm.linkTile(nodeIn(cm, t1, 1), kNoTile); }, "tile 0 is not pinned");
    badArgument([&] { cm.linkTile(nodeIn(cm, t1, 1), TileId{77}); }, "tile 77 is not pinned");
    // No free tile: out of memory, and nothing changed.
    bool threw = false;
    try {
        cm.pinTile(nodeIn(cm, p, 0));
    } catch (const gv::Error& e) {
        threw = true;
        CHECK(e.code() == ErrorCode::OutOfMemory);
        CHECK(std::string(e.what()).find("pinTile: no free tile") != std::string::npos);
        CHECK(std::string(e.what()).find("tileCapacity") != std::string::npos);
    }
    CHECK(threw);
    CHECK(cm.childTile(nodeIn(cm, p, 0)) == kNoTile);
    CHECK(cm.stats().tilesUsed == 2);
    CHECK(cm.stats().tilesPinned == 1);

    const NodeId owner = nodeIn(cm, p, 0);
    const SlotId s = cm.pinSlot(owner);
    badArgument([&] { cm.pinSlot(owner); }, "pinSlot: node 16 already has a brick (slot 1)");
    badArgument([&] { cm.linkSlot(owner, s); }, "linkSlot: node 16 already has a brick (slot 1)");
    const SlotId ordinary = loadBrick(cm, 2, nodeIn(cm, p, 1));
    badArgument([&] { cm.linkSlot(nodeIn(cm, p, 2), ordinary); }, "linkSlot: slot 2 is not pinned");
    badArgument([&] { cm.linkSlot(nodeIn(cm, p, 2), kNoSlot); }, "slot 0 is not pinned");
    threw = false;
    try {
        cm.pinSlot(nodeIn(cm, p, 3));
    } catch (const gv::Error& e) {
        threw = true;
        CHECK(e.code() == ErrorCode::OutOfMemory);
        CHECK(std::string(e.what()).find("pinSlot: no free slot") != std::string::npos);
    }
    CHECK(threw);
    CHECK(cm.brickSlot(nodeIn(cm, p, 3)) == kNoSlot);
    CHECK(cm.stats().slotsUsed == 2);
    CHECK(cm.stats().slotsPinned == 1);
}

TEST_CASE("cache: pinned tiles and slots are never victims, ordinary ones are recycled around them") {
    const auto run = [](bool portable) {
        gv::detail::portableScansForTests = portable;
        std::string trace;
        CacheDesc d;
        d.tileCapacity = 5;  // two pinned tiles and two ordinary ones
        d.slotCapacity = 4;
        CacheManager cm(d);
        const TileId p = cm.pinTile(kRootNode);
        const SlotId s = cm.pinSlot(nodeIn(cm, p, 0));
        // A pinned tile that no request's chain passes through: only its pin protects it.
        const TileId aside = cm.pinTile(nodeIn(cm, p, 7));
        REQUIRE(p == TileId{1});
        REQUIRE(aside == TileId{2});
        REQUIRE(s == SlotId{1});
        FrameBuilder f1(cm, 1);
        f1.useTile(p).useSlot(s);
        f1.subdivide(nodeIn(cm, p, 1)).subdivide(nodeIn(cm, p, 2)).load(nodeIn(cm, p, 1)).load(nodeIn(cm, p, 2));
        const Plan& p1 = cm.plan(f1.input());
        trace += describePlan(p1, cm.stats());
        CHECK(subdivisionOrder(p1) == std::vector<uint32_t>{9, 10});
        CHECK(cm.tileParent(TileId{3}) == nodeIn(cm, p, 1));
        CHECK(cm.nodeLevel(nodeIn(cm, TileId{3}, 0)) == 2);
        CHECK(indices(cm.lruTiles()) == std::vector<uint32_t>{3, 4});
        CHECK(indices(cm.lruSlots()) == std::vector<uint32_t>{2, 3});

        // No stamps at all: the pinned objects are the oldest, yet only the ordinary ones are
        // recycled, and the third request of each kind starves instead of taking a pinned one.
        FrameBuilder f2(cm, 2);
        for (uint32_t c = 3; c < 6; ++c) f2.subdivide(nodeIn(cm, p, c)).load(nodeIn(cm, p, c));
        const Plan& p2 = cm.plan(f2.input());
        trace += describePlan(p2, cm.stats());
        CHECK(subdivisionOrder(p2) == std::vector<uint32_t>{11, 12});
        CHECK(loadOrder(p2) == std::vector<uint32_t>{11, 12});
        for (const Subdivision& j : p2.subdivisions) CHECK((j.tile != p && j.tile != aside));
        for (const BrickLoad& j : p2.loads) CHECK(j.slot != s);
        CHECK(p2.unlinkChild == std::vector<NodeId>{nodeIn(cm, p, 1), nodeIn(cm, p, 2)});
        CHECK(p2.unlinkBrick == std::vector<NodeId>{nodeIn(cm, p, 1), nodeIn(cm, p, 2)});
        CHECK(cm.stats().starvedSubdivisions == 1);
        CHECK(cm.stats().starvedLoads == 1);
        checkBucketsAddUp(cm.stats());
        CHECK(cm.childTile(kRootNode) == p);
        CHECK(cm.childTile(nodeIn(cm, p, 7)) == aside);
        CHECK(cm.isPinned(p));
        CHECK(cm.isPinned(aside));
        CHECK(cm.slotOwner(s) == nodeIn(cm, p, 0));
        CHECK(cm.brickSlot(nodeIn(cm, p, 0)) == s);

        // Stamps on the pinned objects only: the same again, one frame later.
        FrameBuilder f3(cm, 3);
        f3.useTile(p).useSlot(s);
        f3.subdivide(nodeIn(cm, p, 6)).load(nodeIn(cm, p, 6));
        const Plan& p3 = cm.plan(f3.input());
        trace += describePlan(p3, cm.stats());
        CHECK(p3.unlinkChild == std::vector<NodeId>{nodeIn(cm, p, 3)});
        CHECK(p3.unlinkBrick == std::vector<NodeId>{nodeIn(cm, p, 3)});
        CHECK(cm.isAllocated(aside));
        CHECK(cm.stats().tilesUsed == 4);
        CHECK(cm.stats().slotsUsed == 3);
        CHECK(cm.stats().tilesPinned == 2);
        CHECK(cm.stats().slotsPinned == 1);
        gv::detail::portableScansForTests = false;
        return trace;
    };
    const std::string wide = run(false);
    const std::string portable = run(true);
    CHECK(wide == portable);
}

TEST_CASE("cache: a subtree drop stops at pinned tiles and slots, it only unlinks them") {
    CacheDesc d;
    d.tileCapacity = 4;  // the pinned tile and two ordinary ones
    d.slotCapacity = 8;
    CacheManager cm(d);
    const TileId p = cm.pinTile(kRootNode);
    const SlotId s = cm.pinSlot(nodeIn(cm, p, 1));
    const TileId t = grow(cm, 1, nodeIn(cm, p, 0));
    const SlotId ordinary = loadBrick(cm, 2, nodeIn(cm, t, 3));
    const TileId u = grow(cm, 3, nodeIn(cm, t, 0));  // t is stamped before u is allocated: t is the LRU
    REQUIRE(t == TileId{2});
    REQUIRE(u == TileId{3});
    // A DAG: the pinned tile gets a second and a third parent below itself, the slot two sharers.
    cm.linkTile(nodeIn(cm, t, 1), p);
    cm.linkTile(nodeIn(cm, u, 0), p);
    cm.linkSlot(nodeIn(cm, t, 2), s);
    cm.linkSlot(nodeIn(cm, u, 1), s);
    CHECK(cm.childTile(nodeIn(cm, u, 0)) == p);
    CHECK(cm.brickSlot(nodeIn(cm, t, 2)) == s);

    SUBCASE("recycling the ordinary tile above the links") {
        FrameBuilder f4(cm, 4);
        visit(cm, f4, nodeIn(cm, p, 2));
        f4.useSlot(s);
        f4.subdivide(nodeIn(cm, p, 2));
        const Plan& p4 = cm.plan(f4.input());
        REQUIRE(p4.subdivisions.size() == 1);
        CHECK(p4.subdivisions[0].tile == t);  // the victim, reused
        CHECK(p4.subdivisions[0].level == 2);
        CHECK(p4.unlinkChild == std::vector<NodeId>{nodeIn(cm, p, 0)});
        CHECK(p4.unlinkBrick.empty());
        CHECK(cm.stats().tilesEvicted == 2);  // t and u, not the pinned tile
        CHECK(cm.stats().slotsEvicted == 1);  // the ordinary brick, not the pinned slot
        CHECK_FALSE(cm.isAllocated(u));
        CHECK(cm.slotOwner(ordinary) == kNoNode);
        // The reused tile's nodes carry none of the old links.
        for (uint32_t c = 0; c < 8; ++c) {
            CHECK(cm.childTile(nodeIn(cm, t, c)) == kNoTile);
            CHECK(cm.brickSlot(nodeIn(cm, t, c)) == kNoSlot);
        }
    }
    SUBCASE("dropChildren of a node above the links") {
        const Plan dropped = cm.dropChildren(nodeIn(cm, p, 0));
        CHECK(dropped.unlinkChild == std::vector<NodeId>{nodeIn(cm, p, 0)});
        CHECK(cm.stats().tilesEvicted == 2);
        CHECK(cm.stats().slotsEvicted == 1);
        CHECK_FALSE(cm.isAllocated(t));
        CHECK_FALSE(cm.isAllocated(u));
        CHECK(cm.stats().tilesUsed == 1);
        CHECK(cm.stats().slotsUsed == 1);
    }
    // Either way the pinned structure is whole.
    CHECK(cm.isAllocated(p));
    CHECK(cm.isPinned(p));
    CHECK(cm.childTile(kRootNode) == p);
    CHECK(cm.tileParent(p) == kRootNode);
    CHECK(cm.isPinned(s));
    CHECK(cm.slotOwner(s) == nodeIn(cm, p, 1));
    CHECK(cm.brickSlot(nodeIn(cm, p, 1)) == s);
    CHECK(cm.stats().tilesPinned == 1);
    CHECK(cm.stats().slotsPinned == 1);
}

TEST_CASE("cache: dropChildren of a node whose child is pinned only unlinks it, the root's too") {
    CacheDesc d;
    d.tileCapacity = 4;
    d.slotCapacity = 4;
    CacheManager cm(d);
    const TileId p = cm.pinTile(kRootNode);
    const NodeId loop = nodeIn(cm, p, 3);
    cm.linkTile(loop, p);
    const TileId t = grow(cm, 1, nodeIn(cm, p, 0));
    const Plan a = cm.dropChildren(loop);
    CHECK(a.unlinkChild == std::vector<NodeId>{loop});
    CHECK(cm.childTile(loop) == kNoTile);
    CHECK(cm.isAllocated(p));
    CHECK(cm.isPinned(p));
    CHECK(cm.isAllocated(t));  // what hangs below the pinned tile stays too
    CHECK(cm.stats().tilesEvicted == 0);
    CHECK(cm.stats().tilesUsed == 2);
    CHECK(cm.stats().tilesPinned == 1);
    CHECK(cm.dropChildren(loop).unlinkChild.empty());
    cm.linkTile(loop, p);  // and back
    CHECK(cm.childTile(loop) == p);

    const Plan r = cm.dropChildren(kRootNode);
    CHECK(r.unlinkChild == std::vector<NodeId>{kRootNode});
    CHECK(cm.childTile(kRootNode) == kNoTile);
    CHECK(cm.isPinned(p));
    CHECK(cm.isAllocated(t));
    CHECK(cm.childTile(loop) == p);
    CHECK(cm.stats().tilesEvicted == 0);
    CHECK(cm.stats().tilesUsed == 2);
    cm.linkTile(kRootNode, p);
    CHECK(cm.childTile(kRootNode) == p);
    // A root subdivision request is stale again, the tile below the pinned one still counts.
    FrameBuilder f2(cm, 2);
    f2.subdivide(kRootNode);
    cm.plan(f2.input());
    CHECK(cm.stats().stale == 1);
    CHECK(cm.stats().tilesUsed == 2);
}

TEST_CASE("cache: dropBrick and releaseBrick of a pinned slot only unlink the node") {
    const auto run = [](bool portable) {
        gv::detail::portableScansForTests = portable;
        std::string trace;
        CacheDesc d;
        d.tileCapacity = 4;
        d.slotCapacity = 4;  // the pinned slot and two ordinary ones
        CacheManager cm(d);
        const TileId t1 = grow(cm, 1, kRootNode);
        const NodeId owner = nodeIn(cm, t1, 0), b = nodeIn(cm, t1, 1), c = nodeIn(cm, t1, 2);
        const SlotId s = cm.pinSlot(owner);
        cm.linkSlot(b, s);
        cm.linkSlot(c, s);
        const Plan db = cm.dropBrick(b);
        CHECK(db.unlinkBrick == std::vector<NodeId>{b});
        CHECK(cm.brickSlot(b) == kNoSlot);
        CHECK(cm.isPinned(s));
        CHECK(cm.slotOwner(s) == owner);
        CHECK(cm.brickSlot(c) == s);
        CHECK(cm.stats().slotsEvicted == 0);
        CHECK(cm.stats().slotsUsed == 1);
        CHECK(cm.stats().slotsPinned == 1);
        // The owner's own link is only a link too.
        CHECK(cm.dropBrick(owner).unlinkBrick == std::vector<NodeId>{owner});
        CHECK(cm.brickSlot(owner) == kNoSlot);
        CHECK(cm.isPinned(s));
        CHECK(cm.slotOwner(s) == owner);
        cm.releaseBrick(c);
        CHECK(cm.brickSlot(c) == kNoSlot);
        CHECK(cm.stats().released == 1);
        CHECK(cm.isPinned(s));
        CHECK(cm.stats().slotsUsed == 1);
        CHECK(cm.stats().slotsPinned == 1);
        cm.linkSlot(owner, s);

        // A LoadBrick for an unlinked node is served like a first one, with an ordinary slot.
        FrameBuilder f2(cm, 2);
        f2.useSlot(s);
        f2.load(b);
        const Plan& p2 = cm.plan(f2.input());
        trace += describePlan(p2, cm.stats());
        REQUIRE(p2.loads.size() == 1);
        CHECK(p2.loads[0].slot == SlotId{2});
        CHECK_FALSE(cm.isPinned(SlotId{2}));
        CHECK_THROWS_WITH_AS(cm.linkSlot(b, s), doctest::Contains("already has a brick"), gv::Error);
        // Three loads, nothing stamped: the free slot, then the ordinary victim, then starved.
        FrameBuilder f3(cm, 3);
        f3.load(nodeIn(cm, t1, 3)).load(nodeIn(cm, t1, 4)).load(nodeIn(cm, t1, 5));
        const Plan& p3 = cm.plan(f3.input());
        trace += describePlan(p3, cm.stats());
        CHECK(loadOrder(p3) == std::vector<uint32_t>{nodeIn(cm, t1, 3).index, nodeIn(cm, t1, 4).index});
        CHECK(p3.loads.at(0).slot == SlotId{3});
        CHECK(p3.loads.at(1).slot == SlotId{2});
        CHECK(p3.unlinkBrick == std::vector<NodeId>{b});
        CHECK(cm.stats().starvedLoads == 1);
        CHECK(cm.brickSlot(owner) == s);
        CHECK(cm.slotOwner(s) == owner);
        gv::detail::portableScansForTests = false;
        return trace;
    };
    CHECK(run(false) == run(true));
}

TEST_CASE("cache: cancel never takes pinned objects, nor links a producer added to a cancelled tile") {
    CacheDesc d;
    d.tileCapacity = 4;
    d.slotCapacity = 4;
    CacheManager cm(d);
    FrameBuilder f1(cm, 1);
    f1.subdivide(kRootNode).load(kRootNode);
    const Plan& p1 = cm.plan(f1.input());
    const Subdivision sub = p1.subdivisions.at(0);
    const BrickLoad load = p1.loads.at(0);
    cm.cancel(sub);
    cm.cancel(load);
    // Pinned objects take the cancelled jobs' tile and slot, under the same nodes.
    const TileId p = cm.pinTile(kRootNode);
    const SlotId s = cm.pinSlot(kRootNode);
    REQUIRE(p == sub.tile);
    REQUIRE(s == load.slot);
    CHECK_THROWS_WITH_AS(cm.cancel(sub), doctest::Contains("not a live job"), gv::Error);
    CHECK_THROWS_WITH_AS(cm.cancel(load), doctest::Contains("not a live job"), gv::Error);
    CHECK(cm.childTile(kRootNode) == p);
    CHECK(cm.brickSlot(kRootNode) == s);
    CHECK(cm.isPinned(p));
    CHECK(cm.isPinned(s));
    CHECK(cm.lruSlots().empty());

    FrameBuilder f2(cm, 2);
    f2.subdivide(nodeIn(cm, p, 0));
    const Plan& p2 = cm.plan(f2.input());
    const Subdivision job = p2.subdivisions.at(0);
    cm.linkTile(nodeIn(cm, job.tile, 0), p);
    cm.linkSlot(nodeIn(cm, job.tile, 1), s);
    cm.cancel(job);
    CHECK_FALSE(cm.isAllocated(job.tile));
    CHECK(cm.isPinned(p));
    CHECK(cm.isPinned(s));
    CHECK(cm.slotOwner(s) == kRootNode);
    const TileId again = grow(cm, 3, nodeIn(cm, p, 1));
    CHECK(again == job.tile);
    for (uint32_t c = 0; c < 8; ++c) {
        CHECK(cm.childTile(nodeIn(cm, again, c)) == kNoTile);
        CHECK(cm.brickSlot(nodeIn(cm, again, c)) == kNoSlot);
    }
}

TEST_CASE("cache: clear frees pinned tiles and slots too") {
    CacheDesc d;
    d.tileCapacity = 4;
    d.slotCapacity = 4;
    CacheManager cm(d);
    const TileId p = cm.pinTile(kRootNode);
    cm.linkTile(nodeIn(cm, p, 0), p);
    const SlotId s = cm.pinSlot(nodeIn(cm, p, 1));
    const TileId t = grow(cm, 1, nodeIn(cm, p, 2));
    const Plan c = cm.clear();
    CHECK(c.unlinkChild == std::vector<NodeId>{kRootNode});
    CHECK(c.unlinkBrick.empty());
    CHECK_FALSE(cm.isAllocated(p));
    CHECK_FALSE(cm.isAllocated(t));
    CHECK_FALSE(cm.isPinned(p));
    CHECK_FALSE(cm.isPinned(s));
    CHECK(cm.tileParent(p) == kNoNode);
    CHECK(cm.slotOwner(s) == kNoNode);
    CHECK(cm.childTile(nodeIn(cm, p, 0)) == kNoTile);
    CHECK(cm.brickSlot(nodeIn(cm, p, 1)) == kNoSlot);
    CHECK(cm.stats().tilesUsed == 0);
    CHECK(cm.stats().tilesPinned == 0);
    CHECK(cm.stats().slotsUsed == 0);
    CHECK(cm.stats().slotsPinned == 0);
    CHECK_THROWS_WITH_AS(cm.linkTile(kRootNode, p), doctest::Contains("is not pinned"), gv::Error);
    CHECK_THROWS_WITH_AS(cm.linkSlot(kRootNode, s), doctest::Contains("is not pinned"), gv::Error);
    // The producer builds its structure again: lowest indices first.
    CHECK(cm.pinTile(kRootNode) == TileId{1});
    CHECK(cm.pinSlot(nodeIn(cm, TileId{1}, 0)) == SlotId{1});
    CHECK(cm.stats().tilesPinned == 1);
    CHECK(cm.stats().slotsPinned == 1);
    // A pinned slot the root shares stays as the root's own brick, no longer pinned.
    cm.linkSlot(kRootNode, SlotId{1});
    cm.clear();
    CHECK(cm.brickSlot(kRootNode) == SlotId{1});
    CHECK(cm.slotOwner(SlotId{1}) == kRootNode);
    CHECK_FALSE(cm.isPinned(SlotId{1}));
    CHECK(cm.stats().slotsUsed == 1);
    CHECK(cm.stats().slotsPinned == 0);
    CHECK(cm.stats().tilesPinned == 0);
}

TEST_CASE("cache: a tile reached through a loop or a second parent keeps its first parent's level + 1") {
    CacheDesc d;
    d.tileCapacity = 8;
    d.slotCapacity = 8;
    CacheManager cm(d);
    const TileId t1 = grow(cm, 1, kRootNode);           // level 1
    const TileId p = cm.pinTile(nodeIn(cm, t1, 0));     // level 2
    const TileId t2 = grow(cm, 2, nodeIn(cm, t1, 1));   // level 2
    const TileId t3 = grow(cm, 3, nodeIn(cm, t2, 0));   // level 3
    cm.linkTile(nodeIn(cm, p, 1), p);                   // a loop
    cm.linkTile(nodeIn(cm, t3, 0), p);                  // a parent at level 3
    CHECK(cm.nodeLevel(nodeIn(cm, t3, 0)) == 3);
    for (uint32_t c = 0; c < 8; ++c) CHECK(cm.nodeLevel(nodeIn(cm, p, c)) == 2);
    CHECK(cm.tileParent(p) == nodeIn(cm, t1, 0));
    // CoarseFirst: the pinned tile's node (level 2) goes before the nearer level-3 one, and its new
    // tile is at level 3.
    FrameBuilder f4(cm, 4);
    visit(cm, f4, nodeIn(cm, t3, 1));
    f4.subdivide(nodeIn(cm, t3, 1), 0.5f).subdivide(nodeIn(cm, p, 2), 8.0f).load(nodeIn(cm, p, 3));
    const Plan& p4 = cm.plan(f4.input());
    REQUIRE(p4.subdivisions.size() == 2);
    CHECK(p4.subdivisions[0].parent == nodeIn(cm, p, 2));
    CHECK(p4.subdivisions[0].level == 3);
    CHECK(p4.subdivisions[1].parent == nodeIn(cm, t3, 1));
    CHECK(p4.subdivisions[1].level == 4);
    REQUIRE(p4.loads.size() == 1);
    CHECK(p4.loads[0].level == 2);
    CHECK(cm.nodeLevel(nodeIn(cm, p4.subdivisions[0].tile, 0)) == 3);
}

// The loop case in full: a branching-3 tile pinned under the root whose 20 solid nodes (all but the
// centre and face centres) have the tile itself as child and share one pinned brick, with two
// ordinary tiles and slots recycled around it frame after frame. Any walk that followed the loop
// would never end; any drop that followed it would free the pinned tile.
TEST_CASE("cache: a Menger tile that is its own child never makes a drop, the closure or a plan loop") {
    const auto run = [](bool portable, gv::detail::Stamp ceiling) {
        gv::detail::portableScansForTests = portable;
        gv::detail::stampCeilingForTests = ceiling;
        std::string trace;
        CacheDesc d;
        d.branching = 3;
        d.tileCapacity = 4;  // the pinned tile and two ordinary ones
        d.slotCapacity = 4;  // the pinned slot and two ordinary ones
        CacheManager cm(d);
        const uint32_t npt = cm.nodesPerTile();
        const TileId p = cm.pinTile(kRootNode);
        REQUIRE(p == TileId{1});
        std::vector<NodeId> solid, holes;
        for (uint32_t c = 0; c < npt; ++c) (mengerHole(c) ? holes : solid).push_back(nodeIn(cm, p, c));
        REQUIRE(solid.size() == 20);
        for (const NodeId n : solid) cm.linkTile(n, p);
        const SlotId s = cm.pinSlot(solid[0]);
        for (size_t i = 1; i < solid.size(); ++i) cm.linkSlot(solid[i], s);

        const auto checkSponge = [&](uint32_t frame) {
            CAPTURE(frame);
            CHECK(cm.isPinned(p));
            CHECK(cm.isAllocated(p));
            CHECK(cm.childTile(kRootNode) == p);
            CHECK(cm.tileParent(p) == kRootNode);
            CHECK(cm.nodeLevel(solid[5]) == 1);
            CHECK(cm.isPinned(s));
            CHECK(cm.slotOwner(s) == solid[0]);
            bool whole = true;
            for (const NodeId n : solid) whole &= cm.childTile(n) == p && cm.brickSlot(n) == s;
            CHECK(whole);
            CHECK(cm.stats().tilesPinned == 1);
            CHECK(cm.stats().slotsPinned == 1);
            CHECK(cm.stats().tilesUsed <= 3);
            CHECK(cm.stats().slotsUsed <= 3);
            for (const TileId t : cm.lruTiles()) CHECK(t != p);
            for (const SlotId x : cm.lruSlots()) CHECK(x != s);
        };

        // Frame 1 exactly: requests for what the solid nodes have are stale, the holes are served.
        FrameBuilder f1(cm, 1);
        f1.useTile(p).useSlot(s);
        f1.subdivide(solid[0]).subdivide(solid[7]).subdivide(solid[19]).load(solid[0]).load(solid[3]).load(solid[12]);
        f1.subdivide(holes[0]).load(holes[1]);
        const Plan& p1 = cm.plan(f1.input());
        trace += describePlan(p1, cm.stats());
        CHECK(cm.stats().stale == 6);
        CHECK(cm.stats().served == 2);
        REQUIRE(p1.subdivisions.size() == 1);
        CHECK(p1.subdivisions[0].parent == holes[0]);
        CHECK(p1.subdivisions[0].level == 2);
        REQUIRE(p1.loads.size() == 1);
        CHECK(p1.loads[0].node == holes[1]);
        CHECK(p1.loads[0].level == 1);
        checkBucketsAddUp(cm.stats());
        checkSponge(1);

        std::mt19937 rng(0x5E4A6E);
        const auto below = [&rng](size_t n) { return static_cast<uint32_t>(rng() % n); };
        uint32_t tilesEvicted = 0, slotsEvicted = 0, droppedLinks = 0;
        std::vector<NodeId> ordinaryLinks;  // nodes of ordinary tiles linked to the pinned tile
        for (uint32_t frame = 2; frame <= 80; ++frame) {
            std::vector<TileId> ordinary;
            for (uint32_t t = 2; t < d.tileCapacity; ++t)
                if (cm.isAllocated(TileId{t})) ordinary.push_back(TileId{t});
            FrameBuilder f(cm, frame);
            f.useTile(p).useSlot(s);  // rays through the sponge stamp its tile and brick every frame
            for (const TileId t : ordinary)
                if (below(3) == 0) visit(cm, f, nodeIn(cm, t, below(npt)), true);
            uint32_t staleAsked = 0;
            for (int k = 0; k < 3; ++k) {
                f.subdivide(solid[below(solid.size())], static_cast<float>(1 + below(4)));
                f.load(solid[below(solid.size())]);
                staleAsked += 2;
            }
            f.subdivide(holes[below(holes.size())], static_cast<float>(1 + below(4)));
            f.load(holes[below(holes.size())]);
            if (!ordinary.empty()) {
                const TileId t = ordinary[below(ordinary.size())];
                f.subdivide(nodeIn(cm, t, below(npt)), 0.5f).load(nodeIn(cm, t, below(npt)));
            }
            const Plan& plan = cm.plan(f.input());
            trace += describePlan(plan, cm.stats());
            CAPTURE(frame);
            checkBucketsAddUp(cm.stats());
            CHECK(cm.stats().stale >= staleAsked);
            for (const Subdivision& j : plan.subdivisions) {
                CHECK(j.tile != p);
                CHECK(std::find(solid.begin(), solid.end(), j.parent) == solid.end());
                const bool inPinned = j.parent.index / npt == p.index;
                CHECK(j.level == (inPinned ? 2u : cm.nodeLevel(j.parent) + 1));
            }
            for (const BrickLoad& j : plan.loads) {
                CHECK(j.slot != s);
                CHECK(std::find(solid.begin(), solid.end(), j.node) == solid.end());
            }
            for (const NodeId n : plan.unlinkChild) CHECK(std::find(solid.begin(), solid.end(), n) == solid.end());
            for (const NodeId n : plan.unlinkBrick) CHECK(std::find(solid.begin(), solid.end(), n) == solid.end());
            tilesEvicted += cm.stats().tilesEvicted;
            slotsEvicted += cm.stats().slotsEvicted;
            checkSponge(frame);
            // Links from recycled ordinary tiles are gone with them, the sponge stays.
            for (size_t i = ordinaryLinks.size(); i-- > 0;) {
                if (cm.childTile(ordinaryLinks[i]) == p) continue;
                ++droppedLinks;
                ordinaryLinks.erase(ordinaryLinks.begin() + static_cast<std::ptrdiff_t>(i));
            }

            // Between plans, the producer links ordinary nodes into the sponge (a loop through an
            // ordinary tile) and sometimes invalidates a solid node or the root.
            for (uint32_t t = 2; t < d.tileCapacity; ++t) {
                if (!cm.isAllocated(TileId{t}) || below(2) != 0) continue;
                const NodeId n = nodeIn(cm, TileId{t}, below(npt));
                if (cm.childTile(n) == kNoTile) {
                    cm.linkTile(n, p);
                    ordinaryLinks.push_back(n);
                }
                const NodeId m = nodeIn(cm, TileId{t}, below(npt));
                if (cm.brickSlot(m) == kNoSlot) cm.linkSlot(m, s);
            }
            if (frame % 7 == 0) {
                const NodeId n = solid[below(solid.size())];
                const uint32_t before = cm.stats().tilesEvicted;  // drops add to the plan's counts
                CHECK(cm.dropChildren(n).unlinkChild == std::vector<NodeId>{n});
                CHECK(cm.stats().tilesEvicted == before);
                CHECK(cm.isPinned(p));
                cm.linkTile(n, p);
            }
            if (frame % 11 == 0) {
                const NodeId n = solid[1 + below(solid.size() - 1)];
                const uint32_t before = cm.stats().slotsEvicted;
                CHECK(cm.dropBrick(n).unlinkBrick == std::vector<NodeId>{n});
                CHECK(cm.stats().slotsEvicted == before);
                CHECK(cm.isPinned(s));
                cm.linkSlot(n, s);
            }
            if (frame % 13 == 0) {
                CHECK(cm.dropChildren(kRootNode).unlinkChild == std::vector<NodeId>{kRootNode});
                CHECK(cm.isPinned(p));
                cm.linkTile(kRootNode, p);
            }
        }
        // The run did what it is meant to: ordinary objects recycled, links into the sponge dropped.
        CHECK(tilesEvicted > 10);
        CHECK(slotsEvicted > 10);
        CHECK(droppedLinks > 3);

        const Plan c = cm.clear();
        CHECK(c.unlinkChild == std::vector<NodeId>{kRootNode});
        CHECK_FALSE(cm.isAllocated(p));
        CHECK(cm.stats().tilesUsed == 0);
        CHECK(cm.stats().slotsUsed == 0);
        CHECK(cm.stats().tilesPinned == 0);
        CHECK(cm.stats().slotsPinned == 0);
        gv::detail::portableScansForTests = false;
        gv::detail::stampCeilingForTests = ~gv::detail::Stamp{0};
        return trace;
    };
    const std::string wide = run(false, ~gv::detail::Stamp{0});
    CHECK(wide == run(true, ~gv::detail::Stamp{0}));
    // Stamps renumbered every few plans (a plan may advance a clock by 10 here): pinned objects,
    // whose stamps are never read, change nothing either.
    CHECK(wide == run(false, 40));
}

// A victim queue built in one plan may still list an object that is freed (a drop) and then pinned
// before the next plan: the pin must not leave it there as a victim.
TEST_CASE("cache: pinning an object a victim queue still lists does not make it a victim") {
    CacheDesc d;
    d.tileCapacity = 5;  // tiles 1..4
    d.slotCapacity = 4;  // slots 1..3
    CacheManager cm(d);
    const TileId t1 = grow(cm, 1, kRootNode);
    const TileId c = grow(cm, 2, nodeIn(cm, t1, 2));
    const TileId a = grow(cm, 3, nodeIn(cm, t1, 0));
    const TileId b = grow(cm, 4, nodeIn(cm, t1, 1));
    REQUIRE(indices(cm.lruTiles()) == std::vector<uint32_t>{c.index, a.index, t1.index, b.index});
    // One victim (c) out of a queue that also lists a.
    FrameBuilder f5(cm, 5);
    visit(cm, f5, nodeIn(cm, b, 0));
    f5.subdivide(nodeIn(cm, b, 0));
    const Plan& p5 = cm.plan(f5.input());
    REQUIRE(p5.subdivisions.size() == 1);
    CHECK(p5.subdivisions[0].tile == c);
    cm.dropChildren(nodeIn(cm, t1, 0));  // a is free
    const TileId pinned = cm.pinTile(nodeIn(cm, t1, 3));
    REQUIRE(pinned == a);
    FrameBuilder f6(cm, 6);
    visit(cm, f6, nodeIn(cm, b, 1));
    f6.subdivide(nodeIn(cm, b, 1));
    const Plan& p6 = cm.plan(f6.input());
    REQUIRE(p6.subdivisions.size() == 1);
    CHECK(p6.subdivisions[0].tile == c);  // b's other child, not the pinned tile
    CHECK(p6.unlinkChild == std::vector<NodeId>{nodeIn(cm, b, 0)});
    CHECK(cm.isPinned(pinned));
    CHECK(cm.childTile(nodeIn(cm, t1, 3)) == pinned);

    // The same for slots.
    const NodeId x = nodeIn(cm, t1, 4), y = nodeIn(cm, t1, 5), z = nodeIn(cm, t1, 6);
    CHECK(loadBrick(cm, 7, x) == SlotId{1});
    CHECK(loadBrick(cm, 8, y) == SlotId{2});
    CHECK(loadBrick(cm, 9, z) == SlotId{3});
    FrameBuilder f10(cm, 10);
    f10.load(nodeIn(cm, t1, 7));
    const Plan& p10 = cm.plan(f10.input());
    REQUIRE(p10.loads.size() == 1);
    CHECK(p10.loads[0].slot == SlotId{1});
    cm.dropBrick(y);  // slot 2 is free, and still in the queue
    const SlotId pinnedSlot = cm.pinSlot(nodeIn(cm, b, 2));
    REQUIRE(pinnedSlot == SlotId{2});
    FrameBuilder f11(cm, 11);
    f11.load(nodeIn(cm, b, 3));
    const Plan& p11 = cm.plan(f11.input());
    REQUIRE(p11.loads.size() == 1);
    CHECK(p11.loads[0].slot == SlotId{3});
    CHECK(p11.unlinkBrick == std::vector<NodeId>{z});
    CHECK(cm.isPinned(pinnedSlot));
    CHECK(cm.brickSlot(nodeIn(cm, b, 2)) == pinnedSlot);
}
