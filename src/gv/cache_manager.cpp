// Index
//   [SECTION] Index lists   : intrusive LRU list and lowest-first free list
//   [SECTION] Construction  : description validation
//   [SECTION] Frame         : plan() and its phases, in the order plan() runs them
//   [SECTION] Allocation    : taking free or least recently used tiles and slots, eviction
//   [SECTION] After the plan: cancel, releaseBrick, clear
//   [SECTION] Queries
#include "gv/cache_manager.hpp"
#include "gv/error.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>

namespace gv {

// [SECTION] Index lists

namespace detail {

IndexLru::IndexLru(uint32_t capacity) : prev_(capacity, kAbsent), next_(capacity, kAbsent) {
    reset();
}

void IndexLru::reset() {
    std::fill(prev_.begin(), prev_.end(), kAbsent);
    std::fill(next_.begin(), next_.end(), kAbsent);
    prev_[0] = 0;
    next_[0] = 0;
}

void IndexLru::pushBack(uint32_t i) {
    assert(i != 0 && !contains(i));
    const uint32_t last = prev_[0];
    prev_[i] = last;
    next_[i] = 0;
    next_[last] = i;
    prev_[0] = i;
}

void IndexLru::remove(uint32_t i) {
    assert(i != 0 && contains(i));
    next_[prev_[i]] = next_[i];
    prev_[next_[i]] = prev_[i];
    prev_[i] = kAbsent;
    next_[i] = kAbsent;
}

void IndexLru::moveToBack(uint32_t i) {
    remove(i);
    pushBack(i);
}

FreeIndices::FreeIndices(uint32_t capacity) : capacity_(capacity) {
    heap_.reserve(capacity);
    refill();
}

void FreeIndices::refill(uint32_t except) {
    // An ascending sequence already is a min-heap.
    heap_.clear();
    for (uint32_t i = 1; i < capacity_; ++i)
        if (i != except) heap_.push_back(i);
}

void FreeIndices::push(uint32_t i) {
    heap_.push_back(i);
    std::push_heap(heap_.begin(), heap_.end(), std::greater<uint32_t>());
}

uint32_t FreeIndices::pop() {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<uint32_t>());
    const uint32_t i = heap_.back();
    heap_.pop_back();
    return i;
}

}  // namespace detail

// [SECTION] Construction

namespace {

const CacheDesc& validated(const CacheDesc& d) {
    // Checked before any pool vector is sized, so a bad description never allocates.
    if (d.branching < 2 || d.branching > 8)
        throw Error(ErrorCode::BadArgument, "CacheDesc::branching = " + std::to_string(d.branching) +
                                    " is out of range: use 2 (octree), 3 or 4; any value in [2, 8] works");
    if (d.tileCapacity < 2)
        throw Error(ErrorCode::BadArgument, "CacheDesc::tileCapacity = " + std::to_string(d.tileCapacity) +
                                    " is too small: it counts the null tile 0, so use at least 2");
    if (d.slotCapacity < 2)
        throw Error(ErrorCode::BadArgument, "CacheDesc::slotCapacity = " + std::to_string(d.slotCapacity) +
                                    " is too small: it counts the null slot 0, so use at least 2");
    const uint64_t perTile = uint64_t{d.branching} * d.branching * d.branching;
    if (uint64_t{d.tileCapacity} * perTile > kMaxNodeCount)
        throw Error(ErrorCode::BadArgument, "CacheDesc::tileCapacity = " + std::to_string(d.tileCapacity) +
                                    " gives " + std::to_string(uint64_t{d.tileCapacity} * perTile) +
                                    " nodes, more than the 2^29 a node word can index: lower tileCapacity to at most " +
                                    std::to_string(kMaxNodeCount / perTile) + " or lower branching");
    switch (d.policy) {
        case PriorityPolicy::CoarseFirst:
        case PriorityPolicy::ParentMissingFirst:
        case PriorityPolicy::NearestFirst: break;
        default:
            throw Error(ErrorCode::BadArgument, "CacheDesc::policy is not a PriorityPolicy value: use CoarseFirst, "
                                        "ParentMissingFirst or NearestFirst");
    }
    return d;
}

}  // namespace

