// 19-sphere-ray-tracing: spheres in bricks (seed section 8.2). A GPU producer makes millions of
// spheres (10.7 million at the default --grid 512) inside a torus: one at most per grid cell,
// each wholly inside its cell, so an octree leaf of 2^3 cells holds at most 8 in its brick. Rays
// descend the octree to the leaves they reach (empty regions are answered empty by the oracle
// and never tested), and the brick type's marcher intersects the leaf's spheres and keeps the
// nearest. Only the bricks of leaves rays reach are produced.
#include "harness.hpp"
#include "sphere_field.hpp"

#include <cstdio>

int main(int argc, char** argv) {
    gvexample::SphereField field;
    double grid = field.grid, probability = field.probability;
    gvexample::ExampleOptions defaults;
    const auto options = gvexample::parseOptions(
        argc, argv, "19-sphere-ray-tracing", "millions of spheres in bricks, produced on the GPU",
        {{"--grid", "G", "cells per axis, a power of two in [4, 1024] (default 512: 10.7 M spheres)",
          [&](const std::string& v) { return gvexample::parseWholeNumber(v, 4, 1024, grid); }},
         {"--probability", "P", "share of the torus's cells holding a sphere (default 0.8)",
          [&](const std::string& v) { return gvexample::parseNumber(v, 0, 1, probability); }}},
        defaults);
    field.grid = uint32_t(grid);
    field.probability = float(probability);
    if ((field.grid & (field.grid - 1)) != 0) gvexample::usageError(options.name, "--grid: give a power of two");
    std::printf("gv-%s: %llu spheres (grid %u^3, leaves at level %u)\n", options.name.c_str(),
                (unsigned long long)gvexample::countFieldSpheres(field), field.grid, field.leafLevel());
    gvexample::SpaceScene scene;
    scene.make = [&] {
        return std::make_unique<gv::Space>(gvexample::sphereFieldSpaceDesc(field, options.width, options.height),
                                           std::make_shared<gvexample::SphereFieldProducer>(field));
    };
    scene.camera = [](int) { return gvexample::sphereFieldCamera(); };
    return gvexample::runSpaceExample(options, scene);
}
