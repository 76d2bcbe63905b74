#include "gv/spectral.hpp"

#include "gv/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace gv {

namespace {

// A lobe of the fit: a Gaussian with one width below its centre and another above.
float lobe(float x, float centre, float below, float above) {
    const float t = (x - centre) / (x < centre ? below : above);
    return std::exp(-0.5f * t * t);
}

float srgbEncode(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

// XYZ -> linear sRGB (IEC 61966-2-1, D65).
glm::vec3 xyzToLinearSrgb(const glm::vec3& xyz) {
    return {3.2406f * xyz.x - 1.5372f * xyz.y - 0.4986f * xyz.z, -0.9689f * xyz.x + 1.8758f * xyz.y + 0.0415f * xyz.z,
            0.0557f * xyz.x - 0.2040f * xyz.y + 1.0570f * xyz.z};
}

std::string number(float v) { return std::to_string(v); }

} // namespace

glm::vec3 cie1931(float l) {
    return {1.056f * lobe(l, 599.8f, 37.9f, 31.0f) + 0.362f * lobe(l, 442.0f, 16.0f, 26.7f) - 0.065f * lobe(l, 501.1f, 20.4f, 26.2f),
            0.821f * lobe(l, 568.8f, 46.9f, 40.5f) + 0.286f * lobe(l, 530.9f, 16.3f, 31.1f),
            1.217f * lobe(l, 437.0f, 11.8f, 36.0f) + 0.681f * lobe(l, 459.0f, 26.0f, 13.8f)};
}

float bandLow(const SpectralOptions& o, uint32_t k) {
    return o.wavelengthMin + (o.wavelengthMax - o.wavelengthMin) * float(k) / float(o.bands);
}
float bandHigh(const SpectralOptions& o, uint32_t k) { return bandLow(o, k + 1); }
float bandCentre(const SpectralOptions& o, uint32_t k) { return 0.5f * (bandLow(o, k) + bandHigh(o, k)); }

uint32_t bandGroup(const SpectralOptions& o, uint32_t k) {
    if (o.bands == 1) return 3;
    const float c = bandCentre(o, k);
    return c >= 580.0f ? 0u : c >= 490.0f ? 1u : 2u;
}

std::vector<glm::vec4> spectralDisplayWeights(const SpectralOptions& o) {
    std::vector<glm::vec4> w(o.bands);
    if (o.display == SpectralOptions::Display::RgbGroups) {
        uint32_t count[4] = {};
        for (uint32_t k = 0; k < o.bands; ++k) ++count[bandGroup(o, k)];
        for (uint32_t k = 0; k < o.bands; ++k) {
            const uint32_t g = bandGroup(o, k);
            glm::vec3 rgb = g == 3 ? glm::vec3(1.0f) : glm::vec3(0.0f);
            if (g < 3) rgb[int(g)] = 1.0f / float(count[g]);
            w[k] = glm::vec4(rgb, float(g));
        }
        return w;
    }
    glm::vec3 white(0.0f);
    for (uint32_t k = 0; k < o.bands; ++k) {
        // The band's integral of the matching functions, 1 nm steps at their midpoints.
        const float lo = bandLow(o, k), hi = bandHigh(o, k);
        const int steps = std::max(1, int(std::ceil(hi - lo)));
        glm::vec3 xyz(0.0f);
        for (int i = 0; i < steps; ++i) xyz += cie1931(lo + (hi - lo) * (float(i) + 0.5f) / float(steps));
        xyz *= (hi - lo) / float(steps);
        const glm::vec3 rgb = xyzToLinearSrgb(xyz);
        w[k] = glm::vec4(rgb, float(bandGroup(o, k)));
        white += rgb;
    }
    // White balance: radiance 1 in every band is (1, 1, 1).
    for (glm::vec4& v : w)
        for (int c = 0; c < 3; ++c) v[c] = white[c] != 0.0f ? v[c] / white[c] : 0.0f;
    return w;
}

glm::vec4 spectralPixelColour(const SpectralOptions& o, const std::vector<float>& radiance, const std::vector<float>& transmittance) {
    const std::vector<glm::vec4> w = spectralDisplayWeights(o);
    const bool backlight = !o.backlight.empty();
    glm::vec3 rgb(0.0f);
    float meanT = 0.0f, depthSum = 0.0f, depthOfBand = 0.0f;
    for (uint32_t k = 0; k < o.bands; ++k) {
        const float light = radiance[k] + (backlight ? transmittance[k] * o.backlight[k] : 0.0f);
        rgb += light * glm::vec3(w[k]);
        meanT += transmittance[k];
        const float depth = -std::log(std::max(transmittance[k], 1e-30f));
        depthSum += depth;
        if (int(k) == o.logDepthBand) depthOfBand = depth;
    }
    meanT /= float(o.bands);
    if (o.display == SpectralOptions::Display::LogOpticalDepth) {
        const float depth = o.logDepthBand < 0 ? depthSum / float(o.bands) : depthOfBand;
        const float v = std::clamp((std::log10(std::max(depth, 1e-30f)) + 2.0f) / 4.0f, 0.0f, 1.0f);
        return glm::vec4(glm::vec3(v), 1.0f);
    }
    const float alpha = backlight ? 1.0f : 1.0f - meanT;
    if (o.display == SpectralOptions::Display::Cie1931) rgb = glm::vec3(srgbEncode(rgb.r), srgbEncode(rgb.g), srgbEncode(rgb.b));
    return glm::vec4(glm::min(glm::clamp(rgb, 0.0f, 1.0f), glm::vec3(alpha)), alpha);
}

void validateSpectralOptions(const SpectralOptions& o) {
    if (o.bands == 0) return;
    if (o.bands > kMaxSpectralBands)
        throw Error(ErrorCode::BadArgument, "RenderOptions::spectral.bands = " + std::to_string(o.bands) +
                                            ": give 1 to 16 bands (0 = the RGB renderer)");
    if (!(std::isfinite(o.wavelengthMin) && std::isfinite(o.wavelengthMax) && o.wavelengthMin > 0.0f &&
          o.wavelengthMax > o.wavelengthMin))
        throw Error(ErrorCode::BadArgument, "RenderOptions::spectral.wavelengthMin / wavelengthMax = " + number(o.wavelengthMin) +
                                            " / " + number(o.wavelengthMax) + ": give 0 < min < max nanometres (e.g. 380 and 730)");
    auto perBand = [&](const std::vector<float>& v, const char* field) {
        if (v.empty()) return;
        if (v.size() != o.bands)
            throw Error(ErrorCode::BadArgument, std::string("RenderOptions::spectral.") + field + " has " +
                                                std::to_string(v.size()) + " values for " + std::to_string(o.bands) +
                                                " bands: give one per band (or none)");
        for (size_t k = 0; k < v.size(); ++k)
            if (!std::isfinite(v[k]) || v[k] < 0.0f)
                throw Error(ErrorCode::BadArgument, std::string("RenderOptions::spectral.") + field + "[" + std::to_string(k) +
                                                    "] = " + number(v[k]) + ": values must be finite and >= 0");
    };
    perBand(o.absorption, "absorption");
    perBand(o.backlight, "backlight");
    if (!std::isfinite(o.emission) || o.emission < 0.0f)
        throw Error(ErrorCode::BadArgument, "RenderOptions::spectral.emission = " + number(o.emission) + ": give a finite value >= 0");
    using D = SpectralOptions::Display;
    if (o.display != D::Cie1931 && o.display != D::RgbGroups && o.display != D::LogOpticalDepth)
        throw Error(ErrorCode::BadArgument, "RenderOptions::spectral.display = " + std::to_string(int(o.display)) +
                                            " is not a SpectralOptions::Display: use Cie1931, RgbGroups or LogOpticalDepth");
    if (o.logDepthBand < -1 || o.logDepthBand >= int(o.bands))
        throw Error(ErrorCode::BadArgument, "RenderOptions::spectral.logDepthBand = " + std::to_string(o.logDepthBand) +
                                            ": give a band in 0.." + std::to_string(o.bands - 1) + " or -1 for their mean");
}

} // namespace gv
