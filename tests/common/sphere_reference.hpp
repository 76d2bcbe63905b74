// Independent reference for sphere images: analytic ray-sphere intersection in double precision,
// supersampled 4x4 per pixel, shaded with the renderer's default Lambert formula. No voxels, no
// tree.
#pragma once

#include "sphere.hpp"

#include <gv/image.hpp>
#include <gv/volume.hpp>

namespace gvtest {

// Premultiplied RGBA, top row first (like gv::readTexture).
gv::Image renderSphereReference(const gvexample::SphereParams& sphere, const gv::Camera& camera, int width,
                                int height, const gv::RenderOptions& options = {});

} // namespace gvtest
