// Independent references for the procedural scenes (tests/gl/test_csg.cpp, test_mandelbulb.cpp):
// primary rays like the renderer's (gv_pixel_ray_with: pixel centres unprojected through
// inverse(P V M), from the near plane, clipped to the unit cube, the cone the pixel footprint),
// lit with the renderer's default formula (gv_shade_default: ambient + (1 - ambient) Lambert
// from RenderOptions::lightDirection, Blinn-Phong where RenderOptions::specular > 0). No tree:
// no nodes, bricks, oracle, atlas or cache.
//
// Two kinds, for two questions:
//   references   the field itself: the CSG's surface found by sphere tracing its C++ twin, lit
//                with the analytic gradient; the Mandelbulb's opacity ramp (the producer's
//                clamp(1 - DE / voxel, 0, 1) at the level the cone asks for, continuous) marched
//                through its GLSL estimate. Compared with gv::countOutliers and a PSNR.
//   voxel models one ray at a time, the producer's voxels (the C++ twins of gv_produce_voxel at
//                the voxel centres of the level's regular grid) reconstructed as the renderer
//                documents it (trilinear, the coarser level blended in, normals stored or from
//                the opacity gradient, front-to-back compositing). They explain a pixel where
//                render and reference disagree by what voxels do to a field (a crease's blended
//                normal, an orbit trap's colour filtered over a voxel); a pixel they do not explain
//                is a defect of the tree, the producer's oracle or the renderer. Their limits:
//                they filter in float (llvmpipe's atlas rounds RGBA8 filtering to 8 bits, which
//                makes gradient normals of a faint fine level noisy) and evaluate the C++ twins
//                (the Mandelbulb's orbit trap is chaotic near the surface): at 256^2, 13 of the
//                Mandelbulb's 19k pixels differ from its model by more than 24 steps (up to 35;
//                9 from the rounding, 3 from the trap), none of them a window outlier; the CSG
//                scene's model agrees within 6 steps everywhere.
#pragma once

#include "common/image_check.hpp"

#include "csg.hpp"
#include "mandelbulb.hpp"

#include <gv/image.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <functional>
#include <string>
#include <vector>

