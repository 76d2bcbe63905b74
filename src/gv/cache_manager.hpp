// CPU cache manager of GigaVoxels-GL (ARCHITECTURE.md §2 and §4).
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
//   resort, so it is never recycled and is not in the slot LRU list.
//
// Rules that make eviction safe
//   * "Used this frame" = stamp == frame in the GPU's usage buffers, plus everything this plan
//     allocates. The manager closes that set upward: a used tile makes its whole ancestor chain
//     used, a used slot makes its owner's tile chain used, and a request for node X (a ray reached
//     X) makes X's tile chain used. Rays already stamp that way; the closure only guards against a
//     driver or test that does not, because with it an unused tile can never have a used object
//     below it, so dropping its subtree can never recycle anything used this frame.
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
};

// Which requests are served first when budgets or capacity cannot serve them all (seed §11.1.2.2).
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
};

// One frame of GPU feedback, read through the mapped request and usage buffers. Pointers are
// borrowed for the duration of plan() only.
struct FrameInput {
    uint32_t frame;             // must not decrease; an equal frame is a quality-mode re-plan
    const Request* requests;    // may be null when requestCount == 0
    size_t requestCount;
    uint32_t overflowed;        // requests the GPU dropped because its buffer was full
    const uint32_t* tileUsage;  // tileCapacity entries, entry == frame if rays touched the tile
    const uint32_t* slotUsage;  // slotCapacity entries, entry == frame if rays touched the slot
};

struct Subdivision {
    NodeId parent;
    TileId tile;
    uint32_t level;  // of the new tile's nodes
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
// occupancy afterwards). Every request lands in exactly one bucket:
// requests == served + starved + deferred + invalid + stale.
struct CacheStats {
    uint32_t frame;
    uint32_t requests;      // all requests given, valid or not
    uint32_t served;        // subdivisions + loads planned (cancellations not subtracted)
    uint32_t subdivisions;
    uint32_t loads;
    uint32_t starved;       // no free object and the LRU one was used this frame: cache too small
    uint32_t deferred;      // cut by a per-frame budget; rays will ask again
    uint32_t overflowed;    // copied from FrameInput
    uint32_t invalid;       // node out of range or not in an allocated tile, unknown kind, NaN
    uint32_t stale;         // node already has the child / brick asked for (incl. duplicates)
    uint32_t cancelled;     // jobs of this plan withdrawn through cancel()
    uint32_t released;      // bricks given back through releaseBrick() since this plan
    uint32_t tilesEvicted;  // every tile freed by recycling, subtree descendants included
    uint32_t slotsEvicted;  // every slot freed by recycling or by a subtree drop
    uint32_t tilesUsed;     // occupancy: allocated tiles (tile 0 not counted)
    uint32_t slotsUsed;     // occupancy: allocated slots (the pinned root brick counted)
};

namespace detail {

// Intrusive doubly linked list over indices 1..capacity-1 with index 0 as the sentinel: tile 0 and
// slot 0 are never cached objects, so the sentinel costs nothing. Front = least recently used.
class IndexLru {
public:
    explicit IndexLru(uint32_t capacity);
    void pushBack(uint32_t i);
    void remove(uint32_t i);
    void moveToBack(uint32_t i);
    void reset();
    uint32_t front() const { return next_[0]; }  // 0 when empty
    uint32_t next(uint32_t i) const { return next_[i]; }
    bool contains(uint32_t i) const { return next_[i] != kAbsent; }

private:
    static constexpr uint32_t kAbsent = 0xFFFFFFFFu;
    std::vector<uint32_t> prev_, next_;
};

// Free indices 1..capacity-1, handed out lowest first (a min-heap over a reserved vector, so no
// allocation after construction).
class FreeIndices {
public:
    explicit FreeIndices(uint32_t capacity);
    void push(uint32_t i);
    uint32_t pop();
    void refill(uint32_t except = 0);  // all indices but `except`
    bool empty() const { return heap_.empty(); }
    size_t size() const { return heap_.size(); }

private:
    uint32_t capacity_;
    std::vector<uint32_t> heap_;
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
    // for a job that is not live (cancelled twice, from an older plan, or after clear()).
    void cancel(const Subdivision& job);
    void cancel(const BrickLoad& job);

