// docs/glsl-api.md, "On the C++ side": what the text names before the block.
#include <gv/gl/shader.hpp>
#include <gv/volume.hpp>

#include <memory>
#include <string>

void drawProxy(const gv::gl::Program& program);  // "your draw calls"

void docSnippet(const gv::VolumeDesc& desc, const std::shared_ptr<const gv::Producer>& producer, const std::string& vertexText,
                const std::string& fragmentText, const gv::Camera& camera, int width, int height);
void docSnippet(const gv::VolumeDesc& desc, const std::shared_ptr<const gv::Producer>& producer, const std::string& vertexText,
                const std::string& fragmentText, const gv::Camera& camera, int width, int height) {
@SNIPPET@
}
