// The simple sphere as the GL tests set it up (tests/gl/test_sphere.cpp and the cases at the
// size users see, tests/gl/test_user_size.cpp): producers, tree, camera, the quality render and
// the check against the analytic sphere.
#pragma once

#include "common/image_check.hpp"

#include "gv/volume.hpp"

#include <chrono>
#include <ctime>
#include <memory>
#include <string>

namespace gvtest {

std::shared_ptr<const gv::Producer> gpuSphere();
std::shared_ptr<const gv::Producer> cpuSphere();

// A small tree for the sphere: 24 MiB of bricks, 4 MiB of nodes, two worker threads.
gv::VolumeDesc treeDesc(uint32_t maxDepth = 10, uint32_t bricks = 0, uint32_t branching = 2,
                        gv::PoolPlacement placement = gv::PoolPlacement::Auto);
// The pools the example gives a 512^2 view (examples/harness/harness.cpp, volumeDescFor): a
// converged 512^2 sphere keeps ~26k bricks, more than treeDesc's 24 MiB hold.
gv::VolumeDesc atUserSize(gv::VolumeDesc d);

// The examples' default orbit camera (distance 3.2) at an azimuth and elevation, square image.
gv::Camera camera(float azimuth = 30.0f, float elevation = 20.0f);
gv::RenderOptions quality();

gv::Image renderImage(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& cam,
                      const gv::RenderOptions& options, gv::FrameStats* stats = nullptr);

// A sphere image against the analytic render of its camera: no pixel off by more than 24/255
// two pixels away from the silhouette, and a PSNR floor. The PSNR alone once passed 106 dark
// specks at 512^2. The edges are those of the premultiplied reference itself (partial alpha at
// the silhouette), the default edge source.
ImageCheck checkAgainstAnalytic(const gv::Image& image, const gv::Camera& cam, const std::string& name, double minPsnr);

// Wall and process CPU time (all threads: llvmpipe's too) since construction, for MESSAGEs.
class Stopwatch {
public:
    double wallMs() const { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_).count(); }
    double cpuMs() const { return 1000.0 * double(std::clock() - cpu_) / double(CLOCKS_PER_SEC); }

private:
    std::chrono::steady_clock::time_point wall_ = std::chrono::steady_clock::now();
    std::clock_t cpu_ = std::clock();
};

} // namespace gvtest
