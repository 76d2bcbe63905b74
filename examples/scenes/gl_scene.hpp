// Shared OpenGL drawing of the interop examples (07-opengl-scene, 08-proxy-geometry, 09-...):
// everything an example needs to put GigaVoxels volumes and ordinary rasterised geometry in one
// picture. Tutorials: docs/tutorials/07-opengl-scene.md, docs/tutorials/08-proxy-geometry.md.
//
//   MeshData / Mesh       indexed triangle meshes (position + normal): cube, plane, UV sphere,
//                         torus; unit-sized, centred on the origin, placed by a model matrix
//   Framebuffer           colour RGBA8 (optional) + depth GL_DEPTH_COMPONENT32F, both textures
//   SceneRenderer         Lambert + ambient meshes, depth-only meshes (depth layers), and the
//                         pass that composites a gv::RenderTarget (or any premultiplied colour +
//                         window depth pair) into the bound framebuffer
//   renderDepthLayers     clip layers: one renderFrame per interval between depth layers, each
//                         with its own transfer function, blended front to back
//   ProxyVolumeProgram    a volume drawn by a fragment shader over a proxy box (gv/gigavoxels.glsl),
//                         one box per draw or many instances per draw, with per-instance shading
//   drawFeedbackRounds    the rounds of a frame drawn by the user's own shaders (feedbackRounds:
//                         of any passes, compute ones too)
//   (the run loop is the harness's: a Scene whose draw function does the GL passes)
//
// Conventions (the same as the library's):
//   * World space is whatever gv::Camera::view looks at; gv::Camera::model places a volume's
//     tree space [0,1]^3 in it. Meshes get their own model matrix.
//   * Depth is GL window depth in [0,1] with the default glDepthRange(0, 1) and glClipControl
//     (GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE): depth = ndc.z * 0.5 + 0.5, 1 = nothing. This is
//     what gv::RenderTarget::depth holds (gv_window_depth in glsl/gv/camera.glsl) and what
//     RenderOptions::inputDepth / inputNearDepth expect, so a depth texture rasterised here
//     with the *same* projection * view as the volume's camera can be handed to renderFrame
//     as is, and a RenderTarget's depth written to gl_FragDepth is comparable with GL depth.
//   * Colours of volumes are premultiplied; composites use premultiplied "over".
//   * Images read back (readColor, readDepth) have row 0 at the top, like gv::readTexture.
//   * GL state: every draw sets what it needs (blend, depth test and function, culling, colour
//     mask) and leaves blending and culling off and the depth function GL_LESS.
//   * Texture units: the library uses 0..GV_TEXTURE_INPUT_NEAR_DEPTH (6); this file's
//     programs sample on units 12 and 13 only, and its one buffer (proxy instances) is bound
//     at shader storage binding kProxyInstanceBinding (12), above the library's, so they can
//     run between Volume::beginFrame and endFrame without unbinding the pools.
#pragma once

#include "harness.hpp"

#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/image.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gvexample {

constexpr unsigned kProxyInstanceBinding = 12;  // GVX_BINDING_INSTANCES of gl_scene_proxy.glsl

// [SECTION] programs
// The library's default include paths (one assembler for every scene program).
const gv::gl::ShaderAssembler& defaultAssembler();
// A vertex and a fragment stage from one text: the vertex stage compiled with GLS_VERTEX_STAGE.
gv::gl::Program buildStages(const gv::gl::ShaderAssembler& assembler, const std::string& name, const char* text,
                            gv::gl::Defines defines);

// [SECTION] meshes
// Counter-clockwise front faces, outward normals.
struct MeshData {
    std::vector<glm::vec3> positions, normals;  // one normal per position
    std::vector<uint32_t> indices;              // triangles
};

MeshData cubeMesh();                                        // [-0.5, 0.5]^3, flat faces
MeshData planeMesh();                                       // y = 0, x and z in [-0.5, 0.5], normal +y
MeshData uvSphereMesh(int slices = 48, int stacks = 24);    // radius 0.5
MeshData torusMesh(float tube = 0.1f, int rings = 64, int sides = 16);  // ring radius 0.5 in the
                                                            // xz plane, tube radius `tube`

