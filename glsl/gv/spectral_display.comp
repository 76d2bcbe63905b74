// The display pass of spectral renders (GV_SPECTRAL_BANDS; gv::SpectralOptions::display): the
// bands render.comp left per pixel (radiance, then transmittance, four per layer) into the
// colour image. With the backlight on, the light behind the volume is what each band's
// transmittance lets through, and the image is opaque; without it the image is premultiplied,
// its opacity one minus the mean transmittance.
//   CIE          sum of the bands' radiance times their CIE 1931 weights (integrated over each
//                band, into linear sRGB, white-balanced so that a flat spectrum is white), then
//                the sRGB transfer curve
//   GROUPS       each channel the mean of its group of bands, no curve: K bands shown as the RGB
//                renderer would (flat spectra give its image)
//   LOG_DEPTH    log10 of the optical depth -ln(transmittance), of one band or their mean,
//                -2..2 as black..white
#include "gv/spectral_params.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba32f, binding = GV_IMAGE_BANDS) uniform readonly image2DArray gv_in_bands;
layout(rgba8, binding = GV_IMAGE_COLOR) uniform writeonly image2D gv_out_color;

float gv_srgb_encode_(float c) {
    c = clamp(c, 0.0, 1.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, imageSize(gv_out_color)))) return;
    const uint layers = (GV_SPECTRAL_BANDS + 3u) / 4u;
    bool backlight = gv_spectral_params.y > 0.0;
    uint display = uint(gv_spectral_params.z);
    vec3 rgb = vec3(0.0);
    float meanTransmittance = 0.0, depthSum = 0.0, depthOfBand = 0.0;
    for (uint layer = 0u; layer < layers; ++layer) {
        vec4 radiance = imageLoad(gv_in_bands, ivec3(pixel, int(layer)));
        vec4 transmittance = imageLoad(gv_in_bands, ivec3(pixel, int(layers + layer)));
        for (uint c = 0u; c < 4u && layer * 4u + c < GV_SPECTRAL_BANDS; ++c) {
            uint k = layer * 4u + c;
            float light = radiance[c] + (backlight ? transmittance[c] * gv_spectral_backlight[k] : 0.0);
            rgb += light * gv_spectral_to_rgb[k].xyz;
            meanTransmittance += transmittance[c];
            float depth = -log(max(transmittance[c], 1e-30));
            depthSum += depth;
            if (float(k) == gv_spectral_params.w) depthOfBand = depth;
        }
    }
    meanTransmittance /= float(GV_SPECTRAL_BANDS);
    vec4 color;
    if (display == GV_SPECTRAL_DISPLAY_LOG_DEPTH) {
        float depth = gv_spectral_params.w < 0.0 ? depthSum / float(GV_SPECTRAL_BANDS) : depthOfBand;
        float v = clamp((log(max(depth, 1e-30)) / log(10.0) + 2.0) / 4.0, 0.0, 1.0);
        color = vec4(vec3(v), 1.0);
    } else {
        float alpha = backlight ? 1.0 : 1.0 - meanTransmittance;
        if (display == GV_SPECTRAL_DISPLAY_CIE)
            rgb = vec3(gv_srgb_encode_(rgb.r), gv_srgb_encode_(rgb.g), gv_srgb_encode_(rgb.b));
        color = vec4(min(rgb, vec3(alpha)), alpha);  // premultiplied: no channel above its opacity
    }
    imageStore(gv_out_color, pixel, color);
}
