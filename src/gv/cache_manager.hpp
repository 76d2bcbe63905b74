// CPU cache manager of GigaVoxels-GL (docs/architecture.md, "Data layout" and "The cache manager").
//
// No GL and no threads: one frame of GPU feedback (requests + usage stamps) goes in, a Plan comes
// out, and a thin GL layer carries the plan out (like Dear ImGui's backends execute the lists the
// core emits). Everything here can be tested without a context.
//
// Model
//   Tree of branching N per axis; nodes live in tiles of N^3 nodes, node = tile * N^3 + child.
//   Tile 0 is the null tile: never allocated, never cached, but its node 0 is the ROOT (level 0),
//   which is permanent. Nodes of a tile made by subdividing a level-L node are at level L + 1.
//   Slot 0 means "no brick". The root's brick, once loaded, is pinned: it is the fallback of last
//   resort, so it is never recycled and is not in the slot LRU order (lruSlots()).
//
// Pinned structure (pinTile, linkTile, pinSlot, linkSlot)
//   Everything above is a tree the manager grows from requests. A producer whose node type shares
//   children (a DAG) or loops (a Menger-sponge tile that is its own child) builds that part itself,
//   as pinned tiles and slots: they are allocated like any other, but are never victims, a subtree
//   drop stops at them (it unlinks the node that pointed there and goes no further) and only
//   clear() frees them. That is what makes sharing safe: a drop that freed a shared tile would
//   leave its other parents pointing at garbage, and one that followed a loop would never end.
//   Ordinary tiles still have one parent each, so everything the manager frees is a tree.
//   * A pinned tile's parent (tileParent()) and level are those of the node it was pinned under;
//     links added with linkTile change neither. So a tile reached through a loop or a second parent
//     has the level of its first parent + 1 wherever rays meet it, and requests for its nodes are
//     prioritised (and their subdivisions levelled) with that level. The first parent may lose its
//     link later (its own tile recycled, dropChildren); the pinned tile stays allocated.
//   * A pinned slot is owned (slotOwner()) by the node it was pinned for; linkSlot lets other nodes
//     share it. Unlinking a node from it (a drop, dropBrick, releaseBrick) never frees it.
//   * Pinned objects count as used every frame: the usage scan marks them so (their stamps are not
//     read), so the victim gathers skip them and the usage closure stops at a pinned tile. Nothing
//     above a pinned tile has to stay for its sake, because no drop can free it; and since every
//     loop or shared edge goes through a pinned tile, no walk (closure, drop) can meet one twice.
//   * Nodes of a pinned tile are live nodes like any other: a request for one that lacks a child
//     or a brick is served normally, with an ordinary tile or slot below it.
//
// Rules that make eviction safe
//   * "Used this frame" = stamp == frame in the GPU's usage buffers, plus everything this plan
//     allocates. The manager closes that set upward: a used tile makes its whole ancestor chain
//     used, a used slot makes its owner's tile chain used, and a request for node X (a ray reached
//     X) makes X's tile chain used. Rays already stamp that way; the closure only guards against a
//     driver or test that does not, because with it an unused tile can never have a used object
//     below it, so dropping its subtree can never recycle anything used this frame. (The closure
//     stops at a pinned tile: a drop never goes below one, so what is used there is safe anyway.)
//   * A recycled object is the least recently used one, and only if it was not used this frame;
//     otherwise the request is starved and its kind is not served again this frame (no thrash).
//   * Free objects are always taken before recycled ones, lowest index first, which keeps the
//     pools compact and makes allocations reproducible.
//
// Frame order inside plan(): touch (usage stamps, then closure, in index order) -> classify
// requests in input order (invalid, else touch the node's tile chain, then stale at frame start)
// -> sort by policy -> serve in order (stale again for duplicates, then starved, then
// budget-deferred, then allocate) -> drop unlinks of nodes this plan made unreachable.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gv {

// Typed indices so a tile cannot be passed where a slot or node is expected.
struct NodeId { uint32_t index; };
struct TileId { uint32_t index; };
struct SlotId { uint32_t index; };

