// Internal (not installed): the library's one wall clock, for frame statistics and time budgets.
#pragma once

#include <chrono>

namespace gv {

// Milliseconds of the steady clock (an arbitrary origin: take differences).
inline double nowMs() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

} // namespace gv
