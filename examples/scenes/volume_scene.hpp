// The volume viewer's scene (examples/06-volume-viewer, tests/gl/test_volume_viewer.cpp): a
// brick file streamed by gv::BrickFileProducer, its transfer function and clipping plane.
//
//   openBrickFile        a .gvb as it is; any other supported volume (NIfTI-1, NRRD) converted
//                        once into `cacheDir` (gv::convertVolume, slab by slab)
//   viewerTransferFunction  a preset name (gv::TransferFunction::presetNames, plus "mri") or a
//                        file (TransferFunction::load), over the volume's normalised range
//   ClipPlane            a world-space half-space removed from view: rays start or stop at the
//                        plane (a depth layer); with a second transfer function the removed side
//                        is drawn with it instead (clip layers, gvexample::renderDepthLayers)
#pragma once

#include "gl_scene.hpp"
#include "harness.hpp"

#include <gv/data/brick_file_producer.hpp>

#include <memory>
#include <optional>
#include <string>

namespace gvexample {

// The MRI template the viewer shows by default (Debian package mricron-data), "" if not installed.
std::string defaultVolumePath();

std::shared_ptr<const gv::BrickFile> openBrickFile(const std::string& path, const std::string& cacheDir,
                                                    uint64_t maxMemory = 0);

// Transfer function by preset name or file; "mri" shows skin faintly and brain tissue opaque.
gv::TransferFunction viewerTransferFunction(const std::string& nameOrFile);

// A render-time threshold: `tf` with zero opacity for values below `cut` (the transfer function's
// domain units). Takes effect next frame, produces nothing; bricks below the cut are still read
// (compare BrickFileProducerOptions::threshold, which never reads them).
gv::TransferFunction thresholdTransferFunction(gv::TransferFunction tf, float cut);

// Tree space -> world of the viewer: the producer's centred extent turned so the volume's z axis
// points up (world +y) and its y axis towards the default camera (medical volumes: superior up,
// anterior facing the viewer).
glm::mat4 viewerModel(const gv::BrickFileProducer& producer);

struct ClipPlane {
    glm::vec3 normal{1.0f, 0.0f, 0.0f};  // world space; the side n.p > offset is removed
    float offset = 0.0f;
    bool enabled = false;
};
// Parses "NX,NY,NZ,D"; returns an error message or "".
std::string parseClipPlane(const std::string& text, ClipPlane& plane);

// Renders `volume` seen by `camera` with `plane` (rays start or stop at it), or, with
// `removedSide` non-null, both sides with their own transfer functions. Result in out.color().
gv::FrameStats renderClipped(gv::Volume& volume, const gv::Camera& camera, const ClipPlane& plane,
                             const gv::TransferFunction& tf, const gv::TransferFunction* removedSide,
                             const gv::RenderOptions& options, const SceneRenderer& renderer, gv::RenderTarget& scratch,
                             const Framebuffer& planeDepth, const Framebuffer& out);

// What 06-volume-viewer shows, shared with gv-viewer's scene list: a brick file's volume, turned
// upright (viewerModel), lit by a light fixed in the world, through `tf`, with an optional clip
// plane whose removed side may be drawn with a transfer function of its own.
struct VolumeView {
    std::shared_ptr<const gv::BrickFile> file;
    std::shared_ptr<gv::BrickFileProducer> producer;
    gv::TransferFunction tf;  // what the viewer's transfer-function editor (e) edits
    std::optional<gv::TransferFunction> removedSide;
    ClipPlane clip;
    bool lit = true;     // gradient shading
    float spin = 0.0f;   // degrees per frame around the orbit, headless runs
    bool printReads = true;  // a line of file I/O per frame headless, every 60 frames in a window
};
// The view of the ch2 MRI template (defaultVolumePath, converted once into the temp folder)
// with the "mri" transfer function; throws gv::Error (Io) naming the package when it is missing.
std::shared_ptr<VolumeView> mriView();
// The run-loop scene of a view (harness.hpp); its framebuffers have the options' size.
Scene volumeViewerScene(std::shared_ptr<VolumeView> view, const ExampleOptions& options);

} // namespace gvexample