constexpr bool operator==(NodeId a, NodeId b) { return a.index == b.index; }
constexpr bool operator!=(NodeId a, NodeId b) { return a.index != b.index; }
constexpr bool operator<(NodeId a, NodeId b) { return a.index < b.index; }
constexpr bool operator==(TileId a, TileId b) { return a.index == b.index; }
constexpr bool operator!=(TileId a, TileId b) { return a.index != b.index; }
constexpr bool operator<(TileId a, TileId b) { return a.index < b.index; }
constexpr bool operator==(SlotId a, SlotId b) { return a.index == b.index; }
constexpr bool operator!=(SlotId a, SlotId b) { return a.index != b.index; }
constexpr bool operator<(SlotId a, SlotId b) { return a.index < b.index; }

inline constexpr NodeId kRootNode{0};
// Node 0 is the root, so "no node" (parent of a free tile, owner of a free slot) needs its own value.
inline constexpr NodeId kNoNode{0xFFFFFFFFu};
inline constexpr TileId kNoTile{0};
inline constexpr SlotId kNoSlot{0};
// Node indices stay below 2^29, the width the node word's index field has in glsl/gv/layout.glsl
// (GV_NODE_CHILD_MASK); the top 3 bits of that word are flags.
inline constexpr uint64_t kMaxNodeCount = uint64_t{1} << 29;

enum class RequestKind : uint32_t { Subdivide = 0, LoadBrick = 1 };

struct Request {
    NodeId node;
    RequestKind kind;
    float distance;  // from the camera, in the units the renderer uses; only compared
    // Subdivisions: how many levels below the new tile the rays that asked want, 0..3 (more is
    // taken as 3; the
    // renderer's largest wish; gv/traversal.glsl). Passed through to Subdivision::levelsAhead for
    // the caller's predicted subdivisions; the manager's own order and service ignore it.
    uint32_t levelsAhead = 0;
};

// Which requests are served first when budgets or capacity cannot serve them all.
// Every policy ends with the node index, then the kind, so the order never depends on the order
// the GPU appended requests in. (The distance a request carries is the one of whichever ray won
// the node's request stamp, which a multi-threaded driver does not make reproducible; allocation
// order can therefore differ between runs while converged images do not.)
enum class PriorityPolicy {
    CoarseFirst,         // lower level, then smaller distance
    ParentMissingFirst,  // requests whose parent node has no brick (rays have no fallback there;
                         // the root counts as such), then as CoarseFirst
    NearestFirst,        // smaller distance, then lower level
};

// Default configuration: an octree, 4096 tiles and 4096 brick slots (both counting the null
// entry 0), no per-frame budgets, coarse-first service. The constructor validates it and throws
// gv::Error (ErrorCode::BadArgument) naming the field and the fix.
struct CacheDesc {
    uint32_t branching = 2;                // N per axis, in [2, 8]
    uint32_t tileCapacity = 4096;          // >= 2; tiles 1..tileCapacity-1 are usable
    uint32_t slotCapacity = 4096;          // >= 2; slots 1..slotCapacity-1 are usable
    uint32_t maxSubdivisionsPerFrame = 0;  // 0 = unlimited
    uint32_t maxLoadsPerFrame = 0;         // 0 = unlimited
    PriorityPolicy policy = PriorityPolicy::CoarseFirst;
    // Measurement only: new tiles come from a fixed pseudo-random place in the pool instead of the
    // lowest free one, so the tiles of one parent lie far apart (what a long LRU churn does).
    // gv-bench's "layout" section compares the two orders (docs/performance.md).
    bool scatterTiles = false;
};

// One frame of GPU feedback, read through the mapped request and usage buffers. Pointers are
// borrowed for the duration of plan() only.
struct FrameInput {
    uint32_t frame;             // must not decrease; an equal frame is a quality-mode re-plan
    const Request* requests;    // may be null when requestCount == 0
    size_t requestCount;
    uint32_t overflowed;        // requests the GPU dropped because its buffer was full
    // tileCapacity / slotCapacity entries, entry == frame if rays touched the tile / slot. Both
    // may be null in a re-plan of the same frame: the latest plan's usage then stands (the
    // scan is not repeated).
    const uint32_t* tileUsage;
    const uint32_t* slotUsage;
    // Serve from free tiles and slots only, never recycling (cached data is not given up for it):
    // for speculative work such as predicted subdivisions. Requests that find nothing free are
    // counted as deferred. In a re-plan of the same frame, the jobs of this frame's earlier plans
    // stay cancellable too (cancel() takes them as of the latest plan).
    bool freeObjectsOnly = false;
};

