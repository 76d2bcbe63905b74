// gv_mesh_render and gv_mesh_check (issue 23, acceptance "Against an independent mesh renderer"
// and "Scale"): a triangle mesh voxelized by gv::MeshProducer, rendered until converged in
// quality mode, against the same mesh ray traced by Embree (tests/common/mesh_reference.hpp).
//
//   gv_mesh_render [MESH] [--size N|WxH] [--mode coverage|sdf] [--depth D] [--subdivide K]
//                  [--azimuth A] [--elevation E] [--distance R] [--ramp-offset O] [--ramp-width W]
//                  [--sharpen on|off] [--exact-rule on|off] [--normals stored|gradient] [--backend egl|egl-device|osmesa] --render-only PREFIX
//   gv_mesh_check  the same options, and either --compare PREFIX (reads what gv_mesh_render
//                  wrote there) or --out PREFIX (renders, then compares, in one run)
//   MESH: --bunny (the bundled Stanford bunny, the default), --torus (a vertex-coloured torus)
//         or --mesh FILE (OBJ, PLY, STL, glTF: gv::loadMesh, fitted into the unit cube)
//
// One source, two programs: gv_mesh_render (GV_MESH_CHECK_REFERENCE=0) links no Embree, so it
// runs where only a GL driver is (the GPU machine); gv_mesh_check links the reference renderer.
//
// The render prints the rounds, bricks and wall time to convergence, then the mean of 8 converged
// frames (CPU wall and GL timer), and writes:
//   PREFIX.png        the premultiplied RGBA image as RenderTarget::color holds it (row 0 at the
//                     top; alpha is the coverage the silhouette comparison binarizes)
//   PREFIX.view.png   the same over the examples' background, to look at
//   PREFIX.depth      a 48-byte header, then width * height little-endian float32 GL window
//                     depths (RenderTarget::depth, row 0 at the top, 1 = nothing hit). Header:
//                     char[8] "GVDEPTH1"; uint32 width, height; float32 azimuth, elevation,
//                     distance (the orbit camera, degrees and world units); uint32 maxDepth,
//                     brickSize, branching, mode (0 coverage, 1 sdf); uint32 triangles.
// The comparison takes the camera and tree from the header, checks that its mesh has the
// triangle count written there, prints describe() and the depth agreement within one finest
// voxel per pixel (below), exits 1 when a threshold of the issue fails, and writes
// PREFIX.reference.png and PREFIX.diagnostic.png (red: reference only, blue: image only, yellow:
// depth off by more than the tolerance, magenta: interior colour off by more than 8 steps).
//
// Finest voxel at a pixel: the voxel side of the deepest level the pixel's centre ray samples at
// the mesh's surface. The ray's cone is D(t) = coneNear + coneSlope * t wide at its parameter t
// from the near plane (glsl/gv/camera.glsl, gv_pixel_ray_with); the march reads level
// L = clamp(ceil(log_N(1 / (B D(t)))), 0, maxDepth) there, blended with L - 1
// (glsl/gv/cone_march.glsl), so the finest voxel is 1 / (B N^L), between D / N and D, taken at the
// reference's hit t.
#include "harness.hpp"
#include "mesh_scene.hpp"

#if GV_MESH_CHECK_REFERENCE
#include "common/mesh_reference.hpp"
#endif

#include "gv/data/mesh_file.hpp"
#include "gv/error.hpp"
#include "gv/gl/context.hpp"
#include "gv/image.hpp"
#include "gv/mesh.hpp"
#include "gv/mesh_producer.hpp"
#include "gv/volume.hpp"

#include "gl_scene.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace {

#if GV_MESH_CHECK_REFERENCE
const char* kProgram = "gv_mesh_check";
#else
const char* kProgram = "gv_mesh_render";
#endif

struct Options {
    std::string mesh = "bunny";  // "bunny", "torus" or a file
    int width = 256, height = 256;
    gv::MeshVoxelization mode = gv::MeshVoxelization::Coverage;
    uint32_t maxDepth = 10;
    int subdivide = 0;
    float azimuth = 30.0f, elevation = 20.0f, distance = 3.2f;
    std::optional<float> rampOffset, rampWidth;  // the stored ramp; unset: the producer's default for the mode
    bool sharpen = true;                          // --sharpen off: Coverage composited as stored
    bool exactRule = true;                        // --exact-rule off: the oracle's reaches alone
    bool gradientNormals = false;  // --normals gradient: the coverage's gradient instead of the stored normals
    std::string backend;
    std::string renderOnly, compare, out;
};