namespace gvtest {

// A primary ray (tree space). tMin >= tMax: it misses the unit cube.
struct PixelRay {
    glm::vec3 origin{0.0f}, dir{0.0f, 0.0f, 1.0f};
    float tMin = 0.0f, tMax = -1.0f;
    float coneNear = 0.0f, coneSlope = 0.0f;  // the pixel footprint: coneNear + coneSlope * t
    float cone(float t) const { return coneNear + coneSlope * t; }
};

// The ray through window position `pixel` (pixel centres at +0.5, y up as in GL) of a camera given
// by inverse(P V M); the footprint is measured from the pixel to the right, as the renderer's.
PixelRay pixelRay(const glm::mat4& treeFromNdc, const glm::vec2& pixel, const glm::vec2& viewport);
// The ray through the centre of image pixel (x, row), row 0 the top.
PixelRay imagePixelRay(const gv::Camera& camera, int width, int height, int x, int row);

// gv_shade_default: straight `colour` lit with unit tree-space `normal` (0: ambient only);
// `toEye` is the unit direction towards the eye (-ray direction).
glm::vec3 shadeDefault(const glm::vec3& colour, const glm::vec3& normal, const glm::vec3& toEye,
                       const gv::RenderOptions& options);

// [SECTION] References

// What a reference ray sees: false for a miss, else the lit straight colour in `rgb`.
using SurfaceShader = std::function<bool(const PixelRay& ray, glm::vec3& rgb)>;

// Premultiplied RGBA, row 0 the top (like gv::readTexture). One ray per pixel centre; pixels
// where that image has a step (alpha, or a channel more than `edgeStep` from an 8-neighbour) are
// rendered again with `edgeSamples`^2 rays spread over the pixel (each with the whole pixel's
// footprint), which anti-aliases silhouettes and colour edges at a fraction of the cost of
// supersampling everything. `raysTraced` (optional) receives the number of rays.
gv::Image renderSurfaceReference(const gv::Camera& camera, int width, int height, const SurfaceShader& shade,
                                 int edgeSamples = 4, int edgeStep = 8, size_t* raysTraced = nullptr);

// The CSG scene: csgTrace of the C++ twin of the field (unclamped) to 1e-5, the colour and the
// normalised analytic gradient of csgEvaluate at the hit (what the producer stores as voxel colour
// and normal), lit by shadeDefault.
gv::Image renderCsgReference(const gvexample::CsgScene& scene, const gv::Camera& camera, int width, int height,
                             const gv::RenderOptions& options = {}, size_t* raysTraced = nullptr);

// The Mandelbulb, on the GPU (the iteration is chaotic and 2^16 rays of it take seconds on one
// CPU core; the estimate is the producer's own GLSL, mb_estimate): one ray per pixel centre (the
// renderer casts one too, anti-aliased by the one-voxel ramp, which the reference shares). Along
// it the producer's opacity clamp(1 - DE / voxel, 0, 1) at the voxel side of the level the cone
// asks for (RenderOptions::lodBias, apertureScale, maxDepth or `maxDepth`), the coarser level
// (twice the voxel) blended in by 1 - fract(lod) as the renderer blends levels, composited front
// to back with the renderer's opacity correction in steps of stepFactor * max(voxel, footprint) to
// the opacity threshold; sphere tracing where DE says the ramp is further. Each sample: the orbit
// trap's colour there, the normal from central differences of the opacity 1.25 voxels each way
// (the renderer's gradient normals, gradientSign -1, differentiate the trilinear reconstruction
// one voxel each way). `hits` (optional, row 0 the bottom as GL's depth): per pixel the ray
// parameter where opacity first reached 0.5 (-1: never) and the footprint there. Needs a GL
// context.
gv::Image renderMandelbulbReference(const gvexample::MandelbulbGpuProducer& producer, const gv::Camera& camera,
                                    int width, int height, const gv::RenderOptions& options, uint32_t maxDepth,
                                    std::vector<glm::vec2>* hits = nullptr, uint32_t brickSize = 8);

// [SECTION] Voxel models

// A producer's voxels for traceVoxelModel.
struct VoxelModel {
    // Premultiplied colour + opacity of the voxel centred at p of side `voxel`, and its stored
    // normal (unit or 0; ignored without storedNormals).
    std::function<void(const glm::vec3& p, float voxel, glm::vec4& colour, glm::vec3& normal)> voxel;
    // A lower bound of the distance from p to any sample whose taps (trilinear, gradient, the
    // coarser level's) meet a voxel of side `voxel` with opacity: a node whose centre is farther
    // than its half-diagonal is stepped over.
    std::function<float(const glm::vec3& p, float voxel)> skip;
    bool storedNormals = true;  // else gradient normals: -gradient of opacity (gradientSign -1)
    uint32_t maxDepth = 7, brickSize = 8, brickBorder = 1;
};

// One ray through the model, marched as gv_cone_march marches a converged tree, on the regular
// node grid of each level instead of the tree: at the point where the ray enters a node, the
// level of the footprint (ceil of the continuous LOD, clamped to maxDepth) and the fine weight
// fract(lod) (the coarser level, its opacity restated per fine voxel, blended in by 1 - it; stored
// normals blended with the same weight); nodes whose centre is farther than `skip` says from any
// opacity are stepped over; inside a node, samples from its entry face in steps of stepFactor *
// max(voxel, footprint) (one voxel where the sample is empty), trilinear on the level's grid
// (voxel centres at (i + 0.5) voxels), gradient normals from central differences of the fine
// opacity one voxel each way with the taps clamped to the node's brick (brickBorder voxels beyond
// its faces) as gv_sample_brick clamps them, shaded by shadeDefault, composited with the opacity
// correction (the last step cut at the node's face) to the opacity threshold. Premultiplied RGBA,
// unclamped. What it leaves out: the RGBA8 rounding of voxels and of their filtering (llvmpipe's
// atlas returns trilinear results rounded to 8 bits), the tree's own empty and constant nodes
// (stepped over without samples where the model samples transparent voxels).
glm::vec4 traceVoxelModel(const VoxelModel& model, const PixelRay& ray, const gv::RenderOptions& options);

// csgVoxel (both channels) of `scene`; skips by the field's distance (1-Lipschitz).
VoxelModel csgVoxelModel(const gvexample::CsgScene& scene, uint32_t maxDepth);
// mandelbulbVoxel with gradient normals; skips by the distance estimate.
VoxelModel mandelbulbVoxelModel(const gvexample::MandelbulbParams& params, uint32_t maxDepth);

// [SECTION] Comparisons

// Pixels of `actual` outside the range of `expected` over the (2 radius + 1)^2 pixels around
// them by more than `threshold` in some channel: a comparison that needs no edge band (a
// sub-pixel shift of a silhouette or a colour edge stays inside the range), so it covers surfaces
// whose detail makes nearly every pixel an edge of gv::countOutliers (the Mandelbulb at 256^2),
// and still sees an isolated dark or bright speck. Row 0 is the top.
struct WindowReport {
    size_t outliers = 0;
    int maxDeviation = 0;             // largest excess over the range, any channel
    std::vector<glm::ivec2> where;    // the outliers (x, row), row order
    gv::Image map;                    // expected at a third of its brightness, outliers yellow
};
WindowReport countWindowOutliers(const gv::Image& actual, const gv::Image& expected, int threshold = 24,
                                 int radius = 1);

// The pixels of `actual` that a voxel model does not explain: the model's pixel differs from
// `actual` by more than `threshold` in some channel.
struct Explanation {
    size_t checked = 0, unexplained = 0;
    int worst = 0;                    // largest difference to the model over the checked
    std::vector<glm::ivec2> where;    // the unexplained pixels
    std::vector<glm::vec4> model;     // the model's pixel there (premultiplied, 0..1)
};
Explanation explainPixels(const gv::Image& actual, const std::vector<glm::ivec2>& pixels, const VoxelModel& model,
                          const gv::Camera& camera, const gv::RenderOptions& options, int threshold = 24);

// A copy of a reference with alpha >= minAlpha raised to 255: the edge source of
// gv::countOutliers for a reference that composites up to the renderer's opacity threshold (0.99:
// alpha 253), where partial alpha would otherwise mark every opaque pixel as an edge.
gv::Image opaqueEdges(const gv::Image& reference, int minAlpha = 250);

// Pixels that gv::countOutliers compared (not in its edge band), and those of them where
// `reference` is opaque (alpha >= 250): how much of the surface the comparison saw.
struct CountedShare {
    size_t counted = 0, countedOpaque = 0, opaque = 0;
};
CountedShare countedShare(const gv::OutlierReport& report, const gv::Image& reference);

// "N outliers among C counted pixels (K of the reference's O opaque ones), max deviation there M;
// PSNR P dB (floor F); W outside the reference's 3x3 range (max X), U of them not explained by
// the voxel model (worst V steps against it)": the common part of the reference cases' reports.
std::string describeReferenceCheck(const ImageCheck& check, const CountedShare& share, double psnrFloor,
                                   const WindowReport& window, const Explanation& why);

// MESSAGEs the first unexplained pixels (render, reference, voxel model) and, when any is
// unexplained, writes <name>_window.png (yellow: outside the reference's 3x3 range),
// <name>.actual.png and <name>.expected.png under the test output folder.
void reportUnexplained(const gv::Image& actual, const gv::Image& reference, const WindowReport& window,
                       const Explanation& why, const std::string& name);

} // namespace gvtest
