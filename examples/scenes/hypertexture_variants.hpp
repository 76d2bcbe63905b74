// Hypertextures on gv/noise.glsl (examples/04-hypertexture, docs/tutorials/04-hypertexture.md):
// one sphere, five ways of putting noise on it, which differ in what is computed where.
//
//   density   sphere x fbm: a semi-transparent cloud-like ball (RGBA8 colour * opacity).
//   skin      Perlin & Hoffert's model: D(p) = R - |p - c| + s * fbm(p * f), an opaque surface
//             where D > 0 with a one-voxel soft edge. Node oracle: the full amplitude bound only.
//   lazy      the same field and image; the oracle also bounds the noise over the node box
//             (value at the centre + Lipschitz spread per octave, then, where that cannot decide,
//             branch and bound on a lattice with the noise's curvature bound) and answers
//             EMPTY / CONSTANT where the surface cannot be: about a third fewer bricks.
//   inherit   the same field; each level adds its new octaves to the sum its parent stored in an
//             R32F channel (gv/parent.glsl) instead of recomputing all of them.
//   dynamic   the producer stores only the base sphere (R16F signed distance within a skin wide
//             enough for the largest amplitude); a renderer hook adds the noise at every sample,
//             so amplitude, frequency and offset change the image without producing a brick.
//
// Band limit (all variants): a level with voxels of side v uses the octaves whose wavelength
// 1 / (f * lacunarity^o) is at least 2 v. Normals: skin, lazy and inherit store the field's
// (tetrahedral differences in the producer), the dynamic hook differentiates its own field, and
// density takes the renderer's gradient of its opacity. The C++ functions below are the twins of
// hypertexture_variants.glsl.
#pragma once

#include <gv/gl/objects.hpp>
#include <gv/producer.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>

#include <memory>
#include <string>
#include <vector>

