// The three techniques of 08-proxy-geometry (docs/tutorials/08-proxy-geometry.md), shared by its
// main.cpp and by tests/gl/test_interop.cpp:
//
//   drawBox     a proxy box drawn by a fragment shader (gvexample::ProxyVolumeProgram): the
//               volume is placed by a model matrix, only the box's footprint runs rays, the
//               rays feed the cache through Volume::beginFrame / endFrame
//   drawCarved  a mesh proxy by depth peeling: the mesh's nearest front faces and nearest back
//               faces into two depth textures, then renderFrame with inputNearDepth = front and
//               inputDepth = back: the volume carved into the mesh's shape
//   drawCarvedPeeled  the same for a mesh of any shape (concave: a torus): depth peeling, one
//               pair of layers per interval of the rays inside the mesh, composited front to back
//   drawLayers  clipping by depth layers: the same two layers split every ray into three
//               intervals (before, inside, behind the mesh), each drawn with its own transfer
//               function and blended front to back (gvexample::renderDepthLayers)
#pragma once

#include "density_ball.hpp"
#include "gl_scene.hpp"

#include <gv/volume.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <vector>

namespace gvexample {

// The scene of the example (also the goldens' in tests/gl/test_interop.cpp).
struct ProxyDemo {
    // Orbit camera distance of the example (the volume's box then covers about half the frame).
    static constexpr float kDistance = 4.0f;
    // A density ball with noise, so that its rotation shows.
    static DensityBallParams ball() {
        DensityBallParams b;
        b.radius = 0.42f;
        b.noise = 0.3f;
        return b;
    }
    // Embers: nearly transparent where thin, an opaque orange skin from density ~0.34, white-hot
    // inside (what a cut shows).
    static gv::TransferFunction embers() {
        gv::TransferFunction tf = gv::TransferFunction::fromPoints({{0.0f, {0.2f, 0.3f, 0.8f, 0.0f}},
                                                                   {0.2f, {0.3f, 0.4f, 0.9f, 0.0f}},
                                                                   {0.3f, {0.4f, 0.5f, 1.0f, 0.01f}},
                                                                   {0.34f, {1.0f, 0.5f, 0.15f, 0.6f}},
                                                                   {0.42f, {1.0f, 0.6f, 0.25f, 0.95f}},
                                                                   {0.55f, {1.0f, 0.9f, 0.5f, 1.0f}},
                                                                   {0.7f, {1.0f, 1.0f, 0.9f, 1.0f}},
                                                                   {1.0f, {1.0f, 1.0f, 1.0f, 1.0f}}});
        tf.opacityLength = 1.0f / 128.0f;
        return tf;
    }
    // Glass: a faint blue veil.
    static gv::TransferFunction glass() {
        gv::TransferFunction tf = gv::TransferFunction::fromPoints(
            {{0.0f, {0.3f, 0.5f, 0.9f, 0.0f}}, {0.1f, {0.5f, 0.7f, 1.0f, 0.012f}}, {1.0f, {0.8f, 0.9f, 1.0f, 0.03f}}});
        tf.opacityLength = 1.0f / 128.0f;
        return tf;
    }
    static glm::vec3 spinAxis() { return glm::normalize(glm::vec3(0.25f, 1.0f, 0.1f)); }
    // The volume rotated by `radians` about the world origin (its centre); `orbitModel` is the
    // harness camera's model (tree space -> world [-1,1]^3).
    static glm::mat4 volumeModel(float radians, const glm::mat4& orbitModel) {
        return glm::rotate(glm::mat4(1.0f), radians, spinAxis()) * orbitModel;
    }
    // A clip box: the volume's box scaled by `side` about its centre, rotating the other way.
    static glm::mat4 clipBox(float radians, const glm::mat4& orbitModel, float side) {
        const glm::mat4 I(1.0f);
        const glm::mat4 aboutCentre =
            glm::translate(I, glm::vec3(0.5f)) * glm::scale(I, glm::vec3(side)) * glm::translate(I, glm::vec3(-0.5f));
        return glm::rotate(I, -radians, spinAxis()) * orbitModel * aboutCentre;
    }
    // The mesh of the mesh and layer proxies: a cube of side 0.8 (world) turned about the
    // volume's centre. Its faces lie inside the ball's skin and its corners outside it, so the
    // carve is a cube with the ball's skin rounding its corners, and its faces show the inside.
    static glm::mat4 cutter(float radians) {
        const glm::mat4 I(1.0f);
        return glm::rotate(I, 0.5f * radians + 0.4f, glm::normalize(glm::vec3(1.0f, 1.0f, 0.0f))) *
               glm::scale(I, glm::vec3(0.8f));
    }
};

class ProxyScene {
public:
    // The proxy's fragment shader is compiled with volume.glslDefines(): draw `volume` with it.
    ProxyScene(const gv::Volume& volume, int width, int height)
        : framebuffer(width, height), front(width, height, false), back(width, height, false), target(width, height),
          proxy(volume) {}

