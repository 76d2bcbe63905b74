// The brick_file target's libFuzzer custom mutator (linked into gv_fuzz_brick_file only; see
// docs/volume-file-format.md, "Fuzzing"). A brick file carries three kinds of CRC-32 - the
// header's (headerCrc), the index's (indexCrc) and one per stored payload (IndexEntry::crc) -
// so almost every plain mutation is refused at a checksum and never reaches the geometry, index
// and payload checks, zstd or the voxel checks behind them. This mutator lets libFuzzer mutate
// (LLVMFuzzerMutate: its usual byte, dictionary, compare-operand and cross-over mutations), then
// recomputes the checksums the mutated bytes now need, with the library's own functions
// (gv/data/brick_file_checksum.hpp). One mutation in 8 is left as it is, so the checksum refusals stay
// covered. GV_FUZZ_NO_CHECKSUM_FIX=1 (any value but empty or 0) turns the fixing off at run time:
// the target then mutates as a plain libFuzzer target does (used to compare the two).
#include <gv/data/brick_file.hpp>
#include <gv/data/brick_file_checksum.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t maxSize);

namespace {

using gv::brickfile::Header;
using gv::brickfile::IndexEntry;

bool fixingDisabled() {
    static const bool disabled = [] {
        const char* v = std::getenv("GV_FUZZ_NO_CHECKSUM_FIX");
        return v && *v && std::strcmp(v, "0") != 0;
    }();
    return disabled;
}

// Rewrites, in place, every checksum the reader would check against these bytes: first each
// payload's CRC in its index entry (the entries are part of the index's bytes), then the index's
// CRC, then the header's (which covers indexCrc). Entries whose payload lies outside the file or
// overlaps the index are left alone: the reader refuses them before reading a payload.
void fixChecksums(uint8_t* data, size_t size) {
    if (size < sizeof(Header)) return;
    Header h;
    std::memcpy(&h, data, sizeof h);
    const uint64_t entriesInFile = (size - sizeof(Header)) / sizeof(IndexEntry);
    const uint64_t entries = std::min<uint64_t>(h.brickCount, entriesInFile);
    const uint64_t payloadStart = sizeof(Header) + entries * sizeof(IndexEntry);
    for (uint64_t i = 0; i < entries; ++i) {
        uint8_t* at = data + sizeof(Header) + i * sizeof(IndexEntry);
        IndexEntry e;
        std::memcpy(&e, at, sizeof e);
        if (e.flags & gv::brickfile::Uniform) continue;
        if (e.offset < payloadStart || e.offset > size || size - e.offset < e.storedBytes) continue;
        e.crc = gv::brickfile::crc(data + e.offset, e.storedBytes);
        std::memcpy(at, &e, sizeof e);
    }
    // An index longer than the file is refused before its checksum is computed.
    if (h.brickCount <= entriesInFile) h.indexCrc = gv::brickfile::crc(data + sizeof(Header), size_t(entries * sizeof(IndexEntry)));
    h.headerCrc = gv::brickfile::headerCrc(h);
    std::memcpy(data, &h, sizeof h);
}

} // namespace

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t maxSize, unsigned int seed) {
    size = LLVMFuzzerMutate(data, size, maxSize);
    if (!fixingDisabled() && seed % 8 != 0) fixChecksums(data, size);
    return size;
}
