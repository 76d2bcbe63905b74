// gv-bench: speed of the ray-guided core next to the baselines users would pick instead,
// measured in one run on the same data. Prints a Markdown report (and --json FILE).
//
//   gv-bench [--quick] [--json FILE] [--md FILE] [--images DIR] [--dense-res R] [--backend NAME]
//
// Timings: GPU timer queries (GL_TIME_ELAPSED) where the driver reports them, CPU wall clock
// otherwise (llvmpipe reports 0); every row says which. Rays/s counts every pixel of the image.
#include "cache_workload.hpp"
#include "density_ball.hpp"
#include "harness.hpp"
#include "hypertexture.hpp"
#include "mandelbulb.hpp"
#include "mesh_raster.hpp"
#include "noise_torus.hpp"
#include "particles.hpp"
#include "effects_booster.hpp"
#include "point_cloud.hpp"
#include "solid_texture.hpp"
#include "soft_shadows.hpp"
#include "spectral_scene.hpp"
#include "sphere.hpp"
#include "volume_scene.hpp"

#include <gv/data/brick_file_producer.hpp>
#include <gv/data/mesh_file.hpp>
#include <gv/cache_manager.hpp>
#include <gv/error.hpp>
#include <gv/gl/context.hpp>
#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/image.hpp>
#include <gv/layout.hpp>
#include <gv/mesh_bvh.hpp>
#include <gv/mesh_producer.hpp>
#include <gv/volume.hpp>
#include <gv/data/volume_source.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#if GV_HAVE_NANOVDB
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <nanovdb/util/GridBuilder.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
#endif

#ifndef GV_BENCH_SOURCE_DIR
#define GV_BENCH_SOURCE_DIR "."
#endif
#ifndef GV_GIT_COMMIT
#define GV_GIT_COMMIT "unknown"
#endif

namespace {

double nowMs() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Row {
    std::string section, name;
    std::vector<std::pair<std::string, std::string>> values;
};

std::string fmt(double v, int digits = 2) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

struct Report {
    std::vector<Row> rows;
    std::vector<std::pair<std::string, std::string>> targets;  // name, "PASS ..." / "FAIL ..."
    void add(Row r) {
        std::printf("  %-28s", r.name.c_str());
        for (auto& [k, v] : r.values) std::printf(" %s=%s", k.c_str(), v.c_str());
        std::printf("\n");
        std::fflush(stdout);
        rows.push_back(std::move(r));
    }
};

// Best of `frames`, with GPU timer queries where the driver has real ones. llvmpipe answers
// timer queries with near-zero values (its dispatches run synchronously), so a software
// rasterizer is always timed by the wall clock.
struct Timing { double ms; bool gpu; };
bool g_gpuTimers = true;

// Untimed work before every timed loop on a GPU: sub-millisecond dispatches timed right after the
// CPU-side work between measurements (convergence, grid builds) caught the card at lower clocks,
// and the same 512^2 view measured 0.49, 1.3 and 2.2 ms in three runs while its 1080p figure held
// to 1 %. A software rasterizer's frames are long enough and need none.
double g_warmUpMs = 0.0;
template <class Work>
void warmUp(Work&& work) {
    if (g_warmUpMs <= 0.0) return;
    const double until = nowMs() + g_warmUpMs;
    for (int i = 0; i < 1000 && nowMs() < until; ++i) work();
    glFinish();
}

Timing timeConverged(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& camera, int frames,
                     gv::FrameStats* last = nullptr, const gv::RenderOptions& o = {}) {
    // Progressive with feedback on, as an application renders a converged view: usage stamps
    // are written (the LRU needs them) and nothing is left to produce.
    warmUp([&] { volume.renderFrame(camera, target, o); });
    double best = 1e30;
    bool gpu = false;
    for (int i = 0; i < frames; ++i) {
        const gv::FrameStats s = volume.renderFrame(camera, target, o);
        const bool hasGpu = g_gpuTimers && s.renderGpuMs > 0.0;
        const double ms = hasGpu ? s.renderGpuMs : s.renderMs;
        gpu = hasGpu;
        best = std::min(best, ms);
        if (last) *last = s;
    }
    return {best, gpu};
}

// Binds a baseline march program with the camera and the renderer's default shading, so the
// baselines shade like gv_cone_march.
void useMarch(const gv::gl::Program& march, const gv::Camera& camera, int resolution) {
    const gv::RenderOptions defaults;
    march.use();
    const glm::mat4 treeFromNdc = glm::inverse(camera.projection * camera.view * camera.model);
    glUniformMatrix4fv(march.uniform("u_tree_from_ndc"), 1, GL_FALSE, &treeFromNdc[0][0]);
    const glm::vec4 light(glm::normalize(defaults.lightDirection), defaults.ambient);
    glUniform4fv(march.uniform("u_light"), 1, &light.x);
    glUniform1f(march.uniform("u_threshold"), defaults.opacityThreshold);
    glUniform1i(march.uniform("u_resolution"), resolution);
}

// Best of `frames` dispatches of the bound compute program over the target's pixels.
Timing timeDispatch(GLuint query, const gv::RenderTarget& target, int frames) {
    const GLuint groupsX = GLuint((target.width() + 7) / 8), groupsY = GLuint((target.height() + 7) / 8);
    warmUp([&] { glDispatchCompute(groupsX, groupsY, 1); });
    double best = 1e30;
    bool gpu = false;
    for (int i = 0; i < frames; ++i) {
        const double start = nowMs();
        glBeginQuery(GL_TIME_ELAPSED, query);
        glDispatchCompute(groupsX, groupsY, 1);
        glEndQuery(GL_TIME_ELAPSED);
        glFinish();
        const double wall = nowMs() - start;
        GLuint64 ns = 0;
        glGetQueryObjectui64v(query, GL_QUERY_RESULT, &ns);
        gpu = g_gpuTimers && ns > 0;
        best = std::min(best, gpu ? double(ns) * 1e-6 : wall);
    }
    return {best, gpu};
}

class DenseBaseline {
public:
    DenseBaseline(gv::gl::ShaderAssembler& assembler, const gv::GpuProducer& producer, int resolution)
        : resolution_(resolution), programs_(assembler) {
        assembler.addVirtualFile("gv_producer.glsl", producer.glsl());
        for (gv::gl::Texture* t : {&colour_, &normal_})
            *t = gv::gl::Texture({GL_TEXTURE_3D, GL_RGBA8, resolution, resolution, resolution, 1, GL_LINEAR, "dense"});
        const gv::gl::Program& fill = programs_.compute("dense_fill.comp", {{"GV_BRICK_SIZE", "8u"}});
        fill.use();
        producer.setUniforms(fill);
        glUniform1i(fill.uniform("u_resolution"), resolution);
        colour_.bindImage(0, GL_WRITE_ONLY);
        normal_.bindImage(1, GL_WRITE_ONLY);
        const GLuint groups = GLuint((resolution + 3) / 4);
        glDispatchCompute(groups, groups, groups);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
        glFinish();
        march_ = &programs_.compute("dense_march.comp");
        // The macrocell grid of the empty-space-skipping variant, from the filled colour texture.
        const int cells = resolution / kCellVoxels;
        cells_ = gv::gl::Texture({GL_TEXTURE_3D, GL_R8UI, cells, cells, cells, 1, GL_NEAREST, "dense-macrocells"});
        const gv::gl::Program& build = programs_.compute("dense_macrocells.comp");
        build.use();
        glUniform1i(build.uniform("u_resolution"), resolution);
        glUniform1i(build.uniform("u_cell_voxels"), kCellVoxels);
        colour_.bindUnit(0);
        cells_.bindImage(0, GL_WRITE_ONLY);
        const GLuint cellGroups = GLuint((cells + 3) / 4);
        glDispatchCompute(cellGroups, cellGroups, cellGroups);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
        glFinish();
        marchCells_ = &programs_.compute("dense_march.comp", {{"DENSE_MACROCELLS", "1"}});
        glCreateQueries(GL_TIME_ELAPSED, 1, &query_);
    }
    ~DenseBaseline() { glDeleteQueries(1, &query_); }

    // The plain dense march, or (macrocells) the same march skipping empty macrocells.
    Timing render(gv::RenderTarget& target, const gv::Camera& camera, int frames, bool macrocells = false) {
        const gv::gl::Program& march = macrocells ? *marchCells_ : *march_;
        useMarch(march, camera, resolution_);
        if (macrocells) glUniform1i(march.uniform("u_cell_voxels"), kCellVoxels);
        colour_.bindUnit(0);
        normal_.bindUnit(1);
        cells_.bindUnit(2);
        target.color.bindImage(0, GL_WRITE_ONLY);
        return timeDispatch(query_, target, frames);
    }
    std::string macrocellName() const { return std::to_string(kCellVoxels) + "^3-voxel macrocells"; }
    int resolution() const { return resolution_; }

private:
    static constexpr int kCellVoxels = 8;  // 1/8 resolution, the usual choice
    int resolution_;
    gv::gl::ProgramCache programs_;
    gv::gl::Texture colour_, normal_, cells_;
    const gv::gl::Program* march_ = nullptr;
    const gv::gl::Program* marchCells_ = nullptr;
    GLuint query_ = 0;
};

// The dense baseline of a scalar volume shown through a transfer function (the MRI scene):
// the source's voxels, normalised like the brick-file producer's channel, in one R16F 3D
// texture at full resolution; the LUT in a 2D texture (dense_march_scalar.comp).
class DenseScalarBaseline {
public:
    DenseScalarBaseline(gv::gl::ShaderAssembler& assembler, gv::VolumeSource& source, const gv::BrickFileProducer& producer,
                        const gv::TransferFunction& tf)
        : programs_(assembler), tf_(tf) {
        const gv::VolumeInfo& info = source.info();
        dims_ = info.dims;
        std::vector<float> voxels(size_t(info.voxelCount()));
        source.readSlices(0, info.dims.z, voxels.data());
        for (float& v : voxels) v = producer.normalise(v);
        scalar_ = gv::gl::Texture({GL_TEXTURE_3D, GL_R16F, int(dims_.x), int(dims_.y), int(dims_.z), 1, GL_LINEAR, "dense-scalar"});
        glTextureSubImage3D(scalar_.id(), 0, 0, 0, 0, GLsizei(dims_.x), GLsizei(dims_.y), GLsizei(dims_.z), GL_RED, GL_FLOAT,
                            voxels.data());
        for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
            glTextureParameteri(scalar_.id(), wrap, GL_CLAMP_TO_EDGE);
        lut_ = gv::gl::Texture({GL_TEXTURE_2D, GL_RGBA32F, int(tf.table.size()), 1, 1, 1, GL_LINEAR, "dense-lut"});
        glTextureSubImage2D(lut_.id(), 0, 0, 0, GLsizei(tf.table.size()), 1, GL_RGBA, GL_FLOAT, tf.table.data());
        glTextureParameteri(lut_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        const gv::brickfile::Pyramid& pyramid = producer.file().pyramid();
        resolution_ = int(pyramid.brickSize << (pyramid.levels - 1));
        march_ = &programs_.compute("dense_march_scalar.comp");
        glCreateQueries(GL_TIME_ELAPSED, 1, &query_);
    }
    ~DenseScalarBaseline() { glDeleteQueries(1, &query_); }
    size_t bytes() const { return size_t(dims_.x) * dims_.y * dims_.z * 2; }

    Timing render(gv::RenderTarget& target, const gv::Camera& camera, int frames) {
        useMarch(*march_, camera, resolution_);
        const glm::vec3 box = glm::vec3(dims_) / float(resolution_);
        glUniform3fv(march_->uniform("u_box"), 1, &box.x);
        glUniform3f(march_->uniform("u_transfer"), tf_.domainMin, 1.0f / (tf_.domainMax - tf_.domainMin), tf_.opacityLength);
        scalar_.bindUnit(0);
        lut_.bindUnit(1);
        target.color.bindImage(0, GL_WRITE_ONLY);
        const Timing t = timeDispatch(query_, target, frames);
        gv::gl::checkGlError("dense scalar baseline");
        return t;
    }

private:
    gv::gl::ProgramCache programs_;
    gv::TransferFunction tf_;
    glm::uvec3 dims_{0};
    int resolution_ = 0;
    gv::gl::Texture scalar_, lut_;
    const gv::gl::Program* march_ = nullptr;
    GLuint query_ = 0;
};

#if GV_HAVE_NANOVDB
// The sphere's coverage as a NanoVDB float grid at resolution R: the same data the dense
// baseline and the sparse tree hold, stored the way a NanoVDB user would (sparse: only the
// shell, 4 voxels deep inside the surface, is active; rays are opaque well before its end).
class NanoVdbBaseline {
public:
    // `alpha(p, voxel)`: opacity of the voxel centred at tree-space p (0 = background, inactive).
    NanoVdbBaseline(gv::gl::ShaderAssembler& assembler, const std::function<float(const glm::vec3&, float)>& alpha,
                    const glm::vec3& colour, int resolution)
        : resolution_(resolution), colour_(colour), programs_(assembler) {
        const double start = nowMs();
        nanovdb::GridBuilder<float> builder(0.0f, nanovdb::GridClass::FogVolume);
        const float voxel = 1.0f / float(resolution);
        builder([&](const nanovdb::Coord& ijk) -> float {
            const glm::vec3 p = (glm::vec3(static_cast<float>(ijk[0]), static_cast<float>(ijk[1]), static_cast<float>(ijk[2])) + 0.5f) * voxel;
            return alpha(p, voxel);
        }, nanovdb::CoordBBox(nanovdb::Coord(0), nanovdb::Coord(resolution - 1)));
        handle_ = builder.getHandle<>(double(voxel));
        buildMs_ = nowMs() - start;
        grid_ = gv::gl::Buffer({handle_.size(), gv::gl::BufferMapping::None, false, handle_.data(), false, "nanovdb-grid"});
        march_ = &programs_.compute("nanovdb_march.comp");
        marchHdda_ = &programs_.compute("nanovdb_march.comp", {{"NANOVDB_HDDA", "1"}});
        glCreateQueries(GL_TIME_ELAPSED, 1, &query_);
    }
    ~NanoVdbBaseline() { glDeleteQueries(1, &query_); }
    size_t bytes() const { return handle_.size(); }
    double buildMs() const { return buildMs_; }

