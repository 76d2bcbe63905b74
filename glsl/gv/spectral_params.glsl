// The frame's spectral parameters (gv::SpectralOptions, written by gv::Volume for renders with
// GV_SPECTRAL_BANDS): read by the march (gv/spectral.glsl) and the display pass
// (gv/spectral_display.comp). std430; the C++ side is Volume's SpectralBlock (src/gv/volume.cpp).
#ifndef GV_SPECTRAL_PARAMS_GLSL
#define GV_SPECTRAL_PARAMS_GLSL

#include "gv/layout.glsl"

layout(std430, binding = GV_BINDING_SPECTRAL) readonly buffer GvSpectral {
    vec4 gv_spectral_params;           // x: the samples' colour as emitted radiance (emission), y: backlight on (0/1),
                                       // z: display (GV_SPECTRAL_DISPLAY_*), w: the log view's band (-1 = their mean)
    float gv_spectral_absorption[16];  // per band: extinction of a grey sample times this
    float gv_spectral_backlight[16];   // per band: radiance behind the volume (backlight on)
    vec4 gv_spectral_to_rgb[16];       // per band: linear RGB display weights (xyz), w its RGB group (0 r, 1 g, 2 b, 3 all)
};

#endif // GV_SPECTRAL_PARAMS_GLSL
