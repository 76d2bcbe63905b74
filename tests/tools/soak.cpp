// gv_soak [--frames N] [--size S] [--cache-mb M] [--backend egl|osmesa]
//
// A long scripted orbit and zoom with small caches, as a test (issue "Robustness round 2"): two
// volumes drawn every frame, the Mandelbulb (GPU producer, gradient normals) and the simple
// sphere (CPU producer: worker threads, the staging ring), each one progressive round a frame, so
// every frame evicts what the last views needed and produces what this one needs. It fails
// (exit 1) when
//   - any frame leaves a GL error or throws;
//   - the resident memory grows after warm-up (one period of the camera path: every later frame
//     repeats a view already seen, so nothing should still be growing) by more than --rss-mb;
//   - back at the first view, the converged image differs from the first converged one.
// ctest runs 600 frames (2.5 camera periods) in the default suite (soak/short) and 10 000 under the label soak-long
// (`ctest -L soak-long`), which the default run leaves out.
#include "common/image_check.hpp"
#include "harness.hpp"
#include "mandelbulb.hpp"
#include "sphere.hpp"

#include "gv/error.hpp"
#include "gv/gl/context.hpp"
#include "gv/gl/gl.hpp"
#include "gv/gl/objects.hpp"
#include "gv/image.hpp"
#include "gv/volume.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

constexpr int kPathPeriod = 240;  // frames: the camera path repeats with this period

[[noreturn]] void usage(const std::string& why) {
    std::fprintf(stderr,
                 "gv_soak: %s\nusage: gv_soak [--frames N] [--size S] [--cache-mb M] [--rss-mb R] [--backend egl|osmesa]\n",
                 why.c_str());
    std::exit(2);
}

double residentMb() {
    // /proc/self/statm: size resident shared text lib data dt, in pages.
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (!f) return 0.0;
    unsigned long size = 0, resident = 0;
    const int n = std::fscanf(f, "%lu %lu", &size, &resident);
    std::fclose(f);
    return n == 2 ? double(resident) * double(sysconf(_SC_PAGESIZE)) / 1048576.0 : 0.0;
}

// Frame f of the path: one turn of azimuth per period, elevation swinging +-25 degrees, the
// distance zooming from 3.2 (whole object) to 1.25 (close to the surface) and back.
gv::Camera pathCamera(int f, float aspect) {
    const float phase = float(f % kPathPeriod) / float(kPathPeriod);
    const float twoPi = 6.2831853f;
    const float azimuth = 30.0f + 360.0f * phase;
    const float elevation = 20.0f + 25.0f * std::sin(twoPi * phase);
    const float distance = 2.225f + 0.975f * std::cos(2.0f * twoPi * phase);
    return gvexample::orbitCamera(azimuth, elevation, distance, aspect);
}

struct Soaked {
    std::string name;
    std::unique_ptr<gv::Volume> volume;
    gv::Image first;   // the first converged image of the start view
    int allowedStep = 0;            // largest difference allowed on return (atlas rounding)
    double allowedPixels = 0.0;     // fraction of the pixels that may differ by that step
    uint64_t evicted = 0, produced = 0, starved = 0;
    double renderMs = 0.0, productionMs = 0.0, totalMs = 0.0;
};

gv::Image converge(gv::Volume& v, gv::RenderTarget& target, const gv::Camera& camera, const std::string& name) {
    gv::RenderOptions quality;
    quality.mode = gv::RenderMode::Quality;
    quality.maxQualityRounds = 256;
    const gv::FrameStats s = v.renderFrame(camera, target, quality);
    gv::gl::checkGlError(name.c_str());
    if (!s.converged)
        throw gv::Error(gv::ErrorCode::BadArgument,
                        name + ": the start view did not converge in " + std::to_string(s.rounds) + " rounds (" +
                            std::to_string(s.starved) + " starved requests): raise --cache-mb");
    return gv::readTexture(target.color);
}

} // namespace

