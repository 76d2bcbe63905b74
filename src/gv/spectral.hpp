// Spectral rendering (seed §6.3.3, "special colour spaces"; RenderOptions::spectral,
// glsl/gv/spectral.glsl): the march carries K wavelength bands instead of RGB, and a post pass
// turns them into the colour image. What the bands are and how they are shown is described
// here; the CPU functions below are the display pass's arithmetic, for tests and for callers
// who want a band image's colour themselves.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace gv {

inline constexpr uint32_t kMaxSpectralBands = 16;  // GV_SPECTRAL_BANDS <= 16

struct SpectralOptions {
    // 0: the RGB renderer. 1..16: K bands of equal width over [wavelengthMin, wavelengthMax]
    // (nanometres), a render variant compiled with GV_SPECTRAL_BANDS = K.
    uint32_t bands = 0;
    float wavelengthMin = 380.0f, wavelengthMax = 730.0f;
    // Per band, the extinction of a grey sample (its opacity, per unit length) times this:
    // a medium that absorbs some wavelengths more than others. Empty: 1 in every band (grey).
    std::vector<float> absorption;
    // The samples' colour as radiance they emit, by RGB group (a band's channel: red for the
    // long wavelengths, green the middle, blue the short): 1 draws lit voxels as the RGB
    // renderer does, 0 a medium that only absorbs.
    float emission = 1.0f;
    // Per band, radiance behind the volume (a light table under a filter): the image is then
    // opaque, the backlight filtered by each band's transmittance. Empty: no backlight, a
    // premultiplied image over whatever is behind.
    std::vector<float> backlight;
    enum class Display {
        Cie1931,          // CIE 1931 colour matching into sRGB (white-balanced: a flat spectrum is white)
        RgbGroups,        // each channel the mean of its group of bands, no transfer curve: with flat
                          // spectra, the RGB renderer's image
        LogOpticalDepth,  // log10 of -ln(transmittance), -2..2 as black..white (logDepthBand, or the mean)
    };
    Display display = Display::Cie1931;
    int logDepthBand = -1;  // LogOpticalDepth: the band shown, -1 = the mean of all
};

// The CIE 1931 2-degree colour matching functions (x-bar, y-bar, z-bar) at a wavelength, by the
// multi-lobe Gaussian fit of Wyman, Sloan and Shirley (JCGT 2013); y-bar peaks near 1 at 555 nm.
glm::vec3 cie1931(float nanometres);
// Band k's wavelength range and centre for `options` (equal widths).
float bandLow(const SpectralOptions& options, uint32_t k);
float bandHigh(const SpectralOptions& options, uint32_t k);
float bandCentre(const SpectralOptions& options, uint32_t k);
// Band k's RGB group: 0 red (centre >= 580 nm), 1 green (>= 490 nm), 2 blue; 3 (all three) when
// there is one band.
uint32_t bandGroup(const SpectralOptions& options, uint32_t k);
// Per band, the linear RGB the display pass adds per unit of its radiance (xyz) and its group (w):
// Cie1931, the colour matching functions integrated over the band (1 nm steps) into linear sRGB
// (D65 primaries), scaled per channel so that radiance 1 in every band gives (1, 1, 1);
// RgbGroups, 1 / (bands in the group) on the group's channel (a group of all three for K = 1).
std::vector<glm::vec4> spectralDisplayWeights(const SpectralOptions& options);
// The display pass for one pixel: the bands' radiance and transmittance (K each) to the
// premultiplied colour it writes, in [0, 1] (the backlight added, the sRGB curve applied for
// Cie1931).
glm::vec4 spectralPixelColour(const SpectralOptions& options, const std::vector<float>& radiance,
                              const std::vector<float>& transmittance);
// Throws gv::Error (BadArgument) naming the field and the fix.
void validateSpectralOptions(const SpectralOptions& options);

} // namespace gv
