#include "common/sphere_scene.hpp"

#include "common/sphere_reference.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/gl/objects.hpp"

#include <doctest/doctest.h>

namespace gvtest {

std::shared_ptr<const gv::Producer> gpuSphere() { return std::make_shared<gvexample::SphereGpuProducer>(); }
std::shared_ptr<const gv::Producer> cpuSphere() { return std::make_shared<gvexample::SphereCpuProducer>(); }

gv::VolumeDesc treeDesc(uint32_t maxDepth, uint32_t bricks, uint32_t branching, gv::PoolPlacement placement) {
    gv::VolumeDesc d;
    d.tree.maxDepth = maxDepth;
    d.tree.branching = branching;
    d.tree.brickCount = bricks;
    d.tree.brickPoolBytes = size_t(24) << 20;
    d.tree.nodePoolBytes = size_t(4) << 20;
    d.tree.placement = placement;
    d.workerThreads = 2;
    return d;
}

gv::Camera camera(float azimuth, float elevation) {
    return gvexample::orbitCamera(azimuth, elevation, 3.2f, 1.0f);
}

gv::RenderOptions quality() {
    gv::RenderOptions o;
    o.mode = gv::RenderMode::Quality;
    return o;
}

gv::Image renderImage(gv::Volume& volume, gv::RenderTarget& target, const gv::Camera& cam,
                      const gv::RenderOptions& options, gv::FrameStats* stats) {
    const gv::FrameStats s = volume.renderFrame(cam, target, options);
    if (stats) *stats = s;
    gv::gl::checkGlError("renderFrame");
    return gv::readTexture(target.color);
}

gv::VolumeDesc atUserSize(gv::VolumeDesc d) {
    const gv::VolumeDesc example = gvexample::volumeDescFor(gvexample::ExampleOptions{});
    d.tree.brickPoolBytes = example.tree.brickPoolBytes;
    d.tree.nodePoolBytes = example.tree.nodePoolBytes;
    return d;
}

ImageCheck checkAgainstAnalytic(const gv::Image& image, const gv::Camera& cam, const std::string& name,
                                        double minPsnr) {
    const gv::Image reference = gvtest::renderSphereReference(gvexample::SphereParams{}, cam, image.width, image.height);
    gvtest::Tolerance tolerance{255, 255.0, minPsnr};
    tolerance.outlierThreshold = 24;
    tolerance.maxOutliers = 0;
    tolerance.edgeMargin = 2;
    const gvtest::ImageCheck c = gvtest::checkImage(image, reference, name, tolerance);
    MESSAGE(name << " (" << image.width << "^2): PSNR " << c.psnr << " dB (floor " << minPsnr << "), "
                 << c.outliers.outliers << " outliers, max deviation away from the silhouette "
                 << c.outliers.maxDeviation);
    return c;
}

} // namespace gvtest
