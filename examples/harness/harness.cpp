#include "harness.hpp"

#include <gv/error.hpp>
#include <gv/gl/context.hpp>
#include <gv/gl/gl.hpp>
#include <gv/image.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace gvexample {

void usageError(const std::string& name, const std::string& message) {
    std::fprintf(stderr, "gv-%s: %s (see --help)\n", name.c_str(), message.c_str());
    std::exit(2);
}

const char* renderModeName(gv::RenderMode m) {
    switch (m) {
    case gv::RenderMode::Progressive: return "progressive";
    case gv::RenderMode::Quality: return "quality";
    case gv::RenderMode::TimeBudget: return "budget";
    }
    return "?";
}

std::string frameStatsLine(const gv::FrameStats& s) {
    char line[320];
    std::snprintf(line, sizeof line,
                  "%u rounds, %llu requests, %llu subdivisions, %llu bricks (+%llu constant), %llu starved, "
                  "cache %u tiles / %u bricks, %.1f ms (render %.1f, produce %.1f)%s",
                  s.rounds, (unsigned long long)s.requests, (unsigned long long)s.subdivisions,
                  (unsigned long long)s.bricksProduced, (unsigned long long)s.bricksConstant,
                  (unsigned long long)s.starved, s.tilesUsed, s.slotsUsed, s.totalMs, s.renderMs, s.productionMs,
                  s.converged ? ", converged" : "");
    return line;
}

namespace {

std::string shortNumber(double d) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", d);
    return text;
}

} // namespace

std::string parseNumber(const std::string& v, double lo, double hi, double& out) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    // !(lo <= d <= hi) rather than d < lo || d > hi: NaN fails every comparison, and strtod reads
    // "nan" and "inf".
    if (end == v.c_str() || *end != '\0' || !(d >= lo && d <= hi))
        return v + ": expected a finite number in [" + shortNumber(lo) + ", " + shortNumber(hi) + "]";
    out = d;
    return "";
}

std::string parseWholeNumber(const std::string& v, double lo, double hi, double& out) {
    const std::string problem = parseNumber(v, lo, hi, out);
    if (!problem.empty() || out == std::floor(out)) return problem;
    return v + ": expected a whole number in [" + shortNumber(lo) + ", " + shortNumber(hi) + "]";
}

std::function<std::string(const std::string&)> numberInto(float& target, double lo, double hi) {
    return [&target, lo, hi](const std::string& v) {
        double d = 0.0;
        const std::string e = parseNumber(v, lo, hi, d);
        if (e.empty()) target = float(d);
        return e;
    };
}

