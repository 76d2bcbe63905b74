// docs/tutorials/08-proxy-geometry.md: the pieces of gvexample::ProxyScene the text names.
#include "08-proxy-geometry/proxy_scene.hpp"

void docSnippet(gv::Volume& volume, const gv::Camera& camera, gv::RenderTarget& target, gv::RenderTarget& scratch,
                gv::RenderOptions& options, const gvexample::Framebuffer& front, const gvexample::Framebuffer& back,
                const gvexample::Framebuffer& framebuffer, const gvexample::SceneRenderer& renderer,
                const gvexample::Mesh& mesh, const glm::mat4& meshModel, const gv::TransferFunction& glass,
                const gv::TransferFunction& embers);
void docSnippet([[maybe_unused]] gv::Volume& volume, [[maybe_unused]] const gv::Camera& camera,
                [[maybe_unused]] gv::RenderTarget& target, [[maybe_unused]] gv::RenderTarget& scratch,
                [[maybe_unused]] gv::RenderOptions& options, [[maybe_unused]] const gvexample::Framebuffer& front,
                [[maybe_unused]] const gvexample::Framebuffer& back, [[maybe_unused]] const gvexample::Framebuffer& framebuffer,
                [[maybe_unused]] const gvexample::SceneRenderer& renderer, [[maybe_unused]] const gvexample::Mesh& mesh,
                [[maybe_unused]] const glm::mat4& meshModel, [[maybe_unused]] const gv::TransferFunction& glass,
                [[maybe_unused]] const gv::TransferFunction& embers) {
@SNIPPET@
}