CacheManager::CacheManager(const CacheDesc& desc)
    : desc_(validated(desc)),
      nodesPerTile_(desc.branching * desc.branching * desc.branching),
      nodeCount_(desc.tileCapacity * nodesPerTile_),
      childTile_(nodeCount_, 0),
      nodeSlot_(nodeCount_, 0),
      tileParent_(desc.tileCapacity, kNoNode.index),
      tileLevel_(desc.tileCapacity, 0),
      tileLastUsed_(desc.tileCapacity, 0),
      tileBornPlan_(desc.tileCapacity, 0),
      slotOwner_(desc.slotCapacity, kNoNode.index),
      slotLastUsed_(desc.slotCapacity, 0),
      slotBornPlan_(desc.slotCapacity, 0),
      tileLru_(desc.tileCapacity),
      slotLru_(desc.slotCapacity),
      freeTiles_(desc.tileCapacity),
      freeSlots_(desc.slotCapacity) {
    // The drop stack holds each tile at most once, so its worst case is small next to the node
    // arrays. The plan and request vectors are only cleared, never shrunk: they stop allocating
    // once they reach the largest frame seen (reserving their worst case would cost far more).
    dropStack_.reserve(desc.tileCapacity);
    refreshOccupancy();
}

// [SECTION] Frame

const Plan& CacheManager::plan(const FrameInput& input) {
    checkInput(input);
    frame_ = input.frame;
    sawFrame_ = true;
    ++planSerial_;

    plan_.unlinkChild.clear();
    plan_.unlinkBrick.clear();
    plan_.subdivisions.clear();
    plan_.loads.clear();
    stats_ = CacheStats{};
    stats_.frame = input.frame;
    stats_.requests = static_cast<uint32_t>(input.requestCount);
    stats_.overflowed = input.overflowed;

    touchFromUsage(input);
    classifyRequests(input);
    sortRequests();
    serveRequests();
    dropUnreachableUnlinks();
    refreshOccupancy();
    return plan_;
}

void CacheManager::checkInput(const FrameInput& input) const {
    if (input.requestCount != 0 && input.requests == nullptr)
        throw Error(ErrorCode::BadArgument, "FrameInput::requests is null but requestCount is " +
                                    std::to_string(input.requestCount));
    if (input.tileUsage == nullptr || input.slotUsage == nullptr)
        throw Error(ErrorCode::BadArgument, "FrameInput::tileUsage and slotUsage must point to tileCapacity and "
                                    "slotCapacity stamps (rays write frame numbers there)");
    // Recency is "last frame used"; a frame going backwards would make used objects look old.
    if (sawFrame_ && input.frame < frame_)
        throw Error(ErrorCode::BadArgument, "FrameInput::frame = " + std::to_string(input.frame) +
                                    " is older than the previous frame " + std::to_string(frame_) +
                                    ": frame numbers must not decrease");
}

void CacheManager::touchTile(uint32_t tile) {
    tileLastUsed_[tile] = frame_;
    tileLru_.moveToBack(tile);
}

// Marks a tile and its ancestors used. It may stop at the first ancestor already used this frame:
// that one's chain is complete, or will be when its own stamp is processed.
void CacheManager::touchTileChain(uint32_t tile) {
    while (tile != 0 && tileLastUsed_[tile] != frame_) {
        touchTile(tile);
        tile = tileOf(tileParent_[tile]);
    }
}

