// Reading the small text inputs (scripts, camera paths, transfer functions) with a size bound,
// so that a wrong path (a device such as /dev/zero, a volume given where a script belongs) is
// refused with a message instead of growing memory without end.
#pragma once

#include <cstddef>
#include <string>

namespace gv {

// The bound of readTextFile: far above any hand-written or recorded text input (a recorded
// camera path is ~60 bytes a frame: 16 MiB holds 250 000 frames).
inline constexpr size_t kMaxTextFileBytes = size_t(16) << 20;

// The whole file. Throws gv::Error: Io naming `path` and `what` when it cannot be opened,
// BadFile when it holds more than `maxBytes` (the message names the limit and what the file
// should be).
std::string readTextFile(const std::string& path, const std::string& what, size_t maxBytes = kMaxTextFileBytes);

} // namespace gv