    // The ReadAccessor march, or (hdda) the same march crossing empty space with PNanoVDB's HDDA.
    Timing render(gv::RenderTarget& target, const gv::Camera& camera, int frames, bool hdda = false) {
        const gv::gl::Program& march = hdda ? *marchHdda_ : *march_;
        useMarch(march, camera, resolution_);
        glUniform3fv(march.uniform("u_colour"), 1, &colour_.x);
        grid_.bindBase(GL_SHADER_STORAGE_BUFFER, 0);
        target.color.bindImage(0, GL_WRITE_ONLY);
        const Timing t = timeDispatch(query_, target, frames);
        gv::gl::checkGlError("PNanoVDB baseline");
        return t;
    }

private:
    int resolution_;
    glm::vec3 colour_;
    gv::gl::ProgramCache programs_;
    nanovdb::GridHandle<> handle_;
    gv::gl::Buffer grid_;
    const gv::gl::Program* march_ = nullptr;
    const gv::gl::Program* marchHdda_ = nullptr;
    GLuint query_ = 0;
    double buildMs_ = 0.0;
};
#endif

std::string timingName(const Timing& t) { return t.gpu ? "gpu-timer" : "wall-clock"; }

// The best of `runs` runs of GL work `work`, each between glFinish calls with `before` and `after`
// untimed around it: GL_TIME_ELAPSED where the driver reports it, else the wall clock. With
// `wallFloor` the larger of the two (work that reads back inside the timed span, whose stall the
// timer does not see). Shared by the sections that time draws of their own.
double bestGlTime(int runs, const std::function<void()>& before, const std::function<void()>& work,
                  const std::function<void()>& after, bool wallFloor = false) {
    GLuint query = 0;
    if (g_gpuTimers) glGenQueries(1, &query);
    double best = 1e30;
    for (int r = 0; r < runs; ++r) {
        before();
        glFinish();
        const double w0 = nowMs();
        if (g_gpuTimers) glBeginQuery(GL_TIME_ELAPSED, query);
        work();
        if (g_gpuTimers) glEndQuery(GL_TIME_ELAPSED);
        glFinish();
        double ms = nowMs() - w0;
        if (g_gpuTimers) {
            GLuint64 ns = 0;
            glGetQueryObjectui64v(query, GL_QUERY_RESULT, &ns);
            if (wallFloor) ms = std::max(ms, double(ns) * 1e-6);
            else if (ns > 0) ms = double(ns) * 1e-6;
        }
        after();
        best = std::min(best, ms);
    }
    if (query) glDeleteQueries(1, &query);
    return best;
}

// The macrocell variant of a dense baseline, rendered right after its plain march, whose image
// is still in `target`: its time, the sparse tree's time against it, and how far the two images
// are apart (0: the same samples).
void addMacrocellRow(Report& report, const std::string& section, DenseBaseline& dense, gv::RenderTarget& target,
                     const gv::Camera& cam, int frames, double sparseMs) {
    const gv::Image plain = gv::readTexture(target.color);
    const Timing cellT = dense.render(target, cam, frames, true);
    report.add({section, "dense " + std::to_string(dense.resolution()) + "^3 + " + dense.macrocellName(),
                {{"ms", fmt(cellT.ms, 3)}, {"timing", timingName(cellT)},
                 {"gigavoxels vs dense", fmt(sparseMs / cellT.ms, 2) + "x the time"},
                 {"max diff vs plain dense", std::to_string(gv::compareImages(gv::readTexture(target.color), plain).maxAbs)}}});
}

// "20 (13 coarse, 5 partial)": a quality convergence's rounds and their kinds.
std::string roundsText(const gv::FrameStats& s) {
    return std::to_string(s.rounds) + " (" + std::to_string(s.coarseRounds) + " coarse, " + std::to_string(s.partialRounds) +
           " partial)";
}

gv::VolumeDesc benchDesc(uint32_t maxDepth, size_t brickMb, gv::BrickStorage storage = gv::BrickStorage::Auto) {
    gv::VolumeDesc d;
    d.tree.brickStorage = storage;
    d.tree.maxDepth = maxDepth;
    d.tree.brickPoolBytes = brickMb << 20;
    // Measured: about one node tile (64 B) per 4 bricks (8 KB): 1/64 of the brick pool is ample.
    d.tree.nodePoolBytes = std::max<size_t>((brickMb << 20) / 64, 1 << 20);
    return d;
}

gv::RenderOptions qualityOptions() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    o.maxQualityRounds = 200;
    return o;
}


// Where a convergence's wall-clock time went, summed over its rounds: the render passes (dispatch
// to fence, so the wait for the GPU is in it), CacheManager::plan, the production passes, and the
// rest (reading the feedback back, uploads, the frame's own bookkeeping).
std::string convergeSplit(const gv::FrameStats& s, double totalMs) {
    const double rest = totalMs - s.renderMs - s.planMs - s.productionMs;
    return fmt(s.renderMs, 1) + " / " + fmt(s.planMs, 1) + " / " + fmt(s.productionMs, 1) + " / " + fmt(rest, 1);
}

// A scene's converged view, measured the same way for every scene: quality rounds from an empty
// cache (timed by the wall clock), one frozen render that counts samples and node descents per
// ray, then the best of `frames` converged frames (timeConverged).
struct ConvergedView {
    gv::FrameStats converge, counted;
    double convergeMs = 0.0;
    Timing time{0.0, false};
};

// The converged view of `volume` again with the beam pre-pass switched the other way from its
// default here (RenderOptions::beamPrepass: Auto is on for llvmpipe, off on GPUs): its time, the
// pre-pass's speed-up (time without / time with), the descents per ray of both, and how far the
// images are apart (0: the pre-pass changes nothing but where rays start). The default view is
// in `target`, and left there.
void addBeamRow(Report& report, const std::string& section, gv::Volume& volume, gv::RenderTarget& target,
                const gv::Camera& cam, int frames, const ConvergedView& byDefault) {
    const bool defaultOn = volume.featureOn(gv::RenderOptions{}.beamPrepass);
    const gv::Image defaultImage = gv::readTexture(target.color);
    gv::RenderOptions other;
    other.beamPrepass = defaultOn ? gv::FeatureSwitch::Off : gv::FeatureSwitch::On;
    gv::RenderOptions statsOther = other;
    statsOther.freezeCache = true;
    statsOther.collectRenderStats = true;
    const gv::FrameStats counted = volume.renderFrame(cam, target, statsOther);
    const Timing t = timeConverged(volume, target, cam, frames, nullptr, other);
    const double withMs = defaultOn ? byDefault.time.ms : t.ms, withoutMs = defaultOn ? t.ms : byDefault.time.ms;
    const gv::FrameStats& with = defaultOn ? byDefault.counted : counted;
    const gv::FrameStats& without = defaultOn ? counted : byDefault.counted;
    report.add({section, std::string("gigavoxels converged, beam pre-pass ") + (defaultOn ? "off" : "on (off by default here)"),
                {{"ms", fmt(t.ms, 3)}, {"timing", timingName(t)},
                 {"beam speed-up", fmt(withoutMs / withMs, 2) + "x"},
                 {"descents/ray", fmt(without.descentsPerRay, 1) + " without, " + fmt(with.descentsPerRay, 1) + " with"},
                 {"node visits/ray", fmt(without.nodeVisitsPerRay, 1) + " without, " + fmt(with.nodeVisitsPerRay, 1) + " with"},
                 {"max diff vs default", std::to_string(gv::compareImages(gv::readTexture(target.color), defaultImage).maxAbs)}}});
    // Leave the default view in the target, as the caller rendered it.
    volume.renderFrame(cam, target, {});
}

ConvergedView measureConverged(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& camera, int frames);

// The brick occupancy bits (TreeDesc::brickOccupancy, buffer brick storage only): the same view
// on two fresh volumes of `desc` in buffer storage, with and without the bits. Their converged
// times, their convergence, and how far the images are apart (0: the bits only skip fetches of
// zeros). The pool stays inside GL_MAX_SHADER_STORAGE_BLOCK_SIZE.
void addOccupancyRow(Report& report, const std::string& section, gv::VolumeDesc desc, std::shared_ptr<const gv::Producer> producer,
                     gv::RenderTarget& target, const gv::Camera& cam, int frames) {
    GLint64 maxBlock = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBlock);
    desc.tree.brickStorage = gv::BrickStorage::Buffer;
    desc.tree.brickPoolBytes = std::min<size_t>(desc.tree.brickPoolBytes, size_t(maxBlock) - (1u << 20));
    ConvergedView views[2];
    gv::Image images[2];
    for (int on = 0; on < 2; ++on) {
        desc.tree.brickOccupancy = on == 1;
        gv::Volume volume(desc, producer);
        views[on] = measureConverged(volume, target, cam, frames);
        images[on] = gv::readTexture(target.color);
    }
    report.add({section, "buffer bricks, brick occupancy bits on against off",
                {{"ms on", fmt(views[1].time.ms, 3)}, {"ms off", fmt(views[0].time.ms, 3)}, {"timing", timingName(views[1].time)},
                 {"bits speed-up", fmt(views[0].time.ms / views[1].time.ms, 2) + "x"},
                 {"converge ms on / off", fmt(views[1].convergeMs, 1) + " / " + fmt(views[0].convergeMs, 1)},
                 {"max diff", std::to_string(gv::compareImages(images[1], images[0]).maxAbs)}}});
}

ConvergedView measureConverged(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& camera, int frames) {
    ConvergedView v;
    // Converged once and emptied again before the timed convergence: the first frames of a
    // process compile the volume's programs, cold (an H100 took 46-59 ms to converge the 512^2
    // sphere first in a process, and 20-30 ms from empty afterwards). After clearCache() every
    // tile and slot is free again, taken lowest index first, so the timed run allocates as a
    // fresh volume would.
    volume.renderFrame(camera, target, qualityOptions());
    volume.clearCache();
    glFinish();
    const double start = nowMs();
    v.converge = volume.renderFrame(camera, target, qualityOptions());
    v.convergeMs = nowMs() - start;
    gv::RenderOptions statsOptions;
    statsOptions.freezeCache = true;
    statsOptions.collectRenderStats = true;
    v.counted = volume.renderFrame(camera, target, statsOptions);
    v.time = timeConverged(volume, target, camera, frames);
    return v;
}

// measureConverged on a fresh volume of `desc` seen from the benchmarks' orbit view at w x h;
// `image`, when given, receives the converged frame (the comparisons of renderer variants).
ConvergedView measureFresh(const gv::VolumeDesc& desc, std::shared_ptr<const gv::Producer> producer, int w, int h,
                           int frames, gv::Image* image = nullptr) {
    gv::Volume volume(desc, std::move(producer));
    gv::RenderTarget target(w, h);
    const ConvergedView v = measureConverged(volume, target, gvexample::orbitCamera(30.0f, 20.0f, 3.2f, float(w) / float(h)), frames);
    if (image) *image = gv::readTexture(target.color);
    return v;
}


} // namespace