void CacheManager::touchFromUsage(const FrameInput& input) {
    const uint32_t pinned = nodeSlot_[kRootNode.index];
    // Stamps first, in index order, so a consistent GPU frame gives exactly the stamped objects at
    // the MRU end in index order; the closure passes below then change nothing. The stamped
    // indices are kept so the closure walks them alone instead of scanning the pools again.
    touchedTiles_.clear();
    touchedSlots_.clear();
    for (uint32_t t = 1; t < tileEnd_; ++t)
        if (input.tileUsage[t] == frame_ && tileIsAllocated(t)) {
            touchTile(t);
            touchedTiles_.push_back(t);
        }
    for (uint32_t s = 1; s < slotEnd_; ++s) {
        if (input.slotUsage[s] == frame_ && slotOwner_[s] != kNoNode.index && s != pinned) {
            slotLastUsed_[s] = frame_;
            slotLru_.moveToBack(s);
            touchedSlots_.push_back(s);
        }
    }
    for (uint32_t t : touchedTiles_) touchTileChain(tileOf(tileParent_[t]));
    for (uint32_t s : touchedSlots_) touchTileChain(tileOf(slotOwner_[s]));
}

bool CacheManager::isLiveNode(uint32_t node) const {
    if (node >= nodeCount_) return false;
    const uint32_t tile = tileOf(node);
    return tile == 0 ? node == kRootNode.index : tileIsAllocated(tile);
}

void CacheManager::classifyRequests(const FrameInput& input) {
    pending_.clear();
    for (size_t i = 0; i < input.requestCount; ++i) {
        const Request& r = input.requests[i];
        const bool knownKind = r.kind == RequestKind::Subdivide || r.kind == RequestKind::LoadBrick;
        // NaN would break the strict weak order of the sort.
        if (!knownKind || std::isnan(r.distance) || !isLiveNode(r.node.index)) {
            ++stats_.invalid;
            continue;
        }
        // A ray reached this node, so its tile chain is in use: this keeps an earlier request of
        // this frame from evicting the node this one is about.
        touchTileChain(tileOf(r.node.index));
        const bool has = r.kind == RequestKind::Subdivide ? childTile_[r.node.index] != 0
                                                          : nodeSlot_[r.node.index] != 0;
        if (has) {
            ++stats_.stale;
            continue;
        }
        const uint32_t tile = tileOf(r.node.index);
        const bool parentHasBrick = tile != 0 && nodeSlot_[tileParent_[tile]] != 0;
        pending_.push_back(PendingRequest{r.node.index, tileLevel_[tile], r.distance, r.kind, parentHasBrick, 0, 0});
    }
}

void CacheManager::sortRequests() {
    // The policy's comparison folded into two integers per request, so the sort compares keys
    // instead of branching on the policy (10 000 requests sort about 3x faster). Same order as a
    // field-by-field comparison: non-negative floats order like their bit patterns (-0 is
    // folded to +0; NaN never gets here, classifyRequests rejects it).
    const PriorityPolicy policy = desc_.policy;
    for (PendingRequest& r : pending_) {
        float d = r.distance == 0.0f ? 0.0f : r.distance;
        uint32_t bits;
        std::memcpy(&bits, &d, sizeof bits);
        const uint32_t ordered = (bits & 0x80000000u) ? ~bits : bits | 0x80000000u;
        const uint64_t level = r.level;
        switch (policy) {
            case PriorityPolicy::ParentMissingFirst:
                r.keyHigh = (uint64_t(r.parentHasBrick ? 1u : 0u) << 63) | (level << 32) | ordered;
                break;
            case PriorityPolicy::CoarseFirst: r.keyHigh = (level << 32) | ordered; break;
            case PriorityPolicy::NearestFirst: r.keyHigh = (uint64_t(ordered) << 32) | level; break;
        }
        r.keyLow = (uint64_t(r.node) << 1) | uint64_t(r.kind);
    }
    std::sort(pending_.begin(), pending_.end(), [](const PendingRequest& a, const PendingRequest& b) {
        return a.keyHigh != b.keyHigh ? a.keyHigh < b.keyHigh : a.keyLow < b.keyLow;
    });
}