namespace gvexample {

enum class HyperVariant { Density = 0, Skin = 1, Lazy = 2, Inherit = 3, Dynamic = 4 };

const char* hyperVariantName(HyperVariant v);
// Parses "density", "skin", "lazy", "inherit", "dynamic"; false for anything else.
bool parseHyperVariant(const std::string& name, HyperVariant& out);
std::vector<std::string> hyperVariantNames();

struct HyperParams {
    glm::vec3 centre{0.5f};
    float radius = 0.3f;
    float amplitude = 0.1f;      // s: skin thickness (density: width of the rim ramp)
    float frequency = 3.0f;      // f: octave 0 per tree unit (wavelength 1/3 of the tree)
    int octaves = 6;             // O: octaves of the finest levels
    float lacunarity = 2.0f;
    float gain = 0.5f;
    glm::vec3 offset{0.0f};      // noise-space translation (dynamic --animate moves it)
    float rampOffset = -0.25f;   // coverage = clamp(rampOffset + D / voxel, 0, 1)
    glm::vec3 colour{0.80f, 0.66f, 0.50f};
    float extinction = 40.0f;    // density: opacity per tree unit at density 1
    float maxAmplitude = 0.0f;   // dynamic: the stored skin holds amplitudes up to this (0: amplitude)
    int lazyDepth = 4;           // lazy oracle: bisect the bordered box up to this often (0: interval only)
    // inherit: keep the sum in the bricks within this many voxels (in D) of the soft edge and its
    // normal band, a "compute it yourself" sentinel beyond; < 0: everywhere. Kept sums make a
    // brick non-uniform (the library turns only bricks uniform in every channel constant), so
    // each voxel of band costs bricks (docs/tutorials/04-hypertexture.md).
    float inheritBand = 0.0f;
    glm::vec3 cloudColour{0.93f, 0.95f, 1.0f};  // density
    // skin, lazy, inherit: normals computed by the producer (tetrahedral differences of D, four
    // more field evaluations where coverage > 0) and stored in an RGBA8 channel; false: the
    // renderer's central differences of the stored opacity (gv::NormalSource::Gradient).
    bool storedNormals = true;
    bool countSums = false;      // inherit: count inherited / fresh sums (an atomic per sum)
};

// Octaves a level with voxels of side `voxelSize` uses.
int hyperOctavesAt(const HyperParams& h, float voxelSize);
// gv::noise::fbm(p * f + offset, octaves) and the field D_n(p) = R - |p - c| + s * fbm (> 0 inside).
float hyperFbm(const HyperParams& h, const glm::vec3& p, int octaves);
float hyperField(const HyperParams& h, const glm::vec3& p, int octaves);
float hyperCoverage(const HyperParams& h, float d, float voxelSize);
// The node oracles' intervals of D over the box grown by one voxel, for the box's level and
// every finer one (x = lower, y = upper bound): skin (full amplitude bound) and lazy.
glm::vec2 hyperSkinInterval(const HyperParams& h, const gv::NodeBox& box, uint32_t brickSize = 8);
glm::vec2 hyperLazyInterval(const HyperParams& h, const gv::NodeBox& box, uint32_t brickSize = 8);
// The lazy oracle's second stage, for boxes its interval leaves open: branch and bound over the
// bordered box (hypertexture_variants.glsl, htv_lazy_refine). Empty or Constant only when that
// holds at this level and every finer one, else Data.
gv::NodeKind hyperLazyRefine(const HyperParams& h, const gv::NodeBox& box, uint32_t brickSize = 8);
// Limits of the lazy refinement (HTV_LAZY_MAX_DEPTH, HTV_MAX_OCTAVES, HTV_LAZY_STACK in the GLSL).
inline constexpr int kHyperLazyMaxDepth = 5;
inline constexpr int kHyperMaxOctaves = 12;
inline constexpr int kHyperLazyStack = 7 * kHyperLazyMaxDepth + 1;
// What the oracle of `variant` answers for a node (Empty / Constant / Data).
gv::NodeKind hyperClassify(const HyperParams& h, HyperVariant variant, const gv::NodeBox& box, uint32_t brickSize = 8);
// Density of the density variant (0..1): clamp((R - r) / s, 0, 1) * clamp(0.35 + 2 fbm, 0, 1).
float hyperDensity(const HyperParams& h, const glm::vec3& p, int octaves);

// CPU reference: marches D_n along a ray (tree space, unit dir) over [t0, t1] with steps
// bounded by D's Lipschitz constant, returns the first t where D >= threshold, or -1.
float hyperTrace(const HyperParams& h, int octaves, float threshold, const glm::vec3& origin, const glm::vec3& dir,
                 float t0, float t1, int maxSteps = 4096);

class HyperProducer final : public gv::GpuProducer {
public:
    HyperProducer(HyperVariant variant, HyperParams p = {});
    std::string name() const override;
    std::string glsl() const override;
    void setUniforms(const gv::gl::Program& program) const override;
    bool readsParentBrick() const override { return variant_ == HyperVariant::Inherit; }
    HyperVariant variant() const { return variant_; }
    const HyperParams& params() const { return p_; }
    // Parameters are uniforms: no recompilation, but cached bricks hold the old field, so call
    // Volume::clearCache() (or invalidate) after changing them.
    void setParams(const HyperParams& p);

    // Inherit only: bricks whose parent's brick was resident / not (the root, an evicted or never
    // loaded parent), and with HyperParams::countSums the sums (voxel evaluations and normal taps)
    // that added octaves to the parent's / that computed every octave (no parent, or the parent's
    // sentinel). Waits for the GPU.
    struct InheritCounts { uint64_t inherited = 0, afresh = 0, voxelsInherited = 0, voxelsAfresh = 0; };
    InheritCounts inheritCounts() const;

private:
    HyperVariant variant_;
    HyperParams p_;
    mutable gv::gl::Buffer counts_;  // inherit: made on first use (needs the context)
};

// Sets the tree's channels and shading for a variant: RGBA8 colour with gradient normals
// (density); RGBA8 colour + RGBA8 normal (skin, lazy; without the normal channel and with gradient
// normals when !storedNormals), + R32F sum (inherit); or R16F base distance + the noise hook
// (dynamic), whose uniforms are read from `live` before every render (edit it between frames).
// `live` also gives storedNormals (the producer's params must agree).
void configureHyperTree(gv::VolumeDesc& desc, HyperVariant variant, std::shared_ptr<const HyperParams> live);

// The GLSL of the dynamic variant's renderer hook (gv::ShadingDesc::hookGlsl).
std::string hyperHookGlsl();
void setHyperUniforms(const gv::gl::Program& program, const HyperParams& h);

} // namespace gvexample
