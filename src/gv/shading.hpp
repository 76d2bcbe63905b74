// Render-time shading: what the renderer computes per sample instead of
// what producers store. Everything here is applied while rays march, so changing it never
// re-produces a brick — the other side of the producer-vs-renderer trade-off.
//
//   ShadingDesc        per tree, fixed when the Volume is made: where normals come from,
//                      whether a transfer function colours the samples, and an optional GLSL
//                      hook that replaces the sample shading (gv_shade) with the user's.
//   TransferFunction   colour + opacity LUT over a scalar domain; Volume::setTransferFunction
//                      uploads it between frames.
//   RenderOptions      (volume.hpp) per frame: light, ambient, specular strength and exponent.
#pragma once

#include <glm/glm.hpp>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace gv {

namespace gl { class Program; }

enum class NormalSource {
    Auto,      // Stored when channel 1 exists and is RGBA8, else None
    None,      // unlit: the stored (or transfer-function) colour as is
    Stored,    // channel 1 holds the normal (RGBA8, n * 0.5 + 0.5): memory and production time
    Gradient,  // central differences of channel 0's scalar in the renderer: six taps per sample
};

struct ShadingDesc {
    NormalSource normals = NormalSource::Auto;
    // Gradient only: normal = gradientSign * gradient. Densities grow inwards (-1); signed
    // distances grow outwards (+1).
    float gradientSign = -1.0f;
    // Colour samples from the LUT of Volume::setTransferFunction, indexed by channel 0's scalar
    // (R16F/R32F: the value; RGBA8: alpha, read as a density).
    bool transferFunction = false;
    // Optional GLSL that defines `vec4 gv_shade(GvSample s)` (see glsl/gv/cone_march.glsl) and
    // any uniforms it reads; it may call gv_shade_default(s), gv_sample_brick, gv_noise ... It is
    // compiled into the library's renderer as "gv_render_hook.glsl".
    std::string hookGlsl;
    // The hook defines gv_shade (GV_CUSTOM_SHADE); false for a hook that only sets the stop or the
    // aperture below.
    bool hookShades = true;
    // The hook also defines `bool gv_stop(GvMarchResult r)` (GV_CUSTOM_STOP): where rays stop
    // marching (and so which nodes they ask for), instead of the opacity threshold.
    bool hookStops = false;
    // The hook also defines `float gv_cone_diameter(GvRay ray, float t)` (GV_CUSTOM_APERTURE): the
    // cone's tree-space diameter at t, which picks the level of detail rays sample and ask for
    // (depth of field, soft shadows), instead of the pixel footprint times apertureScale.
    bool hookAperture = false;
    // The hook also defines the brick type's marcher (GV_CUSTOM_BRICK_MARCH):
    //   void gv_march_brick(inout GvMarchResult r, GvRay ray, inout float t, GvBrickSegment b,
    //                       inout vec3 lastNormal)
    // which marches each loaded brick a ray meets, instead of the voxel brick type
    // (gv_march_voxel_brick, which it may call for bricks that hold voxels: several types in one
    // cache). The bricks stay the tree's fixed-size chunks (its channels); what their words mean
    // is the hook's and its producer's (docs/architecture.md, "Brick types of a volume"). A brick
    // whose words are all equal still turns its node constant (drawn as a voxel value): keep one
    // word different.
    bool hookMarchesBricks = false;
    // The hook also defines the medium's spectrum for spectral renders (GV_CUSTOM_SPECTRUM;
    // RenderOptions::spectral, glsl/gv/spectral.glsl):
    //   void gv_spectrum(GvSample s, vec4 shaded, out float extinction[GV_SPECTRAL_BANDS],
    //                    out float source[GV_SPECTRAL_BANDS])
    // per band the extinction per tree unit and the radiance emitted per unit of opacity, from
    // the sample and its shaded colour (gv_spectrum_default(s, shaded, ...) is the library's).
    // The hook is compiled into RGB renders too: put gv_spectrum inside #ifdef GV_SPECTRAL_BANDS.
    bool hookSpectrum = false;
    // Channel 0's alpha is a value the hook turns into opacity (e.g. a coverage ramp it sharpens,
    // glsl/gv/mesh/coverage_shading.glsl), not opacity per voxel length: the two levels of a
    // sample blend it linearly instead of restating the coarse one's opacity per fine voxel
    // (GV_LINEAR_LEVEL_BLEND). Needs a hook that shades, and one that shows an alpha of 0 as
    // nothing: the checking mode (VolumeDesc::validateProducers) then still checks empty answers.
    bool linearLevelBlend = false;
    // Sets the hook's uniforms; called with the renderer bound before every render pass, so
    // parameters it reads take effect in the next frame without touching the cache.
    std::function<void(const gl::Program&)> setHookUniforms;
};

// A colour + opacity lookup table over [domainMin, domainMax], sampled linearly. Colours are
// straight (not premultiplied). Opacity is given per `opacityLength` tree units, so the image
// does not depend on the level of detail the renderer samples.
struct TransferFunction {
    std::vector<glm::vec4> table;  // >= 2 entries
    float domainMin = 0.0f, domainMax = 1.0f;
    float opacityLength = 1.0f / 256.0f;

    // Piecewise linear through (position in [0,1] of the domain, rgba) points, resampled to
    // `size` entries. Points need not be sorted; positions outside [0,1] are clamped.
    static TransferFunction fromPoints(std::vector<std::pair<float, glm::vec4>> points, size_t size = 256);
    // Named presets: "grey" (black transparent -> white opaque), "fire", "cool-warm", "bone".
    // Throws gv::Error (BadArgument) listing the names for an unknown one.
    static TransferFunction preset(const std::string& name);
    static std::vector<std::string> presetNames();
    // Text file: "domain MIN MAX", "opacity-length L", then "POSITION R G B A" rows (position in
    // [0,1] of the domain, straight colour); '#' starts a comment. Throws gv::Error (Io, BadFile)
    // naming the file, the line and the fix.
    static TransferFunction load(const std::string& path);
    // Writes every table entry as a row: load(save(tf)) gives the same table.
    void save(const std::string& path) const;

    // Linear lookup, as the GPU does it (for tests and CPU references).
    glm::vec4 lookup(float value) const;
    // Throws gv::Error (BadArgument) naming the field and the fix.
    void validate() const;
};

} // namespace gv