// A mesh on the GPU (vertex array + buffers). Move-only; needs a current context.
class Mesh {
public:
    explicit Mesh(const MeshData& data);
    ~Mesh();
    Mesh(Mesh&& o) noexcept;
    Mesh& operator=(Mesh&& o) noexcept;
    Mesh(const Mesh&) = delete;
    Mesh& operator=(const Mesh&) = delete;

    void draw() const;  // binds the vertex array, draws every triangle
    void drawInstanced(GLsizei instances) const;  // the same, `instances` times (gl_InstanceID)
    size_t triangleCount() const { return indexCount_ / 3; }

private:
    GLuint vao_ = 0;
    gv::gl::Buffer vertices_, indices_;
    GLsizei indexCount_ = 0;
};

// [SECTION] framebuffer
// A framebuffer whose attachments are textures: colour GL_RGBA8 (unless withColor is false:
// a depth layer) and depth GL_DEPTH_COMPONENT32F, nearest filtering.
class Framebuffer {
public:
    Framebuffer(int width, int height, bool withColor = true);
    ~Framebuffer();
    Framebuffer(Framebuffer&& o) noexcept;
    Framebuffer& operator=(Framebuffer&& o) noexcept;
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;

    int width() const { return depth_.width(); }
    int height() const { return depth_.height(); }
    GLuint id() const { return fbo_; }
    const gv::gl::Texture& color() const { return color_; }  // empty without colour
    const gv::gl::Texture& depth() const { return depth_; }  // window depth, 1 = cleared

    void bind() const;  // draw framebuffer + viewport
    void clear(const glm::vec4& color = glm::vec4(0.0f), float depth = 1.0f) const;
    gv::Image readColor() const;
    std::vector<float> readDepth() const;

private:
    GLuint fbo_ = 0;
    gv::gl::Texture color_, depth_;
};

// Window depth of a depth texture (GL_DEPTH_COMPONENT*) or of a RenderTarget's R32F depth,
// row 0 at the top.
std::vector<float> readDepth(const gv::gl::Texture& texture);

// [SECTION] scene renderer
struct SceneLight {
    glm::vec3 direction{0.4f, 0.7f, 0.6f};  // world space, towards the light
    float ambient = 0.25f;
};

struct Material {
    glm::vec3 color{0.8f};
    float checker = 0.0f;   // > 0: a checkerboard of this many squares per world unit (x, z)
    bool unlit = false;     // flat colour (tests classify pixels by colour)
};

// How SceneRenderer::composite puts premultiplied colour + window depth into the framebuffer.
enum class Composite {
    // GL first: blend the colour over what is there everywhere, without a depth test (the
    // volume's rays already ended at the scene's depth: RenderOptions::inputDepth), then keep
    // the nearer of the two depths, so geometry drawn afterwards is hidden by the voxels too.
    Over,
    // Voxels first (or in any order): each pixel's voxel depth (gl_FragDepth) is depth-tested
    // (GL_LEQUAL) against the framebuffer and written; where it passes, the colour is blended
    // over. Pixels whose opacity never reached 0.5 carry depth 1: they blend only over empty
    // depth, so geometry drawn later replaces such a faint fringe instead of showing through it.
    DepthTested,
    // Layer stacks front to back: dst += (1 - dst.a) * src ("under"), no depth test. Start from
    // a framebuffer cleared to transparent black, composite the nearest layer first.
    Under,
};

// The programs of plain GL drawing. Draws go to the bound framebuffer (Framebuffer::bind).
class SceneRenderer {
public:
    // `assembler` may be null (the library's default include paths).
    explicit SceneRenderer(const gv::gl::ShaderAssembler* assembler = nullptr);
    ~SceneRenderer();
    SceneRenderer(const SceneRenderer&) = delete;
    SceneRenderer& operator=(const SceneRenderer&) = delete;

