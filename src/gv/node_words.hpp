// C++ view of glsl/gv/node_words.glsl: how node words change, the same functions the kernels use.
#pragma once

#include "gv/layout.hpp"

#include <cstdint>

namespace gv::layout {
using uint = std::uint32_t;  // the shared text's GLSL type name
#include "gv/node_words.glsl"
}  // namespace gv::layout
