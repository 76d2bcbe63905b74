// Statements in a function body that has a volume's description `desc` and its `producer`.
#include <gv/gl/gl.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <memory>

void docSnippet(gv::VolumeDesc& desc, const std::shared_ptr<const gv::Producer>& producer);
void docSnippet([[maybe_unused]] gv::VolumeDesc& desc, [[maybe_unused]] const std::shared_ptr<const gv::Producer>& producer) {
@SNIPPET@
}