void CacheManager::serveRequests() {
    bool starved[2] = {false, false};
    uint32_t served[2] = {0, 0};
    const uint32_t budget[2] = {desc_.maxSubdivisionsPerFrame, desc_.maxLoadsPerFrame};

    for (const PendingRequest& p : pending_) {
        const bool subdivide = p.kind == RequestKind::Subdivide;
        const size_t k = subdivide ? 0 : 1;
        // The request's tile chain was touched, so no eviction of this frame can have freed it.
        assert(isLiveNode(p.node));
        // Stale now but not at frame start: a duplicate of a request served earlier in this loop.
        if (subdivide ? childTile_[p.node] != 0 : nodeSlot_[p.node] != 0) {
            ++stats_.stale;
            continue;
        }
        // Once a kind starved, all its objects were used this frame and stay allocated: used tiles
        // are never evicted, and a used brick's owner tile is used, so no eviction frees one either.
        // Later tries would fail the same way.
        if (starved[k]) {
            ++stats_.starved;
            continue;
        }
        if (budget[k] != 0 && served[k] >= budget[k]) {
            ++stats_.deferred;
            continue;
        }
        if (subdivide) {
            const uint32_t tile = takeTile();
            if (tile == 0) {
                starved[k] = true;
                ++stats_.starved;
                continue;
            }
            tileParent_[tile] = p.node;
            tileLevel_[tile] = p.level + 1;
            tileLastUsed_[tile] = frame_;
            tileBornPlan_[tile] = planSerial_;
            tileLru_.pushBack(tile);
            childTile_[p.node] = tile;
            plan_.subdivisions.push_back(Subdivision{NodeId{p.node}, TileId{tile}, p.level + 1});
            ++stats_.subdivisions;
        } else {
            const uint32_t slot = takeSlot();
            if (slot == 0) {
                starved[k] = true;
                ++stats_.starved;
                continue;
            }
            slotOwner_[slot] = p.node;
            slotLastUsed_[slot] = frame_;
            slotBornPlan_[slot] = planSerial_;
            if (p.node != kRootNode.index) slotLru_.pushBack(slot);  // the root's brick is pinned
            nodeSlot_[p.node] = slot;
            plan_.loads.push_back(BrickLoad{NodeId{p.node}, SlotId{slot}, p.level});
            ++stats_.loads;
        }
        ++served[k];
        ++stats_.served;
    }
}

// An unlinked node can lose its tile to a later eviction of the same plan (then it is unreachable)
// or see that tile reallocated (then its subdivision rewrites every node of it).
void CacheManager::dropUnreachableUnlinks() {
    const auto gone = [this](NodeId n) {
        const uint32_t tile = tileOf(n.index);
        return tile != 0 && (!tileIsAllocated(tile) || tileBornPlan_[tile] == planSerial_);
    };
    plan_.unlinkChild.erase(std::remove_if(plan_.unlinkChild.begin(), plan_.unlinkChild.end(), gone),
                            plan_.unlinkChild.end());
    plan_.unlinkBrick.erase(std::remove_if(plan_.unlinkBrick.begin(), plan_.unlinkBrick.end(), gone),
                            plan_.unlinkBrick.end());
}

void CacheManager::refreshOccupancy() {
    stats_.tilesUsed = desc_.tileCapacity - 1 - static_cast<uint32_t>(freeTiles_.size());
    stats_.slotsUsed = desc_.slotCapacity - 1 - static_cast<uint32_t>(freeSlots_.size());
}

// [SECTION] Allocation

// Returns a tile detached from everything (not free, not in the LRU list), or 0 when starved.
uint32_t CacheManager::takeTile() {
    if (!freeTiles_.empty()) {
        const uint32_t t = freeTiles_.pop();
        tileEnd_ = std::max(tileEnd_, t + 1);
        return t;
    }
    const uint32_t victim = tileLru_.front();
    // The list is ordered by last use, so a used front means everything is used this frame.
    if (victim == 0 || tileLastUsed_[victim] == frame_) return 0;
    evictTile(victim);
    return victim;
}