int main(int argc, char** argv) {
    bool quick = false, cacheManagerOnly = false;
    std::string only;  // comma-separated section names, empty = all
    std::string jsonPath, mdPath, backend, imagesDir, volumePath = gvexample::defaultVolumePath();
    int denseRes = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) { std::fprintf(stderr, "gv-bench: %s needs a value\n", a.c_str()); std::exit(2); }
            return argv[++i];
        };
        if (a == "--quick") quick = true;
        else if (a == "--cache-manager") cacheManagerOnly = true;
        else if (a == "--only") only = "," + next() + ",";
        else if (a == "--json") jsonPath = next();
        else if (a == "--md") mdPath = next();
        else if (a == "--dense-res") denseRes = std::atoi(next().c_str());
        else if (a == "--backend") backend = next();
        else if (a == "--images") imagesDir = next();
        else if (a == "--volume") volumePath = next();
        else if (a == "--help" || a == "-h") {
            std::printf("gv-bench [--quick] [--json FILE] [--md FILE] [--images DIR] [--dense-res R] [--backend egl|egl-device|osmesa]\n"
                        "         [--volume FILE] [--cache-manager] [--only SECTIONS]\n"
                        "  --images DIR  also write each method's image of the converged views (same data, same view)\n"
                        "  --volume FILE the real-data scene (NIfTI, NRRD or .gvb; default: the ch2 MRI template of\n"
                        "                mricron-data when installed; none: the scene is left out)\n"
                        "  --cache-manager  only the CPU cache manager's section (no GL context): 5 runs of 300 frames\n"
                        "  --only SECTIONS  comma-separated: sphere, hypertexture, mandelbulb, scaling, workgroup,\n"
                        "                traversal, layout, queries, collision, vbo-culling, solid-texture, booster, producers, mri, cache, shadows, effects, meshes\n");
            return 0;
        } else {
            std::fprintf(stderr, "gv-bench: unknown option %s (see --help)\n", a.c_str());
            return 2;
        }
    }
    if (cacheManagerOnly) {
        // The CPU section alone, repeated: its spread on a shared host is the figure to read
        // (gv-bench-cache runs the same without linking GL).
        for (int run = 0; run < 5; ++run)
            std::printf("cache manager, 10000 requests: %.3f ms/frame\n",
                        gvbench::runCacheWorkload(10000, quick ? 60 : 300).msPerFrame);
        return 0;
    }
    try {
        gv::gl::ContextDesc cd;
        if (!backend.empty()) {
            auto b = gv::gl::parseBackend(backend);
            if (!b) { std::fprintf(stderr, "gv-bench: --backend %s: use egl, egl-device or osmesa\n", backend.c_str()); return 2; }
            cd.backend = *b;
        }
        auto context = gv::gl::Context::create(cd);
        const gv::gl::ContextInfo& info = context->info();
        const bool software = info.isSoftware;
        g_gpuTimers = !software;
        g_warmUpMs = software ? 0.0 : 200.0;
        if (denseRes == 0) denseRes = software ? 256 : 512;
        const int frames = quick ? 3 : 10;
        char date[32];
        const std::time_t now = std::time(nullptr);
        std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
        std::printf("gv-bench: %s | %s | %s | %s | commit %s\n", gv::gl::backendName(info.backend), info.renderer.c_str(),
                    info.version.c_str(), date, GV_GIT_COMMIT);
        Report report;
        const auto runs = [&only](const char* section) {
            return only.empty() || only.find("," + std::string(section) + ",") != std::string::npos;
        };

        struct Size { const char* name; int w, h; };
        std::vector<Size> sizes = {{"512x512", 512, 512}, {"1920x1080", 1920, 1080}};
        if (quick && software) sizes = {{"256x256", 256, 256}};
        const size_t poolMb = software ? 384 : 4096;
        gv::gl::ShaderAssembler denseAssembler;
        denseAssembler.addSearchPath(GV_BENCH_SOURCE_DIR);
        const gvexample::SphereGpuProducer sphereProducer;
        DenseBaseline dense(denseAssembler, sphereProducer, denseRes);
#if GV_HAVE_NANOVDB
        gv::gl::ShaderAssembler nanoAssembler;
        nanoAssembler.addSearchPath(GV_BENCH_SOURCE_DIR);
        nanoAssembler.addSearchPath(GV_NANOVDB_INCLUDE_DIR);
        // The sphere grid is sparse like a NanoVDB user would build it: only the shell, 4 voxels
        // deep inside the surface, is active (rays are opaque well before its end).
        const gvexample::SphereParams sphere;
        NanoVdbBaseline nano(nanoAssembler, [&](const glm::vec3& p, float voxel) {
            const float sdf = glm::length(p - sphere.centre) - sphere.radius;
            return sdf < -4.0f * voxel ? 0.0f : gvexample::sphereCoverage(sdf, voxel, sphere.rampOffset);
        }, sphere.colour, denseRes);
        std::printf("NanoVDB grid %d^3: %.1f MiB, built in %.0f ms\n", denseRes, double(nano.bytes()) / 1048576.0, nano.buildMs());
#endif

        for (const Size& size : runs("sphere") ? sizes : std::vector<Size>{}) {
            std::printf("\n[sphere %s]\n", size.name);
            const float aspect = float(size.w) / float(size.h);
            const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, aspect);
            gv::RenderTarget target(size.w, size.h);
            const double pixels = double(size.w) * double(size.h);

            // Static converged view, GPU producer.
            gv::Volume volume(benchDesc(10, poolMb), std::make_shared<gvexample::SphereGpuProducer>());
            const ConvergedView view = measureConverged(volume, target, cam, frames);
            const gv::FrameStats& conv = view.converge;
            const gv::FrameStats& counted = view.counted;
            const Timing sparse = view.time;
            const double convergeMs = view.convergeMs;
            auto saveImage = [&](const std::string& method) {
                if (!imagesDir.empty())
                    gv::writePng(imagesDir + "/" + method + "-" + size.name + ".png",
                                 gvexample::onBackground(gv::readTexture(target.color)));
            };
            saveImage("gigavoxels");
            report.add({"sphere " + std::string(size.name), "gigavoxels converged (atlas bricks)",
                        {{"ms", fmt(sparse.ms, 3)}, {"timing", timingName(sparse)},
                         {"Mrays/s", fmt(pixels / sparse.ms / 1e3, 1)},
                         {"samples/ray", fmt(counted.samplesPerRay, 1)}, {"descents/ray", fmt(counted.descentsPerRay, 1)},
                         {"rounds to converge", roundsText(conv)},
                         {"converge ms", fmt(convergeMs, 1)},
                         {"of which render / plan / production / rest ms", convergeSplit(conv, convergeMs)},
                         {"bricks", std::to_string(conv.slotsUsed)},
                         {"tiles (predicted subdivisions)", std::to_string(conv.tilesUsed) + " (" +
                                                                std::to_string(conv.predictedSubdivisions) + ")"},
                         {"occupancy", fmt(100.0 * conv.slotsUsed / volume.layout().brickCount, 1) + "% of " +
                                           std::to_string(volume.layout().brickCount)},
                         {"converged", conv.converged ? "yes" : "no"}}});
            addBeamRow(report, "sphere " + std::string(size.name), volume, target, cam, frames, view);
            addOccupancyRow(report, "sphere " + std::string(size.name), benchDesc(10, poolMb),
                            std::make_shared<gvexample::SphereGpuProducer>(), target, cam, frames);
            volume.renderFrame(cam, target, {});  // the converged view's image again
            if (std::string(size.name) == "1920x1080" && !software) {
                const double mrays = pixels / sparse.ms / 1e3;
                report.targets.push_back({"converged opaque sphere at 1080p >= 1000 Mrays/s",
                                          std::string(mrays >= 1000.0 ? "PASS " : "FAIL ") + fmt(mrays, 0) + " Mrays/s"});
            }

            // The level blend off (RenderOptions::levelBlend): the same converged cache, each
            // sample one fetch instead of two; how far the image moves.
            {
                volume.renderFrame(cam, target, {});
                const gv::Image blended = gv::readTexture(target.color);
                gv::RenderOptions noBlend;
                noBlend.levelBlend = false;
                const Timing nb = timeConverged(volume, target, cam, frames, nullptr, noBlend);
                const gv::ImageDiff d = gv::compareImages(gv::readTexture(target.color), blended);
                report.add({"sphere " + std::string(size.name), "gigavoxels converged, level blend off",
                            {{"ms", fmt(nb.ms, 3)}, {"timing", timingName(nb)}, {"vs blended", fmt(nb.ms / sparse.ms, 2) + "x the time"},
                             {"vs blended image", "mean " + fmt(d.meanAbs, 2) + "/255, max " + std::to_string(d.maxAbs) +
                                                      ", " + fmt(d.psnr, 1) + " dB"}}});
            }

            // Early ray termination for opaque surfaces (RenderOptions::opacityThreshold, 0.99 by
            // default): the same converged cache stopped at lower opacities, and how far the
            // image moves (the samples a ray spends inside the surface's ramp).
            {
                volume.renderFrame(cam, target, {});
                const gv::Image byDefault = gv::readTexture(target.color);
                for (const float threshold : {0.95f, 0.9f}) {
                    gv::RenderOptions early;
                    early.opacityThreshold = threshold;
                    const Timing et = timeConverged(volume, target, cam, frames, nullptr, early);
                    const gv::ImageDiff d = gv::compareImages(gv::readTexture(target.color), byDefault);
                    report.add({"sphere " + std::string(size.name), "gigavoxels converged, rays stop at opacity " + fmt(threshold, 2),
                                {{"ms", fmt(et.ms, 3)}, {"timing", timingName(et)}, {"vs 0.99", fmt(et.ms / sparse.ms, 2) + "x the time"},
                                 {"vs 0.99 image", "mean " + fmt(d.meanAbs, 2) + "/255, max " + std::to_string(d.maxAbs) + ", " +
                                                        std::to_string(d.differingPixels) + " pixels differ"}}});
                }
            }

            // The tree read no finer than the dense baseline's resolution (RenderOptions::maxDepth:
            // B * 2^depth = denseRes): the same detail as the dense march, where the converged
            // row above reads the finer levels the pixel footprint asks for.
            {
                uint32_t sameDepth = 0;
                while ((8u << sameDepth) < uint32_t(denseRes)) ++sameDepth;
                gv::RenderOptions same;
                same.maxDepth = sameDepth;
                const Timing st = timeConverged(volume, target, cam, frames, nullptr, same);
                report.add({"sphere " + std::string(size.name),
                            "gigavoxels converged, maxDepth " + std::to_string(sameDepth) + " (" + std::to_string(denseRes) +
                                "^3, the dense baseline's detail)",
                            {{"ms", fmt(st.ms, 3)}, {"timing", timingName(st)}, {"vs footprint levels", fmt(st.ms / sparse.ms, 2) + "x the time"}}});
            }

            // Depth of field (RenderOptions::lensRadius, focusDistance), the view of example
            // 11-depth-of-field: a fresh volume converged through the lens, then its frames. The
            // seed's claim: the blur reads coarser levels, so fewer bricks and less time.
            {
                gv::Volume lensVolume(benchDesc(10, poolMb), std::make_shared<gvexample::SphereGpuProducer>());
                gv::RenderOptions lens;
                lens.lensRadius = 0.15f;
                lens.focusDistance = 2.0f;
                gv::RenderOptions lensQuality = qualityOptions();
                lensQuality.lensRadius = lens.lensRadius;
                lensQuality.focusDistance = lens.focusDistance;
                const double lensStart = nowMs();
                const gv::FrameStats lc = lensVolume.renderFrame(cam, target, lensQuality);
                const double lensConvergeMs = nowMs() - lensStart;
                const Timing lt = timeConverged(lensVolume, target, cam, frames, nullptr, lens);
                report.add({"sphere " + std::string(size.name), "depth of field, lens 0.15 focused at 2.0 (example 11)",
                            {{"ms", fmt(lt.ms, 3)}, {"timing", timingName(lt)},
                             {"vs pinhole", fmt(lt.ms / sparse.ms, 2) + "x the time"},
                             {"bricks", std::to_string(lc.slotsUsed) + " (pinhole " + std::to_string(conv.slotsUsed) + ")"},
                             {"converge ms", fmt(lensConvergeMs, 1) + " (pinhole " + fmt(convergeMs, 1) + ")"},
                             {"converged", lc.converged ? "yes" : "no"}}});
                if (size.w == sizes.front().w)
                    report.targets.push_back({"depth of field: less time and fewer bricks than the pinhole view (" + std::string(size.name) + ")",
                                              std::string(lt.ms < sparse.ms && lc.slotsUsed < conv.slotsUsed ? "PASS " : "FAIL ") +
                                                  fmt(lt.ms / sparse.ms, 2) + "x the time, " + std::to_string(lc.slotsUsed) + " / " +
                                                  std::to_string(conv.slotsUsed) + " bricks"});
            }

            // Converging from an empty cache again with one quality feature switched from its
            // default, side by side: what the default saves against it ("x the time" > 1: the
            // default converges faster). The rays asking for the first missing region only
            // (askAhead off); every round rendering the whole target (coarseFirst, redoTiles off).
            const auto convergeOther = [&](const std::string& what, const std::string& saves,
                                           const std::function<void(gv::RenderOptions&)>& change, bool roundsSaved) {
                gv::Volume fresh(benchDesc(10, poolMb), std::make_shared<gvexample::SphereGpuProducer>());
                gv::RenderOptions options = qualityOptions();
                change(options);
                const double start = nowMs();
                const gv::FrameStats f = fresh.renderFrame(cam, target, options);
                const double ms = nowMs() - start;
                std::string saved = fmt(ms / convergeMs, 2) + "x the time";
                if (roundsSaved) saved += ", " + std::to_string(int(f.rounds) - int(conv.rounds)) + " rounds";
                report.add({"sphere " + std::string(size.name), "converge from empty, " + what,
                            {{"rounds to converge", roundsText(f)}, {"converge ms", fmt(ms, 1)},
                             {"bricks", std::to_string(f.slotsUsed)}, {"tiles", std::to_string(f.tilesUsed)}, {saves, saved},
                             {"converged", f.converged ? "yes" : "no"}}});
            };
            convergeOther("first missing region only (askAhead off)", "asking ahead saves",
                          [](gv::RenderOptions& o) { o.askAhead = false; }, true);
            convergeOther("every round whole (coarseFirst, redoTiles off)", "coarse first + partial rounds save",
                          [](gv::RenderOptions& o) { o.coarseFirst = o.redoTiles = false; }, false);
            convergeOther("one level per round (levelsAhead 0)", "predicted subdivisions save",
                          [](gv::RenderOptions& o) { o.levelsAhead = 0; }, true);
            convergeOther("levelsAhead 1", "levelsAhead 3 saves", [](gv::RenderOptions& o) { o.levelsAhead = 1; }, true);

            // The other brick storage, same view: the measurement behind BrickStorage::Auto.
            {
                // One SSBO holds the whole buffer pool: stay inside GL_MAX_SHADER_STORAGE_BLOCK_SIZE
                // (2 GiB on the H100, 128 MiB on llvmpipe).
                GLint64 maxBlock = 0;
                glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBlock);
                const size_t bufferMb = std::min<size_t>(poolMb, size_t(maxBlock >> 20) - 1);
                gv::Volume buffered(benchDesc(10, bufferMb, gv::BrickStorage::Buffer),
                                    std::make_shared<gvexample::SphereGpuProducer>());
                const gv::FrameStats bc = buffered.renderFrame(cam, target, qualityOptions());
                const Timing t = timeConverged(buffered, target, cam, frames);
                report.add({"sphere " + std::string(size.name), "gigavoxels, buffer bricks",
                            {{"ms", fmt(t.ms, 3)}, {"timing", timingName(t)}, {"Mrays/s", fmt(pixels / t.ms / 1e3, 1)},
                             {"atlas speed-up", fmt(t.ms / sparse.ms, 2) + "x"}, {"pool MiB", std::to_string(bufferMb)},
                             {"converged", bc.converged ? "yes" : "no"}}});
            }

            // Dense baseline, same view and data.
            const Timing denseT = dense.render(target, cam, frames);
            saveImage("dense");
            report.add({"sphere " + std::string(size.name), "dense 3D texture " + std::to_string(denseRes) + "^3",
                        {{"ms", fmt(denseT.ms, 3)}, {"timing", timingName(denseT)},
                         {"Mrays/s", fmt(pixels / denseT.ms / 1e3, 1)},
                         {"gigavoxels speed-up", fmt(denseT.ms / sparse.ms, 2) + "x"}}});
            {
                const gv::Image plain = gv::readTexture(target.color);
                const Timing cellT = dense.render(target, cam, frames, true);
                saveImage("dense-macrocells");
                report.add({"sphere " + std::string(size.name), "dense " + std::to_string(denseRes) + "^3 + " + dense.macrocellName(),
                            {{"ms", fmt(cellT.ms, 3)}, {"timing", timingName(cellT)},
                             {"Mrays/s", fmt(pixels / cellT.ms / 1e3, 1)},
                             {"gigavoxels speed-up", fmt(cellT.ms / sparse.ms, 2) + "x"},
                             {"max diff vs plain dense", std::to_string(gv::compareImages(gv::readTexture(target.color), plain).maxAbs)}}});
            }
