#include "spectral_scene.hpp"

#include "density_ball.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gvexample {

const char* spectralDisplayName(gv::SpectralOptions::Display display) {
    switch (display) {
    case gv::SpectralOptions::Display::Cie1931: return "cie";
    case gv::SpectralOptions::Display::RgbGroups: return "groups";
    case gv::SpectralOptions::Display::LogOpticalDepth: return "log-depth";
    }
    return "?";
}

std::string parseSpectralDisplay(const std::string& text, gv::SpectralOptions::Display& display) {
    using D = gv::SpectralOptions::Display;
    for (D d : {D::Cie1931, D::RgbGroups, D::LogOpticalDepth})
        if (text == spectralDisplayName(d)) {
            display = d;
            return "";
        }
    return text + ": use cie, groups or log-depth";
}

std::vector<float> dichroicAbsorption(const gv::SpectralOptions& o) {
    // The band's mean of the medium's spectrum, 1 nm steps: what a band of that width measures.
    auto at = [](float l) { return l > 640.0f ? 0.4f : (l > 490.0f && l < 570.0f) ? 4.0f : 48.0f; };
    std::vector<float> a(o.bands);
    for (uint32_t k = 0; k < o.bands; ++k) {
        const float lo = gv::bandLow(o, k), hi = gv::bandHigh(o, k);
        const int steps = std::max(1, int(std::ceil(hi - lo)));
        float sum = 0.0f;
        for (int i = 0; i < steps; ++i) sum += at(lo + (hi - lo) * (float(i) + 0.5f) / float(steps));
        a[k] = sum / float(steps);
    }
    return a;
}

Scene spectralScene(std::shared_ptr<SpectralSceneSettings> settings) {
    Scene scene;
    // The density ball without lighting: a filter shows what it lets through, not its surface.
    scene.producer = std::make_shared<DensityBallGpuProducer>();
    scene.configure = [](gv::VolumeDesc& desc) { desc = densityBallTree(desc, false); };
    scene.start = [settings](gv::Volume& volume) {
        // White, with the opacity per opacityLength that gives `density` extinction per tree
        // unit at density 1 (linear in the density in between, to first order).
        gv::TransferFunction tf;
        tf.opacityLength = 1.0f / 256.0f;
        tf.table = {glm::vec4(1.0f, 1.0f, 1.0f, 0.0f),
                    glm::vec4(1.0f, 1.0f, 1.0f, 1.0f - std::exp(-settings->density * tf.opacityLength))};
        volume.setTransferFunction(tf);
        std::printf("gv-13-spectral: %u bands, %s display\n", settings->bands, spectralDisplayName(settings->display));
    };
    scene.beforeFrame = [settings](gv::Volume& volume, int, int, gv::Camera&, gv::RenderOptions& ro) {
        gv::SpectralOptions& s = ro.spectral;
        s.bands = settings->bands;
        s.display = settings->display;
        s.emission = 0.0f;                       // it only absorbs
        s.backlight.assign(s.bands, 1.0f);       // a white light table behind it
        s.absorption = dichroicAbsorption(s);
        // The panel's density edits the transfer function's opacity: a render-time change.
        const float a = 1.0f - std::exp(-settings->density * volume.transferFunction().opacityLength);
        if (volume.transferFunction().table.back().a != a) {
            gv::TransferFunction tf = volume.transferFunction();
            tf.table.back().a = a;
            volume.setTransferFunction(tf);
        }
    };
    using I = SceneParameter::Invalidation;
    scene.parameters = {
        {"bands", 1.0f, 16.0f, 1.0f, [settings] { return float(settings->bands); },
         [settings](float v) { settings->bands = uint32_t(std::lround(std::fmin(std::fmax(v, 1.0f), 16.0f))); }, I::None},
        {"density", 0.5f, 32.0f, 0.5f, [settings] { return settings->density; }, [settings](float v) { settings->density = v; },
         I::None}};
    return scene;
}

} // namespace gvexample