struct Subdivision {
    NodeId parent;
    TileId tile;
    uint32_t level;  // of the new tile's nodes
    uint32_t levelsAhead = 0;  // the request's (Request::levelsAhead)
};

struct BrickLoad {
    NodeId node;
    SlotId slot;
    uint32_t level;  // of the node
};

// What the GL layer must carry out, in this member order: unlinks first, so that writing a fresh
// tile or brick always comes after the old pointers to it are gone.
struct Plan {
    // Nodes whose child pointer must be reset: roots of evicted subtrees only. Nodes inside dropped
    // subtrees are unreachable, and nodes in tiles reallocated by this plan are rewritten whole by
    // their subdivision, so neither is listed.
    std::vector<NodeId> unlinkChild;
    // Nodes whose brick pointer must be reset: owners of recycled slots that are still reachable.
    std::vector<NodeId> unlinkBrick;
    std::vector<Subdivision> subdivisions;  // in priority order
    std::vector<BrickLoad> loads;           // in priority order
};

// Counts of the latest plan() (cancel/releaseBrick/clear update cancelled, released and
// occupancy afterwards; dropChildren/dropBrick add what they free to tilesEvicted/slotsEvicted and
// update occupancy). Every request lands in exactly one bucket:
// requests == served + starved + deferred + invalid + stale.
struct CacheStats {
    uint32_t frame;
    uint32_t requests;      // all requests given, valid or not
    uint32_t served;        // subdivisions + loads planned (cancellations not subtracted)
    uint32_t subdivisions;
    uint32_t loads;
    uint32_t starved;       // no free object and the LRU one was used this frame: cache too small
    uint32_t starvedSubdivisions, starvedLoads;  // of starved: no tile / no brick slot
    uint32_t deferred;      // cut by a per-frame budget; rays will ask again
    uint32_t overflowed;    // copied from FrameInput
    uint32_t invalid;       // node out of range or not in an allocated tile, unknown kind, NaN
    uint32_t stale;         // node already has the child / brick asked for (incl. duplicates)
    uint32_t cancelled;     // jobs of this plan withdrawn through cancel()
    uint32_t released;      // bricks given back through releaseBrick() since this plan
    uint32_t tilesEvicted;  // every tile freed by recycling or dropChildren(), subtree descendants included
    uint32_t slotsEvicted;  // every slot freed by recycling, a subtree drop, dropChildren() or dropBrick()
    uint32_t tilesUsed;     // occupancy: allocated tiles (tile 0 not counted), pinned ones included
    uint32_t slotsUsed;     // occupancy: allocated slots (the root brick and pinned slots included)
    uint32_t tilesPinned;   // occupancy: of tilesUsed, tiles from pinTile() (never recycled)
    uint32_t slotsPinned;   // occupancy: of slotsUsed, slots from pinSlot() (the root brick not counted)
};

// Where the latest plan() spent its time, in milliseconds of the steady clock (a few clock reads a
// plan): for profiling on the machine at hand, e.g. gv-bench-cache. Not part of CacheStats, whose
// counts are reproducible where these are not.
struct PlanTimings {
    double usageScan;     // stamps from the usage buffers and their closure
    double classify;      // requests: validity, the requests' tile chains, staleness, keys
    double sort;          // the requests into service order
    double serve;         // allocation and eviction, victimBuilds included
    double victimBuilds;  // gathering and sorting the victim queues (part of serve)
    double total;         // the whole plan(), the unlink filter included
};

