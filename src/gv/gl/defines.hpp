// GLSL preprocessor defines: what the tree and the volume hand to shader compilation
// (TreeLayout::glslDefines, Volume::glslDefines). No GL here, so that GL-free code (the tree
// description, the cache manager's users) can name them.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace gv::gl {

using Defines = std::vector<std::pair<std::string, std::string>>;  // NAME, value ("" allowed)

} // namespace gv::gl