    // Lambert + ambient, depth test GL_LESS with depth writes, back faces culled.
    // clipFromWorld = projection * view (gvexample::clipFromWorld(camera)).
    void drawLit(const Mesh& mesh, const glm::mat4& model, const Material& material, const glm::mat4& clipFromWorld,
                 const SceneLight& light = {}) const;

    enum class Faces { Front, Back, Both };
    // Depth only (colour writes off), GL_LESS: Front gives the nearest front face, Back the
    // nearest back face: for a closed convex mesh seen from outside, where rays enter and
    // leave it (the pair of a depth-peeled proxy or of a clip layer).
    // With `peelAfter` (a depth texture of the framebuffer's size), only faces behind its depth
    // count: called with the previous layer, the next layer of a depth peel.
    void drawDepth(const Mesh& mesh, const glm::mat4& model, const glm::mat4& clipFromWorld, Faces faces,
                   const gv::gl::Texture* peelAfter = nullptr) const;

    // Full-screen pass: premultiplied `color` and window `depth` (a RenderTarget's R32F depth
    // or a depth texture; may be null for Under), both the size of the bound framebuffer.
    void composite(const gv::gl::Texture& color, const gv::gl::Texture* depth, Composite mode) const;
    void composite(const gv::RenderTarget& target, Composite mode) const { composite(target.color, &target.depth, mode); }

private:
    struct Programs;
    std::unique_ptr<Programs> p_;
    GLuint emptyVao_ = 0;
};

gv::Camera withModel(gv::Camera camera, const glm::mat4& model);
inline glm::mat4 clipFromWorld(const gv::Camera& camera) { return camera.projection * camera.view; }
// A tree-space light direction (RenderOptions::lightDirection) that lights a volume placed by
// `model` like the world-space `worldDirection` lights meshes.
glm::vec3 treeLightDirection(const glm::mat4& model, const glm::vec3& worldDirection);

// [SECTION] depth layers
// Clipping by depth layers: renders `volume` once per interval between consecutive layers,
// [layers[k], layers[k + 1]] (RenderOptions::inputNearDepth and inputDepth; nullptr stands for
// the near plane first and the far plane last), with transfer function tfs[k] (the volume must
// have ShadingDesc::transferFunction), and composites the passes front to back (Composite::Under)
// into `out`, which it binds and clears to transparent black first. The layers are depth
// textures rasterised with the camera's projection * view (SceneRenderer::drawDepth), so the
// intervals are where rays are between two surfaces. layers.size() must be tfs.size() + 1.
// Each pass is one renderFrame (its own frame number: keep the cache large enough for all
// layers' bricks, or they evict each other). Returns the passes' statistics summed.
gv::FrameStats renderDepthLayers(gv::Volume& volume, const gv::Camera& camera, gv::RenderTarget& scratch,
                                 const std::vector<const gv::gl::Texture*>& layers,
                                 const std::vector<gv::TransferFunction>& tfs, const gv::RenderOptions& options,
                                 const SceneRenderer& renderer, const Framebuffer& out);
// Adds b's counts and times to a (a frame made of several passes).
void accumulate(gv::FrameStats& a, const gv::FrameStats& b);

// [SECTION] proxy volume
// A volume drawn by rasterising a proxy box whose fragment shader (gl_scene_proxy.glsl) traces
// it through gv/gigavoxels.glsl: only pixels of the box's footprint run a ray. The box is the
// back faces of a cube, so it works with the camera inside it; each ray starts at the near
// plane or where it enters the box and ends where it leaves. Rays are built from the draw's own
// matrices (uniforms), so one frame may draw many boxes and instances.
//
// Output: premultiplied colour blended "over" the framebuffer; gl_FragDepth = the window
// depth where opacity reached 0.5 (1 where it never did); GL_LEQUAL depth test with writes,
// like Composite::DepthTested. Fully transparent fragments are discarded.
// What a ProxyVolumeProgram is compiled with.
struct ProxyProgramDesc {
    // false compiles GV_NO_FEEDBACK: draws what is cached, outside beginFrame/endFrame.
    bool feedback = true;
    // GLSL defining `vec4 gv_shade(GvSample s)` (compiled with GV_CUSTOM_SHADE): per-sample
    // shading that may read the drawn instance's `vec4 gvx_instance_params` (ProxyInstance::
    // params, or draw's `params`) and `mat4 gvx_world_from_tree` (its volume model). Empty: the
    // library's shading (gv_shade_default).
    std::string shadeHookGlsl;
    const gv::gl::ShaderAssembler* assembler = nullptr;  // null: the library's include paths
};