uint32_t CacheManager::takeSlot() {
    if (!freeSlots_.empty()) {
        const uint32_t s = freeSlots_.pop();
        slotEnd_ = std::max(slotEnd_, s + 1);
        return s;
    }
    const uint32_t victim = slotLru_.front();
    if (victim == 0 || slotLastUsed_[victim] == frame_) return 0;
    const uint32_t owner = slotOwner_[victim];
    nodeSlot_[owner] = 0;
    slotOwner_[victim] = kNoNode.index;
    slotLru_.remove(victim);
    plan_.unlinkBrick.push_back(NodeId{owner});
    ++stats_.slotsEvicted;
    return victim;
}

// Drops the tile's whole subtree: descendants and every brick owned inside go to the free lists;
// the tile itself is left detached for the caller to reuse. Only the subtree root's parent needs an
// unlink, everything below it becomes unreachable with it. O(1) per freed object via the mirrors.
void CacheManager::evictTile(uint32_t victim) {
    const uint32_t parent = tileParent_[victim];
    childTile_[parent] = 0;
    plan_.unlinkChild.push_back(NodeId{parent});

    dropStack_.clear();
    dropStack_.push_back(victim);
    while (!dropStack_.empty()) {
        const uint32_t tile = dropStack_.back();
        dropStack_.pop_back();
        const uint32_t first = tile * nodesPerTile_;
        for (uint32_t n = first; n < first + nodesPerTile_; ++n) {
            if (nodeSlot_[n] != 0) {
                freeSlot(nodeSlot_[n]);
                ++stats_.slotsEvicted;
            }
            if (childTile_[n] != 0) {
                dropStack_.push_back(childTile_[n]);
                childTile_[n] = 0;
            }
        }
        tileParent_[tile] = kNoNode.index;
        tileLru_.remove(tile);
        if (tile != victim) freeTiles_.push(tile);
        ++stats_.tilesEvicted;
    }
}

void CacheManager::freeSlot(uint32_t slot) {
    const uint32_t owner = slotOwner_[slot];
    if (slotLru_.contains(slot)) slotLru_.remove(slot);  // the pinned root brick is not listed
    nodeSlot_[owner] = 0;
    slotOwner_[slot] = kNoNode.index;
    freeSlots_.push(slot);
}

// [SECTION] After the plan

void CacheManager::cancel(const Subdivision& job) {
    const uint32_t tile = job.tile.index;
    const uint32_t parent = job.parent.index;
    const bool live = tile != 0 && tile < desc_.tileCapacity && parent < nodeCount_ &&
                      tileParent_[tile] == parent && childTile_[parent] == tile &&
                      tileBornPlan_[tile] == planSerial_ && tileLevel_[tile] == job.level;
    if (!live)
        throw Error(ErrorCode::BadArgument, "CacheManager::cancel(Subdivision{parent " + std::to_string(parent) +
                                    ", tile " + std::to_string(tile) +
                                    "}): not a live job of the latest plan (cancelled twice, from an older "
                                    "plan, or after clear())");
    // Nodes of a tile made by this plan cannot have been asked for yet, so it has nothing below.
    childTile_[parent] = 0;
    tileParent_[tile] = kNoNode.index;
    tileLru_.remove(tile);
    freeTiles_.push(tile);
    ++stats_.cancelled;
    refreshOccupancy();
}

void CacheManager::cancel(const BrickLoad& job) {
    const uint32_t slot = job.slot.index;
    const uint32_t node = job.node.index;
    const bool live = slot != 0 && slot < desc_.slotCapacity && node < nodeCount_ && slotOwner_[slot] == node &&
                      nodeSlot_[node] == slot && slotBornPlan_[slot] == planSerial_;
    if (!live)
        throw Error(ErrorCode::BadArgument, "CacheManager::cancel(BrickLoad{node " + std::to_string(node) + ", slot " +
                                    std::to_string(slot) +
                                    "}): not a live job of the latest plan (cancelled twice, from an older "
                                    "plan, or after clear())");
    freeSlot(slot);
    ++stats_.cancelled;
    refreshOccupancy();
}

