// 02-simple-sphere-cpu: the same sphere as 01, produced by C++ on worker threads.
//
// SphereCpuProducer (examples/scenes/sphere.cpp) fills each brick through gv::BrickVoxels,
// which points into the mapped staging ring (device-local pools) or straight into the mapped
// pool; one compute pass per frame scatters staged bricks into place.
#include "harness.hpp"
#include "sphere.hpp"

int main(int argc, char** argv) {
    const auto options = gvexample::parseOptions(argc, argv, "02-simple-sphere-cpu",
                                                 "the simple sphere produced on CPU worker threads");
    return gvexample::runExample(options, [] { return std::make_shared<gvexample::SphereCpuProducer>(); });
}