[[noreturn]] void usage(const std::string& why) {
    std::fprintf(stderr,
                 "%s: %s\nusage: %s [--bunny|--torus|--mesh FILE] [--size N|WxH] [--mode coverage|sdf] [--depth D] "
                 "[--subdivide K] [--azimuth A] [--elevation E] [--distance R] [--ramp-offset O] [--ramp-width W] [--sharpen on|off] [--exact-rule on|off] "
                 "[--normals stored|gradient] [--backend egl|egl-device|osmesa] (--render-only PREFIX | --compare PREFIX | --out PREFIX)\n",
                 kProgram, why.c_str(), kProgram);
    std::exit(2);
}

double number(const std::string& flag, const std::string& text, double lo, double hi) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(v >= lo && v <= hi))
        usage(flag + " " + text + ": give a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        if (flag == "--bunny") { o.mesh = "bunny"; continue; }
        if (flag == "--torus") { o.mesh = "torus"; continue; }
        if (i + 1 >= argc) usage(flag + (flag.rfind("--", 0) == 0 ? " needs a value" : ": unknown argument"));
        const std::string value = argv[++i];
        if (flag == "--mesh") o.mesh = value;
        else if (flag == "--size") {
            const size_t x = value.find('x');
            if (x == std::string::npos) o.width = o.height = int(number(flag, value, 1, 16384));
            else {
                o.width = int(number(flag, value.substr(0, x), 1, 16384));
                o.height = int(number(flag, value.substr(x + 1), 1, 16384));
            }
        } else if (flag == "--mode") {
            if (value != "coverage" && value != "sdf") usage("--mode takes coverage or sdf");
            o.mode = value == "sdf" ? gv::MeshVoxelization::SignedDistance : gv::MeshVoxelization::Coverage;
        } else if (flag == "--depth") o.maxDepth = uint32_t(number(flag, value, 1, gv::maxTreeDepth()));
        else if (flag == "--subdivide") o.subdivide = int(number(flag, value, 0, 6));
        else if (flag == "--azimuth") o.azimuth = float(number(flag, value, -360, 360));
        else if (flag == "--elevation") o.elevation = float(number(flag, value, -89, 89));
        else if (flag == "--distance") o.distance = float(number(flag, value, 0.1, 100));
        else if (flag == "--ramp-offset") o.rampOffset = float(number(flag, value, -4, 4));
        else if (flag == "--ramp-width") o.rampWidth = float(number(flag, value, 0.01, 8));
        else if (flag == "--exact-rule") {
            if (value != "on" && value != "off") usage("--exact-rule takes on or off");
            o.exactRule = value == "on";
        } else if (flag == "--sharpen") {
            if (value != "on" && value != "off") usage("--sharpen takes on or off");
            o.sharpen = value == "on";
        }
        else if (flag == "--normals") {
            if (value != "stored" && value != "gradient") usage("--normals takes stored or gradient");
            o.gradientNormals = value == "gradient";
        } else if (flag == "--backend") o.backend = value;
        else if (flag == "--render-only") o.renderOnly = value;
        else if (flag == "--compare") o.compare = value;
        else if (flag == "--out") o.out = value;
        else usage(flag + ": unknown option");
    }
    const int outputs = !o.renderOnly.empty() + !o.compare.empty() + !o.out.empty();
    if (outputs != 1) usage("give one of --render-only PREFIX, --compare PREFIX or --out PREFIX");
#if !GV_MESH_CHECK_REFERENCE
    if (o.renderOnly.empty()) usage("this program renders only (--render-only PREFIX); gv_mesh_check compares");
#endif
    return o;
}

// A torus whose vertex colours are an affine function of position, so that their barycentric
// interpolation is the same function of the surface point: the colour test's mesh.
gv::Mesh colouredTorus() {
    gv::Mesh m = gv::makeTorusMesh(glm::vec3(0.5f), 0.3f, 0.12f, 128, 48);
    m.source = "vertex-coloured torus";
    m.colors.clear();
    // The torus lies in [0.08, 0.92] x [0.08, 0.92] x [0.38, 0.62]: every channel stays in (0, 1).
    for (const glm::vec3& p : m.positions) m.colors.push_back(glm::vec4(0.2f + 0.7f * p.x, 0.9f - 0.6f * p.y, 0.6f * p.z, 1.0f));
    return m;
}

