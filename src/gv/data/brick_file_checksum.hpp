// Internal (not part of the brick-file API): the brick file's checksums, shared by the writer and
// reader in brick_file.cpp and by the brick_file fuzz target's mutator (tests/fuzz/), which
// recomputes them after mutating a file so that mutated inputs reach the payload checks.
#pragma once

#include "gv/data/brick_file.hpp"

#include <cstddef>
#include <cstdint>

namespace gv::brickfile {

// CRC-32 (zlib's) of `bytes` bytes: a payload's IndexEntry::crc, the index's Header::indexCrc.
uint32_t crc(const void* data, size_t bytes);
// Header::headerCrc: the CRC-32 of the header with that field 0.
uint32_t headerCrc(Header h);

} // namespace gv::brickfile