namespace detail {

// Tests set this to compare the AVX-512 paths of the per-frame scans (the usage scan and the victim
// gathers, taken where the CPU has AVX-512) with the portable ones; it is not meant for anything else.
extern bool portableScansForTests;

// Recency order without a linked list. Every touch stamps the object with a value of a 32-bit clock
// above every earlier stamp: the next one for a single touch, clock + 1 + index for the usage scan,
// which then moves the clock past the pool's end. So "least recently used" is "smallest stamp" and
// a touch is one store instead of six scattered list writes. The stamp is also the object's "last
// used" record: beginFrame() notes the clock when a new frame number starts, and an object was
// used this frame exactly when its stamp is above that (frames never go backwards, so stamp order
// and frame-of-last-use order agree).
//
// 32 bits, not 64: the usage scan writes the stamps of about half of each pool every frame, and the
// gathers and builds read them; half the bytes is half that memory traffic. A clock reaches 2^32
// after some 30 000 frames of a 131 072-slot pool, so a plan that might pass it first renumbers
// (renumberIfNeeded): the allocated objects' stamps move down, in the same order.
//
// Victims come from a queue built lazily: when one is needed and the queue holds no current entry,
// the caller gathers its candidates (allocated, evictable, not used this frame) and build() keeps
// the oldest of them (every one below a stamp cut, as many as the next victims need) and sorts
// those by stamp with an LSD radix sort whose top digit is the one the cut was chosen on (O(n):
// two passes over the candidates, one per digit over those kept). Popping
// skips entries that went stale since the build: stamped again (stamp > the build's clock) or freed.
// Why that pops exactly the object a recency list would have at its front is argued at
// CacheManager::nextTileVictim in cache_manager.cpp.
using Stamp = uint32_t;
// Tests lower this (default 2^32 - 1) to make renumbering happen every few plans.
extern Stamp stampCeilingForTests;

class RecencyQueue {
public:
    explicit RecencyQueue(uint32_t capacity);
    void touch(uint32_t i) { stamp_[i] = ++clock_; }
    Stamp stamp(uint32_t i) const { return stamp_[i]; }
    void beginFrame() { frameStart_ = clock_; }
    Stamp frameStart() const { return frameStart_; }
    bool usedThisFrame(uint32_t i) const { return stamp_[i] > frameStart_; }
    // For the usage scans, which write clock + 1 + index and then move the clock past the pool.
    Stamp* stamps() { return stamp_.data(); }
    Stamp clock() const { return clock_; }
    void setClock(Stamp clock) { clock_ = clock; }
    // At the start of a plan that may advance the clock by up to `room`: when that could pass the
    // ceiling, the allocated objects' stamps (link[i] != kNoNode) are moved down so that the oldest
    // is 1, or, if that leaves too little room (an object unused for about 2^32 touches), replaced
    // by their ranks in stamp order; free objects get 0 (they are stamped when allocated), and so
    // do pinned ones (bits in `pinned`, if given: their stamps are never read). The frame's start
    // moves with them, and the queue is emptied. O(capacity), every many thousand plans.
    void renumberIfNeeded(const uint32_t* link, uint64_t room, const uint64_t* pinned = nullptr);

    // The caller writes the indices to queue to candidates() (room for the pool's capacity), then
    // build(count, lo, hi) replaces the queue by the oldest of them in stamp order (stamps are
    // distinct; lo and hi are the smallest and largest of the candidates' stamps, which the
    // caller's gather reads anyway). The buffers trade places and are sized once, at construction,
    // so nothing allocates or clears per build.
    uint32_t* candidates() { return candidates_.data(); }
    void build(size_t count, Stamp lo, Stamp hi);
    // Next entry not stamped since build(), or 0 when there is none; the caller checks that it is
    // still allocated (a freed entry is re-stamped when allocated again, so a stale one never comes
    // back).
    uint32_t popUnstamped();
    // The entry `distance` places behind the head among those filtered (0 past them), for
    // prefetching; popUnstamped() keeps twice the serving loop's prefetch distance filtered.
    uint32_t ahead(size_t distance) const {
        return head_ + distance < filtered_ ? queue_[head_ + distance] : 0;
    }
    void clearQueue() { queueSize_ = head_ = filtered_ = scanned_ = 0; }

private:
    // The stamp digits of both the cut and the sort's passes.
    static constexpr unsigned kDigitBits = 11;
    static constexpr uint32_t kBuckets = 1u << kDigitBits;
    void filterAhead();
    void sortPass(size_t n, unsigned at, uint32_t mask, uint32_t* counts, uint32_t buckets);