#if GV_HAVE_NANOVDB
            {
                const Timing nanoT = nano.render(target, cam, frames);
                saveImage("pnanovdb");
                report.add({"sphere " + std::string(size.name), "PNanoVDB " + std::to_string(denseRes) + "^3 grid",
                            {{"ms", fmt(nanoT.ms, 3)}, {"timing", timingName(nanoT)},
                             {"Mrays/s", fmt(pixels / nanoT.ms / 1e3, 1)},
                             {"gigavoxels speed-up", fmt(nanoT.ms / sparse.ms, 2) + "x"},
                             {"grid MiB", fmt(double(nano.bytes()) / 1048576.0, 1)}}});
                const gv::Image accessor = gv::readTexture(target.color);
                const Timing hddaT = nano.render(target, cam, frames, true);
                saveImage("pnanovdb-hdda");
                report.add({"sphere " + std::string(size.name), "PNanoVDB " + std::to_string(denseRes) + "^3 grid, HDDA",
                            {{"ms", fmt(hddaT.ms, 3)}, {"timing", timingName(hddaT)},
                             {"Mrays/s", fmt(pixels / hddaT.ms / 1e3, 1)},
                             {"gigavoxels speed-up", fmt(hddaT.ms / sparse.ms, 2) + "x"},
                             {"max diff vs accessor march", std::to_string(gv::compareImages(gv::readTexture(target.color), accessor).maxAbs)}}});
            }
