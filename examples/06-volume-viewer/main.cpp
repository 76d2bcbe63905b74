// 06-volume-viewer: real volume data streamed from disk (docs/tutorials/06-volume-viewer.md).
//
// The default volume is the Colin27 "ch2" T1 MRI template (Debian package mricron-data):
// converted once into a brick file (gv-convert's pyramid of bordered bricks, see
// docs/volume-file-format.md), then rendered by cone tracing while gv::BrickFileProducer reads
// only the bricks the rays ask for: the node oracle answers empty and constant regions from the
// file's index, so the air around the head is never read.
//
//   --volume FILE     .gvb, .nii, .nii.gz, .nrrd or .nhdr (converted into --cache-dir first)
//   --tf NAME|FILE    transfer function: mri (default), grey, fire, cool-warm, bone, or a file
//   --clip NX,NY,NZ,D cut away the world half-space n.p > D: rays start or stop at the plane
//   --clip-tf NAME|FILE  draw the cut-away side with this transfer function instead (clip layers)
//   --threshold V     production-time threshold in source units: voxels below it are not
//                     produced at all, bricks entirely below it never read
//   --render-threshold V  the same cut at render time: the transfer function's opacity is zero
//                     below V (no production when it changes; bricks below V are still read)
//   --unlit           no gradient shading
//   --spin DEG        turn the camera by DEG per frame (headless too: streaming benchmarks)
#include "gl_scene.hpp"
#include "harness.hpp"
#include "volume_scene.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

int main(int argc, char** argv) {
    std::string volumePath = gvexample::defaultVolumePath(), tfName = "mri", clipTfName, cacheDir;
    gvexample::ClipPlane clip;
    float threshold = -INFINITY, renderThreshold = -INFINITY, spin = 0.0f;
    bool lit = true;
    const std::vector<gvexample::ExtraOption> extras = {
        {"--volume", "FILE", "volume to show (default: the ch2 MRI template of mricron-data)",
         [&](const std::string& v) {
             volumePath = v;
             return v.empty() ? std::string(": the path is empty; give a .gvb, .nii, .nii.gz, .nrrd or .nhdr file") : std::string();
         }},
        {"--tf", "NAME|FILE", "transfer function: mri, grey, fire, cool-warm, bone or a file (default mri)",
         [&](const std::string& v) { tfName = v; return std::string(); }},
        {"--clip", "NX,NY,NZ,D", "cut away the world half-space n.p > D", [&](const std::string& v) { return gvexample::parseClipPlane(v, clip); }},
        {"--clip-tf", "NAME|FILE", "draw the cut-away side with this transfer function", [&](const std::string& v) { clipTfName = v; return std::string(); }},
        {"--threshold", "V", "production-time threshold (source units)", gvexample::numberInto(threshold, -1e30, 1e30)},
        {"--render-threshold", "V", "render-time threshold (source units): no opacity below V",
         gvexample::numberInto(renderThreshold, -1e30, 1e30)},
        {"--cache-dir", "DIR", "where converted volumes go (default: a gigavoxels-gl folder in the system temp folder)", [&](const std::string& v) { cacheDir = v; return std::string(); }},
        {"--unlit", "", "no gradient shading", [&](const std::string&) { lit = false; return std::string(); }},
        {"--spin", "DEG", "turn the camera by DEG per frame", gvexample::numberInto(spin, -360, 360)},
    };
    gvexample::ExampleOptions defaults;
    defaults.distance = 4.4f;  // the whole head in view
    gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "06-volume-viewer", "real volume data (NIfTI, NRRD, brick files) streamed from disk", extras, defaults);
    if (volumePath.empty()) {
        std::fprintf(stderr, "gv-06-volume-viewer: no --volume given and the MRI template is not installed "
                             "(install the Debian package mricron-data, or pass --volume FILE)\n");
        return 2;
    }
    std::shared_ptr<const gv::BrickFile> file;
    gv::TransferFunction tf, clipTf;
    try {
        file = gvexample::openBrickFile(volumePath, cacheDir);
        tf = gvexample::viewerTransferFunction(tfName);
        if (!clipTfName.empty()) clipTf = gvexample::viewerTransferFunction(clipTfName);
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "gv-06-volume-viewer: %s\n", e.what());
        return 1;
    }
    gv::BrickFileProducerOptions po;
    po.threshold = threshold;
    auto producer = std::make_shared<gv::BrickFileProducer>(file, po);
    if (std::isfinite(renderThreshold)) {
        tf = gvexample::thresholdTransferFunction(tf, producer->normalise(renderThreshold));
        if (!clipTfName.empty()) clipTf = gvexample::thresholdTransferFunction(clipTf, producer->normalise(renderThreshold));
    }
    auto view = std::make_shared<gvexample::VolumeView>();
    view->file = file;
    view->producer = producer;
    view->tf = tf;
    if (!clipTfName.empty()) view->removedSide = clipTf;
    view->clip = clip;
    view->lit = lit;
    view->spin = spin;
    const glm::uvec3 d = file->dims();
    std::printf("gv-06-volume-viewer: %s, %u x %u x %u voxels, spacing %g x %g x %g, %u levels, %llu bricks in the file\n",
                file->path().c_str(), d.x, d.y, d.z, double(file->spacing().x), double(file->spacing().y),
                double(file->spacing().z), file->pyramid().levels, (unsigned long long)file->pyramid().brickCount);
    return gvexample::runExample(options, [&] { return gvexample::volumeViewerScene(view, options); });
}