    std::vector<Stamp> stamp_;
    Stamp clock_ = 0;
    Stamp frameStart_ = 0;  // clock_ when the current frame number started
    std::vector<uint32_t> queue_, candidates_;  // capacity entries each; the queue is queue_[0, queueSize_)
    size_t queueSize_ = 0;
    // queue_[head_, filtered_) are the entries of queue_[head_, scanned_) that were not stamped when
    // filterAhead() looked at them, moved forward in order; queue_[scanned_, queueSize_) is not
    // looked at yet.
    size_t head_ = 0, filtered_ = 0, scanned_ = 0;
    Stamp builtAt_ = 0;  // clock_ when the queue was built
    // A build keeps (and sorts) only the oldest candidates: victims are taken oldest first, so a
    // frame needs a few thousand of a pool's hundreds of thousands. It keeps twice what the
    // previous build served, never less than minKeep_ (a 64th of the pool, at least 64), so a
    // burst of demand after a quiet spell rebuilds a few times, not many.
    size_t popped_ = 0;   // current entries popped since the build
    bool built_ = false;  // the first build keeps every candidate
    size_t minKeep_;
    std::vector<uint32_t> keys_, keysTmp_;  // the sort's keys (stamps minus the smallest) and scratch
    std::vector<uint32_t> itemsTmp_;
    std::vector<uint32_t> lowCounts_;  // histograms of the digits below the top one (at most two: 32-bit stamps)
};

// A pending request's place in the priority order as one 128-bit integer (CacheManager::sortRequests).
struct RequestKey {
    uint64_t high, low;  // high: the policy's fields (level, distance, parent brick); low: levels ahead << 30 | node << 1 | kind
};
// Sorts keys[0, n) (scratch grows to n if smaller; the two may trade buffers).
void radixSort(std::vector<RequestKey>& keys, std::vector<RequestKey>& scratch, size_t n);

// Free indices 1..capacity-1, handed out lowest first. A bitset (1 = free) with a summary bit per
// word that has any free index, so pop and push are a few word operations instead of a heap's
// log2(capacity) scattered moves, and nothing is allocated after construction.
class FreeIndices {
public:
    explicit FreeIndices(uint32_t capacity);
    // Hands indices out in a fixed pseudo-random order instead of lowest first (from then on, and
    // refills all). Only for measuring what the pool's layout costs (CacheDesc::scatterTiles).
    void scatter(uint32_t seed);
    void push(uint32_t i);
    uint32_t pop();  // !empty()
    void refill(uint32_t except = 0);  // all indices but `except`
    bool empty() const { return count_ == 0; }
    size_t size() const { return count_; }

private:
    uint32_t capacity_;
    uint32_t count_ = 0;
    uint32_t firstSummary_ = 0;          // no summary word below this one has a bit set
    std::vector<uint64_t> words_;        // bit i % 64 of word i / 64: index i is free
    std::vector<uint64_t> summary_;      // bit w % 64 of word w / 64: words_[w] != 0
    std::vector<uint32_t> order_, orderInverse_;  // scatter(): bit i stands for index order_[i]
};

}  // namespace detail

class CacheManager {
public:
    explicit CacheManager(const CacheDesc& desc);

    // Reads one frame's feedback and returns what to do. The reference stays valid (and its vectors
    // keep their capacity) until the next plan(); cancel() does not edit it.
    const Plan& plan(const FrameInput& input);

