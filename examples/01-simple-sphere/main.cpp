// 01-simple-sphere: the seed's "simple sphere" (§3.3) produced on the GPU.
//
// The producer is two GLSL functions (examples/scenes/sphere.glsl): a node oracle that says
// which nodes are empty, uniformly inside, or hold surface data, and a voxel function that
// writes premultiplied colour and the normal. Rays ask only for the bricks they reach, at the
// resolution of their pixel footprint; the rest of the 8192^3 virtual grid never exists.
#include "harness.hpp"
#include "sphere.hpp"

int main(int argc, char** argv) {
    const auto options = gvexample::parseOptions(argc, argv, "01-simple-sphere",
                                                 "a signed-distance sphere produced by a GPU producer");
    return gvexample::runExample(options, [] { return std::make_shared<gvexample::SphereGpuProducer>(); });
}
