// Index
//   [SECTION] Index lists   : recency stamps with a lazily sorted victim queue, lowest-first free list
//   [SECTION] Construction  : description validation
//   [SECTION] Frame         : plan() and its phases, in the order plan() runs them
//   [SECTION] Allocation    : taking free or least recently used tiles and slots, eviction
//   [SECTION] After the plan: cancel, releaseBrick, clear, dropChildren, dropBrick, pinned structure
//   [SECTION] Queries
#include "gv/cache_manager.hpp"
#include "gv/clock.hpp"
#include "gv/error.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define GV_CACHE_SSE2 1
#endif
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
// GCC 12 warns inside its own AVX-512 headers (their _mm512_undefined_* values) wherever they are
// inlined; the warning points into the header, so it is silenced there.
#if defined(__clang__)
#include <immintrin.h>
#else
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif
#define GV_CACHE_AVX512 1
#endif

namespace gv {

namespace {

// A hint for the random reads of the per-frame paths (requests, victims): the pools are megabytes,
// so each object's first touch would otherwise be a cache miss in sequence. A macro, not a
// function: GCC can judge a helper or lambda whose only effect is a prefetch to be pure and delete
// its calls (it did, silently, for the request prefetch of classifyRequests).
#if defined(__GNUC__) || defined(__clang__)
#define GV_PREFETCH(p) __builtin_prefetch(p)
#else
#define GV_PREFETCH(p) ((void)(p))
#endif

inline bool testBit(const std::vector<uint64_t>& words, uint32_t i) { return (words[i / 64] >> (i % 64)) & 1u; }
inline void setBit(std::vector<uint64_t>& words, uint32_t i) { words[i / 64] |= uint64_t{1} << (i % 64); }
inline void clearBit(std::vector<uint64_t>& words, uint32_t i) { words[i / 64] &= ~(uint64_t{1} << (i % 64)); }
inline void assignBit(std::vector<uint64_t>& words, uint32_t i, bool on) {
    words[i / 64] = (words[i / 64] & ~(uint64_t{1} << (i % 64))) | (uint64_t{on} << (i % 64));
}

inline unsigned countTrailingZeros(uint64_t x) {  // x != 0
#if defined(__GNUC__) || defined(__clang__)
    return static_cast<unsigned>(__builtin_ctzll(x));
#else
    unsigned n = 0;
    while (!(x & 1u)) {
        x >>= 1;
        ++n;
    }
    return n;
#endif
}

// The bits of word w that lie in [first, end) (a tile's nodes in the per-node bitsets).
inline uint64_t rangeBits(uint32_t w, uint32_t first, uint32_t end) {
    uint64_t range = ~uint64_t{0};
    if (w == first / 64) range <<= first % 64;
    if ((w + 1) * 64 > end) range &= ~uint64_t{0} >> ((w + 1) * 64 - end);
    return range;
}

// The bits of [first, first + count) when they lie in one word (count in [1, 64]): a tile's nodes
// always do for branching 2 and 4, which is where these helpers spend their time.
inline bool inOneWord(uint32_t first, uint32_t count) { return first / 64 == (first + count - 1) / 64; }
inline uint64_t oneWordBits(uint32_t first, uint32_t count) { return (~uint64_t{0} >> (64 - count)) << (first % 64); }

// Calls f(i) for every set bit i in [first, first + count), in order, and clears those bits.
template <class F>
inline void takeSetBits(uint64_t* words, uint32_t first, uint32_t count, F&& f) {
    if (inOneWord(first, count)) {
        const uint32_t w = first / 64;
        const uint64_t range = oneWordBits(first, count);
        uint64_t bits = words[w] & range;
        words[w] &= ~range;
        for (; bits != 0; bits &= bits - 1) f(w * 64 + static_cast<uint32_t>(countTrailingZeros(bits)));
        return;
    }
    const uint32_t end = first + count;
    for (uint32_t w = first / 64; w * 64 < end; ++w) {
        const uint64_t range = rangeBits(w, first, end);
        uint64_t bits = words[w] & range;
        words[w] &= ~range;
        for (; bits != 0; bits &= bits - 1) f(w * 64 + static_cast<uint32_t>(countTrailingZeros(bits)));
    }
}

// Whether any bit in [first, first + count) is set in a or b.
inline bool anySetBit(const uint64_t* a, const uint64_t* b, uint32_t first, uint32_t count) {
    if (inOneWord(first, count)) return ((a[first / 64] | b[first / 64]) & oneWordBits(first, count)) != 0;
    const uint32_t end = first + count;
    for (uint32_t w = first / 64; w * 64 < end; ++w)
        if ((a[w] | b[w]) & rangeBits(w, first, end)) return true;
    return false;
}

// How far ahead the serving loop prefetches requests and victims.
constexpr size_t kPrefetchAhead = 16;

// Bit j: usage[j] == frame and link[j] != kNoNode (an allocated tile or slot stamped this frame),
// for j < count <= 64. Index 0 is never allocated (its link is always kNoNode), so it needs no
// special case.
inline uint64_t stampedMask(const uint32_t* usage, const uint32_t* link, uint32_t frame, uint32_t count) {
#if defined(GV_CACHE_SSE2)
    if (count == 64) {
        const __m128i f = _mm_set1_epi32(static_cast<int>(frame)), none = _mm_set1_epi32(-1);
        uint64_t bits = 0;
        for (unsigned j = 0; j < 64; j += 4) {
            const __m128i u = _mm_loadu_si128(reinterpret_cast<const __m128i*>(usage + j));
            const __m128i l = _mm_loadu_si128(reinterpret_cast<const __m128i*>(link + j));
            const __m128i m = _mm_andnot_si128(_mm_cmpeq_epi32(l, none), _mm_cmpeq_epi32(u, f));
            bits |= uint64_t(static_cast<uint32_t>(_mm_movemask_ps(_mm_castsi128_ps(m)))) << j;
        }
        return bits;
    }
#endif
    uint64_t bits = 0;
    for (uint32_t j = 0; j < count; ++j)
        bits |= uint64_t((usage[j] == frame) & (link[j] != kNoNode.index)) << j;
    return bits;
}

// Bit j: index 64 * word + j is in [1, end), not `skip`, and its bit in `touched` is clear.
inline uint64_t idleBits(const uint64_t* touched, uint32_t word, uint32_t end, uint32_t skip) {
    uint64_t idle = ~touched[word];
    if (word == 0) idle &= ~uint64_t{1};  // index 0 is the null tile / slot
    if (skip / 64 == word) idle &= ~(uint64_t{1} << (skip % 64));
    const uint32_t rest = end - word * 64;
    if (rest < 64) idle &= (uint64_t{1} << rest) - 1;
    return idle;
}

// The victim queue's candidates: indices i in [1, end) whose bit in `touched` is clear, with
// link[i] != kNoNode (allocated), i != skip and stamp[i] <= frameStart (not used this frame), in
// index order, written to `out`, with the smallest and largest of their stamps. Written either way
// and counted only when kept (whether a gathered object is evictable is a coin toss for a branch
// predictor).
struct Gathered {
    size_t count;
    detail::Stamp lo, hi;  // lo > hi when count == 0
};
Gathered gatherIdle(const uint64_t* touched, uint32_t end, const uint32_t* link, const detail::Stamp* stamp,
                    detail::Stamp frameStart, uint32_t skip, uint32_t* out) {
    size_t n = 0;
    detail::Stamp lo = ~detail::Stamp{0}, hi = 0;
    for (uint32_t word = 0; word * 64 < end; ++word) {
        uint64_t idle = idleBits(touched, word, end, skip);
        for (; idle != 0; idle &= idle - 1) {
            const uint32_t i = word * 64 + static_cast<uint32_t>(countTrailingZeros(idle));
            const detail::Stamp st = stamp[i];
            const bool keep = (link[i] != kNoNode.index) & (st <= frameStart);
            out[n] = i;
            n += keep;
            lo = std::min(lo, keep ? st : lo);
            hi = std::max(hi, keep ? st : hi);
        }
    }
    return {n, lo, hi};
}

#if defined(GV_CACHE_AVX512)
// The usage scan of one pool 16 objects at a time, where the CPU has AVX-512 (see touchFromUsage).
// The mask of 16 objects stamped this frame and allocated (below end).
__attribute__((target("avx512f"))) inline __mmask16 stampedWide(const uint32_t* usage, const uint32_t* link,
                                                                 uint32_t end, uint32_t at, __m512i frame,
                                                                 __m512i& links) {
    // Lanes past the pool's end are never read.
    const __mmask16 valid = at >= end ? 0 : end - at >= 16 ? 0xFFFF : static_cast<__mmask16>((1u << (end - at)) - 1);
    links = _mm512_maskz_loadu_epi32(valid, link + at);
    const __mmask16 stamped = _mm512_mask_cmpeq_epi32_mask(valid, _mm512_maskz_loadu_epi32(valid, usage + at), frame);
    return _mm512_mask_cmpneq_epi32_mask(stamped, links, _mm512_set1_epi32(-1));
}

// The tiles' masks alone, bits[w] for every word (pinned tiles set, see scanUsageWide), so that
// the tile pass of scanUsageWide lists exactly the tiles whose parent tile is not stamped (with
// bits still to come it would list many more, each an extra closure call).
__attribute__((target("avx512f"))) void maskWordsWide(const uint32_t* usage, const uint32_t* link, uint32_t end,
                                                      uint32_t frame, const uint64_t* pinned, uint64_t* bits) {
    const __m512i f = _mm512_set1_epi32(static_cast<int>(frame));
    for (uint32_t word = 0; word * 64 < end; ++word) {
        uint64_t b = 0;
        __m512i links;
        for (unsigned g = 0; g < 4; ++g) b |= uint64_t(stampedWide(usage, link, end, word * 64 + g * 16, f, links)) << (16 * g);
        bits[word] = b | pinned[word];
    }
}

// One pass over a pool's usage and links. Per word of 64 objects: the objects stamped this frame
// and allocated (below end, neither `skip` nor pinned) each get the stamp first + i and are
// appended to `list`, in index order, when the tile their link names (link >> shift) has its bit in
// `tileBits` clear (gathered: the bits stay in L1); bits[word] = those objects and the pinned ones
// (pinned objects count as touched, unstamped and unlisted). For the tile pass tileBits is bits
// itself, computed beforehand by maskWordsWide. Returns the list's count.
__attribute__((target("avx512f"))) size_t scanUsageWide(const uint32_t* usage, const uint32_t* link, uint32_t end,
                                                         uint32_t frame, uint32_t skip, const uint64_t* pinned,
                                                         detail::Stamp first, detail::Stamp* stamp, uint64_t* bits,
                                                         const uint64_t* tileBits, unsigned shift, uint32_t* list) {
    const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m512i f = _mm512_set1_epi32(static_cast<int>(frame));
    const __m512i one = _mm512_set1_epi32(1), low5 = _mm512_set1_epi32(31);
    const __m128i sh = _mm_cvtsi32_si128(static_cast<int>(shift));
    const __m512i firstWide = _mm512_set1_epi32(static_cast<int>(first));
    size_t n = 0;
    for (uint32_t word = 0; word * 64 < end; ++word) {
        __m512i links[4];
        uint64_t b = 0;
        for (unsigned g = 0; g < 4; ++g)
            b |= uint64_t(stampedWide(usage, link, end, word * 64 + g * 16, f, links[g])) << (16 * g);
        if (skip / 64 == word) b &= ~(uint64_t{1} << (skip % 64));
        b &= ~pinned[word];
        bits[word] = b | pinned[word];
        if (b == 0) continue;
        for (unsigned g = 0; g < 4; ++g) {
            const __mmask16 m = static_cast<__mmask16>(b >> (16 * g));
            if (m == 0) continue;
            const uint32_t at = word * 64 + g * 16;
            const __m512i index = _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(at)), iota);
            _mm512_mask_storeu_epi32(stamp + at, m, _mm512_add_epi32(firstWide, index));
            // Lanes outside m may hold kNoNode: the masked gather never reads for them.
            const __m512i tile = _mm512_srl_epi32(links[g], sh);
            const __m512i words = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), m, _mm512_srli_epi32(tile, 5),
                                                              tileBits, 4);
            const __mmask16 clear = _mm512_mask_testn_epi32_mask(m, _mm512_srlv_epi32(words, _mm512_and_si512(tile, low5)), one);
            _mm512_mask_compressstoreu_epi32(list + n, clear, index);
            n += static_cast<size_t>(__builtin_popcount(clear));
        }
    }
    return n;
}