// One instance of ProxyVolumeProgram::drawInstances.
struct ProxyInstance {
    glm::mat4 volumeModel{1.0f};  // tree space [0,1]^3 -> world
    glm::mat4 boxModel{1.0f};     // the proxy box [0,1]^3 -> world (volumeModel: the whole tree)
    glm::vec4 params{0.0f};       // the shade hook's gvx_instance_params
};

class ProxyVolumeProgram {
public:
    // Compiled with volume.glslDefines(): draw it with that volume (or one made with the same desc).
    ProxyVolumeProgram(const gv::Volume& volume, const ProxyProgramDesc& desc);
    // `feedback` false compiles GV_NO_FEEDBACK: draws what is cached, outside beginFrame/endFrame.
    ProxyVolumeProgram(const gv::Volume& volume, bool feedback = true, const gv::gl::ShaderAssembler* assembler = nullptr);
    ~ProxyVolumeProgram();
    ProxyVolumeProgram(const ProxyVolumeProgram&) = delete;
    ProxyVolumeProgram& operator=(const ProxyVolumeProgram&) = delete;

    // Draws into the bound framebuffer (width x height pixels). With feedback, call it between
    // volume.beginFrame(camera, width, height, options) and volume.endFrame(): the frame block
    // supplies the frame number, LOD and shading parameters, the rays' matrices come from the
    // arguments (so several draws of one frame may use different model matrices).
    // `camera.model` places the volume (tree space -> world); `boxModel` places the proxy box
    // [0,1]^3 -> world: the volume's own box when it equals camera.model, else a box that clips
    // the volume (it may be rotated against it).
    void draw(const gv::Camera& camera, const glm::mat4& boxModel, int width, int height,
              const glm::vec4& params = glm::vec4(0.0f)) const;
    void draw(const gv::Camera& camera, int width, int height) const { draw(camera, camera.model, width, height); }

    // Many placements of the volume in one instanced draw (camera.model is ignored): the same
    // cached tree seen through each instance's box. Rays of every instance ask for the level
    // their own footprint needs, so instances at the same distance share bricks. Instances are
    // drawn far to near (by box centre), which "over" blending of overlapping translucent boxes
    // needs.
    void drawInstances(const gv::Camera& camera, const std::vector<ProxyInstance>& instances, int width, int height) const;

private:
    void setDrawState() const;
    void resetDrawState() const;

    std::unique_ptr<gv::gl::ShaderAssembler> assembler_;  // with the hook's virtual file
    gv::gl::Defines defines_;
    gv::gl::Program program_;
    mutable gv::gl::Program instanced_;  // GVX_INSTANCED, built by the first drawInstances
    std::unique_ptr<Mesh> box_;
    mutable gv::gl::Buffer instanceBuffer_;
    mutable size_t instanceCapacity_ = 0;
};

// Rounds of one frame made by the user's own passes (draws or compute dispatches) over a
// width x height view: beginFrame, `pass`, endFrame; options.mode Quality repeats rounds until
// the rays ask for nothing (at most options.maxQualityRounds), other modes do one. Returns the
// rounds' statistics summed (converged: the last round's).
gv::FrameStats feedbackRounds(gv::Volume& volume, const gv::Camera& camera, int width, int height,
                              const gv::RenderOptions& options, const std::function<void()>& pass);
// The same for draws into `target`, which each round binds and clears to transparent black
// before `draw`.
gv::FrameStats drawFeedbackRounds(gv::Volume& volume, const gv::Camera& camera, const Framebuffer& target,
                                  const gv::RenderOptions& options, const std::function<void()>& draw);

} // namespace gvexample
