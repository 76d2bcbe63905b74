// The spectral scene (examples/13-spectral, docs/tutorials/13-spectral.md; the viewer's list): a
// ball of a dichroic medium on a white light table, rendered in K wavelength bands
// (RenderOptions::spectral). Its absorption has a window in the green and a clearer, narrower
// one in the deep red, like pumpkin-seed oil: light that crosses little of it (the rim) comes
// out green, light that crosses much (the centre) red, because the green window closes first.
// Three RGB channels average each window with the opaque wavelengths around it, and the shift
// is lost (--bands 3 shows it).
#pragma once

#include "harness.hpp"

#include <gv/spectral.hpp>

#include <memory>
#include <string>
#include <vector>

namespace gvexample {

struct SpectralSceneSettings {
    uint32_t bands = 16;                                              // 1..16
    gv::SpectralOptions::Display display = gv::SpectralOptions::Display::Cie1931;
    float density = 4.0f;   // extinction per tree unit where the ball's density is 1, at absorption 1
};

// The scene's tree depth: the ball's density is linear, level 5 holds all of it.
inline constexpr uint32_t kSpectralSceneDepth = 5;

// "cie", "groups", "log-depth"; parseSpectralDisplay returns "" or the fix.
const char* spectralDisplayName(gv::SpectralOptions::Display display);
std::string parseSpectralDisplay(const std::string& text, gv::SpectralOptions::Display& display);

// The dichroic medium's absorption per band (relative; 1 = the grey density's extinction), the
// band's mean of a spectrum that is 4 in 490..570 nm, 0.4 above 640 nm and 48 elsewhere.
// tests/gl/test_spectral.cpp uses the same.
std::vector<float> dichroicAbsorption(const gv::SpectralOptions& options);

// The scene and its panel (bands, PageUp / PageDown; density): neither produces anything again,
// the bands are how the same bricks are marched.
Scene spectralScene(std::shared_ptr<SpectralSceneSettings> settings);

} // namespace gvexample