// gatherIdle 16 objects at a time: masked compares instead of the per-object checks, and a
// compressed store of the kept indices.
__attribute__((target("avx512f"))) Gathered gatherIdleWide(const uint64_t* touched, uint32_t end, const uint32_t* link,
                                                            const detail::Stamp* stamp, detail::Stamp frameStart, uint32_t skip,
                                                            uint32_t* out) {
    const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m512i none = _mm512_set1_epi32(-1);
    const __m512i start = _mm512_set1_epi32(static_cast<int>(frameStart));
    __m512i lo = _mm512_set1_epi32(-1), hi = _mm512_setzero_si512();
    size_t n = 0;
    for (uint32_t word = 0; word * 64 < end; ++word) {
        uint64_t idle = idleBits(touched, word, end, skip);
        for (unsigned g = 0; idle != 0 && g < 4; ++g) {
            __mmask16 m = static_cast<__mmask16>(idle >> (16 * g));
            if (m == 0) continue;
            const uint32_t at = word * 64 + g * 16;
            // Masked loads: lanes past the pool's end are never read.
            m = _mm512_mask_cmpneq_epi32_mask(m, _mm512_maskz_loadu_epi32(m, link + at), none);
            const __m512i stamps = _mm512_maskz_loadu_epi32(m, stamp + at);
            const __mmask16 keep = _mm512_mask_cmple_epu32_mask(m, stamps, start);
            lo = _mm512_mask_min_epu32(lo, keep, lo, stamps);
            hi = _mm512_mask_max_epu32(hi, keep, hi, stamps);
            _mm512_mask_compressstoreu_epi32(out + n, keep, _mm512_add_epi32(_mm512_set1_epi32(static_cast<int>(at)), iota));
            n += static_cast<size_t>(__builtin_popcount(keep));
        }
    }
    // Reduced through memory: GCC 12's reduce intrinsics read undefined lanes (-Wuninitialized).
    alignas(64) detail::Stamp los[16], his[16];
    _mm512_store_si512(los, lo);
    _mm512_store_si512(his, hi);
    return {n, *std::min_element(los, los + 16), *std::max_element(his, his + 16)};
}

bool cpuHasAvx512() {
    static const bool has = __builtin_cpu_supports("avx512f");
    return has;
}
#endif

}  // namespace

// [SECTION] Index lists