    // The executor ran out of time before producing this job of the latest plan. Its tile or slot
    // goes back to the free list and the node's mirror back to "none". Throws gv::Error (BadArgument)
    // for a job that is not live (cancelled twice, from an older plan, or after clear()); pinned
    // tiles and slots are never jobs. Links to pinned objects that a producer added to a cancelled
    // tile's nodes in the meantime are dropped with it.
    void cancel(const Subdivision& job);
    void cancel(const BrickLoad& job);
    // A whole batch back in one call (what an executor hands back after a frame's production): the
    // subdivisions, then the loads, each in order, with the checks of the single cancels. The first
    // job that is not live throws gv::Error (BadArgument) naming it; the jobs before it stay
    // cancelled, as if cancelled one by one.
    void cancel(const std::vector<Subdivision>& subdivisions, const std::vector<BrickLoad>& loads);

    // A producer found the node's brick empty or constant after all: its slot is freed. Nothing
    // to unlink on the GPU, the executor writes the constant node word itself. Releasing the root's
    // brick unpins it. A pinned slot (shared, or the node's own from pinSlot) is only unlinked from
    // the node and stays allocated. Throws gv::Error (BadArgument) if the node is not live or has no
    // brick.
    void releaseBrick(NodeId node);

    // Drops everything but the root node and its pinned brick (the viewer's "clear cache" key, c),
    // pinned tiles and slots included: the producer builds its pinned structure again after a clear
    // (if the root shared a pinned slot, that slot stays as the root's own brick).
    // The returned plan only unlinks the root's child; a previous plan must not be executed after.
    Plan clear();

    // Cache invalidation for content that changed (a procedural-scene editor moved something):
    // what is cached below or at a node is stale and must be produced again, while the rest of the
    // tree stays. Same contract as clear(): execute the returned plan, and not a previous one (its
    // jobs may name what was just freed; cancel() of them throws). Freed objects go back to the
    // free lists, so they are reused lowest index first before anything is recycled, and are
    // counted in stats().tilesEvicted / slotsEvicted. Both throw gv::Error (BadArgument) for a node
    // that is not live (out of range, in a free tile, or in tile 0 but not the root).
    //
    // dropChildren frees the node's child tile and its whole subtree, tiles and the bricks their
    // nodes own; the node keeps its own brick. The plan unlinks just `node` (empty if it had no
    // children); rays then stop at the node and ask for its subdivision again. The drop stops at
    // pinned tiles and slots, which stay allocated: nodes in the freed tiles that linked them are
    // unreachable with those tiles, and a node whose child is itself pinned is only unlinked. For
    // the root this leaves what clear() leaves, but for pinned structure.
    Plan dropChildren(NodeId node);
    // dropBrick frees the node's brick slot (the root's too, which unpins it); a pinned slot is only
    // unlinked from the node and stays allocated. The plan unlinks the node's brick (empty if it
    // had none); rays then ask for the brick again and a LoadBrick request for the node is served
    // like a first one.
    Plan dropBrick(NodeId node);

    // Structure a producer builds itself, for node types whose children may be shared by several
    // parents (a DAG) or loop (a Menger tile is its own child): pinned objects are never victims,
    // a subtree drop stops at them, and only clear() frees them (see "Pinned structure" above).
    // They take free objects only, lowest index first, never a recycled one: pin before the
    // requests fill the pools (at start, or after clear()). Nothing is planned for them: the
    // producer writes their node words and bricks itself. Every call throws gv::Error naming the
    // problem: BadArgument for a node that is not live or already has what is asked for, or an
    // object that is not pinned; OutOfMemory when no object is free.
    //
    // pinTile allocates a tile as the child of `parent` (live, without a child), pinned; its nodes'
    // level is the parent's + 1.
    TileId pinTile(NodeId parent);
    // `node` (live, without a child) gets the pinned tile as its child: the tile may already have
    // other parents (sharing) or be node's own tile (a loop).
    void linkTile(NodeId node, TileId pinned);
    // pinSlot allocates a slot owned by `owner` (live, without a brick), never recycled.
    SlotId pinSlot(NodeId owner);
    // `node` (live, without a brick) shares the pinned slot.
    void linkSlot(NodeId node, SlotId pinned);
    // False for tile / slot 0, out-of-range indices and a root brick a LoadBrick loaded (kept, see
    // the model above, but not pinned in this sense); true for a slot pinSlot(kRootNode) gave.
    bool isPinned(TileId tile) const;
    bool isPinned(SlotId slot) const;