int main(int argc, char** argv) {
    // 64^2 and 6 MiB pools: each start view converges (about 1 500 of the Mandelbulb's 4 KB
    // bricks, 750 of the sphere's 8 KB ones) and every frame of the path evicts.
    int frames = 1000, size = 64;
    double cacheMb = 6.0, rssLimitMb = 1.0;
    std::string backend = "egl";
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come, also into a log
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        if (i + 1 >= argc) usage(flag + " needs a value");
        const std::string value = argv[++i];
        double d = 0.0;
        if (flag == "--backend") {
            backend = value;
            continue;
        }
        const bool whole = flag == "--frames" || flag == "--size";
        const std::string problem = whole ? gvexample::parseWholeNumber(value, flag == "--frames" ? 1 : 16, 1e7, d)
                                          : gvexample::parseNumber(value, 0.05, 4096, d);
        if (!problem.empty()) usage(flag + " " + problem);
        if (flag == "--frames") frames = int(d);
        else if (flag == "--size") size = int(d);
        else if (flag == "--cache-mb") cacheMb = d;
        else if (flag == "--rss-mb") rssLimitMb = d;
        else usage("unknown option " + flag);
    }

    try {
        gv::gl::ContextDesc cd;
        cd.width = cd.height = size;
        const auto parsed = gv::gl::parseBackend(backend);
        if (!parsed) usage("--backend " + backend + ": use egl, egl-device or osmesa");
        cd.backend = *parsed;
        std::unique_ptr<gv::gl::Context> context;
        try {
            context = gv::gl::Context::create(cd);
        } catch (const gv::Error& e) {
            if (e.code() != gv::ErrorCode::NoContext || std::getenv("GV_REQUIRE_GL")) throw;
            std::printf("[gv-skip] no GL context: %s\n", e.what());
            return 0;
        }

        std::vector<Soaked> volumes(2);
        volumes[0].name = "mandelbulb (GPU producer, atlas bricks)";
        volumes[1].name = "sphere (CPU producer, buffer bricks)";
        for (size_t i = 0; i < volumes.size(); ++i) {
            gv::VolumeDesc desc;
            desc.tree.maxDepth = 9;
            desc.tree.brickPoolBytes = size_t(cacheMb * 1048576.0);
            desc.tree.nodePoolBytes = std::max<size_t>(size_t(cacheMb * 1048576.0 / 16.0), 65536);
            desc.workerThreads = 2;
            // One volume per brick storage. Buffer bricks sample by integer addresses: the image on
            // return is identical. Atlas bricks sample through the texture unit at coordinates
            // that depend on the slot a brick landed in, which rounds differently: one 8-bit step
            // in a few pixels, allowed for that volume alone.
            desc.tree.brickStorage = i == 0 ? gv::BrickStorage::Atlas : gv::BrickStorage::Buffer;
            std::shared_ptr<const gv::Producer> producer;
            if (i == 0) {
                gvexample::configureMandelbulbTree(desc);
                producer = std::make_shared<gvexample::MandelbulbGpuProducer>();
            } else {
                producer = std::make_shared<gvexample::SphereCpuProducer>();
            }
            volumes[i].volume = std::make_unique<gv::Volume>(desc, producer);
            if (desc.tree.brickStorage == gv::BrickStorage::Atlas) {
                volumes[i].allowedStep = 1;
                volumes[i].allowedPixels = 0.002;
            }
        }
        gv::RenderTarget target(size, size);
        const gv::Camera start = pathCamera(0, 1.0f);
        for (Soaked& s : volumes) s.first = converge(*s.volume, target, start, s.name);
        std::printf("gv_soak: %d frames at %d^2, %.2f MiB brick pools (%u and %u bricks), path period %d frames\n",
                    frames, size, cacheMb, volumes[0].volume->layout().brickCount,
                    volumes[1].volume->layout().brickCount, kPathPeriod);

        const int warmUp = std::min(frames, kPathPeriod);
        double rssAfterWarmUp = 0.0, rssMax = 0.0;
        gv::RenderOptions progressive;
        for (int f = 0; f < frames; ++f) {
            const gv::Camera camera = pathCamera(f, 1.0f);
            for (Soaked& s : volumes) {
                const gv::FrameStats st = s.volume->renderFrame(camera, target, progressive);
                if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
                    std::fprintf(stderr, "gv_soak: frame %d, %s: GL error 0x%04x\n", f, s.name.c_str(), unsigned(e));
                    return 1;
                }
                s.evicted += st.tilesEvicted + st.slotsEvicted;
                s.produced += st.bricksProduced;
                s.starved += st.starved;
                s.renderMs += st.renderMs;
                s.productionMs += st.productionMs;
                s.totalMs += st.totalMs;
            }
            const double rss = residentMb();
            if (f + 1 == warmUp) rssAfterWarmUp = rss;
            if (f + 1 > warmUp) rssMax = std::max(rssMax, rss);
            if ((f + 1) % 1000 == 0 || f + 1 == warmUp || f + 1 == frames)
                std::printf("gv_soak: frame %d: resident %.1f MiB\n", f + 1, rss);
        }
        for (const Soaked& s : volumes)
            std::printf("gv_soak: %s: %llu bricks produced, %llu tiles and slots evicted, %llu requests starved; "
                        "ms/frame: render %.2f, production %.2f, total %.2f\n",
                        s.name.c_str(), (unsigned long long)s.produced, (unsigned long long)s.evicted,
                        (unsigned long long)s.starved, s.renderMs / frames, s.productionMs / frames, s.totalMs / frames);

        int failures = 0;
        for (Soaked& s : volumes) {
            // The eviction must have been real, or the soak tested nothing.
            if (s.evicted < uint64_t(frames) / 4) {
                std::fprintf(stderr, "gv_soak: %s: only %llu evictions in %d frames: lower --cache-mb\n",
                             s.name.c_str(), (unsigned long long)s.evicted, frames);
                ++failures;
            }
            const gv::Image back = converge(*s.volume, target, start, s.name);
            const gv::ImageDiff d = gv::compareImages(s.first, back);
            std::printf("gv_soak: %s, back at the start view: %zu pixels differ, max difference %d, mean %.4f\n",
                        s.name.c_str(), d.differingPixels, d.maxAbs, d.meanAbs);
            for (size_t p = 0, shown = 0; p < back.rgba.size() && shown < 4; p += 4) {
                if (std::equal(&back.rgba[p], &back.rgba[p] + 4, &s.first.rgba[p])) continue;
                const size_t pixel = p / 4;
                std::printf("  pixel (%zu, %zu): first %d %d %d %d, back %d %d %d %d\n", pixel % size_t(size),
                            pixel / size_t(size), s.first.rgba[p], s.first.rgba[p + 1], s.first.rgba[p + 2],
                            s.first.rgba[p + 3], back.rgba[p], back.rgba[p + 1], back.rgba[p + 2], back.rgba[p + 3]);
                ++shown;
            }
            if (d.maxAbs > s.allowedStep || double(d.differingPixels) > s.allowedPixels * size * size) {
                const std::string stem = "gv-soak-" + std::string(&s == &volumes[0] ? "mandelbulb" : "sphere");
                gv::writePng(stem + "-first.png", s.first);
                gv::writePng(stem + "-back.png", back);
                std::fprintf(stderr,
                             "gv_soak: %s: the start view differs from the first converged image by more than %d in "
                             "%.1f%% of the pixels (%s-*.png)\n",
                             s.name.c_str(), s.allowedStep, 100.0 * s.allowedPixels, stem.c_str());
                ++failures;
            }
        }
        if (frames > warmUp) {
            const double growth = rssMax - rssAfterWarmUp;
            std::printf("gv_soak: resident memory after warm-up %.1f MiB, at most %.1f MiB later (+%.2f MiB, limit %.2f)\n",
                        rssAfterWarmUp, rssMax, growth, rssLimitMb);
            if (growth > rssLimitMb) {
                std::fprintf(stderr, "gv_soak: resident memory grew by %.2f MiB after warm-up\n", growth);
                ++failures;
            }
        }
        if (failures) return 1;
        std::printf("gv_soak: passed\n");
        return 0;
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "gv_soak: error (%s): %s\n", gv::errorCodeName(e.code()), e.what());
        return 1;
    }
}