void CacheManager::releaseBrick(NodeId node) {
    if (!isLiveNode(node.index))
        throw Error(ErrorCode::BadArgument, "CacheManager::releaseBrick: node " + std::to_string(node.index) +
                                    " is not in an allocated tile");
    const uint32_t slot = nodeSlot_[node.index];
    if (slot == 0)
        throw Error(ErrorCode::BadArgument, "CacheManager::releaseBrick: node " + std::to_string(node.index) +
                                    " has no brick to release");
    freeSlot(slot);
    ++stats_.released;
    refreshOccupancy();
}

Plan CacheManager::clear() {
    Plan out;
    if (childTile_[kRootNode.index] != 0) out.unlinkChild.push_back(kRootNode);

    const uint32_t rootSlot = nodeSlot_[kRootNode.index];
    std::fill(childTile_.begin(), childTile_.end(), 0u);
    std::fill(nodeSlot_.begin(), nodeSlot_.end(), 0u);
    std::fill(tileParent_.begin(), tileParent_.end(), kNoNode.index);
    std::fill(slotOwner_.begin(), slotOwner_.end(), kNoNode.index);
    tileLru_.reset();
    slotLru_.reset();
    freeTiles_.refill();
    freeSlots_.refill();
    if (rootSlot != 0) {
        nodeSlot_[kRootNode.index] = rootSlot;
        slotOwner_[rootSlot] = kRootNode.index;
        freeSlots_.refill(rootSlot);
    }
    refreshOccupancy();
    return out;
}

// [SECTION] Queries

namespace {

void checkIndex(uint32_t index, uint32_t count, const char* what) {
    if (index >= count)
        throw Error(ErrorCode::BadArgument, std::string(what) + " " + std::to_string(index) + " is out of range (capacity " +
                                std::to_string(count) + ")");
}

}  // namespace

TileId CacheManager::childTile(NodeId node) const {
    checkIndex(node.index, nodeCount_, "node");
    return TileId{childTile_[node.index]};
}

SlotId CacheManager::brickSlot(NodeId node) const {
    checkIndex(node.index, nodeCount_, "node");
    return SlotId{nodeSlot_[node.index]};
}

NodeId CacheManager::tileParent(TileId tile) const {
    checkIndex(tile.index, desc_.tileCapacity, "tile");
    return NodeId{tileParent_[tile.index]};
}

NodeId CacheManager::slotOwner(SlotId slot) const {
    checkIndex(slot.index, desc_.slotCapacity, "slot");
    return NodeId{slotOwner_[slot.index]};
}

uint32_t CacheManager::nodeLevel(NodeId node) const {
    if (!isLiveNode(node.index))
        throw Error(ErrorCode::BadArgument, "CacheManager::nodeLevel: node " + std::to_string(node.index) +
                                    " is not in an allocated tile");
    return levelOf(node.index);
}

bool CacheManager::isAllocated(TileId tile) const {
    return tile.index != 0 && tile.index < desc_.tileCapacity && tileIsAllocated(tile.index);
}

std::vector<TileId> CacheManager::lruTiles() const {
    std::vector<TileId> out;
    for (uint32_t t = tileLru_.front(); t != 0; t = tileLru_.next(t)) out.push_back(TileId{t});
    return out;
}

std::vector<SlotId> CacheManager::lruSlots() const {
    std::vector<SlotId> out;
    for (uint32_t s = slotLru_.front(); s != 0; s = slotLru_.next(s)) out.push_back(SlotId{s});
    return out;
}

}  // namespace gv