ExampleOptions parseOptions(int argc, char** argv, const std::string& name, const std::string& summary,
                            const std::vector<ExtraOption>& extras, const ExampleOptions& defaults) {
    ExampleOptions o = defaults;
    o.name = name;
    auto value = [&](int& i) -> std::string {
        if (i + 1 >= argc) usageError(name, std::string(argv[i]) + " needs a value");
        return argv[++i];
    };
    // Every numeric option through parseNumber: one rule, NaN and infinities refused by name.
    auto number = [&](int& i, double lo, double hi) {
        const std::string flag = argv[i];
        double d = 0.0;
        if (const std::string problem = parseNumber(value(i), lo, hi, d); !problem.empty()) usageError(name, flag + " " + problem);
        return d;
    };
    auto wholeNumber = [&](int& i, double lo, double hi) {
        const std::string flag = argv[i];
        double d = 0.0;
        if (const std::string problem = parseWholeNumber(value(i), lo, hi, d); !problem.empty())
            usageError(name, flag + " " + problem);
        return d;
    };
    const uint32_t maxDepthLimit = defaults.maxDepthLimit ? defaults.maxDepthLimit : gv::maxTreeDepth();
    // An example's own option of a shared name (14's --mode coverage|sdf) takes the values the
    // shared one does not know.
    auto extraTakes = [&](const std::string& flag, int i) {
        if (i + 1 >= argc) return false;
        const std::string v = argv[i + 1];
        if (v == "progressive" || v == "quality" || v == "budget") return false;
        return std::any_of(extras.begin(), extras.end(), [&](const ExtraOption& e) { return e.flag == flag; });
    };
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::printf("gv-%s: %s\n\nOptions:\n"
                        "  --headless  --frames N  --out FILE.png  --width W (default %d)  --height H (default %d)\n"
                        "  --max-depth D (1-%u, default %u)  --cache-mb M  --mode progressive|quality|budget  --budget-ms T\n"
                        "  --levels-ahead L (0-3, default %u: levels a round may subdivide ahead of the rays)\n"
                        "  --azimuth DEG (default %g)  --elevation DEG (default %g)  --distance R (default %g)\n"
                        "  --backend egl|egl-device|osmesa|glfw  --stats  --bricks atlas|buffer\n"
                        "  --script FILE (viewer input: keys and camera moves, docs/viewer.md)\n"
                        "  --cut NX,NY,NZ,D (repeatable, up to 6: cut away the world half-space n.p > D)\n",
                        name.c_str(), summary.c_str(), defaults.width, defaults.height, maxDepthLimit,
                        defaults.maxDepth, defaults.levelsAhead, double(defaults.azimuth), double(defaults.elevation), double(defaults.distance));
            if (!extras.empty()) std::printf("\nOptions of this example:\n");
            for (const ExtraOption& e : extras)
                std::printf("  %s%s%s  %s\n", e.flag.c_str(), e.valueName.empty() ? "" : " ", e.valueName.c_str(), e.help.c_str());
            std::exit(0);
        } else if (a == "--headless") o.headless = true;
        else if (a == "--frames") o.frames = int(wholeNumber(i, 1, 1e6));
        else if (a == "--out") {
            o.out = value(i);
            if (o.out.empty()) usageError(name, "--out: the path is empty; give FILE.png");
        }
        else if (a == "--width") o.width = int(wholeNumber(i, 8, 16384));
        else if (a == "--height") o.height = int(wholeNumber(i, 8, 16384));
        else if (a == "--max-depth") o.maxDepth = uint32_t(wholeNumber(i, 1, maxDepthLimit));
        else if (a == "--cache-mb") o.cacheMb = number(i, 0.05, 1048576);  // what the GL can hold: makeExampleVolume
        else if (a == "--budget-ms") o.budgetMs = number(i, 0.01, 10000);
        else if (a == "--levels-ahead") o.levelsAhead = uint32_t(wholeNumber(i, 0, 3));
        else if (a == "--azimuth") o.azimuth = float(number(i, -3600, 3600));
        else if (a == "--elevation") o.elevation = float(number(i, -89, 89));
        else if (a == "--distance") o.distance = float(number(i, 0.01, 1000));
        else if (a == "--backend") o.backend = value(i);
        else if (a == "--stats") o.stats = true;
        else if (a == "--script") o.script = value(i);
        else if (a == "--cut") {
            const std::string v = value(i);
            glm::vec4 p(0.0f);
            if (const std::string problem = parsePlane(v, p); !problem.empty()) usageError(name, "--cut " + problem);
            if (o.cuts.size() == gv::layout::GV_MAX_CLIP_PLANES)
                usageError(name, "--cut: at most " + std::to_string(gv::layout::GV_MAX_CLIP_PLANES) + " planes");
            o.cuts.push_back(p);
        }
        else if (a == "--bricks") {
            const std::string b = value(i);
            if (b == "atlas") o.bricks = gv::BrickStorage::Atlas;
            else if (b == "buffer") o.bricks = gv::BrickStorage::Buffer;
            else usageError(name, "--bricks " + b + ": use atlas or buffer");
        }
        else if (a == "--mode" && !extraTakes(a, i)) {
            const std::string m = value(i);
            o.modeGiven = true;
            if (m == "progressive") o.mode = gv::RenderMode::Progressive;
            else if (m == "quality") o.mode = gv::RenderMode::Quality;
            else if (m == "budget") o.mode = gv::RenderMode::TimeBudget;
            else usageError(name, "--mode " + m + ": use progressive, quality or budget");
        } else {
            const auto extra = std::find_if(extras.begin(), extras.end(), [&](const ExtraOption& e) { return e.flag == a; });
            if (extra == extras.end()) usageError(name, "unknown option " + a);
            const std::string v = extra->valueName.empty() ? std::string() : value(i);
            const std::string problem = extra->parse(v);
            if (!problem.empty()) usageError(name, a + " " + problem);
        }
    }
    if (!o.backend.empty() && !gv::gl::parseBackend(o.backend))
        usageError(name, "--backend " + o.backend + ": use egl, egl-device, osmesa or glfw");
    if (!o.headless && !o.modeGiven) o.mode = gv::RenderMode::Progressive;
    if (o.out.empty() && o.headless) o.out = name + ".png";
    return o;
}

gv::Camera orbitCamera(float azimuthDeg, float elevationDeg, float distance, float aspect) {
    const float az = glm::radians(azimuthDeg), el = glm::radians(elevationDeg);
    const glm::vec3 eye = distance * glm::vec3(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
    gv::Camera c;
    c.model = glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f)) * glm::scale(glm::mat4(1.0f), glm::vec3(2.0f));
    c.view = glm::lookAt(eye, glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
    c.projection = glm::perspective(glm::radians(40.0f), aspect, 0.05f, 50.0f);
    return c;
}