gv::Mesh makeMesh(const Options& o) {
    gv::Mesh mesh;
    if (o.mesh == "torus") mesh = colouredTorus();
    else mesh = gv::loadMesh(o.mesh == "bunny" ? gv::bundledMeshPath("bunny.ply") : o.mesh).mesh;
    if (o.subdivide > 0) {
        const auto start = std::chrono::steady_clock::now();
        mesh = gv::subdivideMesh(mesh, o.subdivide);
        std::printf("%s: subdivided %d times: %zu triangles in %.0f ms\n", kProgram, o.subdivide, mesh.triangles.size(),
                    std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    }
    return mesh;
}

gv::Camera cameraOf(float azimuth, float elevation, float distance, int width, int height) {
    return gvexample::orbitCamera(azimuth, elevation, distance, float(width) / float(height));
}

struct DepthHeader {
    char magic[8];
    uint32_t width, height;
    float azimuth, elevation, distance;
    uint32_t maxDepth, brickSize, branching, mode, triangles;
};
static_assert(sizeof(DepthHeader) == 48, "the documented header is 48 bytes");

void writeDepth(const std::string& path, const DepthHeader& header, const std::vector<float>& depth) {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(&header), sizeof header);
    f.write(reinterpret_cast<const char*>(depth.data()), std::streamsize(depth.size() * sizeof(float)));
    if (!f) throw gv::Error(gv::ErrorCode::Io, path + ": cannot write the depth file");
}

// ---- The voxel render (both programs) -------------------------------------------------------
void render(const Options& o, const gv::Mesh& mesh, const std::string& prefix) {
    gv::gl::ContextDesc cd;
    cd.width = o.width;
    cd.height = o.height;
    if (!o.backend.empty()) {
        const auto backend = gv::gl::parseBackend(o.backend);
        if (!backend) usage("--backend " + o.backend + ": give egl, egl-device or osmesa");
        cd.backend = *backend;
    }
    const std::unique_ptr<gv::gl::Context> context = gv::gl::Context::create(cd);
    std::printf("%s: %s, %s\n", kProgram, gv::gl::backendName(context->backend()), context->info().renderer.c_str());

    const auto bvhStart = std::chrono::steady_clock::now();
    auto bvh = std::make_shared<const gv::MeshBvh>(mesh);
    const double bvhMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - bvhStart).count();
    std::printf("%s: mesh '%s': %zu triangles, BVH of %zu nodes built in %.0f ms, %.1f MiB uploaded\n", kProgram,
                mesh.source.c_str(), mesh.triangles.size(), bvh->nodes().size(), bvhMs,
                double(bvh->packGpu().size()) * 4.0 / 1048576.0);
    gv::MeshProducerDesc pd;
    pd.mode = o.mode;
    pd.rampOffset = o.rampOffset;
    pd.rampWidth = o.rampWidth;
    pd.sharpenCoverage = o.sharpen;
    pd.exactEmptyRule = o.exactRule;
    auto producer = std::make_shared<gv::MeshProducer>(std::vector<gv::MeshInstance>{{bvh, glm::mat4(1.0f)}}, pd);

    gvexample::ExampleOptions eo;
    eo.width = o.width;
    eo.height = o.height;
    eo.maxDepth = o.maxDepth;
    gv::VolumeDesc desc = gvexample::volumeDescFor(eo);
    desc.tree = producer->treeDesc(desc.tree);
    desc.shading = producer->shadingDesc();
    if (o.gradientNormals) desc.shading.normals = gv::NormalSource::Gradient;
    gv::Volume volume(desc, producer);
    gv::RenderTarget target(o.width, o.height);
    gv::RenderOptions ro;
    ro.mode = gv::RenderMode::Quality;
    ro.maxQualityRounds = 256;
    const gv::Camera camera = cameraOf(o.azimuth, o.elevation, o.distance, o.width, o.height);

    const auto start = std::chrono::steady_clock::now();
    const gv::FrameStats s = volume.renderFrame(camera, target, ro);
    const double convergeMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    gv::gl::checkGlError("renderFrame");
    const gv::ProducerTotals totals = volume.producerTotals();
    std::printf("%s: %dx%d %s depth %u: %s in %u rounds, %.0f ms (render %.0f, production %.0f); %llu bricks kept, "
                "%llu uniform (%llu of them empty where the oracle could have said so, %llu empty kept); cache %u tiles, %u bricks; %llu starved\n",
                kProgram, o.width, o.height, o.mode == gv::MeshVoxelization::Coverage ? "coverage" : "sdf", o.maxDepth,
                s.converged ? "converged" : "NOT converged", s.rounds, convergeMs, s.renderMs, s.productionMs,
                (unsigned long long)totals.bricksData, (unsigned long long)totals.bricksUniform,
                (unsigned long long)totals.bricksFoundEmpty, (unsigned long long)totals.bricksKeptEmpty, s.tilesUsed, s.slotsUsed,
                (unsigned long long)s.starved);
    const std::vector<gv::MeshOracleCounts> levels = producer->oracleCountsByLevel();
    for (size_t level = 0; level < levels.size(); ++level) {
        const gv::MeshOracleCounts& c = levels[level];
        if (!c.total()) continue;
        const double total = double(c.total());
        std::printf("%s: level %zu oracle: %llu answers, %.1f %% empty, %.1f %% constant, %.1f %% data\n", kProgram, level,
                    (unsigned long long)c.total(), 100.0 * double(c.empty) / total, 100.0 * double(c.constant) / total,
                    100.0 * double(c.data) / total);
    }

    // Converged frames: nothing left to produce, the render alone.
    constexpr int kFrames = 8;
    double wallMs = 0.0, gpuMs = 0.0;
    bool allConverged = true;
    for (int f = 0; f < kFrames; ++f) {
        const gv::FrameStats fs = volume.renderFrame(camera, target, ro);
        wallMs += fs.totalMs;
        gpuMs += fs.renderGpuMs;
        allConverged = allConverged && fs.converged && fs.bricksProduced == 0;
    }
    std::printf("%s: converged frame %.3f ms wall, %.3f ms GPU timer (mean of %d%s)\n", kProgram, wallMs / kFrames,
                gpuMs / kFrames, kFrames, allConverged ? "" : "; some produced again");

    const gv::Image image = gv::readTexture(target.color);
    const std::vector<float> depth = gvexample::readDepth(target.depth);
    gv::writePng(prefix + ".png", image);
    gv::writePng(prefix + ".view.png", gvexample::onBackground(image));
    DepthHeader h{};
    std::memcpy(h.magic, "GVDEPTH1", 8);
    h.width = uint32_t(o.width);
    h.height = uint32_t(o.height);
    h.azimuth = o.azimuth;
    h.elevation = o.elevation;
    h.distance = o.distance;
    h.maxDepth = desc.tree.maxDepth;
    h.brickSize = desc.tree.brickSize;
    h.branching = desc.tree.branching;
    h.mode = o.mode == gv::MeshVoxelization::Coverage ? 0u : 1u;
    h.triangles = uint32_t(mesh.triangles.size());
    writeDepth(prefix + ".depth", h, depth);
    std::printf("%s: wrote %s.png, %s.view.png, %s.depth\n", kProgram, prefix.c_str(), prefix.c_str(), prefix.c_str());
    if (!s.converged) throw gv::Error(gv::ErrorCode::BadArgument, "the view did not converge in " +
                                                                     std::to_string(ro.maxQualityRounds) + " rounds");
}

