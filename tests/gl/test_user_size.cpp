// The simple sphere at the size users see (issue "Image correctness"): the default example's
// 512^2 image once had 106 dark specks that 128^2 PSNR checks did not see. These cases are the
// gv_tests_gl_once executable, run on the egl backend only (tests/CMakeLists.txt): both backends
// run the same llvmpipe shaders, and a 512^2 view costs 10-25 s of a 2-core llvmpipe.
// The example's own image (azimuth 30, `./gv.sh example`) is checked by the ctest
// examples/01-default-image-outliers. Measured (Mesa 22.3.6, LLVM 15): 0 outliers, max
// deviation 5 away from the silhouette, PSNR 44.35-44.52 dB at azimuths 0-90.
#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"
#include "common/sphere_scene.hpp"
#include "harness.hpp"

#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <string>

using gvtest::atUserSize;
using gvtest::camera;
using gvtest::checkAgainstAnalytic;
using gvtest::gpuSphere;
using gvtest::quality;
using gvtest::renderImage;
using gvtest::Stopwatch;
using gvtest::treeDesc;

namespace {

constexpr double kPsnrFloor512 = 44.0;     // measured 44.35-44.52 dB
constexpr double kPsnrFloor512N3 = 43.0;   // measured 43.57 dB
constexpr double kPsnrFloor512Far = 47.0;  // from 4.5 instead of 3.2, more background: 47.52 dB

// Converges one view and checks it against the analytic render.
void checkView512(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& cam, const std::string& name,
                  double minPsnr = kPsnrFloor512) {
    const Stopwatch watch;
    gv::FrameStats s;
    const gv::Image image = renderImage(volume, target, cam, quality(), &s);
    MESSAGE(name << ": " << s.rounds << " rounds, " << s.bricksProduced << " bricks, " << s.slotsUsed
                 << " slots used, " << watch.wallMs() << " ms wall, " << watch.cpuMs() << " ms CPU");
    CHECK(s.converged);
    checkAgainstAnalytic(image, cam, name, minPsnr);
}

} // namespace

TEST_CASE("sphere: 512^2 quality images at azimuths 0, 45, 90 have no outliers against the analytic reference") {
    GV_REQUIRE_CONTEXT();
    // One volume for the views, converged in turn: a view after the first starts from the
    // bricks the others left (10-13 rounds and 3-6k bricks instead of 22-27 rounds and 26.7k).
    gv::Volume volume(atUserSize(treeDesc()), gpuSphere());
    gv::RenderTarget target(512, 512);
    // Azimuth 30 is the example's own image (examples/01-default-image-outliers); 30 and 60 at
    // 256^2-1024^2, and the CPU producer, are measured by hand (docs/performance.md, "Image
    // correctness"): in CI each 512^2 view costs 10-25 s.
    for (const float azimuth : {0.0f, 45.0f, 90.0f})
        checkView512(volume, target, camera(azimuth), "sphere_512_azimuth_" + std::to_string(int(azimuth)));
}

TEST_CASE("sphere: 512^2 quality image of a 27-tree (N = 3) has no outliers against the analytic reference") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(atUserSize(treeDesc(6, 0, 3)), gpuSphere());  // 8 * 3^6 = 5832^3 virtual voxels
    gv::RenderTarget target(512, 512);
    checkView512(volume, target, camera(), "sphere_512_n3", kPsnrFloor512N3);
}

TEST_CASE("sphere: 512^2 quality image from buffer bricks has no outliers against the analytic reference") {
    GV_REQUIRE_CONTEXT();
    // Buffer storage samples with its own trilinear code, not the atlas's hardware filter. Its
    // pool is one SSBO: llvmpipe allows 128 MiB (16k bricks), the default view needs ~26k
    // (`--bricks buffer` at 512^2 is refused there), so the sphere is seen from farther away,
    // its bricks still chosen by the 512^2 pixel footprint.
    gv::VolumeDesc d = atUserSize(treeDesc());
    d.tree.brickStorage = gv::BrickStorage::Buffer;
    GLint64 maxBlockBytes = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBlockBytes);
    d.tree.brickPoolBytes = std::min(d.tree.brickPoolBytes, size_t(maxBlockBytes));
    gv::Volume volume(d, gpuSphere());
    REQUIRE(volume.brickStorage() == gv::BrickStorage::Buffer);
    gv::RenderTarget target(512, 512);
    checkView512(volume, target, gvexample::orbitCamera(30.0f, 20.0f, 4.5f, 1.0f), "sphere_512_buffer_bricks",
                 kPsnrFloor512Far);
}
