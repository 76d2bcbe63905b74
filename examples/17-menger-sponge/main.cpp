// 17-menger-sponge: the seed's Menger sponge (section 8.1) as a GigaSpace whose tree is a loop.
//
// One node tile holds the 27 children of a cube; the 20 solid ones link back to that same tile,
// and every node shares one brick of 9^3 voxels (the sponge two levels further down). Memory is
// one tile and one brick at every depth. Rays descend as deep as their cone asks, in double
// precision, and each node's brick is marched in the node's own frame; `--zoom D` looks at the
// sponge's corner 3^-D times closer, which renders the same image at every depth to about 26
// (docs/adding-a-node-or-brick-type.md, "Precision").
#include "harness.hpp"
#include "menger.hpp"

#include <cstdio>

int main(int argc, char** argv) {
    double zoom = 0.0;
    gvexample::ExampleOptions defaults;
    defaults.maxDepth = 30;
    defaults.maxDepthLimit = 40;  // double coordinates (gv::SpaceDesc::maxDepth)
    const auto options = gvexample::parseOptions(
        argc, argv, "17-menger-sponge", "a Menger sponge: one node tile linked to itself and one brick",
        {{"--zoom", "D", "look at the corner from 3^-D times as close (default 0, up to 30)",
          [&](const std::string& v) { return gvexample::parseWholeNumber(v, 0, 30, zoom); }}},
        defaults);
    gvexample::SpaceScene scene;
    const uint32_t depth = uint32_t(zoom);
    scene.make = [&] {
        auto space = std::make_unique<gv::Space>(gvexample::mengerSpaceDesc(options.maxDepth), nullptr);
        gvexample::buildMenger(*space);
        return space;
    };
    scene.camera = [&](int) { return gvexample::mengerCornerCamera(depth); };
    return gvexample::runSpaceExample(options, scene);
}
