// C++ view of glsl/gv/hash.glsl: the hash GPU producers use, for their CPU references.
#pragma once

#include <cstdint>

namespace gv {
namespace shared_glsl {
using uint = std::uint32_t;  // the shared text's GLSL type name
#include "gv/hash.glsl"
}  // namespace shared_glsl
using shared_glsl::gv_hash;
}  // namespace gv