    const CacheStats& stats() const { return stats_; }
    const PlanTimings& timings() const { return timings_; }
    // One past the highest tile / slot index allocated so far: usage stamps beyond are never read.
    uint32_t tileEnd() const { return tileEnd_; }
    uint32_t slotEnd() const { return slotEnd_; }
    const CacheDesc& desc() const { return desc_; }
    uint32_t nodesPerTile() const { return nodesPerTile_; }

    // Mirrors, for tests and the viewer. Indices beyond capacity throw gv::Error (BadArgument).
    TileId childTile(NodeId node) const;
    SlotId brickSlot(NodeId node) const;
    NodeId tileParent(TileId tile) const;   // kNoNode for a free tile and for tile 0; first parent of a pinned one
    NodeId slotOwner(SlotId slot) const;    // kNoNode for a free slot and for slot 0; pinSlot's owner of a pinned one
    uint32_t nodeLevel(NodeId node) const;  // throws gv::Error (BadArgument) unless the node is live
    bool isAllocated(TileId tile) const;    // false for tile 0 and out-of-range tiles
    std::vector<TileId> lruTiles() const;   // LRU -> MRU, without pinned tiles
    std::vector<SlotId> lruSlots() const;   // LRU -> MRU, without the root brick and pinned slots

private:
    void checkInput(const FrameInput& input) const;
    void touchFromUsage(const FrameInput& input);
    void touchTile(uint32_t tile);
    void touchTileChain(uint32_t tile);
    void classifyRequests(const FrameInput& input);
    detail::RequestKey requestKey(uint32_t node, uint32_t level, float distance, RequestKind kind, uint32_t levelsAhead,
                                  bool parentHasBrick) const;
    uint32_t levelOfKey(const detail::RequestKey& key) const;
    void sortRequests();
    void serveRequests();
    uint32_t takeFreeTile();
    uint32_t takeFreeSlot();
    uint32_t takeTile();
    uint32_t takeSlot();
    uint32_t nextTileVictim();
    uint32_t nextSlotVictim();
    void evictTile(uint32_t tile);
    void dropSubtree(uint32_t tile);
    void checkLive(NodeId node, const char* function) const;
    void freeSlot(uint32_t slot);
    void dropUnreachableUnlinks();
    void refreshOccupancy();
    bool isLiveNode(uint32_t node) const;
    void checkPinnedTile(TileId tile, const char* function) const;
    void checkPinnedSlot(SlotId slot, const char* function) const;
    bool tilePinned(uint32_t tile) const { return (tilePinnedBits_[tile / 64] >> (tile % 64)) & 1u; }
    bool slotPinned(uint32_t slot) const { return (slotPinnedBits_[slot / 64] >> (slot % 64)) & 1u; }
    bool tileIsAllocated(uint32_t tile) const { return tileParent_[tile] != kNoNode.index; }
    // node / nodesPerTile_ without a division (the divisor is only known at run time, and a 32-bit
    // divide costs as much as a cache miss on the per-frame paths): m = ceil(2^38 / d) is exact for
    // every node < 2^29 (the error term node * (m * d - 2^38) stays below 2^38) and node * m fits
    // 64 bits for d >= 8. Checked exhaustively for every branching.
    uint32_t tileOf(uint32_t node) const { return static_cast<uint32_t>((uint64_t{node} * tileOfMagic_) >> 38); }
    uint32_t levelOf(uint32_t node) const { return tileLevel_[tileOf(node)]; }

    CacheDesc desc_;
    uint32_t nodesPerTile_;
    uint32_t nodeCount_;
    uint64_t tileOfMagic_;
    // Where the policy puts a request key's level and distance fields (requestKey).
    unsigned keyLevelShift_, keyDistanceShift_;