namespace detail {

bool portableScansForTests = false;
Stamp stampCeilingForTests = ~Stamp{0};

void RecencyQueue::renumberIfNeeded(const uint32_t* link, uint64_t room, const uint64_t* pinned) {
    if (uint64_t{clock_} + room <= stampCeilingForTests) return;
    const uint32_t capacity = static_cast<uint32_t>(stamp_.size());
    clearQueue();  // its next build reads the new stamps
    // Pinned objects are never victims and their stamps are never read: they count as free here,
    // so one pinned long ago does not hold the oldest stamp down (which would force the ranks).
    const auto stamped = [link, pinned](uint32_t i) {
        return link[i] != kNoNode.index && !(pinned != nullptr && ((pinned[i / 64] >> (i % 64)) & 1u));
    };
    // Usually shifting every allocated stamp down by the oldest one's makes room: two passes,
    // order kept (0.2 ms for 131 072 slots on the development machine).
    Stamp oldest = clock_;
    for (uint32_t i = 1; i < capacity; ++i) oldest = std::min(oldest, stamped(i) ? stamp_[i] : oldest);
    const Stamp base = oldest - 1;  // the oldest becomes 1; free objects 0
    if (uint64_t{clock_ - base} + room <= stampCeilingForTests) {
        for (uint32_t i = 0; i < capacity; ++i) stamp_[i] = stamped(i) ? stamp_[i] - base : 0;
        clock_ -= base;
        frameStart_ = frameStart_ > base ? frameStart_ - base : 0;  // below the oldest: all used
        return;
    }
    // An object kept unused for about 2^32 touches: the allocated objects get their ranks, by an
    // LSD radix sort, 11 bits a pass (stamps are distinct). A few ms for 131 072 slots.
    size_t n = 0;
    for (uint32_t i = 1; i < capacity; ++i) {
        candidates_[n] = i;
        keys_[n] = stamp_[i];
        n += stamped(i);
    }
    uint32_t count[kBuckets];
    for (unsigned shift = 0; shift < 32; shift += kDigitBits) {
        std::fill(count, count + kBuckets, 0u);
        for (size_t i = 0; i < n; ++i) ++count[(keys_[i] >> shift) & (kBuckets - 1)];
        sortPass(n, shift, kBuckets - 1, count, kBuckets);
    }
    Stamp frameStart = 0;
    for (uint32_t i = 0; i < capacity; ++i) stamp_[i] = 0;
    for (size_t r = 0; r < n; ++r) {
        stamp_[candidates_[r]] = static_cast<Stamp>(r + 1);
        frameStart += keys_[r] <= frameStart_;  // not used this frame: keeps its place below the start
    }
    clock_ = static_cast<Stamp>(n);
    frameStart_ = frameStart;
}

RecencyQueue::RecencyQueue(uint32_t capacity)
    : stamp_(capacity, 0), queue_(capacity), candidates_(capacity), minKeep_(std::max<size_t>(64, capacity / 64)),
      keys_(capacity), keysTmp_(capacity), itemsTmp_(capacity), lowCounts_((8 * sizeof(Stamp) / kDigitBits) * kBuckets) {}

// One stable counting pass of an LSD radix sort over keys_ and candidates_[0, n), on the digit
// (key >> at) & mask; counts holds that digit's histogram (`buckets` entries). The sorted pairs land
// in the scratch buffers, which then trade places with keys_ and candidates_.
void RecencyQueue::sortPass(size_t n, unsigned at, uint32_t mask, uint32_t* counts, uint32_t buckets) {
    uint32_t sum = 0;
    for (uint32_t b = 0; b < buckets; ++b) sum += std::exchange(counts[b], sum);
    const uint32_t* const keys = keys_.data();
    const uint32_t* const items = candidates_.data();
    uint32_t* const keysTo = keysTmp_.data();
    uint32_t* const itemsTo = itemsTmp_.data();
    for (size_t i = 0; i < n; ++i) {
        const uint32_t to = counts[(keys[i] >> at) & mask]++;
        keysTo[to] = keys[i];
        itemsTo[to] = items[i];
    }
    keys_.swap(keysTmp_);
    candidates_.swap(itemsTmp_);
}

void RecencyQueue::build(size_t count, Stamp lo, Stamp hi) {
    // What the previous build served sets how much this one keeps: twice as much, so a steady
    // demand costs one build per run dry, and a burst that drains a build within its frame doubles
    // it. The first build keeps every candidate.
    const size_t target = built_ ? std::max(minKeep_, 2 * popped_) : count;
    builtAt_ = clock_;
    built_ = true;
    popped_ = 0;
    head_ = filtered_ = scanned_ = queueSize_ = 0;
    if (count == 0) return;
    const Stamp* const stamp = stamp_.data();
    // Keys are stamps minus the smallest; the top digit is a key's bits from `shift` on, fewer than
    // kBuckets values. The cut keeps every key up to the end of the first top digit whose running
    // count reaches the target: the oldest candidates, at least `target` of them. Why a queue of
    // the oldest alone pops the same victims as one of them all is argued at
    // CacheManager::nextTileVictim: every candidate left out has a stamp above every one kept.
    unsigned shift = 0;
    while (((hi - lo) >> shift) >= kBuckets) ++shift;
    uint32_t top[kBuckets] = {};
    {
        const uint32_t* const items = candidates_.data();
        for (size_t i = 0; i < count; ++i) ++top[(stamp[items[i]] - lo) >> shift];
    }
    uint32_t lastTop = 0;
    for (size_t sum = top[0]; sum < target && lastTop + 1 < kBuckets; sum += top[++lastTop]) {}
    const uint64_t cutKey = ((uint64_t{lastTop} + 1) << shift) - 1;
    // LSD passes over the kept keys: the digits below the top one (none when the stamps span fewer
    // than kBuckets), then the top digit, whose histogram the cut counted (every candidate with a
    // top digit up to lastTop was kept). The usual single low digit is counted while keeping.
    const unsigned lowDigits = (shift + kDigitBits - 1) / kDigitBits;
    const unsigned lowWidth = lowDigits == 0 ? 0 : (shift + lowDigits - 1) / lowDigits;
    const uint64_t lowMask = (uint64_t{1} << lowWidth) - 1;
    uint32_t* const lowCounts = lowCounts_.data();
    std::fill(lowCounts, lowCounts + size_t{lowDigits} * kBuckets, 0u);
    size_t kept = 0;
    {
        uint32_t* const items = candidates_.data();
        uint32_t* const keys = keys_.data();
        const bool countLow = lowDigits == 1;
        for (size_t i = 0; i < count; ++i) {
            const uint32_t entry = items[i];
            const uint32_t key = stamp[entry] - lo;
            const bool keep = key <= cutKey;
            items[kept] = entry;  // written either way: kept or not is a coin toss
            keys[kept] = key;
            kept += keep;
            lowCounts[key & lowMask] += keep & countLow;
        }
        if (lowDigits > 1)
            for (size_t i = 0; i < kept; ++i)
                for (unsigned d = 0; d < lowDigits; ++d) ++lowCounts[d * kBuckets + ((keys[i] >> (d * lowWidth)) & lowMask)];
    }
    for (unsigned d = 0; d <= lowDigits; ++d) {
        const bool isTop = d == lowDigits;
        const uint32_t buckets = isTop ? lastTop + 1 : uint32_t{1} << lowWidth;
        if (buckets == 1) continue;  // one value of this digit: the pass would change nothing
        sortPass(kept, isTop ? shift : d * lowWidth, static_cast<uint32_t>(isTop ? kBuckets - 1 : lowMask),
                 isTop ? top : lowCounts + d * kBuckets, buckets);
    }
    queue_.swap(candidates_);
    queueSize_ = kept;
}

// About half of a queue goes stale between builds, in no order a branch predictor could follow, so
// popping entry by entry would mispredict on every other one. This moves the next chunk's current
// entries forward without a branch, reading its stamps side by side instead of one at a time.
void RecencyQueue::filterAhead() {
    constexpr size_t kChunk = 64;
    const size_t end = std::min(queueSize_, scanned_ + kChunk);
    const Stamp builtAt = builtAt_;
    uint32_t* const q = queue_.data();
    const Stamp* const stamp = stamp_.data();
    size_t out = filtered_;
    for (size_t i = scanned_; i < end; ++i) {
        if (i + kChunk < queueSize_) GV_PREFETCH(&stamp[q[i + kChunk]]);
        const uint32_t entry = q[i];
        q[out] = entry;
        out += stamp[entry] <= builtAt;
    }
    filtered_ = out;
    scanned_ = end;
}

uint32_t RecencyQueue::popUnstamped() {
    for (;;) {
        // Filtered far enough ahead that the callers' prefetches (ahead()) name current entries.
        while (filtered_ - head_ <= 2 * kPrefetchAhead && scanned_ < queueSize_) filterAhead();
        if (head_ == filtered_) return 0;
        // Filtered current, but an entry freed and allocated again since then was stamped.
        const uint32_t i = queue_[head_++];
        if (stamp_[i] <= builtAt_) {
            ++popped_;
            return i;
        }
    }
}

FreeIndices::FreeIndices(uint32_t capacity)
    : capacity_(capacity), words_((capacity + 63) / 64, 0), summary_((words_.size() + 63) / 64, 0) {
    refill();
}

void FreeIndices::refill(uint32_t except) {
    std::fill(words_.begin(), words_.end(), 0);
    std::fill(summary_.begin(), summary_.end(), 0);
    count_ = 0;
    firstSummary_ = 0;
    for (uint32_t i = 1; i < capacity_; ++i)
        if (i != except) push(i);  // external indices: push() maps them
    firstSummary_ = 0;
}

void FreeIndices::scatter(uint32_t seed) {
    order_.resize(capacity_);
    orderInverse_.resize(capacity_);
    for (uint32_t i = 0; i < capacity_; ++i) order_[i] = i;
    uint32_t state = seed | 1u;
    for (uint32_t i = capacity_ - 1; i > 1; --i) {  // Fisher-Yates over 1..capacity-1: 0 stays put
        state ^= state << 13, state ^= state >> 17, state ^= state << 5;
        std::swap(order_[i], order_[1 + state % i]);
    }
    for (uint32_t i = 0; i < capacity_; ++i) orderInverse_[order_[i]] = i;
    refill();
}

void FreeIndices::push(uint32_t index) {
    const uint32_t i = orderInverse_.empty() ? index : orderInverse_[index];
    const uint32_t w = i / 64;
    assert((words_[w] >> (i % 64) & 1u) == 0 && "index pushed twice");
    words_[w] |= uint64_t{1} << (i % 64);
    summary_[w / 64] |= uint64_t{1} << (w % 64);
    firstSummary_ = std::min(firstSummary_, w / 64);
    ++count_;
}

uint32_t FreeIndices::pop() {
    assert(count_ != 0);
    while (summary_[firstSummary_] == 0) ++firstSummary_;
    const uint32_t w = firstSummary_ * 64 + countTrailingZeros(summary_[firstSummary_]);
    const uint32_t i = w * 64 + countTrailingZeros(words_[w]);
    words_[w] &= words_[w] - 1;  // clears the lowest bit: i
    if (words_[w] == 0) summary_[firstSummary_] &= summary_[firstSummary_] - 1;  // w was its lowest bit
    --count_;
    return order_.empty() ? i : order_[i];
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
    // Stamps are 32-bit and a plan may advance them by twice the pool (RecencyQueue).
    if (d.slotCapacity > (1u << 30))
        throw Error(ErrorCode::BadArgument, "CacheDesc::slotCapacity = " + std::to_string(d.slotCapacity) +
                                    " is too large: use at most 2^30 (1073741824) slots");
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
      tileOfMagic_(((uint64_t{1} << 38) + nodesPerTile_ - 1) / nodesPerTile_),
      keyLevelShift_(desc.policy == PriorityPolicy::NearestFirst ? 0 : 32),
      keyDistanceShift_(desc.policy == PriorityPolicy::NearestFirst ? 32 : 0),
      nodes_(nodeCount_, NodeLinks{0, 0}),
      tileParent_(desc.tileCapacity, kNoNode.index),
      tileLevel_(desc.tileCapacity, 0),
      slotOwner_(desc.slotCapacity, kNoNode.index),
      tileRecency_(desc.tileCapacity),
      slotRecency_(desc.slotCapacity),
      freeTiles_(desc.tileCapacity),
      freeSlots_(desc.slotCapacity) {
    if (desc.scatterTiles) freeTiles_.scatter(0x9E3779B9u);
    // The drop stack holds each tile at most once, so its worst case is small next to the node
    // arrays. The plan and request vectors are only cleared, never shrunk: they stop allocating
    // once they reach the largest frame seen (reserving their worst case would cost far more).
    dropStack_.reserve(desc.tileCapacity);
    hasChildBits_.assign((nodeCount_ + 63) / 64, 0);
    hasSlotBits_.assign((nodeCount_ + 63) / 64, 0);
    tileTouchedBits_.assign((desc.tileCapacity + 63) / 64, 0);
    tileBornBits_.assign((desc.tileCapacity + 63) / 64, 0);
    slotBornBits_.assign((desc.slotCapacity + 63) / 64, 0);
    slotTouchedBits_.assign((desc.slotCapacity + 63) / 64, 0);
    tilePinnedBits_.assign((desc.tileCapacity + 63) / 64, 0);
    slotPinnedBits_.assign((desc.slotCapacity + 63) / 64, 0);
    refreshOccupancy();
}

// [SECTION] Frame

const Plan& CacheManager::plan(const FrameInput& input) {
    checkInput(input);
    const double start = nowMs();
    // A plan advances a clock by at most twice its pool: the usage scan by the pool's end, then
    // each object at most one touch (CacheManager::nextTileVictim says why).
    tileRecency_.renumberIfNeeded(tileParent_.data(), 2 * uint64_t{desc_.tileCapacity} + 2, tilePinnedBits_.data());
    slotRecency_.renumberIfNeeded(slotOwner_.data(), 2 * uint64_t{desc_.slotCapacity} + 2, slotPinnedBits_.data());
    // A predicted re-plan (same frame, free objects only) keeps the frame's earlier allocations
    // cancellable: their jobs may still be executed after it (Volume::produce defers bricks).
    const bool keepsBorn = sawFrame_ && input.frame == frame_ && input.freeObjectsOnly;
    if (!sawFrame_ || input.frame != frame_) {
        // Stamps above these clocks are "used this frame"; a re-plan of the same frame keeps them.
        tileRecency_.beginFrame();
        slotRecency_.beginFrame();
    }
    frame_ = input.frame;
    sawFrame_ = true;

    // Only this plan's allocations are "born in the latest plan" (cancel() checks it), and those of
    // the plans of this frame it is a predicted re-plan of (keepsBorn).
    if (!keepsBorn) {
        for (const uint32_t t : bornTiles_) clearBit(tileBornBits_, t);
        for (const uint32_t b : bornSlots_) clearBit(slotBornBits_, b);
        bornTiles_.clear();
        bornSlots_.clear();
    }
    plan_.unlinkChild.clear();
    plan_.unlinkBrick.clear();
    plan_.subdivisions.clear();
    plan_.loads.clear();
    stats_ = CacheStats{};
    stats_.frame = input.frame;
    stats_.requests = static_cast<uint32_t>(input.requestCount);
    stats_.overflowed = input.overflowed;

    timings_ = PlanTimings{};
    freeObjectsOnly_ = input.freeObjectsOnly;
    if (input.tileUsage) touchFromUsage(input);  // null: a re-plan of the same frame (checkInput)
    const double scanned = nowMs();
    classifyRequests(input);
    const double classified = nowMs();
    sortRequests();
    const double sorted = nowMs();
    serveRequests();
    const double served = nowMs();
    dropUnreachableUnlinks();
    refreshOccupancy();
    timings_.usageScan = scanned - start;
    timings_.classify = classified - scanned;
    timings_.sort = sorted - classified;
    timings_.serve = served - sorted;
    timings_.total = nowMs() - start;
    return plan_;
}

void CacheManager::checkInput(const FrameInput& input) const {
    if (input.requestCount != 0 && input.requests == nullptr)
        throw Error(ErrorCode::BadArgument, "FrameInput::requests is null but requestCount is " +
                                    std::to_string(input.requestCount));
    const bool replan = sawFrame_ && input.frame == frame_;
    if ((input.tileUsage == nullptr) != (input.slotUsage == nullptr) || (input.tileUsage == nullptr && !replan))
        throw Error(ErrorCode::BadArgument, "FrameInput::tileUsage and slotUsage must point to tileCapacity and "
                                    "slotCapacity stamps (rays write frame numbers there); only a re-plan of the "
                                    "same frame may leave both null");
    // Recency is "last frame used"; a frame going backwards would make used objects look old.
    if (sawFrame_ && input.frame < frame_)
        throw Error(ErrorCode::BadArgument, "FrameInput::frame = " + std::to_string(input.frame) +
                                    " is older than the previous frame " + std::to_string(frame_) +
                                    ": frame numbers must not decrease");
}

void CacheManager::touchTile(uint32_t tile) {
    tileRecency_.touch(tile);
    tileTouchedBits_[tile / 64] |= uint64_t{1} << (tile % 64);
}

// Marks a tile and its ancestors used. It may stop at the first ancestor already used this frame:
// that one's chain is complete, or will be when its own stamp is processed.
void CacheManager::touchTileChain(uint32_t tile) {
    while (tile != 0 && !((tileTouchedBits_[tile / 64] >> (tile % 64)) & 1u) && !tileRecency_.usedThisFrame(tile)) {
        touchTile(tile);
        tile = tileOf(tileParent_[tile]);
    }
}

void CacheManager::touchFromUsage(const FrameInput& input) {
    const uint32_t rootBrick = slotOf(kRootNode.index);
    const uint32_t frame = frame_;
    // Stamps first, in index order, so a consistent GPU frame gives exactly the stamped objects at
    // the MRU end in index order; the closure passes below then change nothing. A stamped object
    // gets the clock + 1 + its index, and the clock then moves past the pool's end: stamps only
    // need to be distinct and ordered, and no running counter chains one store to the next.
    if (closureTiles_.size() < tileEnd_) closureTiles_.resize(tileEnd_);
    if (orphanSlots_.size() < slotEnd_) orphanSlots_.resize(slotEnd_);
    const detail::Stamp firstTile = tileRecency_.clock() + 1, firstSlot = slotRecency_.clock() + 1;
    tileRecency_.setClock(firstTile + tileEnd_);
    slotRecency_.setClock(firstSlot + slotEnd_);
    // The owner or parent tile by a shift when N^3 is a power of two (branching 2 and 4).
    const bool powerOfTwo = (nodesPerTile_ & (nodesPerTile_ - 1)) == 0;
    unsigned shift = 0;
    while ((1u << shift) < nodesPerTile_) ++shift;
    uint64_t* const tileBits = tileTouchedBits_.data();
    uint64_t* const slotBits = slotTouchedBits_.data();
    const uint32_t* const parents = tileParent_.data();
    const uint32_t* const owners = slotOwner_.data();
    detail::Stamp* const tileStamp = tileRecency_.stamps();
    detail::Stamp* const slotStamp = slotRecency_.stamps();
    // Pinned tiles and slots count as touched every plan: the victim gathers skip them, and the
    // closure stops at a pinned tile (touchTileChain stops at touched tiles, and pinned ones are
    // never listed for a closure of their own). Their stamps are neither written nor read.
    const uint64_t* const tilePinned = tilePinnedBits_.data();
    const uint64_t* const slotPinned = slotPinnedBits_.data();
    uint32_t* const closureList = closureTiles_.data();
    uint32_t* const orphanList = orphanSlots_.data();
    size_t closures = 0, orphans = 0;
    // Slots whose owner tile is not used yet: the tiles are final by then but for the slots' own
    // closure, so the check reads one bit (in L1), and walking those after the stamps touches the
    // same tiles in the same order as walking them all. (Slot stamps come from their own clock,
    // so the slot pass may run after the tile closure.)
    const auto closeTiles = [&] {
        // Skipping tiles whose parent is already used skips only calls that would return at once,
        // so the closure touches the same tiles in the same order as walking every stamped tile.
        for (size_t i = 0; i < closures; ++i) touchTileChain(tileOf(tileParent_[closureList[i]]));
    };
#if defined(GV_CACHE_AVX512)
    if (powerOfTwo && cpuHasAvx512() && !detail::portableScansForTests) {
        // 16 objects at a time (scanUsageWide); the tile pass reads its own final bits.
        maskWordsWide(input.tileUsage, parents, tileEnd_, frame, tilePinned, tileBits);
        closures = scanUsageWide(input.tileUsage, parents, tileEnd_, frame, 0, tilePinned, firstTile, tileStamp, tileBits,
                                 tileBits, shift, closureList);
        closeTiles();
        // The root brick is never stamped (0, the null slot, is never allocated anyway).
        orphans = scanUsageWide(input.slotUsage, owners, slotEnd_, frame, rootBrick, slotPinned, firstSlot, slotStamp,
                                slotBits, tileBits, shift, orphanList);
        for (size_t i = 0; i < orphans; ++i) touchTileChain(tileOf(slotOwner_[orphanList[i]]));
        return;
    }
#endif
    // Portable: one pass, 64 objects at a time. The stamped-and-allocated mask of a word is
    // computed without a branch (about half of a view's objects are stamped, in no order a branch
    // predictor could follow), and only its set bits are visited, in index order.
    const uint64_t magic = tileOfMagic_;  // local: a stamp store could otherwise alias the member
    const auto tileOfNode = [magic](uint32_t node) { return static_cast<uint32_t>((uint64_t{node} * magic) >> 38); };
    const uint32_t tileWords = (tileEnd_ + 63) / 64;
    std::fill(tileBits, tileBits + tileWords, uint64_t{0});
    for (uint32_t word = 0; word < tileWords; ++word) {
        const uint32_t base = word * 64;
        uint64_t bits = stampedMask(input.tileUsage + base, parents + base, frame, std::min(64u, tileEnd_ - base)) &
                        ~tilePinned[word];
        tileBits[word] = bits | tilePinned[word];
        for (; bits != 0; bits &= bits - 1) {
            const uint32_t t = base + countTrailingZeros(bits);
            tileStamp[t] = firstTile + t;
            // Bits of this word and the ones before are final for the scan, later ones still 0:
            // this keeps a superset of the tiles whose parent tile is not used.
            const uint32_t up = tileOfNode(parents[t]);
            closureList[closures] = t;
            closures += ((tileBits[up / 64] >> (up % 64)) & 1u) ^ 1u;
        }
    }
    closeTiles();
    const uint32_t slotWords = (slotEnd_ + 63) / 64;
    // The per-slot work is the hot loop of the scan; orphans are rare enough for a branch.
    const auto scanSlots = [&](auto ownerTile) {
        for (uint32_t word = 0; word < slotWords; ++word) {
            const uint32_t base = word * 64;
            uint64_t bits = stampedMask(input.slotUsage + base, owners + base, frame, std::min(64u, slotEnd_ - base));
            if (rootBrick / 64 == word) bits &= ~(uint64_t{1} << (rootBrick % 64));  // never stamped (0: no-op)
            bits &= ~slotPinned[word];
            slotBits[word] = bits | slotPinned[word];
            for (; bits != 0; bits &= bits - 1) {
                const uint32_t s = base + countTrailingZeros(bits);
                slotStamp[s] = firstSlot + s;
                const uint32_t tile = ownerTile(owners[s]);
                if (!((tileBits[tile / 64] >> (tile % 64)) & 1u)) orphanList[orphans++] = s;
            }
        }
    };
    if (powerOfTwo) scanSlots([shift](uint32_t node) { return node >> shift; });
    else scanSlots(tileOfNode);
    for (size_t i = 0; i < orphans; ++i) touchTileChain(tileOf(slotOwner_[orphanList[i]]));
}

bool CacheManager::isLiveNode(uint32_t node) const {
    if (node >= nodeCount_) return false;
    const uint32_t tile = tileOf(node);
    return tile == 0 ? node == kRootNode.index : tileIsAllocated(tile);
}

void CacheManager::classifyRequests(const FrameInput& input) {
    // Never shrunk, so a frame's keys are written over the last one's instead of zeroed first.
    if (sortKeys_.size() < input.requestCount) sortKeys_.resize(input.requestCount);
    size_t count = 0;
    // Only ParentMissingFirst orders by the parent's brick.
    const bool parentMatters = desc_.policy == PriorityPolicy::ParentMissingFirst;
    // Requests name nodes all over the pools: prefetch the tile records each one reads,
    // 2 * kPrefetchAhead requests ahead. Whether a node has a child or a brick, its own and its
    // parent's, is read from the link bits, which stay in cache.
    const size_t requestCount = input.requestCount;
    for (size_t i = 0; i < requestCount; ++i) {
        if (i + 2 * kPrefetchAhead < requestCount) {
            if (const uint32_t node = input.requests[i + 2 * kPrefetchAhead].node.index; node < nodeCount_) {
                const uint32_t tile = tileOf(node);
                GV_PREFETCH(&tileParent_[tile]);
                GV_PREFETCH(&tileLevel_[tile]);
            }
        }
        const Request& r = input.requests[i];
        const bool knownKind = r.kind == RequestKind::Subdivide || r.kind == RequestKind::LoadBrick;
        // NaN would break the strict weak order of the sort.
        if (!knownKind || std::isnan(r.distance) || !isLiveNode(r.node.index)) {
            ++stats_.invalid;
            continue;
        }
        // A ray reached this node, so its tile chain is in use: this keeps an earlier request of
        // this frame from evicting the node this one is about.
        const uint32_t node = r.node.index;
        const uint32_t tile = tileOf(node);
        if (!testBit(tileTouchedBits_, tile)) touchTileChain(tile);  // usually touched by the scan already
        // Stale or not is a coin toss for the branch predictor, so the request is written either
        // way and only counted as pending when its node lacks what it asks for.
        const bool has = testBit(r.kind == RequestKind::Subdivide ? hasChildBits_ : hasSlotBits_, node);
        stats_.stale += has;
        const bool parentHasBrick = parentMatters && tile != 0 && testBit(hasSlotBits_, tileParent_[tile]);
        sortKeys_[count] = requestKey(node, tileLevel_[tile], r.distance, r.kind, r.levelsAhead, parentHasBrick);
        count += !has;
    }
    pendingCount_ = count;
}

namespace detail {

// LSD radix sort of request keys on (high, low): about 6x faster than std::sort on 10 000
// requests. Only the bits that differ between keys get passes, in digits of up to 12 bits (as
// many as pay for their histogram at this n), and the low word's passes are skipped when the keys
// already come in node order (a GPU that deduplicates requests by sorting them hands them over
// that way). Stable, so equal keys keep classification order (they are equal requests anyway).
void radixSort(std::vector<RequestKey>& keys, std::vector<RequestKey>& scratch, size_t n) {
    if (n < 2) return;
    uint64_t varyHigh = 0, varyLow = 0;
    bool lowSorted = true;
    for (size_t i = 1; i < n; ++i) {
        varyHigh |= keys[i].high ^ keys[0].high;
        varyLow |= keys[i].low ^ keys[0].low;
        lowSorted &= keys[i - 1].low <= keys[i].low;
    }
    if (lowSorted) varyLow = 0;
    constexpr unsigned kMaxDigitBits = 12;
    struct Pass {
        bool high;
        unsigned shift, bits;
    };
    Pass passes[2 * 8];  // at most 8 digits a word
    unsigned passCount = 0;
    for (const bool high : {false, true}) {  // least significant word first
        const uint64_t vary = high ? varyHigh : varyLow;
        if (vary == 0) continue;
        const unsigned lo = countTrailingZeros(vary), span = 64 - lo - static_cast<unsigned>(__builtin_clzll(vary));
        // Fewest passes of a digit small enough that its histogram costs less than the keys do,
        // and never narrower than a byte.
        unsigned digits = (span + kMaxDigitBits - 1) / kMaxDigitBits;
        while (digits < (span + 7) / 8 && (uint64_t{1} << ((span + digits - 1) / digits)) > 2 * n) ++digits;
        const unsigned width = (span + digits - 1) / digits;
        for (unsigned at = 0; at < span; at += width) passes[passCount++] = {high, lo + at, std::min(width, span - at)};
    }
    if (scratch.size() < n) scratch.resize(n);
    uint32_t count[1u << kMaxDigitBits];
    for (unsigned p = 0; p < passCount; ++p) {
        const unsigned sh = passes[p].shift;
        const uint64_t mask = (uint64_t{1} << passes[p].bits) - 1;
        const uint32_t buckets = uint32_t{1} << passes[p].bits;
        const RequestKey* const from = keys.data();
        RequestKey* const to = scratch.data();
        std::fill(count, count + buckets, 0u);
        uint32_t sum = 0;
        if (passes[p].high) {
            for (size_t i = 0; i < n; ++i) ++count[(from[i].high >> sh) & mask];
            for (uint32_t b = 0; b < buckets; ++b) sum += std::exchange(count[b], sum);
            for (size_t i = 0; i < n; ++i) to[count[(from[i].high >> sh) & mask]++] = from[i];
        } else {
            for (size_t i = 0; i < n; ++i) ++count[(from[i].low >> sh) & mask];
            for (uint32_t b = 0; b < buckets; ++b) sum += std::exchange(count[b], sum);
            for (size_t i = 0; i < n; ++i) to[count[(from[i].low >> sh) & mask]++] = from[i];
        }
        keys.swap(scratch);
    }
}

}  // namespace detail

// The policy's comparison folded into one 128-bit integer per request, so the sort compares keys
// instead of branching on the policy, and serving reads nothing else. Same order as a
// field-by-field comparison: floats order like their bit patterns once mapped to unsigned (-0 is
// folded to +0; NaN never gets here, classifyRequests rejects it).
detail::RequestKey CacheManager::requestKey(uint32_t node, uint32_t level, float distance, RequestKind kind,
                                            uint32_t levelsAhead, bool parentHasBrick) const {
    const float d = distance == 0.0f ? 0.0f : distance;
    uint32_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    const uint32_t ordered = (bits & 0x80000000u) ? ~bits : bits | 0x80000000u;
    // The policy's layout (CacheManager constructor): ParentMissingFirst puts "the parent has a
    // brick" in bit 63 (classifyRequests passes false for the other policies), then level, then
    // distance; CoarseFirst level, then distance; NearestFirst distance, then level. Levels stay
    // far below 2^31, so bit 63 is free in the other two.
    const uint64_t high = (uint64_t{parentHasBrick} << 63) | (uint64_t{level} << keyLevelShift_) |
                          (uint64_t{ordered} << keyDistanceShift_);
    // Levels ahead (0..3) in bits 30-31, above the node (< 2^29, kMaxNodeCount) and the kind:
    // carried to the Subdivision, and the sort's digits stay within 32 bits of the low word.
    return detail::RequestKey{high, (uint64_t{std::min(levelsAhead, 3u)} << 30) | (uint64_t{node} << 1) |
                                        static_cast<uint32_t>(kind)};
}

uint32_t CacheManager::levelOfKey(const detail::RequestKey& key) const {
    return static_cast<uint32_t>(key.high >> keyLevelShift_) & 0x7FFFFFFFu;
}

void CacheManager::sortRequests() { detail::radixSort(sortKeys_, sortScratch_, pendingCount_); }

void CacheManager::serveRequests() {
    bool starved[2] = {false, false};
    uint32_t served[2] = {0, 0};
    const uint32_t budget[2] = {desc_.maxSubdivisionsPerFrame, desc_.maxLoadsPerFrame};

    const size_t count = pendingCount_;
    for (size_t i = 0; i < count; ++i) {
        if (i + kPrefetchAhead < count) {
            const uint64_t low = sortKeys_[i + kPrefetchAhead].low;
            const uint32_t node = static_cast<uint32_t>(low >> 1) & (uint32_t(kMaxNodeCount) - 1);
            GV_PREFETCH(low & 1u ? &nodes_[node].slot : &nodes_[node].child);
        }
        const detail::RequestKey& key = sortKeys_[i];
        const uint32_t node = static_cast<uint32_t>(key.low >> 1) & (uint32_t(kMaxNodeCount) - 1), level = levelOfKey(key);
        const uint32_t levelsAhead = static_cast<uint32_t>(key.low >> 30) & 3u;
        const bool subdivide = (key.low & 1u) == static_cast<uint32_t>(RequestKind::Subdivide);
        const size_t k = subdivide ? 0 : 1;
        // The request's tile chain was touched, so no eviction of this frame can have freed it.
        assert(isLiveNode(node));
        // Stale now but not at frame start: a duplicate of a request served earlier in this loop.
        if (testBit(subdivide ? hasChildBits_ : hasSlotBits_, node)) {
            ++stats_.stale;
            continue;
        }
        // Once a kind starved, all its objects were used this frame and stay allocated: used tiles
        // are never evicted, and a used brick's owner tile is used, so no eviction frees one either.
        // Later tries would fail the same way.
        if (starved[k]) {
            ++stats_.starved;
            ++(subdivide ? stats_.starvedSubdivisions : stats_.starvedLoads);
            continue;
        }
        if (budget[k] != 0 && served[k] >= budget[k]) {
            ++stats_.deferred;
            continue;
        }
        if (subdivide) {
            const uint32_t tile = freeObjectsOnly_ ? takeFreeTile() : takeTile();
            if (tile == 0 && freeObjectsOnly_) {
                ++stats_.deferred;
                continue;
            }
            if (tile == 0) {
                starved[k] = true;
                ++stats_.starved;
                ++stats_.starvedSubdivisions;
                continue;
            }
            tileParent_[tile] = node;
            tileLevel_[tile] = level + 1;
            setBit(tileBornBits_, tile);
            bornTiles_.push_back(tile);
            tileRecency_.touch(tile);
            setChild(node, tile);
            plan_.subdivisions.push_back(Subdivision{NodeId{node}, TileId{tile}, level + 1, levelsAhead});
            ++stats_.subdivisions;
        } else {
            const uint32_t slot = freeObjectsOnly_ ? takeFreeSlot() : takeSlot();
            if (slot == 0 && freeObjectsOnly_) {
                ++stats_.deferred;
                continue;
            }
            if (slot == 0) {
                starved[k] = true;
                ++stats_.starved;
                ++stats_.starvedLoads;
                continue;
            }
            slotOwner_[slot] = node;
            setBit(slotBornBits_, slot);
            bornSlots_.push_back(slot);
            slotRecency_.touch(slot);  // the root's brick too: harmless, its slot is never a candidate
            setSlot(node, slot);
            plan_.loads.push_back(BrickLoad{NodeId{node}, SlotId{slot}, level});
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
        return tile != 0 && (!tileIsAllocated(tile) || testBit(tileBornBits_, tile));
    };
    plan_.unlinkChild.erase(std::remove_if(plan_.unlinkChild.begin(), plan_.unlinkChild.end(), gone),
                            plan_.unlinkChild.end());
    plan_.unlinkBrick.erase(std::remove_if(plan_.unlinkBrick.begin(), plan_.unlinkBrick.end(), gone),
                            plan_.unlinkBrick.end());
}

void CacheManager::refreshOccupancy() {
    stats_.tilesUsed = desc_.tileCapacity - 1 - static_cast<uint32_t>(freeTiles_.size());
    stats_.slotsUsed = desc_.slotCapacity - 1 - static_cast<uint32_t>(freeSlots_.size());
    stats_.tilesPinned = pinnedTiles_;
    stats_.slotsPinned = pinnedSlots_;
}

// [SECTION] Allocation

void CacheManager::setChild(uint32_t node, uint32_t tile) {
    if (tile != 0) nodes_[node].child = tile;
    assignBit(hasChildBits_, node, tile != 0);
}

void CacheManager::setSlot(uint32_t node, uint32_t slot) {
    if (slot != 0) nodes_[node].slot = slot;
    assignBit(hasSlotBits_, node, slot != 0);
}

// A free tile detached from everything, or 0 when none is free (FrameInput::freeObjectsOnly).
uint32_t CacheManager::takeFreeTile() {
    if (freeTiles_.empty()) return 0;
    const uint32_t t = freeTiles_.pop();
    tileEnd_ = std::max(tileEnd_, t + 1);
    return t;
}

uint32_t CacheManager::takeFreeSlot() {
    if (freeSlots_.empty()) return 0;
    const uint32_t s = freeSlots_.pop();
    slotEnd_ = std::max(slotEnd_, s + 1);
    return s;
}

// Returns a tile detached from everything (not free, not allocated), or 0 when starved.
uint32_t CacheManager::takeTile() {
    if (const uint32_t t = takeFreeTile()) return t;
    const uint32_t victim = nextTileVictim();
    if (victim == 0) return 0;
    evictTile(victim);
    return victim;
}

uint32_t CacheManager::takeSlot() {
    if (const uint32_t s = takeFreeSlot()) return s;
    const uint32_t victim = nextSlotVictim();
    if (victim == 0) return 0;
    const uint32_t owner = slotOwner_[victim];
    setSlot(owner, 0);
    slotOwner_[victim] = kNoNode.index;
    plan_.unlinkBrick.push_back(NodeId{owner});
    ++stats_.slotsEvicted;
    return victim;
}

namespace {

// One pool's victim candidates into its queue's buffer, with their stamps' range (see gatherIdle).
Gathered gatherCandidates(const uint64_t* touched, uint32_t end, const uint32_t* link, detail::RecencyQueue& queue,
                          uint32_t skip) {
#if defined(GV_CACHE_AVX512)
    if (cpuHasAvx512() && !detail::portableScansForTests)
        return gatherIdleWide(touched, end, link, queue.stamps(), queue.frameStart(), skip, queue.candidates());
#endif
    return gatherIdle(touched, end, link, queue.stamps(), queue.frameStart(), skip, queue.candidates());
}

}  // namespace

// The least recently used allocated tile if it was not used this frame, else 0 (starved). This is
// exactly the front of the recency list the manager used to keep (moved to the back on every
// touch and allocation, removed when freed), so victims, and with them every plan, are unchanged:
//   * Stamps. Every list move happened where a tile is now stamped above every earlier stamp, so
//     the list order is the stamp order and its front is the allocated tile with the smallest
//     stamp. Frames never decrease, so every tile not used this frame has a smaller stamp than
//     every tile used this frame, and ties of the old "last used" frame keep the exact touch order
//     (stamped tiles in index order, then the closure, then the requests' chains, then this plan's
//     allocations in service order).
//   * The queue. Built at clock B from the oldest of the tiles allocated and not used in the frame
//     of the build (every one with a stamp up to a cut C, RecencyQueue::keepOldest), sorted by
//     stamp. An entry becomes stale when its tile is stamped again (stamp > B) or freed; a freed
//     tile is stamped when allocated again, so stale is for good, and entries behind the head are
//     all stale (popped victims are freed or reused). Let x be the allocated tile with the
//     smallest stamp now. If stamp(x) <= C, x has not changed since the build; if it was not used
//     in the build's frame it is in the queue, current, and every current entry before it would
//     have a smaller stamp: it is the first current entry. If x was used in that frame, or
//     stamp(x) > C, every current entry (stamp <= C, allocated) would have a smaller stamp than x,
//     so none is left. Hence: a current entry, if any, is the front, and it was not used this frame.
//   * Otherwise the queue is rebuilt from the tiles not used this frame; its first entry is the
//     front if the front was not used this frame, and it is empty exactly when the old code found a
//     used front (or an empty list) and starved.
// Cost: one O(n) gather and build serves victims until the queue runs dry (it keeps about twice as
// many as the previous build served); a starved kind is not asked again in the same plan, so a
// full cache of used tiles costs one gather per plan, not per request.
uint32_t CacheManager::nextTileVictim() {
    for (uint32_t t = tileRecency_.popUnstamped(); t != 0; t = tileRecency_.popUnstamped()) {
        // What evictTile and the new subdivision will read and write a few victims ahead (the
        // parent's node is not among them: unlinking clears its bit alone).
        if (const uint32_t near = tileRecency_.ahead(kPrefetchAhead); near != 0) {
            GV_PREFETCH(&tileParent_[near]);
            GV_PREFETCH(&tileLevel_[near]);
            if (anySetBit(hasSlotBits_.data(), hasChildBits_.data(), near * nodesPerTile_, nodesPerTile_))
                GV_PREFETCH(&nodes_[near * nodesPerTile_]);
        }
        if (tileIsAllocated(t)) return t;
    }
    // Candidates: every tile allocated and not used this frame. Tiles touched in this plan have
    // their bit set, pinned ones too, so only the others are looked at (and a queue never holds a
    // pinned tile: pinTile empties it, which may hold a stale entry of a tile freed, then pinned).
    // Victims are only taken by serveRequests, after touchFromUsage of the same plan wrote the bits.
    const double start = nowMs();
    const Gathered g = gatherCandidates(tileTouchedBits_.data(), tileEnd_, tileParent_.data(), tileRecency_, 0);
    tileRecency_.build(g.count, g.lo, g.hi);
    timings_.victimBuilds += nowMs() - start;
    return tileRecency_.popUnstamped();  // right after a build every entry is current
}

// Same argument as nextTileVictim, over the slots other than the pinned root brick: a slot becomes
// or stops being the root's only by being allocated (stamped) or freed, so that never changes for
// a current entry.
uint32_t CacheManager::nextSlotVictim() {
    for (uint32_t s = slotRecency_.popUnstamped(); s != 0; s = slotRecency_.popUnstamped()) {
        if (const uint32_t near = slotRecency_.ahead(kPrefetchAhead); near != 0) GV_PREFETCH(&slotOwner_[near]);
        if (slotOwner_[s] != kNoNode.index) return s;
    }
    // The root brick is never a victim, nor a pinned slot (touched, like a pinned tile).
    const double start = nowMs();
    const Gathered g = gatherCandidates(slotTouchedBits_.data(), slotEnd_, slotOwner_.data(), slotRecency_,
                                        slotOf(kRootNode.index));
    slotRecency_.build(g.count, g.lo, g.hi);
    timings_.victimBuilds += nowMs() - start;
    return slotRecency_.popUnstamped();
}

// Recycles a tile: unlinks it from its parent and drops its subtree (dropSubtree), leaving the tile
// itself detached for the caller to reuse.
void CacheManager::evictTile(uint32_t victim) {
    const uint32_t parent = tileParent_[victim];
    setChild(parent, 0);
    plan_.unlinkChild.push_back(NodeId{parent});
    dropSubtree(victim);
}

// Drops a tile's whole subtree: descendants and every brick owned inside go to the free lists, the
// tile itself is left detached (free, but not in the free list). Only the subtree root's parent
// needs an unlink, everything below it becomes unreachable with it. O(1) per freed object via the
// mirrors. Counts every freed tile (the root included) and slot. A link to a pinned tile or slot is
// cleared, never followed or freed: pinned structure may be shared or loop, ordinary tiles below
// it are its own (a drop never reaches them), so what a drop walks is always a tree.
void CacheManager::dropSubtree(uint32_t root) {
    // Most victims are leaves without bricks (the oldest tiles are the ones rays stopped going below).
    if (!anySetBit(hasSlotBits_.data(), hasChildBits_.data(), root * nodesPerTile_, nodesPerTile_)) {
        tileParent_[root] = kNoNode.index;
        ++stats_.tilesEvicted;
        return;
    }
    dropStack_.clear();
    dropStack_.push_back(root);
    while (!dropStack_.empty()) {
        const uint32_t tile = dropStack_.back();
        dropStack_.pop_back();
        // Only nodes with a link are visited (their bits cleared on the way): a leaf tile without
        // bricks costs its bits, not a read of its nodes.
        const uint32_t first = tile * nodesPerTile_;
        takeSetBits(hasSlotBits_.data(), first, nodesPerTile_, [&](uint32_t n) {
            // freeSlot() without reading the owner back: it is n (the read would be a cache miss).
            const uint32_t slot = nodes_[n].slot;
            if (pinnedSlots_ != 0 && slotPinned(slot)) return;  // shared: the cleared bit unlinked n
            slotOwner_[slot] = kNoNode.index;
            freeSlots_.push(slot);
            ++stats_.slotsEvicted;
        });
        takeSetBits(hasChildBits_.data(), first, nodesPerTile_, [&](uint32_t n) {
            const uint32_t child = nodes_[n].child;
            if (pinnedTiles_ == 0 || !tilePinned(child)) dropStack_.push_back(child);
        });
        tileParent_[tile] = kNoNode.index;
        if (tile != root) freeTiles_.push(tile);
        ++stats_.tilesEvicted;
    }
}

void CacheManager::freeSlot(uint32_t slot) {
    const uint32_t owner = slotOwner_[slot];
    setSlot(owner, 0);
    slotOwner_[slot] = kNoNode.index;
    freeSlots_.push(slot);
}

// [SECTION] After the plan

void CacheManager::cancel(const Subdivision& job) {
    const uint32_t tile = job.tile.index;
    const uint32_t parent = job.parent.index;
    // A tile freed after the plan (cancel, dropChildren) keeps its born bit until the next plan,
    // so one pinned since then is ruled out by name.
    const bool live = tile != 0 && tile < desc_.tileCapacity && parent < nodeCount_ &&
                      tileParent_[tile] == parent && childOf(parent) == tile &&
                      testBit(tileBornBits_, tile) && !tilePinned(tile) && tileLevel_[tile] == job.level;
    if (!live)
        throw Error(ErrorCode::BadArgument, "CacheManager::cancel(Subdivision{parent " + std::to_string(parent) +
                                    ", tile " + std::to_string(tile) +
                                    "}): not a live job of the latest plan (cancelled twice, from an older "
                                    "plan, or after clear())");
    // Nodes of a tile made by this plan cannot have been asked for yet, so it has nothing below but
    // links to pinned objects a producer may have added since; those are only unlinked.
    const uint32_t first = tile * nodesPerTile_;
    takeSetBits(hasChildBits_.data(), first, nodesPerTile_, [](uint32_t) {});
    takeSetBits(hasSlotBits_.data(), first, nodesPerTile_, [](uint32_t) {});
    setChild(parent, 0);
    tileParent_[tile] = kNoNode.index;
    freeTiles_.push(tile);
    ++stats_.cancelled;
    refreshOccupancy();
}

void CacheManager::cancel(const BrickLoad& job) {
    const uint32_t slot = job.slot.index;
    const uint32_t node = job.node.index;
    const bool live = slot != 0 && slot < desc_.slotCapacity && node < nodeCount_ && slotOwner_[slot] == node &&
                      slotOf(node) == slot && testBit(slotBornBits_, slot) && !slotPinned(slot);
    if (!live)
        throw Error(ErrorCode::BadArgument, "CacheManager::cancel(BrickLoad{node " + std::to_string(node) + ", slot " +
                                    std::to_string(slot) +
                                    "}): not a live job of the latest plan (cancelled twice, from an older "
                                    "plan, or after clear())");
    freeSlot(slot);
    ++stats_.cancelled;
    refreshOccupancy();
}

void CacheManager::cancel(const std::vector<Subdivision>& subdivisions, const std::vector<BrickLoad>& loads) {
    for (const Subdivision& job : subdivisions) cancel(job);
    for (const BrickLoad& job : loads) cancel(job);
}

void CacheManager::releaseBrick(NodeId node) {
    if (!isLiveNode(node.index))
        throw Error(ErrorCode::BadArgument, "CacheManager::releaseBrick: node " + std::to_string(node.index) +
                                    " is not in an allocated tile");
    const uint32_t slot = slotOf(node.index);
    if (slot == 0)
        throw Error(ErrorCode::BadArgument, "CacheManager::releaseBrick: node " + std::to_string(node.index) +
                                    " has no brick to release");
    if (slotPinned(slot)) setSlot(node.index, 0);  // pinned: only clear() frees it
    else freeSlot(slot);
    ++stats_.released;
    refreshOccupancy();
}

Plan CacheManager::clear() {
    Plan out;
    if (childOf(kRootNode.index) != 0) out.unlinkChild.push_back(kRootNode);

    const uint32_t rootSlot = slotOf(kRootNode.index);
    std::fill(hasChildBits_.begin(), hasChildBits_.end(), 0);
    std::fill(hasSlotBits_.begin(), hasSlotBits_.end(), 0);
    std::fill(tileParent_.begin(), tileParent_.end(), kNoNode.index);
    std::fill(slotOwner_.begin(), slotOwner_.end(), kNoNode.index);
    std::fill(tilePinnedBits_.begin(), tilePinnedBits_.end(), 0);
    std::fill(slotPinnedBits_.begin(), slotPinnedBits_.end(), 0);
    pinnedTiles_ = pinnedSlots_ = 0;
    tileRecency_.clearQueue();
    slotRecency_.clearQueue();
    freeTiles_.refill();
    freeSlots_.refill();
    if (rootSlot != 0) {
        setSlot(kRootNode.index, rootSlot);
        slotOwner_[rootSlot] = kRootNode.index;
        freeSlots_.refill(rootSlot);
    }
    refreshOccupancy();
    return out;
}

void CacheManager::checkLive(NodeId node, const char* function) const {
    if (!isLiveNode(node.index))
        throw Error(ErrorCode::BadArgument,
                    std::string("CacheManager::") + function + ": node " + std::to_string(node.index) +
                        " is not live (out of range, in a free tile, or in tile 0 but not the root): pass the root or "
                        "a node of an allocated tile (see isAllocated()); nodes below an earlier "
                        "dropChildren were freed with it");
}

Plan CacheManager::dropChildren(NodeId node) {
    checkLive(node, "dropChildren");
    Plan out;
    const uint32_t child = childOf(node.index);
    if (child == 0) return out;
    setChild(node.index, 0);
    out.unlinkChild.push_back(node);
    if (!tilePinned(child)) {  // a pinned child is only unlinked
        dropSubtree(child);
        freeTiles_.push(child);
    }
    refreshOccupancy();
    return out;
}

Plan CacheManager::dropBrick(NodeId node) {
    checkLive(node, "dropBrick");
    Plan out;
    const uint32_t slot = slotOf(node.index);
    if (slot == 0) return out;
    out.unlinkBrick.push_back(node);
    if (slotPinned(slot)) {  // shared or pinSlot's own: only unlinked, only clear() frees it
        setSlot(node.index, 0);
        return out;
    }
    freeSlot(slot);  // for the root this unpins: the root brick is whatever slotOf(root) names
    ++stats_.slotsEvicted;
    refreshOccupancy();
    return out;
}

void CacheManager::checkPinnedTile(TileId tile, const char* function) const {
    if (!isPinned(tile))
        throw Error(ErrorCode::BadArgument,
                    std::string("CacheManager::") + function + ": tile " + std::to_string(tile.index) +
                        " is not pinned: pass a tile pinTile() returned since the last clear()");
}

void CacheManager::checkPinnedSlot(SlotId slot, const char* function) const {
    if (!isPinned(slot))
        throw Error(ErrorCode::BadArgument,
                    std::string("CacheManager::") + function + ": slot " + std::to_string(slot.index) +
                        " is not pinned: pass a slot pinSlot() returned since the last clear()");
}

namespace {

[[noreturn]] void throwHasChild(const char* function, NodeId node, uint32_t child) {
    throw Error(ErrorCode::BadArgument, std::string("CacheManager::") + function + ": node " +
                                            std::to_string(node.index) + " already has a child (tile " +
                                            std::to_string(child) + "): dropChildren(node) first");
}

[[noreturn]] void throwHasBrick(const char* function, NodeId node, uint32_t slot) {
    throw Error(ErrorCode::BadArgument, std::string("CacheManager::") + function + ": node " +
                                            std::to_string(node.index) + " already has a brick (slot " +
                                            std::to_string(slot) + "): dropBrick(node) first");
}

}  // namespace

// Pinning takes free objects only, without recycling: it runs between plans, where no victim may
// be chosen (the usage of the frame is not known), and its objects live until clear(). The queues
// are emptied because one may hold a stale entry of this very object (freed since its build, so
// not re-stamped); the next victim rebuilds them, which gives the same victims.
TileId CacheManager::pinTile(NodeId parent) {
    checkLive(parent, "pinTile");
    if (const uint32_t child = childOf(parent.index); child != 0) throwHasChild("pinTile", parent, child);
    if (freeTiles_.empty())
        throw Error(ErrorCode::OutOfMemory,
                    "CacheManager::pinTile: no free tile (tileCapacity = " + std::to_string(desc_.tileCapacity) + ", " +
                        std::to_string(pinnedTiles_) +
                        " pinned): pin before requests fill the pool (at start or after clear()), free tiles with "
                        "dropChildren, or raise CacheDesc::tileCapacity");
    const uint32_t tile = freeTiles_.pop();
    tileEnd_ = std::max(tileEnd_, tile + 1);
    tileParent_[tile] = parent.index;
    tileLevel_[tile] = levelOf(parent.index) + 1;
    setBit(tilePinnedBits_, tile);
    ++pinnedTiles_;
    setChild(parent.index, tile);
    tileRecency_.clearQueue();
    refreshOccupancy();
    return TileId{tile};
}

void CacheManager::linkTile(NodeId node, TileId pinned) {
    checkPinnedTile(pinned, "linkTile");
    checkLive(node, "linkTile");
    if (const uint32_t child = childOf(node.index); child != 0) throwHasChild("linkTile", node, child);
    setChild(node.index, pinned.index);
}

SlotId CacheManager::pinSlot(NodeId owner) {
    checkLive(owner, "pinSlot");
    if (const uint32_t slot = slotOf(owner.index); slot != 0) throwHasBrick("pinSlot", owner, slot);
    if (freeSlots_.empty())
        throw Error(ErrorCode::OutOfMemory,
                    "CacheManager::pinSlot: no free slot (slotCapacity = " + std::to_string(desc_.slotCapacity) + ", " +
                        std::to_string(pinnedSlots_) +
                        " pinned): pin before requests fill the pool (at start or after clear()), free slots with "
                        "dropBrick, or raise CacheDesc::slotCapacity");
    const uint32_t slot = freeSlots_.pop();
    slotEnd_ = std::max(slotEnd_, slot + 1);
    slotOwner_[slot] = owner.index;
    setBit(slotPinnedBits_, slot);
    ++pinnedSlots_;
    setSlot(owner.index, slot);
    slotRecency_.clearQueue();
    refreshOccupancy();
    return SlotId{slot};
}

void CacheManager::linkSlot(NodeId node, SlotId pinned) {
    checkPinnedSlot(pinned, "linkSlot");
    checkLive(node, "linkSlot");
    if (const uint32_t slot = slotOf(node.index); slot != 0) throwHasBrick("linkSlot", node, slot);
    setSlot(node.index, pinned.index);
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
    return TileId{childOf(node.index)};
}

SlotId CacheManager::brickSlot(NodeId node) const {
    checkIndex(node.index, nodeCount_, "node");
    return SlotId{slotOf(node.index)};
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

bool CacheManager::isPinned(TileId tile) const { return tile.index < desc_.tileCapacity && tilePinned(tile.index); }

bool CacheManager::isPinned(SlotId slot) const { return slot.index < desc_.slotCapacity && slotPinned(slot.index); }

// Recency is kept as stamps, so the orders are sorted on demand (tests and the viewer only).
std::vector<TileId> CacheManager::lruTiles() const {
    std::vector<uint32_t> order;
    for (uint32_t t = 1; t < tileEnd_; ++t)
        if (tileIsAllocated(t) && !tilePinned(t)) order.push_back(t);
    std::sort(order.begin(), order.end(),
              [this](uint32_t a, uint32_t b) { return tileRecency_.stamp(a) < tileRecency_.stamp(b); });
    std::vector<TileId> out;
    out.reserve(order.size());
    for (uint32_t t : order) out.push_back(TileId{t});
    return out;
}

std::vector<SlotId> CacheManager::lruSlots() const {
    const uint32_t rootBrick = slotOf(kRootNode.index);
    std::vector<uint32_t> order;
    for (uint32_t s = 1; s < slotEnd_; ++s)
        if (slotOwner_[s] != kNoNode.index && s != rootBrick && !slotPinned(s)) order.push_back(s);
    std::sort(order.begin(), order.end(),
              [this](uint32_t a, uint32_t b) { return slotRecency_.stamp(a) < slotRecency_.stamp(b); });
    std::vector<SlotId> out;
    out.reserve(order.size());
    for (uint32_t s : order) out.push_back(SlotId{s});
    return out;
}

}  // namespace gv

#undef GV_PREFETCH
#undef GV_CACHE_SSE2