#endif
            if (software && size.w == sizes.front().w) {
                report.targets.push_back({"llvmpipe: converged opaque sphere faster than the dense baseline",
                                          std::string(sparse.ms < denseT.ms ? "PASS " : "FAIL ") + fmt(denseT.ms / sparse.ms, 2) + "x"});
            }

            // Orbit: progressive, starting from the converged cache; again with the next frame's
            // render overlapping this one's plan and production (RenderOptions::overlapProduction,
            // device-local pools only: on llvmpipe the row runs sequentially).
            for (const bool overlap : {false, true}) {
                // Each from its own volume converged at the start view, so both see the same cache.
                gv::Volume orbiting(benchDesc(10, poolMb), std::make_shared<gvexample::SphereGpuProducer>());
                orbiting.renderFrame(cam, target, qualityOptions());
                const int orbitFrames = quick ? 12 : 60;
                double worst = 0.0, sum = 0.0, planMs = 0.0, prodMs = 0.0;
                uint64_t bricks = 0, bytes = 0;
                gv::RenderOptions o;
                o.overlapProduction = overlap;
                for (int f = 0; f < orbitFrames; ++f) {
                    const gv::Camera c = gvexample::orbitCamera(30.0f + 6.0f * float(f), 20.0f, 3.2f, aspect);
                    const gv::FrameStats s = orbiting.renderFrame(c, target, o);
                    const double ms = s.totalMs;
                    worst = std::max(worst, ms);
                    sum += ms;
                    planMs += s.planMs;
                    prodMs += s.productionMs;
                    bricks += s.bricksProduced;
                    bytes += s.bytesUploaded;
                }
                if (overlap) glFinish();  // the last overlapped pass, before the next row
                report.add({"sphere " + std::string(size.name), !overlap ? "orbit 6 deg/frame"
                                  : software ? "orbit 6 deg/frame, overlap asked for (left out: mapped pools, so sequential)"
                                             : "orbit 6 deg/frame, production overlapped",
                            {{"mean ms", fmt(sum / orbitFrames, 2)}, {"worst ms", fmt(worst, 2)}, {"timing", "wall-clock"},
                             {"bricks/frame", fmt(double(bricks) / orbitFrames, 0)},
                             {"plan ms/frame", fmt(planMs / orbitFrames, 3)},
                             {"production ms/frame", fmt(prodMs / orbitFrames, 2)},
                             {"upload KiB/frame", fmt(double(bytes) / 1024.0 / orbitFrames, 1)},
                             {"occupancy", std::to_string(orbiting.cache().stats().slotsUsed)}}});
            }

            // Fly-in from far away (the seed's "teleportation" case), progressive; again with rays
            // asking for the first missing region only (RenderOptions::askAhead off).
            for (const bool askAhead : {true, false}) {
                gv::Volume fly(benchDesc(10, poolMb), std::make_shared<gvexample::SphereGpuProducer>());
                gv::RenderOptions progressive;
                progressive.askAhead = askAhead;
                const int flyFrames = quick ? 12 : 60;
                double sum = 0.0, worst = 0.0;
                uint64_t starved = 0;
                for (int f = 0; f < flyFrames; ++f) {
                    const float distance = 40.0f * std::pow(1.25f / 40.0f, float(f) / float(flyFrames - 1));
                    const gv::FrameStats s = fly.renderFrame(gvexample::orbitCamera(30.0f, 20.0f, distance, aspect), target, progressive);
                    sum += s.totalMs;
                    worst = std::max(worst, s.totalMs);
                    starved += s.starved;
                }
                int toConverge = 0;
                for (; toConverge < 500; ++toConverge) {
                    const gv::FrameStats s = fly.renderFrame(gvexample::orbitCamera(30.0f, 20.0f, 1.25f, aspect), target, progressive);
                    if (s.converged) break;
                }
                report.add({"sphere " + std::string(size.name), askAhead ? "fly-in 40 -> 1.25" : "fly-in 40 -> 1.25, askAhead off",
                            {{"mean ms", fmt(sum / flyFrames, 2)}, {"worst ms", fmt(worst, 2)}, {"timing", "wall-clock"},
                             {"progressive frames to converge after arrival", std::to_string(toConverge)},
                             {"starved", std::to_string(starved)}}});
            }
        }

        // Soft shadows (examples/scenes/soft_shadows.hpp), the view of example 10-soft-shadows: the
        // sphere over a GL floor lit by a spherical light, side by side on one volume. Frames:
        // unshadowed; the floor's cones alone (one per fragment, no self-shadowing); the
        // renderer's self-shadowing alone (floor unshadowed); cone shadows (both: self-shadowing
        // + one cone per floor fragment; or per texel of the 512^2 shadow map). Then the shadow-map pass alone at a small map,
        // one wide cone per texel against the brute force it stands for, 64 thin cones per texel
        // to points over the light's disc. Every configuration converges (quality) first, then
        // its progressive frames are timed by the wall clock (floor and volume passes together).
        for (const Size& size : runs("shadows") ? sizes : std::vector<Size>{}) {
            std::printf("\n[shadows %s]\n", size.name);
            const std::string section = "shadows " + std::string(size.name);
            const gv::Camera cam = gvexample::orbitCamera(-20.0f, 28.0f, 4.6f, float(size.w) / float(size.h));
            gv::Volume volume(benchDesc(10, poolMb), std::make_shared<gvexample::SphereGpuProducer>());
            const auto timeFrames = [&](const std::function<gv::FrameStats(const gv::RenderOptions&)>& frame) {
                const gv::FrameStats converged = frame(qualityOptions());
                double best = 1e30;
                for (int i = 0; i < frames; ++i) {
                    const double start = nowMs();
                    frame({});
                    glFinish();
                    best = std::min(best, nowMs() - start);
                }
                return std::make_pair(best, converged);
            };
            // selfShadows: the volume's RenderOptions::shadows, apart from the floor's cones.
            const auto frameOf = [&](gvexample::FloorShadows shadows, bool selfShadows, const char* imageName) {
                gvexample::SoftShadowParams p;
                p.shadows = shadows;
                p.selfShadows = selfShadows;
                gvexample::SoftShadowScene scene(volume, size.w, size.h, p);
                const auto [ms, converged] = timeFrames([&](const gv::RenderOptions& o) { return scene.render(volume, cam, o); });
                if (!imagesDir.empty())
                    gv::writePng(imagesDir + "/soft-shadows-" + imageName + "-" + size.name + ".png",
                                 gvexample::onBackground(scene.framebuffer.readColor()));
                return std::make_pair(ms, converged);
            };
            using gvexample::FloorShadows;
            const auto plain = frameOf(FloorShadows::None, false, "none");
            const auto floorOnly = frameOf(FloorShadows::PerFragment, false, "floor-only");
            const auto selfOnly = frameOf(FloorShadows::None, true, "self-only");
            const auto perFragment = frameOf(FloorShadows::PerFragment, true, "per-fragment");
            const auto mapped = frameOf(FloorShadows::ShadowMap, true, "shadow-map");
            report.add({section, "unshadowed frame (floor + sphere)",
                        {{"ms", fmt(plain.first, 1)}, {"timing", "wall-clock"}, {"bricks", std::to_string(plain.second.slotsUsed)}}});
            const auto shadowedRow = [&](const std::string& name, const std::pair<double, gv::FrameStats>& f) {
                report.add({section, name,
                            {{"ms", fmt(f.first, 1)}, {"timing", "wall-clock"},
                             {"vs unshadowed", fmt(f.first / plain.first, 2) + "x the time"},
                             {"bricks", std::to_string(f.second.slotsUsed)}}});
            };
            shadowedRow("floor cones only (one per fragment; no self-shadowing)", floorOnly);
            shadowedRow("self-shadowing only (floor unshadowed)", selfOnly);
            shadowedRow("cone soft shadows, per floor fragment", perFragment);
            shadowedRow("cone soft shadows, 512^2 shadow map", mapped);

            // The pass alone: 64 thin cones per texel cost minutes per 512^2 pass on llvmpipe.
            const int mapSize = software ? (quick ? 64 : 128) : 512;
            const auto passOf = [&](int samples, std::vector<float>& visibility) {
                gvexample::SoftShadowParams p;
                p.shadows = gvexample::FloorShadows::ShadowMap;
                p.shadowMapSize = mapSize;
                p.lightSamples = samples;
                gvexample::SoftShadowScene scene(volume, size.w, size.h, p);
                const auto result = timeFrames([&](const gv::RenderOptions& o) { return scene.computeShadowMap(volume, cam, o); });
                visibility = scene.readShadowMap();
                return result;
            };
            std::vector<float> coneMap, bruteMap;
            const auto cone = passOf(1, coneMap);
            const auto brute = passOf(64, bruteMap);
            double difference = 0.0;
            for (size_t t = 0; t < coneMap.size(); ++t) difference += std::abs(double(coneMap[t]) - double(bruteMap[t]));
            difference /= double(coneMap.size());
            const std::string pass = std::to_string(mapSize) + "^2 shadow-map pass";
            report.add({section, pass + ", one cone per texel",
                        {{"ms", fmt(cone.first, 2)}, {"timing", "wall-clock"}, {"converged", cone.second.converged ? "yes" : "no"}}});
            report.add({section, pass + ", 64 thin cones per texel (brute force)",
                        {{"ms", fmt(brute.first, 2)}, {"timing", "wall-clock"},
                         {"cone vs brute force", fmt(cone.first / brute.first, 3) + "x the time"},
                         {"mean |cone - brute force|", fmt(difference, 3)}, {"converged", brute.second.converged ? "yes" : "no"}}});
            // The example's two ways (per fragment, shadow map), the cheaper one: fragment shaders
            // are slow on the GPU machine's cards, compute passes fast, and llvmpipe the reverse
            // for this view's 512^2 map.
            const double fragmentRatio = perFragment.first / plain.first, mapRatio = mapped.first / plain.first,
                         frameRatio = std::min(fragmentRatio, mapRatio), passRatio = cone.first / brute.first;
            report.targets.push_back({"cone soft shadows <= 1.5x the unshadowed frame (" + std::string(size.name) + ")",
                                      std::string(frameRatio <= 1.5 ? "PASS " : "FAIL ") + fmt(frameRatio, 2) + "x (" +
                                          (fragmentRatio <= mapRatio ? "per fragment; shadow map " + fmt(mapRatio, 2)
                                                                     : "shadow map; per fragment " + fmt(fragmentRatio, 2)) +
                                          "x)"});
            report.targets.push_back({"cone shadow pass < 1/10 of 64 thin cones (" + std::string(size.name) + ")",
                                      std::string(passRatio < 0.1 ? "PASS " : "FAIL ") + fmt(passRatio, 3) + "x"});
        }

        // Cone effects beside the plain frame of the same view, each on a fresh volume converged
        // with the effect, then its progressive frames: lens maps (example 12), spectral bands
        // (example 13) and adaptive resolution in an orbit.
        for (const Size& size : runs("effects") ? sizes : std::vector<Size>{}) {
            std::printf("\n[effects %s]\n", size.name);
            const std::string section = "effects " + std::string(size.name);
            const float aspect = float(size.w) / float(size.h);
            gv::RenderTarget target(size.w, size.h);
            // A fresh volume converged with `change`, then its best progressive frame with it.
            const auto measure = [&](const gv::VolumeDesc& desc, std::shared_ptr<const gv::Producer> producer,
                                     const gv::Camera& cam, const std::function<void(gv::RenderOptions&)>& change,
                                     const std::function<void(gv::Volume&)>& start = {}) {
                gv::Volume volume(desc, std::move(producer));
                if (start) start(volume);
                gv::RenderOptions quality = qualityOptions(), progressive;
                change(quality);
                change(progressive);
                const gv::FrameStats c = volume.renderFrame(cam, target, quality);
                const Timing t = timeConverged(volume, target, cam, frames, nullptr, progressive);
                return std::make_pair(t, c);
            };
            const auto none = [](gv::RenderOptions&) {};
            const auto sphereOf = [] { return std::make_shared<gvexample::SphereGpuProducer>(); };
            const gv::Camera near = gvexample::orbitCamera(30.0f, 20.0f, 1.9f, aspect);
            const auto plain = measure(benchDesc(10, poolMb), sphereOf(), near, none);
            report.add({section, "sphere from 1.9, the camera's projection",
                        {{"ms", fmt(plain.first.ms, 3)}, {"timing", timingName(plain.first)}, {"bricks", std::to_string(plain.second.slotsUsed)}}});
            for (const auto& lens : {std::make_pair("fisheye 180 deg", gv::LensMap::Kind::Fisheye),
                                     std::make_pair("magnifier x2.5 over a disc of 0.35", gv::LensMap::Kind::Magnifier)}) {
                const auto m = measure(benchDesc(10, poolMb), sphereOf(), near, [&](gv::RenderOptions& o) {
                    o.lensMap.kind = lens.second;
                    o.lensMap.zoom = 2.5f;
                    o.lensMap.magnifierRadius = 0.35f;
                });
                report.add({section, std::string("sphere from 1.9, lens map: ") + lens.first,
                            {{"ms", fmt(m.first.ms, 3)}, {"timing", timingName(m.first)},
                             {"vs projection", fmt(m.first.ms / plain.first.ms, 2) + "x the time"},
                             {"bricks", std::to_string(m.second.slotsUsed)}, {"converged", m.second.converged ? "yes" : "no"}}});
            }
            // Spectral: the dichroic ball of example 13 in 16 bands against its RGB render.
            const gv::Camera ballCam = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, aspect);
            gv::VolumeDesc ballDesc = gvexample::densityBallTree(benchDesc(gvexample::kSpectralSceneDepth, poolMb), false);
            const auto ballStart = [](gv::Volume& v) { v.setTransferFunction(gv::TransferFunction::preset("grey")); };
            const auto ball = [] { return std::make_shared<gvexample::DensityBallGpuProducer>(); };
            const auto rgb = measure(ballDesc, ball(), ballCam, none, ballStart);
            for (const uint32_t bands : {4u, 16u}) {
                const auto sp = measure(ballDesc, ball(), ballCam, [&](gv::RenderOptions& o) {
                    o.spectral.bands = bands;
                    o.spectral.absorption = gvexample::dichroicAbsorption(o.spectral);
                    o.spectral.backlight.assign(bands, 1.0f);
                    o.spectral.emission = 0.0f;
                }, ballStart);
                report.add({section, "density ball, " + std::to_string(bands) + " spectral bands",
                            {{"ms", fmt(sp.first.ms, 3)}, {"timing", timingName(sp.first)},
                             {"vs RGB", fmt(sp.first.ms / rgb.first.ms, 2) + "x the time (RGB " + fmt(rgb.first.ms, 3) + " ms)"},
                             {"bricks", std::to_string(sp.second.slotsUsed) + " (RGB " + std::to_string(rgb.second.slotsUsed) + ")"}}});
            }
            // Adaptive resolution: an orbit of progressive frames (6 degrees a frame) from the
            // converged start view, whole frames (render, plan, production), 1/2 size in motion.
            for (const uint32_t factor : {1u, 2u}) {
                gv::Volume orbiting(benchDesc(10, poolMb), sphereOf());
                const gv::Camera start = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, aspect);
                orbiting.renderFrame(start, target, qualityOptions());
                const int orbitFrames = quick ? 12 : 60;
                double sum = 0.0, worst = 0.0;
                uint64_t bricks = 0;
                gv::RenderOptions o;
                o.adaptiveResolution = factor;
                for (int f = 0; f < orbitFrames; ++f) {
                    const gv::FrameStats s = orbiting.renderFrame(gvexample::orbitCamera(30.0f + 6.0f * float(f), 20.0f, 3.2f, aspect), target, o);
                    sum += s.totalMs;
                    worst = std::max(worst, s.totalMs);
                    bricks += s.bricksProduced;
                }
                glFinish();
                report.add({section, factor == 1 ? "sphere orbit, full size" : "sphere orbit, adaptive resolution 1/2 in motion",
                            {{"mean ms", fmt(sum / orbitFrames, 2)}, {"worst ms", fmt(worst, 2)}, {"timing", "wall-clock"},
                             {"bricks/frame", fmt(double(bricks) / orbitFrames, 0)},
                             {"occupancy", std::to_string(orbiting.cache().stats().slotsUsed)}}});
            }
        }

        // Meshes voxelized on the GPU (gv::MeshProducer, examples 14-16): the bundled bunny and
        // the same bunny subdivided to millions of triangles (GPU only), each converged from
        // empty in quality mode (voxelization throughput: bricks filled per second of the
        // production passes), then its converged frame beside the same mesh rasterized by
        // OpenGL, near (the bunny fills the view) and far (a few dozen pixels).
        if (runs("meshes")) {
            const Size size = software ? Size{"256x256", 256, 256} : Size{"1920x1080", 1920, 1080};
            const std::string section = "meshes " + std::string(size.name);
            std::printf("\n[%s]\n", section.c_str());
            const float aspect = float(size.w) / float(size.h);
            gv::RenderTarget target(size.w, size.h);
            const gv::Mesh bunny = gv::loadMesh(gv::bundledMeshPath("bunny.ply")).mesh;
            std::vector<std::pair<std::string, int>> meshes = {{"bunny", 0}};
            if (!software) meshes.push_back({"bunny subdivided 5 times", 5});
            for (const auto& [meshName, subdivisions] : meshes) {
                double t0 = nowMs();
                gv::Mesh mesh = subdivisions ? gv::subdivideMesh(bunny, subdivisions) : bunny;
                const double subdivideMs = nowMs() - t0;
                t0 = nowMs();
                auto bvh = std::make_shared<const gv::MeshBvh>(mesh);
                const double bvhMs = nowMs() - t0;
                const std::string name = meshName + " (" + std::to_string(mesh.triangles.size()) + " triangles)";
                std::printf("  %s: subdivided in %.0f ms, BVH built in %.0f ms\n", name.c_str(), subdivideMs, bvhMs);
                gvbench::MeshRaster raster(mesh, size.w, size.h);
                // The near view also without the oracle's exact empty rule (MeshProducerDesc::
                // exactEmptyRule): its searches against the bricks it saves from being filled.
                const std::pair<float, bool> views[] = {{2.6f, true}, {2.6f, false}, {24.0f, true}};
                for (const auto& [distance, exactRule] : views) {
                    const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, distance, aspect);
                    gv::MeshProducerDesc meshDesc;
                    meshDesc.exactEmptyRule = exactRule;
                    auto producer = std::make_shared<gv::MeshProducer>(std::vector<gv::MeshInstance>{{bvh, glm::mat4(1.0f)}}, meshDesc);
                    gv::VolumeDesc desc = benchDesc(10, poolMb);
                    desc.tree = producer->treeDesc(desc.tree);
                    desc.shading = producer->shadingDesc();
                    gv::Volume volume(desc, producer);
                    const gv::FrameStats c = volume.renderFrame(cam, target, qualityOptions());
                    const gv::FrameStats settle = volume.renderFrame(cam, target);  // reads the last production timers
                    const gv::ProducerTotals totals = volume.producerTotals();
                    const uint64_t filled = totals.bricksData + totals.bricksUniform;
                    const double productionMs = g_gpuTimers ? c.productionGpuMs + settle.productionGpuMs : c.productionMs;
                    const Timing t = timeConverged(volume, target, cam, frames);
                    const double rasterMs = raster.bestMs(cam, frames, g_gpuTimers, g_warmUpMs);
                    // Triangles tested per brick, counted by the CPU twin of the voxels' nearest-point
                    // search (gv::MeshBvh::closest walks the nodes the GLSL walks, in the same order)
                    // over up to 256 of the bricks this view kept.
                    const std::vector<uint32_t> words = volume.readNodes();
                    const gv::CacheManager& cache = volume.cache();
                    std::vector<uint32_t> bricked;
                    for (uint32_t tile = 1; tile < cache.tileEnd(); ++tile) {
                        if (!cache.isAllocated(gv::TileId{tile})) continue;
                        for (uint32_t k = 0; k < cache.nodesPerTile(); ++k) {
                            const uint32_t node = tile * cache.nodesPerTile() + k;
                            if ((words[2 * node] & gv::layout::GV_NODE_CONSTANT_BIT) == 0u && words[2 * node + 1] != 0u)
                                bricked.push_back(node);
                        }
                    }
                    const size_t sampled = std::min<size_t>(bricked.size(), 256);
                    uint64_t tested = 0;
                    const gv::MeshBounds bounds = bvh->bounds();
                    for (size_t i = 0; i < sampled; ++i) {
                        const gv::NodeBox box = volume.nodeBox(gv::NodeId{bricked[i * bricked.size() / sampled]});
                        const float band = gv::MeshProducer::kBandVoxels * box.voxelSize;
                        for (int z = 0; z < 10; ++z)
                            for (int y = 0; y < 10; ++y)
                                for (int x = 0; x < 10; ++x) {
                                    const glm::vec3 p = box.min + (glm::vec3(float(x), float(y), float(z)) - 0.5f) * box.voxelSize;
                                    const glm::vec3 gap = glm::max(glm::max(bounds.min - p, p - bounds.max), glm::vec3(0.0f));
                                    const float gap2 = glm::dot(gap, gap);
                                    if (gap2 > band * band) continue;  // the voxel function skips the instance
                                    bvh->closest(p, gap2 > 0.0f ? band : INFINITY, &tested);
                                }
                    }
                    const double perBrick = sampled ? double(tested) / double(sampled) : 0.0;
                    const std::string view = distance < 10.0f ? "near" : "far";
                    report.add({section, name + ", " + view + " view" + (exactRule ? "" : ", exact empty rule off"),
                                {{"ms", fmt(t.ms, 3)}, {"timing", timingName(t)},
                                 {"vs rasterized", fmt(t.ms / rasterMs, 2) + "x the time (GL " + fmt(rasterMs, 3) + " ms)"},
                                 {"converge ms", fmt(c.totalMs, 1)}, {"rounds", std::to_string(c.rounds)},
                                 {"bricks filled", std::to_string(filled)}, {"kept", std::to_string(totals.bricksData)},
                                 {"found empty", std::to_string(totals.bricksFoundEmpty)},
                                 {"voxelization", fmt(double(filled) / std::max(productionMs, 1e-3) * 1e3, 0) + " bricks/s"},
                                 {"triangles tested per brick", fmt(perBrick, 0) + " (" + fmt(perBrick / 1000.0, 1) + " per voxel, " +
                                                                    std::to_string(sampled) + " bricks sampled)"},
                                 {"converged", c.converged ? "yes" : "no"}}});
                    if (!imagesDir.empty() && exactRule) {
                        const std::string stem = imagesDir + "/mesh_" + std::to_string(subdivisions) + "_" + view;
                        gv::writePng(stem + "_gigavoxels.png", gvexample::onBackground(gv::readTexture(target.color)));
                        gv::writePng(stem + "_gl.png", raster.image());
                    }
                }
            }
        }

        // Fuzzy hypertexture: semi-transparent, so rays take many samples before they saturate:
        // the case where a dense march pays least for its lack of a tree.
        if (runs("hypertexture")) {
            const int w = software ? 256 : 1024;
            const std::string name = std::to_string(w) + "x" + std::to_string(w);
            std::printf("\n[hypertexture %s]\n", name.c_str());
            const gvexample::HypertextureParams ht;
            const auto producer = std::make_shared<gvexample::HypertextureGpuProducer>(ht);
            gv::RenderTarget target(w, w);
            const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
            const double pixels = double(w) * double(w);
            // The same volume as the baselines: a tree whose finest level is the dense grid.
            uint32_t depth = 0;
            while ((8u << depth) < uint32_t(denseRes)) ++depth;
            gv::Volume volume(benchDesc(depth, poolMb), producer);
            const ConvergedView view = measureConverged(volume, target, cam, frames);
            const gv::FrameStats& conv = view.converge;
            const gv::FrameStats& counted = view.counted;
            const Timing sparse = view.time;
            if (!imagesDir.empty())
                gv::writePng(imagesDir + "/gigavoxels-hypertexture-" + name + ".png", gvexample::onBackground(gv::readTexture(target.color)));
            report.add({"hypertexture " + name, "gigavoxels converged, " + std::to_string(8u << depth) + "^3 tree",
                        {{"ms", fmt(sparse.ms, 3)}, {"timing", timingName(sparse)}, {"Mrays/s", fmt(pixels / sparse.ms / 1e3, 1)},
                         {"samples/ray", fmt(counted.samplesPerRay, 1)}, {"descents/ray", fmt(counted.descentsPerRay, 1)},
                         {"rounds to converge", roundsText(conv)}, {"bricks", std::to_string(conv.slotsUsed)},
                         {"converged", conv.converged ? "yes" : "no"}}});
            addBeamRow(report, "hypertexture " + name, volume, target, cam, frames, view);
            // Opacity-driven LOD (RenderOptions::opacityLod): the same view on a fresh volume, its
            // converged frame against the default's, and how far its image is from the default.
            {
                const gv::Image byDefault = gv::readTexture(target.color);
                gv::Volume coarser(benchDesc(depth, poolMb), producer);
                gv::RenderOptions o;
                o.opacityLod = 1.0f;
                gv::RenderOptions oq = qualityOptions();
                oq.opacityLod = o.opacityLod;
                const gv::FrameStats oc = coarser.renderFrame(cam, target, oq);
                gv::RenderOptions stats = o;
                stats.freezeCache = true;
                stats.collectRenderStats = true;
                const gv::FrameStats os = coarser.renderFrame(cam, target, stats);
                const double psnr = gv::compareImages(gv::readTexture(target.color), byDefault).psnr;
                const Timing ot = timeConverged(coarser, target, cam, frames, nullptr, o);
                report.add({"hypertexture " + name, "gigavoxels converged, opacity LOD 1",
                            {{"ms", fmt(ot.ms, 3)}, {"timing", timingName(ot)},
                             {"vs default", fmt(ot.ms / sparse.ms, 2) + "x the time"},
                             {"samples/ray", fmt(os.samplesPerRay, 1) + " (default " + fmt(counted.samplesPerRay, 1) + ")"},
                             {"bricks", std::to_string(oc.slotsUsed) + " (default " + std::to_string(conv.slotsUsed) + ")"},
                             {"PSNR vs default", fmt(psnr, 1) + " dB"}, {"converged", oc.converged ? "yes" : "no"}}});
            }
            addOccupancyRow(report, "hypertexture " + name, benchDesc(depth, poolMb), producer, target, cam, frames);
            volume.renderFrame(cam, target, {});  // the converged view's image again
            gv::gl::ShaderAssembler htAssembler;
            htAssembler.addSearchPath(GV_BENCH_SOURCE_DIR);
            DenseBaseline htDense(htAssembler, *producer, denseRes);
            const Timing denseT = htDense.render(target, cam, frames);
            if (!imagesDir.empty())
                gv::writePng(imagesDir + "/dense-hypertexture-" + name + ".png", gvexample::onBackground(gv::readTexture(target.color)));
            report.add({"hypertexture " + name, "dense 3D texture " + std::to_string(denseRes) + "^3",
                        {{"ms", fmt(denseT.ms, 3)}, {"timing", timingName(denseT)},
                         {"gigavoxels vs dense", fmt(sparse.ms / denseT.ms, 2) + "x the time"}}});
            addMacrocellRow(report, "hypertexture " + name, htDense, target, cam, frames, sparse.ms);
            report.targets.push_back({"fuzzy hypertexture within 2x of the dense baseline",
                                      std::string(sparse.ms <= 2.0 * denseT.ms ? "PASS " : "FAIL ") +
                                          fmt(sparse.ms / denseT.ms, 2) + "x the dense time"});
#if GV_HAVE_NANOVDB
            NanoVdbBaseline htNano(nanoAssembler, [&](const glm::vec3& p, float voxel) {
                return gvexample::hypertextureVoxelAlpha(ht, p, voxel);
            }, ht.colour, denseRes);
            const Timing nanoT = htNano.render(target, cam, frames);
            if (!imagesDir.empty())
                gv::writePng(imagesDir + "/pnanovdb-hypertexture-" + name + ".png", gvexample::onBackground(gv::readTexture(target.color)));
            report.add({"hypertexture " + name, "PNanoVDB " + std::to_string(denseRes) + "^3 grid",
                        {{"ms", fmt(nanoT.ms, 3)}, {"timing", timingName(nanoT)},
                         {"gigavoxels speed-up", fmt(nanoT.ms / sparse.ms, 2) + "x"},
                         {"grid MiB", fmt(double(htNano.bytes()) / 1048576.0, 1)}}});
            {
                const gv::Image accessor = gv::readTexture(target.color);
                const Timing hddaT = htNano.render(target, cam, frames, true);
                report.add({"hypertexture " + name, "PNanoVDB " + std::to_string(denseRes) + "^3 grid, HDDA",
                            {{"ms", fmt(hddaT.ms, 3)}, {"timing", timingName(hddaT)},
                             {"gigavoxels speed-up", fmt(hddaT.ms / sparse.ms, 2) + "x"},
                             {"max diff vs accessor march", std::to_string(gv::compareImages(gv::readTexture(target.color), accessor).maxAbs)}}});
            }
            report.targets.push_back({"fuzzy hypertexture ahead of PNanoVDB on the same grid",
                                      std::string(sparse.ms < nanoT.ms ? "PASS " : "FAIL ") + fmt(nanoT.ms / sparse.ms, 2) + "x"});
#endif
        }

        // Mandelbulb: an opaque fractal surface with much empty space inside its bounding box
        // and normals computed in the renderer (gradient), converged and on a fly-in that ends
        // at level 13 (the seed's "teleportation problem" on detail that never ends).
        if (runs("mandelbulb")) {
            const int w = software ? 256 : 1024;
            const std::string name = std::to_string(w) + "x" + std::to_string(w);
            std::printf("\n[mandelbulb %s]\n", name.c_str());
            const gvexample::MandelbulbParams mb;
            const auto producer = std::make_shared<gvexample::MandelbulbGpuProducer>(mb);
            gv::RenderTarget target(w, w);
            const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
            const double pixels = double(w) * double(w);
            uint32_t depth = 0;
            while ((8u << depth) < uint32_t(denseRes)) ++depth;
            auto mandelbulbDesc = [&](uint32_t maxDepth) {
                gv::VolumeDesc d = benchDesc(maxDepth, poolMb);
                gvexample::configureMandelbulbTree(d);
                // Many DATA nodes come out uniform: about one node tile per kept brick.
                d.tree.nodePoolBytes = std::max<size_t>((poolMb << 20) / 16, 1 << 20);
                return d;
            };
            gv::Volume volume(mandelbulbDesc(depth), producer);
            const ConvergedView view = measureConverged(volume, target, cam, frames);
            const gv::FrameStats& conv = view.converge;
            const gv::FrameStats& counted = view.counted;
            const Timing sparse = view.time;
            const gv::ProducerTotals totals = volume.producerTotals();
            const double answers = double(totals.nodesEmpty + totals.nodesConstant + totals.nodesData);
            if (!imagesDir.empty())
                gv::writePng(imagesDir + "/gigavoxels-mandelbulb-" + name + ".png", gvexample::onBackground(gv::readTexture(target.color)));
            report.add({"mandelbulb " + name, "gigavoxels converged, " + std::to_string(8u << depth) + "^3 tree, gradient normals",
                        {{"ms", fmt(sparse.ms, 3)}, {"timing", timingName(sparse)}, {"Mrays/s", fmt(pixels / sparse.ms / 1e3, 1)},
                         {"samples/ray", fmt(counted.samplesPerRay, 1)}, {"descents/ray", fmt(counted.descentsPerRay, 1)},
                         {"rounds to converge", roundsText(conv)}, {"bricks", std::to_string(conv.slotsUsed)},
                         {"empty node answers", fmt(answers > 0 ? 100.0 * double(totals.nodesEmpty) / answers : 0.0, 1) + " %"},
                         {"bricks found uniform", std::to_string(totals.bricksUniform)},
                         {"converged", conv.converged ? "yes" : "no"}}});
            addBeamRow(report, "mandelbulb " + name, volume, target, cam, frames, view);
            gv::gl::ShaderAssembler mbAssembler;
            mbAssembler.addSearchPath(GV_BENCH_SOURCE_DIR);
            DenseBaseline mbDense(mbAssembler, *producer, denseRes);
            const Timing denseT = mbDense.render(target, cam, frames);
            report.add({"mandelbulb " + name, "dense 3D texture " + std::to_string(denseRes) + "^3 (stored normals channel empty)",
                        {{"ms", fmt(denseT.ms, 3)}, {"timing", timingName(denseT)},
                         {"gigavoxels vs dense", fmt(sparse.ms / denseT.ms, 2) + "x the time"},
                         {"dense MiB", fmt(2.0 * double(denseRes) * denseRes * denseRes * 4 / 1048576.0, 0)}}});
            addMacrocellRow(report, "mandelbulb " + name, mbDense, target, cam, frames, sparse.ms);

            // Fly-in to level 13, progressive: frame times while detail streams in.
            const uint32_t endLevel = 13;
            const gvexample::ZoomPath path =
                gvexample::makeZoomPath(mb, 30.0f, 20.0f, 3.2f, glm::vec3(0.47f, 0.56f, 0.52f), w, endLevel);
            const int flyFrames = quick ? 20 : 120;
            // Progressive, then again on a fresh volume in time-budget mode (production stops at
            // RenderOptions::productionBudgetMs, 8 ms): the worst frame the budget keeps.
            for (const bool budgeted : {false, true}) {
                gv::Volume fly(mandelbulbDesc(14), producer);
                gv::RenderOptions flyOptions;
                if (budgeted) flyOptions.mode = gv::RenderMode::TimeBudget;
                // The path's first frame rendered once and the cache emptied again, as in
                // measureConverged: a fresh volume makes its programs on its first frame, whose
                // render pass then took 62-64 ms on an H200 (the time-budget runs' worst frame
                // every time), a cost an application pays once at start-up, not per fly-in.
                fly.renderFrame(path.camera(0.0f, 1.0f), target, flyOptions);
                fly.clearCache();
                glFinish();
                double sum = 0.0, worst = 0.0, prodMs = 0.0;
                uint64_t bricks = 0, starved = 0;
                uint32_t deepest = 0;
                gv::FrameStats worstFrame;
                int worstIndex = 0;
                for (int f = 0; f < flyFrames; ++f) {
                    const gv::FrameStats s = fly.renderFrame(path.camera(float(f) / float(flyFrames - 1), 1.0f), target, flyOptions);
                    sum += s.totalMs;
                    if (s.totalMs > worst) {
                        worstFrame = s;
                        worstIndex = f;
                    }
                    worst = std::max(worst, s.totalMs);
                    prodMs += s.productionMs;
                    bricks += s.bricksProduced;
                    starved += s.starved;
                    deepest = std::max(deepest, gvexample::deepestBrickLevel(fly));
                }
                report.add({"mandelbulb " + name, "fly-in to level " + std::to_string(endLevel) + ", " + std::to_string(flyFrames) + " frames" +
                                                      (budgeted ? ", time budget 8 ms" : ", progressive"),
                            {{"mean ms", fmt(sum / flyFrames, 2)}, {"worst ms", fmt(worst, 2)}, {"timing", "wall-clock"},
                             {"bricks/frame", fmt(double(bricks) / flyFrames, 0)},
                             {"production ms/frame", fmt(prodMs / flyFrames, 2)},
                             {"worst frame: index, render / plan / production / rest ms, subdivisions + loads",
                              std::to_string(worstIndex) + ", " + convergeSplit(worstFrame, worstFrame.totalMs) + ", " +
                                  std::to_string(worstFrame.subdivisions) + " + " + std::to_string(worstFrame.loads)},
                             {"deepest level", std::to_string(deepest)}, {"starved", std::to_string(starved)},
                             {"occupancy", std::to_string(fly.cache().stats().slotsUsed)}}});
            }
        }

        // Scaling: the same view at growing virtual resolution (B * 2^depth).
        if (runs("scaling")) {
            std::printf("\n[scaling]\n");
            // 512^2: the sphere spans ~360 pixels, which 512^3 virtual voxels already resolve;
            // every finer tree holds detail below the pixel that rays must not pay for.
            const int w = software ? 256 : 512;
            gv::RenderTarget target(w, w);
            const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f);
            double first = 0.0, last = 0.0;
            for (uint32_t depth = 6; depth <= 13; ++depth) {
                gv::Volume v(benchDesc(depth, software ? 256 : 1024), std::make_shared<gvexample::SphereGpuProducer>());
                // (At 256^2 on llvmpipe the sphere spans ~180 pixels: 256^3 would resolve it.)
                const gv::FrameStats conv = v.renderFrame(cam, target, qualityOptions());
                const Timing t = timeConverged(v, target, cam, frames);
                if (depth == 6) first = t.ms;
                last = t.ms;
                report.add({"scaling", std::to_string(8u << depth) + "^3",
                            {{"ms", fmt(t.ms, 3)}, {"timing", timingName(t)}, {"bricks", std::to_string(conv.slotsUsed)},
                             {"ratio to 512^3", fmt(t.ms / first, 2)}}});
            }
            report.targets.push_back({"scaling 65536^3 vs 512^3 frame time <= 1.5x",
                                      std::string(last / first <= 1.5 ? "PASS " : "FAIL ") + fmt(last / first, 2) + "x"});
        }

        // Workgroup shape of the compute renderer (VolumeDesc::renderGroupWidth/Height), on the
        // converged sphere (coherent rays, early opaque exits) and the fuzzy hypertexture (long
        // semi-transparent marches): the same views as above, every shape side by side.
        if (runs("workgroup")) {
            std::printf("\n[workgroup shape]\n");
            struct Shape { uint32_t w, h; };
            std::vector<Shape> shapes = {{8, 8}, {16, 8}, {8, 16}, {16, 16}, {32, 4}, {32, 8}, {4, 4}};
            if (software && quick) shapes = {{8, 8}, {16, 16}, {4, 4}};
            const int sw = software ? 256 : 1920, sh = software ? 256 : 1080, hw = software ? 256 : 1024;
            uint32_t htDepth = 0;
            while ((8u << htDepth) < uint32_t(denseRes)) ++htDepth;
            double sphereBase = 0.0, hyperBase = 0.0;
            for (const Shape& shape : shapes) {
                const auto measure = [&](std::shared_ptr<const gv::Producer> producer, uint32_t depth, int w, int h) {
                    gv::VolumeDesc d = benchDesc(depth, poolMb);
                    d.renderGroupWidth = shape.w;
                    d.renderGroupHeight = shape.h;
                    return measureFresh(d, std::move(producer), w, h, frames).time;
                };
                const Timing sphereTime = measure(std::make_shared<gvexample::SphereGpuProducer>(), 10, sw, sh);
                const Timing hyperTime = measure(
                    std::make_shared<gvexample::HypertextureGpuProducer>(gvexample::HypertextureParams{}), htDepth, hw, hw);
                if (sphereBase == 0.0) {
                    sphereBase = sphereTime.ms;
                    hyperBase = hyperTime.ms;
                }
                report.add({"workgroup shape", std::to_string(shape.w) + "x" + std::to_string(shape.h),
                            {{"sphere " + std::to_string(sw) + "x" + std::to_string(sh) + " ms", fmt(sphereTime.ms, 3)},
                             {"sphere vs 8x8", fmt(sphereTime.ms / sphereBase, 2) + "x"},
                             {"hypertexture " + std::to_string(hw) + "^2 ms", fmt(hyperTime.ms, 3)},
                             {"hypertexture vs 8x8", fmt(hyperTime.ms / hyperBase, 2) + "x"},
                             {"timing", timingName(sphereTime)}}});
            }
        }

        // Traversal (VolumeDesc::traversal): every descent from the root, against descents that
        // restart from the left node's parent while the ray is still inside it (a short stack of
        // depth one), and from the deepest ancestor on the ray's stack of the last path. Same
        // views as the workgroup shapes; all must give the same image.
        if (runs("traversal")) {
            std::printf("\n[traversal]\n");
            const int sw = software ? 256 : 1920, sh = software ? 256 : 1080, hw = software ? 256 : 1024;
            uint32_t htDepth = 0;
            while ((8u << htDepth) < uint32_t(denseRes)) ++htDepth;
            struct Run { Timing time; double nodeVisits; gv::Image image; };
            const auto measure = [&](gv::Traversal traversal, std::shared_ptr<const gv::Producer> producer, uint32_t depth,
                                     int w, int h) {
                gv::VolumeDesc d = benchDesc(depth, poolMb);
                d.traversal = traversal;
                Run run;
                const ConvergedView v = measureFresh(d, std::move(producer), w, h, frames, &run.image);
                run.time = v.time;
                run.nodeVisits = v.counted.nodeVisitsPerRay;
                return run;
            };
            const auto scene = [&](const std::string& name, auto makeProducer, uint32_t depth, int w, int h) {
                const Run restart = measure(gv::Traversal::Restart, makeProducer(), depth, w, h);
                const Run parent = measure(gv::Traversal::ParentRestart, makeProducer(), depth, w, h);
                const Run stack = measure(gv::Traversal::AncestorStack, makeProducer(), depth, w, h);
                const gv::ImageDiff diff = gv::compareImages(parent.image, restart.image);
                const gv::ImageDiff stackDiff = gv::compareImages(stack.image, restart.image);
                report.add({"traversal", name + " " + std::to_string(w) + "x" + std::to_string(h),
                            {{"restart ms", fmt(restart.time.ms, 3)}, {"parent restart ms", fmt(parent.time.ms, 3)},
                             {"ancestor stack ms", fmt(stack.time.ms, 3)},
                             {"parent restart vs restart", fmt(parent.time.ms / restart.time.ms, 2) + "x the time"},
                             {"ancestor stack vs restart", fmt(stack.time.ms / restart.time.ms, 2) + "x the time"},
                             {"node visits/ray", fmt(restart.nodeVisits, 1) + " / " + fmt(parent.nodeVisits, 1) + " / " +
                                                     fmt(stack.nodeVisits, 1)},
                             {"image max diff", std::to_string(diff.maxAbs) + " / " + std::to_string(stackDiff.maxAbs)},
                             {"timing", timingName(restart.time)}}});
            };
            scene("sphere", [] { return std::make_shared<gvexample::SphereGpuProducer>(); }, 10, sw, sh);
            scene("hypertexture", [] {
                return std::make_shared<gvexample::HypertextureGpuProducer>(gvexample::HypertextureParams{});
            }, htDepth, hw, hw);
        }

        // Node pool layout (VolumeDesc::scatterTiles): tiles handed out lowest free first, so that
        // a view converged from empty has each round's tiles (and the children of one parent)
        // side by side, against tiles scattered over the pool as a long LRU churn leaves them.
        // The same tree either way: the images must be equal.
        if (runs("layout")) {
            std::printf("\n[layout]\n");
            const int sw = software ? 256 : 1920, sh = software ? 256 : 1080, hw = software ? 256 : 1024;
            uint32_t htDepth = 0;
            while ((8u << htDepth) < uint32_t(denseRes)) ++htDepth;
            const auto scene = [&](const std::string& name, auto makeProducer, uint32_t depth, int w, int h) {
                gv::VolumeDesc d = benchDesc(depth, poolMb);
                gv::Image inOrder, scattered;
                const ConvergedView a = measureFresh(d, makeProducer(), w, h, frames, &inOrder);
                d.scatterTiles = true;
                const ConvergedView b = measureFresh(d, makeProducer(), w, h, frames, &scattered);
                const gv::ImageDiff diff = gv::compareImages(scattered, inOrder);
                report.add({"layout", name + " " + std::to_string(w) + "x" + std::to_string(h),
                            {{"tiles in order ms", fmt(a.time.ms, 3)}, {"tiles scattered ms", fmt(b.time.ms, 3)},
                             {"scattered vs in order", fmt(b.time.ms / a.time.ms, 2) + "x the time"},
                             {"image max diff", std::to_string(diff.maxAbs)},
                             {"timing", timingName(a.time)}}});
            };
            scene("sphere", [] { return std::make_shared<gvexample::SphereGpuProducer>(); }, 10, sw, sh);
            scene("hypertexture", [] {
                return std::make_shared<gvexample::HypertextureGpuProducer>(gvexample::HypertextureParams{});
            }, htDepth, hw, hw);
        }

        // Spatial queries (Volume::query): batches of points and segments on the converged sphere,
        // the queries asking for their data first (rounds of query() until every answer is
        // exact), then timed alone: the pass's GPU time, or the call's wall clock on software GL.
        if (runs("queries")) {
            std::printf("\n[queries]\n");
            const uint32_t level = software ? 5u : 7u;
            const size_t pointCount = software ? (size_t(1) << 18) : (size_t(1) << 20);
            gv::VolumeDesc d = benchDesc(10, poolMb);
            gv::Volume volume(d, std::make_shared<gvexample::SphereGpuProducer>());
            const gvexample::SphereParams sp;
            std::mt19937 rng(5);
            std::uniform_real_distribution<float> u(-1.0f, 1.0f), shell(-0.02f, 0.02f);
            std::vector<glm::vec4> points, segments;
            while (points.size() < pointCount) {
                const glm::vec3 dir(u(rng), u(rng), u(rng));
                const float len2 = glm::dot(dir, dir);
                if (len2 > 1.0f || len2 < 1e-4f) continue;
                const glm::vec3 n = dir / std::sqrt(len2);
                points.emplace_back(sp.centre + (sp.radius + shell(rng)) * n, float(level));
                if (segments.size() < pointCount / 4 * 2) {  // a quarter as many segments, radially inwards
                    segments.emplace_back(sp.centre + 0.49f * n, float(level));
                    segments.emplace_back(sp.centre, 0.5f);
                }
            }
            const auto buffer = [](const std::vector<glm::vec4>& v) {
                return gv::gl::Buffer({v.size() * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, v.data(), true, "bench-queries"});
            };
            const gv::gl::Buffer pointBuf = buffer(points), segmentBuf = buffer(segments);
            const gv::gl::Buffer answers = buffer(std::vector<glm::vec4>(points.size()));
            const auto measure = [&](const std::string& name, gv::QueryKind kind, const gv::gl::Buffer& in, size_t count) {
                gv::QueryBatch b;
                b.kind = kind;
                b.count = uint32_t(count);
                b.input = in.id();
                b.answers = answers.id();
                int rounds = 0;
                gv::QueryCounts c;
                const double t0 = nowMs();
                for (; rounds < 64; ++rounds) {
                    c = volume.query(b);
                    if (c.coarser == 0) break;
                }
                const double convergeMs = nowMs() - t0;
                b.ask = false;
                warmUp([&] { volume.query(b); });
                double best = 1e30;
                for (int f = 0; f < frames; ++f) {
                    const double w0 = nowMs();
                    const gv::QueryCounts t = volume.query(b);
                    const double ms = g_gpuTimers && t.gpuMs > 0.0 ? t.gpuMs : nowMs() - w0;
                    best = std::min(best, ms);
                }
                const Timing time{best, g_gpuTimers && c.gpuMs > 0.0};
                report.add({"queries", name, {{"queries", std::to_string(count)}, {"level", std::to_string(level)},
                                              {"ms", fmt(time.ms, 3)}, {"Mqueries/s", fmt(double(count) / time.ms * 1e-3, 1)},
                                              {"exact", std::to_string(c.exact) + " of " + std::to_string(count)},
                                              {"rounds to exact", std::to_string(rounds + 1)}, {"converge ms", fmt(convergeMs, 1)},
                                              {"timing", timingName(time)}}});
            };
            measure("point values, sphere shell", gv::QueryKind::Value, pointBuf, points.size());
            measure("occupancy + normal, sphere shell", gv::QueryKind::Occupancy, pointBuf, points.size());
            measure("first hit, radial segments", gv::QueryKind::FirstHit, segmentBuf, segments.size() / 2);
        }

        // Collision (examples/20-collision): the particle step on the noise torus, 131072 particles
        // colliding at level 6, after 120 steps of rain have brought the torus's bricks in; the
        // step alone (gpu-timer) and the step with its frame (beginFrame, endFrame: the plan of
        // what its queries still miss), as the example runs it.
        if (runs("collision")) {
            std::printf("\n[collision]\n");
            gv::VolumeDesc d = benchDesc(6, poolMb);
            gv::Volume volume(d, std::make_shared<gvexample::NoiseTorusGpuProducer>());
            gvexample::ParticleParams pp;
            gvexample::Particles particles(volume, pp);
            const gv::Camera cam = gvexample::orbitCamera(30.0f, 32.0f, 3.0f, 1.0f);
            const auto step = [&](bool timed) {
                volume.beginFrame(cam, 512, 512);
                const double gpuMs = particles.step(1.0f / 60.0f, 6, true, timed);
                volume.endFrame();
                return gpuMs;
            };
            for (int i = 0; i < 120; ++i) step(false);
            double bestStep = 1e30, bestFrame = 1e30;
            for (int f = 0; f < std::max(frames, 5); ++f) {
                const double w0 = nowMs();
                const double gpuMs = step(true);
                bestFrame = std::min(bestFrame, nowMs() - w0);
                bestStep = std::min(bestStep, gpuMs > 0.0 ? gpuMs : 1e30);
            }
            const bool gpuTimed = g_gpuTimers && bestStep < 1e29;
            const gvexample::ParticleStats st = particles.stats();
            report.add({"collision", "noise torus, " + std::to_string(pp.count) + " particles",
                        {{"step ms", gpuTimed ? fmt(bestStep, 3) : std::string("-")},
                         {"step + frame ms", fmt(bestFrame, 3)},
                         {"Mparticles/s", fmt(double(pp.count) / (gpuTimed ? bestStep : bestFrame) * 1e-3, 1)},
                         {"bounces", std::to_string(st.bounces)}, {"resting", std::to_string(st.resting)},
                         {"timing", gpuTimed ? "gpu-timer (step), wall-clock (step + frame)" : "wall-clock"}}});
        }

        // VBO culling (examples/21-vbo-culling): ten million foliage points around the voxel sphere
        // (two million on software GL), drawn every one in the buffer's order against the culled,
        // chunk-sorted draw, the cull itself (depth pyramid, cull, sort, emit) included; an
        // occluded view close to the sphere and the example's default one. The voxel pass is not
        // in either time (both need it).
        if (runs("vbo-culling")) {
            std::printf("\n[vbo-culling]\n");
            const int w = software ? 512 : 1920, h = software ? 512 : 1080;
            gvexample::PointCloudParams pp;
            if (software) pp.points = 2u << 20;
            gvexample::PointCloud cloud(pp);
            gv::Volume volume(benchDesc(10, poolMb), std::make_shared<gvexample::SphereGpuProducer>());
            gvexample::SceneRenderer renderer;
            gvexample::Framebuffer fb(w, h);
            gv::RenderTarget target(w, h);
            struct View { const char* name; float distance, elevation; };
            for (const View& view : {View{"occluded (close to the sphere)", 2.3f, 10.0f}, View{"default", 4.4f, 30.0f}}) {
                const gv::Camera cam = gvexample::orbitCamera(30.0f, view.elevation, view.distance, float(w) / float(h));
                gv::RenderOptions ro;
                ro.mode = gv::RenderMode::Quality;
                ro.maxQualityRounds = 64;
                volume.renderFrame(cam, target, ro);
                const auto voxels = [&] {
                    fb.bind();
                    fb.clear(glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
                    renderer.composite(target, gvexample::Composite::DepthTested);
                };
                const auto nothing = [] {};
                // The cull reads two counters back inside the timed span: on GPUs the wall clock
                // of the whole is the honest figure, the timer its floor.
                const auto time = [&](const std::function<void()>& draw) {
                    return bestGlTime(std::max(frames, 3), voxels, draw, nothing, true);
                };
                gvexample::CullStats c;
                const double allMs = time([&] { cloud.drawAll(cam, 2.0f); });
                const double culledMs = time([&] {
                    c = cloud.cull(cam, target.depth);
                    cloud.drawCulled(cam, 2.0f);
                });
                report.add({"vbo-culling", std::string(view.name) + " " + std::to_string(w) + "x" + std::to_string(h),
                            {{"points", std::to_string(cloud.pointCount())}, {"all points ms", fmt(allMs, 3)},
                             {"culled + sorted ms", fmt(culledMs, 3)},
                             {"culled vs all", fmt(culledMs / allMs, 2) + "x the time"},
                             {"points drawn", fmt(100.0 * double(c.pointsDrawn) / double(cloud.pointCount()), 1) + " %"},
                             {"cull passes ms", fmt(c.gpuMs, 3)},
                             {"timing", software ? "wall-clock" : "max(wall-clock, gpu-timer)"}}});
            }
        }

        // Effects booster (examples/23-effects-booster): the mirror's pass alone, its cones
        // converged, as its roughness grows (wider cones read coarser levels), and the floor's and
        // slab's passes; each timed without production (the rounds before it converged the view).
        if (runs("booster")) {
            std::printf("\n[booster]\n");
            const int w = software ? 512 : 1920, h = software ? 512 : 1080;
            gv::Volume volume(benchDesc(10, poolMb), std::make_shared<gvexample::SphereGpuProducer>());
            gvexample::EffectsBooster booster(volume);
            gvexample::BoosterParams params;
            gvexample::Framebuffer fb(w, h);
            const gv::Camera cam = gvexample::orbitCamera(20.0f, 18.0f, 4.6f, float(w) / float(h));
            gv::RenderOptions ro;
            ro.mode = gv::RenderMode::Quality;
            ro.maxQualityRounds = 64;
            const auto pass = [&](gvexample::BoosterSurface surface, const std::string& name) {
                const gv::FrameStats first = gvexample::feedbackRounds(volume, cam, w, h, ro, [&] {
                    fb.bind();
                    fb.clear(glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
                    booster.draw(surface, params, cam, h);
                });
                const double best = bestGlTime(
                    std::max(frames, 3),
                    [&] {
                        volume.beginFrame(cam, w, h, ro);
                        fb.bind();
                        fb.clear(glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
                    },
                    [&] { booster.draw(surface, params, cam, h); }, [&] { volume.endFrame(); });
                report.add({"booster", name + " " + std::to_string(w) + "x" + std::to_string(h),
                            {{"ms", fmt(best, 3)}, {"bricks produced for it", std::to_string(first.bricksProduced)},
                             {"rounds", std::to_string(first.rounds)}, {"timing", timingName(Timing{best, g_gpuTimers})}}});
                return best;
            };
            double sharp = 0.0;
            for (const float roughness : {0.0f, 0.1f, 0.2f, 0.4f}) {
                params.roughness = roughness;
                const double ms = pass(gvexample::BoosterSurface::Mirror, "mirror, roughness " + fmt(roughness, 1));
                if (roughness == 0.0f) sharp = ms;
                else std::printf("  (roughness %.1f: %.2fx the sharp mirror's time)\n", double(roughness), ms / sharp);
            }
            params.roughness = 0.0f;
            pass(gvexample::BoosterSurface::Slab, "glass slab (refraction)");
            pass(gvexample::BoosterSurface::Floor, "floor (soft shadow + 5 occlusion cones)");
        }

        // Solid texture (examples/22-solid-texture): the meshes' frame with the marble read from the
        // tree once it is cached (the fragments' queries, no production left), against the same
        // frame evaluating the marble per fragment; and what caching it cost first.
        if (runs("solid-texture")) {
            std::printf("\n[solid-texture]\n");
            const int w = software ? 512 : 1920, h = software ? 512 : 1080;
            gv::Volume volume(gvexample::solidTextureTree(benchDesc(10, poolMb)), std::make_shared<gvexample::SolidTextureProducer>());
            const gvexample::SolidTextureScene scene;
            const gvexample::SolidMeshProgram cached(volume, {}, false), direct(volume, {}, true);
            gvexample::Framebuffer fb(w, h);
            const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, 4.0f, float(w) / float(h));
            gv::RenderOptions ro;
            ro.mode = gv::RenderMode::Quality;
            ro.maxQualityRounds = 64;
            ro.levelsAhead = 1;
            const double c0 = nowMs();
            const gv::FrameStats first = gvexample::drawFeedbackRounds(volume, cam, fb, ro, [&] { scene.draw(cached, cam); });
            const double convergeMs = nowMs() - c0;
            const auto clear = [&] {
                fb.bind();
                fb.clear(glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
            };
            const auto nothing = [] {};
            // The cached frame as users draw it: inside a frame, its queries stamping what they use
            // (beginFrame and endFrame, which finds nothing to produce, outside the timed draw).
            const double cachedMs = bestGlTime(
                std::max(frames, 3),
                [&] {
                    volume.beginFrame(cam, w, h, ro);
                    clear();
                },
                [&] { scene.draw(cached, cam); }, [&] { volume.endFrame(); });
            const double directMs = bestGlTime(std::max(frames, 3), clear, [&] { scene.draw(direct, cam); }, nothing);
            const Timing t{cachedMs, g_gpuTimers};
            report.add({"solid-texture", "marble on 3 meshes " + std::to_string(w) + "x" + std::to_string(h),
                        {{"cached ms", fmt(cachedMs, 3)}, {"direct ms", fmt(directMs, 3)},
                         {"cached vs direct", fmt(cachedMs / directMs, 2) + "x the time"},
                         {"bricks", std::to_string(first.bricksProduced)}, {"rounds", std::to_string(first.rounds)},
                         {"first frame ms", fmt(convergeMs, 1)}, {"timing", timingName(t)}}});
        }

        // Producers: bricks per second from an empty cache (quality rounds).
        if (runs("producers")) {
            std::printf("\n[producers]\n");
            const int w = software ? 256 : 1920, h = software ? 256 : 1080;
            gv::RenderTarget target(w, h);
            const gv::Camera cam = gvexample::orbitCamera(30.0f, 20.0f, 3.2f, float(w) / float(h));
            for (int gpu = 1; gpu >= 0; --gpu) {
                std::shared_ptr<const gv::Producer> producer;
                if (gpu) producer = std::make_shared<gvexample::SphereGpuProducer>();
                else producer = std::make_shared<gvexample::SphereCpuProducer>();
                gv::Volume v(benchDesc(10, poolMb), producer);
                const gv::FrameStats s = v.renderFrame(cam, target, qualityOptions());
                const bool gpuTimed = g_gpuTimers && gpu && s.productionGpuMs > 0.0;
                const double ms = gpuTimed ? s.productionGpuMs : s.productionMs;
                const double rate = double(s.bricksProduced) / (ms / 1e3);
                report.add({"producers", gpu ? "GPU sphere" : "CPU sphere (worker threads)",
                            {{"bricks", std::to_string(s.bricksProduced)}, {"production ms", fmt(ms, 2)},
                             {"timing", gpuTimed ? "gpu-timer" : "wall-clock"},
                             {"bricks/s", fmt(rate, 0)}}});
                if (gpu && !software)
                    report.targets.push_back({"GPU sphere producer >= 100000 bricks/s",
                                              std::string(rate >= 1e5 ? "PASS " : "FAIL ") + fmt(rate, 0) + " bricks/s"});
            }
        }

        // Real data: the ch2 MRI template (or --volume), streamed from its brick file by the CPU
        // producer, through the "mri" transfer function with gradient lighting, against a dense
        // march of the same voxels and transfer function.
        if (!volumePath.empty() && runs("mri")) {
            const int w = software ? 256 : 1024;
            const std::string name = std::to_string(w) + "x" + std::to_string(w);
            std::printf("\n[mri %s]\n", name.c_str());
            const std::shared_ptr<const gv::BrickFile> file = gvexample::openBrickFile(volumePath, "");
            const auto producer = std::make_shared<gv::BrickFileProducer>(file);
            const gv::TransferFunction tf = gvexample::viewerTransferFunction("mri");
            gv::Volume volume(producer->treeDesc(benchDesc(producer->maxDepth(), poolMb)), producer);
            volume.setTransferFunction(tf);
            gv::RenderTarget target(w, w);
            const gv::Camera cam = gvexample::withModel(gvexample::orbitCamera(30.0f, 20.0f, 4.4f, 1.0f), gvexample::viewerModel(*producer));
            const double pixels = double(w) * double(w);
            const ConvergedView view = measureConverged(volume, target, cam, frames);
            const gv::FrameStats& conv = view.converge;
            const gv::FrameStats& counted = view.counted;
            const Timing sparse = view.time;
            const double convergeMs = view.convergeMs;
            if (!imagesDir.empty())
                gv::writePng(imagesDir + "/gigavoxels-mri-" + name + ".png", gvexample::onBackground(gv::readTexture(target.color)));
            const glm::uvec3 d = file->dims();
            report.add({"mri " + name, "gigavoxels converged, " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" +
                                           std::to_string(d.z) + " voxels streamed from a brick file (CPU producer)",
                        {{"ms", fmt(sparse.ms, 3)}, {"timing", timingName(sparse)}, {"Mrays/s", fmt(pixels / sparse.ms / 1e3, 1)},
                         {"samples/ray", fmt(counted.samplesPerRay, 1)}, {"descents/ray", fmt(counted.descentsPerRay, 1)},
                         {"rounds to converge", roundsText(conv)}, {"converge ms", fmt(convergeMs, 1)},
                         {"bricks", std::to_string(conv.slotsUsed)}, {"bricks read", std::to_string(producer->bricksRead())},
                         {"MiB read", fmt(double(file->payloadBytesRead()) / 1048576.0, 2)},
                         {"converged", conv.converged ? "yes" : "no"}}});
            addBeamRow(report, "mri " + name, volume, target, cam, frames, view);
            gv::gl::ShaderAssembler mriAssembler;
            mriAssembler.addSearchPath(GV_BENCH_SOURCE_DIR);
            // A .gvb holds the pyramid only; the dense baseline needs the source's voxels.
            const bool brickFileOnly = volumePath.size() >= 4 && volumePath.compare(volumePath.size() - 4, 4, ".gvb") == 0;
            const std::unique_ptr<gv::VolumeSource> source = brickFileOnly ? nullptr : gv::openVolume(volumePath);
            if (source) {
                DenseScalarBaseline mriDense(mriAssembler, *source, *producer, tf);
                const Timing denseT = mriDense.render(target, cam, frames);
                if (!imagesDir.empty())
                    gv::writePng(imagesDir + "/dense-mri-" + name + ".png", gvexample::onBackground(gv::readTexture(target.color)));
                report.add({"mri " + name, "dense 3D texture " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z),
                            {{"ms", fmt(denseT.ms, 3)}, {"timing", timingName(denseT)},
                             {"gigavoxels vs dense", fmt(sparse.ms / denseT.ms, 2) + "x the time"},
                             {"dense MiB", fmt(double(mriDense.bytes()) / 1048576.0, 1)}}});
            }
        }

        // CPU cache manager alone.
        if (runs("cache")) {
            std::printf("\n[cache manager]\n");
            const gvbench::CacheWorkloadResult r = gvbench::runCacheWorkload(10000, quick ? 60 : 300);
            const double ms = r.msPerFrame;
            report.add({"cache manager", "plan() with 10000 requests, full cache (65535 tiles, 131071 bricks)",
                        {{"ms/frame", fmt(ms, 3)}, {"timing", "wall-clock"},
                         {"usage scan ms", fmt(r.phases.usageScan, 3)}, {"classify ms", fmt(r.phases.classify, 3)},
                         {"sort ms", fmt(r.phases.sort, 3)}, {"serve ms", fmt(r.phases.serve, 3)},
                         {"victim builds ms", fmt(r.phases.victimBuilds, 3)}, {"served/frame", fmt(r.servedPerFrame, 0)}}});
            report.targets.push_back({"CPU cache manager <= 1 ms per frame for 10000 requests",
                                      std::string(ms <= 1.0 ? "PASS " : "FAIL ") + fmt(ms, 3) + " ms"});
        }

        // Markdown + JSON.
        std::ostringstream md;
        md << "### " << info.renderer << " (" << gv::gl::backendName(info.backend) << ", " << info.version << "), " << date
           << ", commit " << GV_GIT_COMMIT << (quick ? ", --quick" : "") << "\n\n";
        std::string section;
        for (const Row& r : report.rows) {
            if (r.section != section) {
                section = r.section;
                md << "\n**" << section << "**\n\n";
            }
            md << "- " << r.name << ":";
            for (auto& [k, v] : r.values) md << " " << k << " " << v << ";";
            md << "\n";
        }
        md << "\n**targets**\n\n| target | result |\n|---|---|\n";
        for (auto& [k, v] : report.targets) md << "| " << k << " | " << v << " |\n";
        std::printf("\n%s", md.str().c_str());
        if (!mdPath.empty()) std::ofstream(mdPath) << md.str();
        if (!jsonPath.empty()) {
            std::ofstream j(jsonPath);
            j << "{\n  \"renderer\": \"" << info.renderer << "\", \"backend\": \"" << gv::gl::backendName(info.backend)
              << "\", \"version\": \"" << info.version << "\", \"date\": \"" << date << "\", \"commit\": \"" << GV_GIT_COMMIT
              << "\",\n  \"rows\": [\n";
            for (size_t i = 0; i < report.rows.size(); ++i) {
                const Row& r = report.rows[i];
                j << "    {\"section\": \"" << r.section << "\", \"name\": \"" << r.name << "\"";
                for (auto& [k, v] : r.values) j << ", \"" << k << "\": \"" << v << "\"";
                j << "}" << (i + 1 < report.rows.size() ? "," : "") << "\n";
            }
            j << "  ],\n  \"targets\": {\n";
            for (size_t i = 0; i < report.targets.size(); ++i)
                j << "    \"" << report.targets[i].first << "\": \"" << report.targets[i].second << "\""
                  << (i + 1 < report.targets.size() ? "," : "") << "\n";
            j << "  }\n}\n";
        }
        return 0;
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "gv-bench: error (%s): %s\n", gv::errorCodeName(e.code()), e.what());
        return 1;
    }
}