#if GV_MESH_CHECK_REFERENCE
// ---- The comparison (gv_mesh_check) ---------------------------------------------------------
DepthHeader readDepth(const std::string& path, std::vector<float>& depth) {
    std::ifstream f(path, std::ios::binary);
    DepthHeader h{};
    if (!f.read(reinterpret_cast<char*>(&h), sizeof h) || std::memcmp(h.magic, "GVDEPTH1", 8) != 0)
        throw gv::Error(gv::ErrorCode::BadFile, path + ": not a depth file of gv_mesh_render (no GVDEPTH1 header)");
    depth.resize(size_t(h.width) * size_t(h.height));
    if (!f.read(reinterpret_cast<char*>(depth.data()), std::streamsize(depth.size() * sizeof(float))))
        throw gv::Error(gv::ErrorCode::BadFile, path + ": shorter than its " + std::to_string(h.width) + " x " +
                                                    std::to_string(h.height) + " depths");
    return h;
}


int compare(const gv::Mesh& mesh, const std::string& prefix) {
    std::vector<float> depth;
    const DepthHeader h = readDepth(prefix + ".depth", depth);
    const gv::Image image = gv::readPng(prefix + ".png");
    if (image.width != int(h.width) || image.height != int(h.height))
        throw gv::Error(gv::ErrorCode::BadFile, prefix + ".png and .depth differ in size");
    if (h.triangles != uint32_t(mesh.triangles.size()))
        throw gv::Error(gv::ErrorCode::BadArgument,
                        prefix + ".depth was rendered from " + std::to_string(h.triangles) + " triangles, this mesh has " +
                            std::to_string(mesh.triangles.size()) + ": give the same mesh and --subdivide");
    const int w = int(h.width), ht = int(h.height);
    const gv::Camera camera = cameraOf(h.azimuth, h.elevation, h.distance, w, ht);
    const gvtest::MeshReference reference = gvtest::renderMeshReference(mesh, camera, w, ht);
    std::printf("%s: Embree reference %dx%d x 16 rays in %.1f s\n", kProgram, w, ht, reference.seconds);
    gv::writePng(prefix + ".reference.png", gvexample::onBackground(reference.image));

    // Depth within one finest voxel, per pixel: the distance from the image's hit to the plane of
    // the reference's triangle (as compareWithMeshReference measures it).
    size_t shared = 0, within = 0;
    double finest = 1.0, coarsest = 0.0, signedSum = 0.0;
    for (int y = 0; y < ht; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = reference.index(x, y);
            if (depth[i] >= 1.0f || reference.hitT[i] < 0.0) continue;
            const double voxel = gvtest::pixelVoxels(camera, w, ht, x, y, reference.hitT[i], h.brickSize, h.branching, h.maxDepth).finest;
            const glm::dvec3 n0 = gvtest::treePointAtWindowDepth(camera, w, ht, x, y, 0.0);
            const glm::dvec3 dir = glm::normalize(gvtest::treePointAtWindowDepth(camera, w, ht, x, y, 1.0) - n0);
            const glm::dvec3 expected = n0 + reference.hitT[i] * dir;
            const glm::dvec3 got = gvtest::treePointAtWindowDepth(camera, w, ht, x, y, depth[i]);
            const double err = glm::dot(got - expected, dir) * std::abs(glm::dot(glm::dvec3(reference.hitFaceNormal[i]), dir));
            ++shared;
            within += std::abs(err) <= voxel;
            signedSum += err / voxel;
            finest = std::min(finest, voxel);
            coarsest = std::max(coarsest, voxel);
        }
    const gvtest::MeshComparison c = gvtest::compareWithMeshReference(image, depth, reference, camera, finest);
    gv::writePng(prefix + ".diagnostic.png", c.diagnostic);
    const double depthAgreement = shared ? double(within) / double(shared) : 0.0;
    std::printf("%s: %s\n", kProgram, gvtest::describe(c, finest).c_str());
    std::printf("%s: finest voxel 1/%.0f to 1/%.0f tree units over the shared pixels; depth within one finest voxel "
                "of the pixel on %.2f %% of %zu (mean signed error %.2f of those voxels, > 0 behind the mesh)\n",
                kProgram, 1.0 / finest, 1.0 / coarsest, 100.0 * depthAgreement, shared, shared ? signedSum / double(shared) : 0.0);
    // Outliers at the size rendered, both images over the examples' background: pixels off by more
    // than 24 steps in a channel, edges (2 pixels around the reference's) left out.
    const gv::Image imageShown = gvexample::onBackground(image), referenceShown = gvexample::onBackground(reference.image);
    const gv::OutlierReport outliers = gv::countOutliers(imageShown, referenceShown);
    const gv::ImageDiff diff = gv::compareImages(imageShown, referenceShown);
    std::printf("%s: against the reference over the background: %zu outliers of %zu pixels away from edges (> 24/255), "
                "max %d; mean %.2f/255, PSNR %.1f dB\n",
                kProgram, outliers.outliers, outliers.counted, outliers.maxDeviation, diff.meanAbs, diff.psnr);
    const bool coloured = !mesh.colors.empty();
    const bool silhouetteOk = c.silhouetteAgreementUnion >= 0.99, depthOk = depthAgreement >= 0.99;
    const bool colourOk = !coloured || c.meanColourDifference <= 2.0;
    std::printf("%s: silhouette (union) >= 99 %%: %s; depth within 1 finest voxel on >= 99 %%: %s; interior colour "
                "mean <= 2/255: %s\n",
                kProgram, silhouetteOk ? "PASS" : "FAIL", depthOk ? "PASS" : "FAIL",
                coloured ? (colourOk ? "PASS" : "FAIL") : "n/a (no vertex colours)");
    std::printf("%s: wrote %s.reference.png, %s.diagnostic.png\n", kProgram, prefix.c_str(), prefix.c_str());
    return silhouetteOk && depthOk && colourOk ? 0 : 1;
}
#endif

} // namespace

int main(int argc, char** argv) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines appear as they are printed, also in a log file
    const Options o = parse(argc, argv);
    try {
        const gv::Mesh mesh = makeMesh(o);
        if (!o.renderOnly.empty()) {
            render(o, mesh, o.renderOnly);
            return 0;
        }
#if GV_MESH_CHECK_REFERENCE
        if (!o.out.empty()) render(o, mesh, o.out);
        return compare(mesh, o.out.empty() ? o.compare : o.out);
#endif
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
        return 1;
    }
    return 0;
}
