#include "volume_scene.hpp"

#include <gv/error.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace gvexample {

std::string defaultVolumePath() {
#ifdef GV_DEFAULT_VOLUME
    struct stat st {};
    if (::stat(GV_DEFAULT_VOLUME, &st) == 0) return GV_DEFAULT_VOLUME;
#endif
    return "";
}

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string baseName(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

} // namespace

std::shared_ptr<const gv::BrickFile> openBrickFile(const std::string& path, const std::string& cacheDir, uint64_t maxMemory) {
    if (endsWith(path, ".gvb")) return std::make_shared<gv::BrickFile>(path);
    // Converting a template-sized volume takes well under a second; a cached copy keyed by the
    // source's size and time would save it, at the price of stale-cache questions.
    // By default next to other temporary files, not in the working folder.
    std::string folder = cacheDir;
    if (!folder.empty()) {
        // A --cache-dir that does not exist yet is made, as the default one is.
        std::error_code ec;
        std::filesystem::create_directories(folder, ec);
        if (ec)
            throw gv::Error(gv::ErrorCode::Io, folder + ": cannot create the cache folder (" + ec.message() +
                                                   "); check --cache-dir");
    } else {
        std::error_code ec;
        const std::filesystem::path temp = std::filesystem::temp_directory_path(ec) / "gigavoxels-gl";
        std::filesystem::create_directories(temp, ec);
        folder = ec ? std::string(".") : temp.string();
    }
    const std::string out = folder + "/" + baseName(path) + ".gvb";
    auto source = gv::openVolume(path);
    gv::ConvertOptions options;
    options.maxMemory = maxMemory;
    // A viewer converts on each start: a Ctrl-C during it must not leave a partial file behind.
    gv::removePartialFilesOnSignals();
    const gv::ConvertStats s = gv::convertVolume(*source, out, options);
    std::printf("converted %s -> %s: %llu bricks, %llu uniform, %.1f MiB\n", path.c_str(), out.c_str(),
                (unsigned long long)s.bricks, (unsigned long long)s.bricksUniform, double(s.fileBytes) / 1048576.0);
    return std::make_shared<gv::BrickFile>(out);
}

gv::TransferFunction viewerTransferFunction(const std::string& nameOrFile) {
    if (nameOrFile == "mri")
        // ch2 (T1): background and CSF below ~0.2, grey matter ~0.3-0.4, white matter ~0.45.
        return gv::TransferFunction::fromPoints({{0.0f, {0, 0, 0, 0}},
                                                 {0.12f, {0.6f, 0.45f, 0.35f, 0.0f}},
                                                 {0.2f, {0.85f, 0.65f, 0.55f, 0.08f}},
                                                 {0.3f, {0.8f, 0.55f, 0.5f, 0.3f}},
                                                 {0.42f, {0.95f, 0.9f, 0.8f, 0.9f}},
                                                 {1.0f, {1, 1, 1, 1}}});
    for (const std::string& preset : gv::TransferFunction::presetNames())
        if (nameOrFile == preset) return gv::TransferFunction::preset(preset);
    return gv::TransferFunction::load(nameOrFile);
}

gv::TransferFunction thresholdTransferFunction(gv::TransferFunction tf, float cut) {
    const float u = (cut - tf.domainMin) / (tf.domainMax - tf.domainMin);
    // Table entry i sits at u = (i + 0.5) / size (gv::TransferFunction::lookup); the cut is
    // sharp to one entry.
    for (size_t i = 0; i < tf.table.size(); ++i)
        if ((float(i) + 0.5f) / float(tf.table.size()) < u) tf.table[i].a = 0.0f;
    return tf;
}

glm::mat4 viewerModel(const gv::BrickFileProducer& producer) {
    glm::mat4 turn(0.0f);
    turn[0] = glm::vec4(-1, 0, 0, 0);  // volume x -> world -x (keeps the turn a rotation)
    turn[1] = glm::vec4(0, 0, 1, 0);   // volume y -> world +z (towards the default camera)
    turn[2] = glm::vec4(0, 1, 0, 0);   // volume z -> world +y (up)
    turn[3] = glm::vec4(0, 0, 0, 1);
    return turn * producer.model();
}

std::string parseClipPlane(const std::string& text, ClipPlane& plane) {
    glm::vec4 v(0.0f);
    if (std::string problem = parsePlane(text, v); !problem.empty()) return problem;
    const float len = glm::length(glm::vec3(v));
    plane.normal = glm::vec3(v) / len;
    plane.offset = v.w / len;
    plane.enabled = true;
    return "";
}