    // The volume (placed by camera.model) seen through the proxy box `boxModel` ([0,1]^3 ->
    // world; camera.model itself for the volume's own box). Each round is beginFrame, one draw
    // of the box, endFrame: options.mode Quality repeats rounds until the rays ask for nothing
    // (at most options.maxQualityRounds), other modes do one. `framebuffer` holds the image
    // (premultiplied over transparent black) and the voxels' depth.
    gv::FrameStats drawBox(gv::Volume& volume, const gv::Camera& camera, const glm::mat4& boxModel,
                           const gv::RenderOptions& options) {
        return drawFeedbackRounds(volume, camera, framebuffer, options, [&] {
            proxy.draw(camera, boxModel, framebuffer.width(), framebuffer.height());
        });
    }

    // The nearest front and back faces of `mesh` (placed by meshModel) into `front` and `back`.
    void peel(const Mesh& mesh, const glm::mat4& meshModel, const gv::Camera& camera) const {
        front.bind();
        front.clear();
        renderer.drawDepth(mesh, meshModel, clipFromWorld(camera), SceneRenderer::Faces::Front);
        back.bind();
        back.clear();
        renderer.drawDepth(mesh, meshModel, clipFromWorld(camera), SceneRenderer::Faces::Back);
    }

    // The volume between the mesh's front and back faces: rays start where they enter it and
    // stop where they leave it (the first such interval: exact for convex meshes). Outside the
    // mesh's footprint both depths are 1 (cleared), so rays start at the far plane: empty.
    // `target` holds the image and the voxels' depth.
    gv::FrameStats drawCarved(gv::Volume& volume, const gv::Camera& camera, const Mesh& mesh, const glm::mat4& meshModel,
                              gv::RenderOptions options) {
        peel(mesh, meshModel, camera);
        options.inputNearDepth = &front.depth();
        options.inputDepth = &back.depth();
        return volume.renderFrame(camera, target, options);
    }

    // The volume inside a closed mesh of any shape: depth peeling gives the k-th nearest front
    // face and the k-th nearest back face of every pixel, which bound the k-th interval of its
    // ray inside the mesh (a torus seen through its ring has two). Each of the `layers`
    // intervals is one renderFrame, composited front to back into `framebuffer` (premultiplied
    // over transparent black). A pixel whose ray has fewer intervals gets cleared layers (depth
    // 1) for the rest: rays that start at the far plane, which cost nothing. With layers = 1 it
    // is drawCarved's image.
    gv::FrameStats drawCarvedPeeled(gv::Volume& volume, const gv::Camera& camera, const Mesh& mesh,
                                    const glm::mat4& meshModel, gv::RenderOptions options, int layers) {
        while (int(peeled.size()) < 2 * layers) peeled.emplace_back(framebuffer.width(), framebuffer.height(), false);
        for (int k = 0; k < layers; ++k)
            for (int side = 0; side < 2; ++side) {
                const Framebuffer& layer = peeled[size_t(2 * k + side)];
                layer.bind();
                layer.clear();
                renderer.drawDepth(mesh, meshModel, clipFromWorld(camera), side == 0 ? SceneRenderer::Faces::Front : SceneRenderer::Faces::Back,
                                   k == 0 ? nullptr : &peeled[size_t(2 * (k - 1) + side)].depth());
            }
        framebuffer.bind();
        framebuffer.clear(glm::vec4(0.0f));
        gv::FrameStats total;
        for (int k = 0; k < layers; ++k) {
            options.inputNearDepth = &peeled[size_t(2 * k)].depth();
            options.inputDepth = &peeled[size_t(2 * k + 1)].depth();
            accumulate(total, volume.renderFrame(camera, target, options));
            framebuffer.bind();
            renderer.composite(target.color, nullptr, Composite::Under);
        }
        return total;
    }

    // Three clip layers from the mesh: [near, front] with tfs[0], [front, back] with tfs[1],
    // [back, far] with tfs[2], composited front to back into `framebuffer`.
    gv::FrameStats drawLayers(gv::Volume& volume, const gv::Camera& camera, const Mesh& mesh, const glm::mat4& meshModel,
                              const std::vector<gv::TransferFunction>& tfs, const gv::RenderOptions& options) {
        peel(mesh, meshModel, camera);
        return renderDepthLayers(volume, camera, target, {nullptr, &front.depth(), &back.depth(), nullptr}, tfs, options,
                                 renderer, framebuffer);
    }

    SceneRenderer renderer;
    Framebuffer framebuffer;  // colour + depth (drawBox, drawLayers)
    Framebuffer front, back;  // depth layers (drawCarved, drawLayers)
    std::vector<Framebuffer> peeled;  // drawCarvedPeeled: front and back of layer k at 2k, 2k + 1
    gv::RenderTarget target;  // the volume's own renders (drawCarved; scratch of drawLayers)
    ProxyVolumeProgram proxy;
};

} // namespace gvexample