    // A producer found the node's brick empty or constant after all: its slot is freed. Nothing
    // to unlink on the GPU, the executor writes the constant node word itself. Releasing the root's
    // brick unpins it. Throws gv::Error (BadArgument) if the node is not live or has no brick.
    void releaseBrick(NodeId node);

    // Drops everything but the root node and its pinned brick (the seed's "clear cache" key).
    // The returned plan only unlinks the root's child; a previous plan must not be executed after.
    Plan clear();

    const CacheStats& stats() const { return stats_; }
    // One past the highest tile / slot index allocated so far: usage stamps beyond are never read.
    uint32_t tileEnd() const { return tileEnd_; }
    uint32_t slotEnd() const { return slotEnd_; }
    const CacheDesc& desc() const { return desc_; }
    uint32_t nodesPerTile() const { return nodesPerTile_; }

    // Mirrors, for tests and the viewer. Indices beyond capacity throw gv::Error (BadArgument).
    TileId childTile(NodeId node) const;
    SlotId brickSlot(NodeId node) const;
    NodeId tileParent(TileId tile) const;   // kNoNode for a free tile and for tile 0
    NodeId slotOwner(SlotId slot) const;    // kNoNode for a free slot and for slot 0
    uint32_t nodeLevel(NodeId node) const;  // throws gv::Error (BadArgument) unless the node is live
    bool isAllocated(TileId tile) const;    // false for tile 0 and out-of-range tiles
    std::vector<TileId> lruTiles() const;   // LRU -> MRU
    std::vector<SlotId> lruSlots() const;   // LRU -> MRU, without the pinned root brick

private:
    struct PendingRequest {
        uint32_t node;
        uint32_t level;
        float distance;
        RequestKind kind;
        bool parentHasBrick;
        uint64_t keyHigh, keyLow;  // the policy's order as two integers (see sortRequests)
    };

    void checkInput(const FrameInput& input) const;
    void touchFromUsage(const FrameInput& input);
    void touchTile(uint32_t tile);
    void touchTileChain(uint32_t tile);
    void classifyRequests(const FrameInput& input);
    void sortRequests();
    void serveRequests();
    uint32_t takeTile();
    uint32_t takeSlot();
    void evictTile(uint32_t tile);
    void freeSlot(uint32_t slot);
    void dropUnreachableUnlinks();
    void refreshOccupancy();
    bool isLiveNode(uint32_t node) const;
    bool tileIsAllocated(uint32_t tile) const { return tileParent_[tile] != kNoNode.index; }
    uint32_t tileOf(uint32_t node) const { return node / nodesPerTile_; }
    uint32_t levelOf(uint32_t node) const { return tileLevel_[tileOf(node)]; }

    CacheDesc desc_;
    uint32_t nodesPerTile_;
    uint32_t nodeCount_;

    // Per node (nodeCount_ entries): 0 = none.
    std::vector<uint32_t> childTile_;
    std::vector<uint32_t> nodeSlot_;
    // Per tile: parent node (kNoNode = free), level of its nodes, last frame used, plan that made it.
    std::vector<uint32_t> tileParent_;
    std::vector<uint32_t> tileLevel_;
    std::vector<uint32_t> tileLastUsed_;
    std::vector<uint32_t> tileBornPlan_;
    // Per slot: owner node (kNoNode = free), last frame used, plan that made it.
    std::vector<uint32_t> slotOwner_;
    std::vector<uint32_t> slotLastUsed_;
    std::vector<uint32_t> slotBornPlan_;

    detail::IndexLru tileLru_;
    detail::IndexLru slotLru_;
    detail::FreeIndices freeTiles_;
    detail::FreeIndices freeSlots_;

    // One past the highest tile / slot index ever handed out. Free objects are taken lowest index
    // first, so allocated indices stay compact and the per-frame usage scans stop here instead of
    // at the capacity (a 4 GiB pool has millions of slots, a typical view uses a fraction).
    uint32_t tileEnd_ = 1, slotEnd_ = 1;
    uint32_t frame_ = 0;
    bool sawFrame_ = false;
    // Counts plan() calls; a frame number can repeat (quality mode), a plan cannot.
    uint32_t planSerial_ = 0;

    Plan plan_;
    CacheStats stats_{};
    std::vector<PendingRequest> pending_;
    std::vector<uint32_t> touchedTiles_, touchedSlots_;  // this frame's stamped objects (scratch)
    std::vector<uint32_t> dropStack_;
};

}  // namespace gv
