// docs/tutorials/07-opengl-scene.md: the pieces of gvexample::OpenGlScene the text names.
#include "07-opengl-scene/opengl_scene.hpp"

#include <vector>

void docSnippet(gv::Volume& volume, const gv::Camera& camera, gv::RenderTarget& target, gv::RenderOptions& options,
                const gvexample::Framebuffer& framebuffer, const glm::vec4& background,
                const std::vector<gvexample::OpenGlScene::Object>& objects, const gvexample::SceneRenderer& renderer,
                const gvexample::SceneLight& light);
void docSnippet(gv::Volume& volume, const gv::Camera& camera, gv::RenderTarget& target, gv::RenderOptions& options,
                const gvexample::Framebuffer& framebuffer, const glm::vec4& background,
                const std::vector<gvexample::OpenGlScene::Object>& objects, const gvexample::SceneRenderer& renderer,
                const gvexample::SceneLight& light) {
@SNIPPET@
}