std::string parsePlane(const std::string& text, glm::vec4& plane) {
    glm::vec4 v(0.0f);
    char tail = 0;
    if (std::sscanf(text.c_str(), "%f,%f,%f,%f%c", &v.x, &v.y, &v.z, &v.w, &tail) != 4)
        return text + ": give the plane as NX,NY,NZ,D (world space, the side n.p > D is cut away)";
    const float len = glm::length(glm::vec3(v));
    if (!(len > 1e-6f) || !std::isfinite(len)) return text + ": the normal must be a finite, non-zero vector";
    if (!std::isfinite(v.w)) return text + ": the offset D must be a finite number";
    plane = v;
    return "";
}

std::string parseVec3(const std::string& text, glm::vec3& out) {
    glm::vec3 v(0.0f);
    char tail = 0;
    if (std::sscanf(text.c_str(), "%f,%f,%f%c", &v.x, &v.y, &v.z, &tail) != 3) return text + ": give it as X,Y,Z";
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return text + ": every component must be a finite number";
    out = v;
    return "";
}

gv::VolumeDesc volumeDescFor(const ExampleOptions& o) {
    gv::VolumeDesc d;
    d.tree.maxDepth = o.maxDepth;
    d.tree.brickStorage = o.bricks;
    // Measured: a converged 512^2 view of the sphere keeps ~26k bricks of 8 KB (210 MiB). The
    // default grows with the image up to kMaxDefaultCacheMb, which every backend can allocate
    // (above ~7300^2 the scaled size was more than an atlas holds; llvmpipe refuses 4 GiB): larger views start with that
    // and report starved requests (FrameStats) rather than failing; --cache-mb asks for more.
    const double scaled = std::max(64.0, 320.0 * double(o.width) * double(o.height) / (512.0 * 512.0));
    const double mb = o.cacheMb > 0.0 ? o.cacheMb : std::min(scaled, kMaxDefaultCacheMb);
    d.tree.brickPoolBytes = size_t(mb * 1024.0 * 1024.0);
    // About one 64-byte node tile per 4 bricks of 8 KB: 1/64 of the brick pool leaves ample room.
    d.tree.nodePoolBytes = std::max<size_t>(size_t(mb * 1024.0 * 1024.0 / 64.0), 65536);
    return d;
}

std::unique_ptr<gv::Volume> makeExampleVolume(const ExampleOptions& o, const gv::VolumeDesc& desc,
                                              std::shared_ptr<const gv::Producer> producer) {
    const double askedMb = double(desc.tree.brickPoolBytes) / 1048576.0;
    char asked[96];
    std::snprintf(asked, sizeof asked, o.cacheMb > 0.0 ? "--cache-mb %g" : "the default cache (%g MiB)", askedMb);
    // The limit the library applies (TreeLayout::make), asked first so that the message names
    // the option the user can change.
    GLint maxTexture3D = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxTexture3D);
    const uint64_t mostBricks = gv::TreeLayout::maxBrickCount(desc.tree, uint32_t(std::max(maxTexture3D, 64)));
    const gv::TreeLayout shape = gv::TreeLayout::make([&] {
        gv::TreeDesc t = desc.tree;  // the brick size alone, with a pool that always fits
        t.brickCount = 2;
        t.tileCount = 2;
        return t;
    }());
    const double mostMb = double(mostBricks) * double(shape.bytesPerBrick()) / 1048576.0;
    if (desc.tree.brickCount == 0 && askedMb > mostMb) {
        const bool atlas = desc.tree.brickStorage != gv::BrickStorage::Buffer;
        char fix[200];
        std::snprintf(fix, sizeof fix, "use at most --cache-mb %.0f%s", std::floor(mostMb),
                      atlas ? " here, or --bricks buffer" : "");
        throw gv::Error(gv::ErrorCode::BadArgument,
                        std::string(asked) + " is more than " +
                            (atlas ? "this GL's " + std::to_string(maxTexture3D) + "^3 brick atlas holds"
                                   : std::string("a brick pool can index")) +
                            " (" + std::to_string(mostBricks) + " bricks of " +
                            std::to_string(shape.bytesPerBrick()) + " bytes); " + fix);
    }
    try {
        return std::make_unique<gv::Volume>(desc, std::move(producer));
    } catch (const gv::Error& e) {
        if (e.code() != gv::ErrorCode::OutOfMemory) throw;
        throw gv::Error(gv::ErrorCode::OutOfMemory,
                        std::string(asked) + ": the GL could not allocate the pools (" + e.what() +
                            "); give a smaller --cache-mb");
    }
}

