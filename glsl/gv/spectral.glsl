// Spectral rendering (GV_SPECTRAL_BANDS = K, 1..16; gv::RenderOptions::spectral): the march
// carries K wavelength bands of radiance and transmittance instead of one RGB colour and one
// opacity, so that a medium whose absorption depends on wavelength filters light as it does in
// nature (dichromatism: a colour that changes with thickness, which three averaged channels
// cannot follow). Included by gv/cone_march.glsl; the display conversion (CIE 1931 colour
// matching into sRGB, the bands' RGB groups, or a log optical-depth view) is the post pass
// gv/spectral_display.comp.
//
// Per sample the medium gives, per band k (gv_spectrum, or a hook's with GV_CUSTOM_SPECTRUM):
//   extinction[k]  per tree-space unit length
//   source[k]      radiance the medium adds per unit of its own opacity (a straight colour)
// and a segment of length dt composites  a = 1 - exp(-extinction dt),
//   radiance[k] += transmittance[k] a source[k],  transmittance[k] *= 1 - a.
#ifndef GV_SPECTRAL_GLSL
#define GV_SPECTRAL_GLSL

#if GV_SPECTRAL_BANDS < 1 || GV_SPECTRAL_BANDS > 16
#error "GV_SPECTRAL_BANDS must be 1..16"
#endif

#include "gv/spectral_params.glsl"

// Public: band k's share of a straight RGB colour, by the band's RGB group (red: the long
// wavelengths, green the middle, blue the short, or their mean for a single band;
// gv_spectral_to_rgb[k].w): what a sample's colour emits in the band.
float gv_band_of_rgb(vec3 rgb, uint k) {
    uint group = uint(gv_spectral_to_rgb[k].w);
    return group == 0u ? rgb.r : group == 1u ? rgb.g : group == 2u ? rgb.b : (rgb.r + rgb.g + rgb.b) / 3.0;
}

// Public: the library's spectrum of a shaded sample (straight colour, opacity per voxel of
// s.voxelSize): its grey extinction -ln(1 - a) / voxelSize scaled by the frame's absorption
// spectrum, and its colour, by RGB group, scaled by the frame's emission.
void gv_spectrum_default(GvSample s, vec4 shaded, out float extinction[GV_SPECTRAL_BANDS],
                         out float source[GV_SPECTRAL_BANDS]) {
    float grey = -log(max(1.0 - shaded.a, 1e-7)) / s.voxelSize;
    for (uint k = 0u; k < GV_SPECTRAL_BANDS; ++k) {
        extinction[k] = grey * gv_spectral_absorption[k];
        source[k] = gv_band_of_rgb(shaded.rgb, k) * gv_spectral_params.x;
    }
}

#ifdef GV_CUSTOM_SPECTRUM
// The user's (gv::ShadingDesc::hookSpectrum), defined before or after this file.
void gv_spectrum(GvSample s, vec4 shaded, out float extinction[GV_SPECTRAL_BANDS], out float source[GV_SPECTRAL_BANDS]);
#else
void gv_spectrum(GvSample s, vec4 shaded, out float extinction[GV_SPECTRAL_BANDS], out float source[GV_SPECTRAL_BANDS]) {
    gv_spectrum_default(s, shaded, extinction, source);
}
#endif

#endif // GV_SPECTRAL_GLSL