    // Per node (nodeCount_ entries), side by side: a subtree drop reads both for every node of a
    // victim, so one cache line serves both. A link means something only while its bit below is
    // set: unlinking clears the bit alone, so evicting a tile or a brick never writes the parent's
    // or owner's node (megabytes of links, a cache miss each). Read them through childOf / slotOf.
    struct NodeLinks {
        uint32_t child, slot;
    };
    std::vector<NodeLinks> nodes_;
    // One bit per node: it has a child tile (hasChildBits_) or a brick (hasSlotBits_). What
    // classifying and serving a request ask of a node, and what a victim's subtree drop looks for,
    // in a 32nd of the links' bytes. Written only by setChild / setSlot (and cleared by the drop).
    std::vector<uint64_t> hasChildBits_, hasSlotBits_;
    void setChild(uint32_t node, uint32_t tile);  // tile 0 unlinks
    void setSlot(uint32_t node, uint32_t slot);   // slot 0 unlinks
    uint32_t childOf(uint32_t node) const {
        return (hasChildBits_[node / 64] >> (node % 64)) & 1u ? nodes_[node].child : 0;
    }
    uint32_t slotOf(uint32_t node) const {
        return (hasSlotBits_[node / 64] >> (node % 64)) & 1u ? nodes_[node].slot : 0;
    }
    // Per tile: parent node (kNoNode = free), level of its nodes. When it was last used is its stamp
    // in tileRecency_.
    std::vector<uint32_t> tileParent_;
    std::vector<uint32_t> tileLevel_;
    // Per slot: owner node (kNoNode = free); last use in slotRecency_.
    std::vector<uint32_t> slotOwner_;
    // One bit per tile / slot allocated by the latest plan (what cancel() accepts): bits, not a
    // per-object plan number, because serving writes them for every allocation and a bitmap stays
    // in cache where a pool-sized array would cost a miss each.
    std::vector<uint64_t> tileBornBits_, slotBornBits_;
    std::vector<uint32_t> bornTiles_, bornSlots_;  // the objects whose born bits are set
    // One bit per tile / slot from pinTile / pinSlot, and their counts. Bits, read where victims are
    // gathered (the usage scan ORs them into the touched bits below) and where a drop meets a link,
    // so pinning costs the per-frame paths a word operation per 64 objects, no pass of its own.
    std::vector<uint64_t> tilePinnedBits_, slotPinnedBits_;
    uint32_t pinnedTiles_ = 0, pinnedSlots_ = 0;

    // Recency of allocated tiles and slots (the pinned root brick is never a victim and not listed).
    detail::RecencyQueue tileRecency_;
    detail::RecencyQueue slotRecency_;
    detail::FreeIndices freeTiles_;
    detail::FreeIndices freeSlots_;

    // One past the highest tile / slot index ever handed out. Free objects are taken lowest index
    // first, so allocated indices stay compact and the per-frame usage scans stop here instead of
    // at the capacity (a 4 GiB pool has millions of slots, a typical view uses a fraction).
    uint32_t tileEnd_ = 1, slotEnd_ = 1;
    uint32_t frame_ = 0;
    bool sawFrame_ = false;
    bool freeObjectsOnly_ = false;  // the current plan's FrameInput::freeObjectsOnly

    Plan plan_;
    CacheStats stats_{};
    PlanTimings timings_{};
    // Pending requests, in service order: sortKeys_[0, pendingCount_); scratch of the sort.
    std::vector<detail::RequestKey> sortKeys_, sortScratch_;
    size_t pendingCount_ = 0;
    // Scratch of touchFromUsage. One bit per tile / slot, set when it is touched this plan (for
    // tiles also by the closure and the requests' chains) and for every pinned one: a filter that
    // stays in L1 in front of the stamps (set implies used this frame, pinned objects counting as
    // used every frame), and what the victim gathers skip. Only the words below tileEnd_ /
    // slotEnd_ are ever written, and the usage scan rewrites them every plan.
    std::vector<uint64_t> tileTouchedBits_, slotTouchedBits_;
    // Tiles whose closure may still have work (parent tile not known used during the scan), and
    // stamped slots whose owner tile was not used yet; sized to tileEnd_ / slotEnd_, never shrunk.
    std::vector<uint32_t> closureTiles_, orphanSlots_;
    std::vector<uint32_t> dropStack_;
};

}  // namespace gv