gv::Image onBackground(const gv::Image& src, const glm::vec3& background) {
    gv::Image out(src.width, src.height);
    for (size_t p = 0; p < src.rgba.size(); p += 4) {
        const float a = float(src.rgba[p + 3]) / 255.0f;
        for (int c = 0; c < 3; ++c) {
            const float v = float(src.rgba[p + size_t(c)]) / 255.0f + (1.0f - a) * background[c];
            out.rgba[p + size_t(c)] = uint8_t(std::min(255.0f, v * 255.0f + 0.5f));
        }
        out.rgba[p + 3] = 255;
    }
    return out;
}

std::unique_ptr<gv::gl::Context> createExampleContext(const ExampleOptions& o, bool& headless) {
    gv::gl::ContextDesc cd;
    cd.width = o.width;
    cd.height = o.height;
    cd.title = o.name.c_str();
    if (!o.backend.empty()) cd.backend = *gv::gl::parseBackend(o.backend);
    if (!headless) {
        cd.backend = gv::gl::Backend::Glfw;
        cd.visible = true;
    }
    std::unique_ptr<gv::gl::Context> context;
    try {
        context = gv::gl::Context::create(cd);
    } catch (const gv::Error& e) {
        if (headless || e.code() != gv::ErrorCode::NoContext) throw;
        std::fprintf(stderr, "gv-%s: no window (%s); running --headless\n", o.name.c_str(), e.what());
        headless = true;
        cd.backend = gv::gl::Backend::Auto;
        cd.visible = false;
        context = gv::gl::Context::create(cd);
    }
    std::printf("gv-%s: %s, %s\n", o.name.c_str(), gv::gl::backendName(context->backend()),
                context->info().renderer.c_str());
    return context;
}

std::string spaceStatsLine(const gv::SpaceFrameStats& s) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "%u rounds, %s, %llu requests, %llu subdivisions, %llu loads, %llu starved; %u tiles (%u pinned), "
                  "%u bricks (%u pinned); anchor level %u; %u node visits (%u rays gave up); render %.2f ms (GPU timer %.2f ms), %.1f ms total",
                  s.rounds, s.converged ? "converged" : "not converged", (unsigned long long)s.requests,
                  (unsigned long long)s.subdivisions, (unsigned long long)s.loads, (unsigned long long)s.starved, s.tilesUsed,
                  s.tilesPinned, s.slotsUsed, s.slotsPinned, s.anchorLevel, s.nodeVisits, s.raysTruncated, s.renderMs, s.renderGpuMs,
                  s.totalMs);
    return line;
}

void writeExamplePng(const std::string& name, const std::string& path, const gv::gl::Texture& image) {
    // The image may come from a compute pass, a framebuffer or a copy: make those writes visible.
    glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    gv::writePng(path, onBackground(gv::readTexture(image)));
    std::printf("gv-%s: wrote %s\n", name.c_str(), path.c_str());
}

int exampleError(const std::string& name, const gv::Error& e) {
    std::fprintf(stderr, "gv-%s: error (%s): %s\n", name.c_str(), gv::errorCodeName(e.code()), e.what());
    return 1;
}

int runSpaceExample(const ExampleOptions& options, const SpaceScene& scene) {
    ExampleOptions o = options;
    if (!o.headless) {
        std::printf("gv-%s: the GigaSpace examples render headless (no viewer yet)\n", o.name.c_str());
        o.headless = true;
    }
    if (o.out.empty()) o.out = o.name + ".png";
    try {
        bool headless = true;
        auto context = createExampleContext(o, headless);
        std::unique_ptr<gv::Space> space = scene.make();
        const gv::SpaceDesc& d = space->desc();
        std::printf("gv-%s: space N=%u depth %u, %u brick type(s), %u tiles, %u slots of %u words\n", o.name.c_str(),
                    d.branching, d.maxDepth, uint32_t(d.brickTypes.size()), d.tileCount, d.brickCount, d.brickWords);
        gv::SpaceTarget target(o.width, o.height);
        const int frames = o.frames > 0 ? o.frames : 1;
        for (int f = 0; f < frames; ++f) {
            const gv::SpaceFrameStats stats = space->renderFrame(scene.camera(f), target, scene.render);
            std::printf("frame %d: %s\n", f + 1, spaceStatsLine(stats).c_str());
            if (scene.afterFrame) scene.afterFrame(*space, f, stats);
        }
        writeExamplePng(o.name, o.out, target.color);
        return 0;
    } catch (const gv::Error& e) {
        return exampleError(o.name, e);
    }
}

} // namespace gvexample