gv::FrameStats renderClipped(gv::Volume& volume, const gv::Camera& camera, const ClipPlane& plane,
                             const gv::TransferFunction& tf, const gv::TransferFunction* removedSide,
                             const gv::RenderOptions& options, const SceneRenderer& renderer, gv::RenderTarget& scratch,
                             const Framebuffer& planeDepth, const Framebuffer& out) {
    if (!plane.enabled) return renderDepthLayers(volume, camera, scratch, {nullptr, nullptr}, {tf}, options, renderer, out);
    // The plane as a large quad (planeMesh: y = 0, normal +y) turned onto the normal.
    const glm::mat4 I(1.0f);
    const glm::vec3 up(0, 1, 0);
    const glm::vec3 axis = glm::cross(up, plane.normal);
    const float angle = std::acos(glm::clamp(glm::dot(up, plane.normal), -1.0f, 1.0f));
    const glm::mat4 turn = glm::length(axis) > 1e-6f ? glm::rotate(I, angle, glm::normalize(axis))
                                                     : (plane.normal.y < 0.0f ? glm::rotate(I, glm::radians(180.0f), glm::vec3(1, 0, 0)) : I);
    const glm::mat4 planeModel = glm::translate(I, plane.offset * plane.normal) * turn * glm::scale(I, glm::vec3(100.0f));
    const Mesh quad(planeMesh());
    planeDepth.bind();
    planeDepth.clear();
    renderer.drawDepth(quad, planeModel, clipFromWorld(camera), SceneRenderer::Faces::Both);
    const glm::vec3 eye = glm::vec3(glm::inverse(camera.view) * glm::vec4(0, 0, 0, 1));
    const bool eyeRemoved = glm::dot(plane.normal, eye) > plane.offset;
    const gv::gl::Texture* at = &planeDepth.depth();
    // Front-to-back intervals [near, plane] and [plane, far]: the removed one is the first when
    // the eye is on the removed side.
    if (removedSide)
        return renderDepthLayers(volume, camera, scratch, {nullptr, at, nullptr},
                                 eyeRemoved ? std::vector<gv::TransferFunction>{*removedSide, tf}
                                            : std::vector<gv::TransferFunction>{tf, *removedSide},
                                 options, renderer, out);
    return renderDepthLayers(volume, camera, scratch, eyeRemoved ? std::vector<const gv::gl::Texture*>{at, nullptr}
                                                                 : std::vector<const gv::gl::Texture*>{nullptr, at},
                             {tf}, options, renderer, out);
}

std::shared_ptr<VolumeView> mriView() {
    const std::string path = defaultVolumePath();
    if (path.empty())
        throw gv::Error(gv::ErrorCode::Io, "the MRI template is not installed: install the Debian package mricron-data "
                                           "(or give gv-06-volume-viewer --volume FILE)");
    auto view = std::make_shared<VolumeView>();
    view->file = openBrickFile(path, "");
    view->producer = std::make_shared<gv::BrickFileProducer>(view->file);
    view->tf = viewerTransferFunction("mri");
    return view;
}

Scene volumeViewerScene(std::shared_ptr<VolumeView> view, const ExampleOptions& options) {
    // GL objects of the draw, made once the context and the volume exist.
    struct Gpu {
        SceneRenderer renderer;
        Framebuffer planeDepth, out;
        gv::RenderTarget scratch;
        Gpu(int w, int h) : planeDepth(w, h, false), out(w, h), scratch(w, h) {}
    };
    auto gpu = std::make_shared<std::unique_ptr<Gpu>>();
    const glm::mat4 model = viewerModel(*view->producer);
    Scene scene;
    scene.producer = view->producer;
    scene.configure = [view](gv::VolumeDesc& tree) { tree = view->producer->treeDesc(tree, view->lit); };
    scene.transferFunction = [view]() -> gv::TransferFunction& { return view->tf; };
    scene.start = [gpu, w = options.width, h = options.height](gv::Volume&) { *gpu = std::make_unique<Gpu>(w, h); };
    scene.draw = [view, gpu, model, options](gv::Volume& volume, gv::Camera& orbit, const gv::RenderOptions& frameOptions,
                                            const DrawInfo& info, gv::FrameStats& stats) -> const gv::gl::Texture& {
        if (view->spin != 0.0f && info.headless)
            orbit = orbitCamera(options.azimuth + view->spin * float(info.frame), options.elevation, options.distance,
                                float(options.width) / float(options.height));
        orbit = withModel(orbit, model);
        const gv::BrickFile& file = *view->file;
        const uint64_t readsBefore = file.payloadReads(), bytesBefore = file.payloadBytesRead();
        gv::RenderOptions o = frameOptions;
        // The options' light (the viewer's l / r turn it) is a world direction here, so the head
        // is lit the same however its file stores the voxels.
        o.lightDirection = treeLightDirection(model, frameOptions.lightDirection);
        o.ambient = SceneLight{}.ambient;
        Gpu& g = **gpu;
        accumulate(stats, renderClipped(volume, orbit, view->clip, view->tf, view->removedSide ? &*view->removedSide : nullptr, o,
                                        g.renderer, g.scratch, g.planeDepth, g.out));
        if (view->printReads && (info.headless || info.frame % 60 == 0))
            std::printf("frame %d: file reads %llu bricks, %.2f MiB (total %.1f MiB)\n", info.frame + 1,
                        (unsigned long long)(file.payloadReads() - readsBefore),
                        double(file.payloadBytesRead() - bytesBefore) / 1048576.0, double(file.payloadBytesRead()) / 1048576.0);
        return g.out.color();
    };
    return scene;
}

} // namespace gvexample
