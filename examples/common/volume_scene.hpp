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

#include <gv/brick_file_producer.hpp>

#include <memory>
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

} // namespace gvexample
