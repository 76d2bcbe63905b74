// 18-simple-triangles: triangles in bricks (seed section 8.2). A mesh (a torus knot over a
// terrain, 229 k triangles at the defaults) is split on the CPU into a BVH of up to 8 children a
// node, with at most --leaf triangles in each leaf's brick. Rays walk the BVH on the GPU, nearest
// child first; a leaf's brick is loaded by the CPU producer only once a ray reaches the leaf
// before anything nearer hides it, and its triangles are ray-traced with a watertight test.
#include "harness.hpp"
#include "triangle_meshes.hpp"

#include <chrono>
#include <cstdio>

int main(int argc, char** argv) {
    gvexample::TriangleScene triangles;
    double segments = triangles.knotSegments, cells = triangles.terrainCells, leaf = 8, aggregate = 4, distance = 1;
    gvexample::ExampleOptions defaults;
    const auto options = gvexample::parseOptions(
        argc, argv, "18-simple-triangles", "a triangle mesh in a BVH whose leaves are bricks, loaded on demand",
        {{"--segments", "S", "segments along the knot (default 1024; 48 around its tube)",
          [&](const std::string& v) { return gvexample::parseWholeNumber(v, 8, 1 << 16, segments); }},
         {"--terrain", "N", "terrain cells per side (default 256)",
          [&](const std::string& v) { return gvexample::parseWholeNumber(v, 1, 4096, cells); }},
         {"--leaf", "K", "triangles per BVH leaf brick (default 8)",
          [&](const std::string& v) { return gvexample::parseWholeNumber(v, 1, 256, leaf); }},
         {"--aggregate", "S", "interior nodes carry S^3 voxels of what is below them, drawn once they fit a pixel "
                              "(default 4; 0: triangles only)",
          [&](const std::string& v) { return gvexample::parseWholeNumber(v, 0, 16, aggregate); }},
         {"--view-distance", "F", "the default view's distance from its target, times F (default 1; 20: far away)",
          [&](const std::string& v) { return gvexample::parseNumber(v, 0.1, 1000, distance); }}},
        defaults);
    triangles.knotSegments = uint32_t(segments);
    triangles.terrainCells = uint32_t(cells);
    const auto start = std::chrono::steady_clock::now();
    auto bvh = std::make_shared<gv::TriangleBvh>(gvexample::triangleSceneMesh(triangles), 8, uint32_t(leaf));
    const double buildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::printf("gv-%s: %zu triangles, BVH of %u leaves and %u interior nodes, %u levels, built in %.0f ms\n",
                options.name.c_str(), bvh->mesh().triangles.size(), bvh->leafCount(), bvh->interiorCount(), bvh->depth() + 1,
                buildMs);
    gvexample::SpaceScene scene;
    scene.make = [&] {
        return std::make_unique<gv::Space>(gv::triangleSpaceDesc(*bvh, 0, 0, uint32_t(aggregate)),
                                           std::make_shared<gv::TriangleBvhProducer>(bvh, uint32_t(aggregate)));
    };
    scene.camera = [&](int) { return gvexample::triangleSceneCamera(distance); };
    scene.afterFrame = [&](gv::Space& space, int, const gv::SpaceFrameStats&) {
        std::printf("gv-%s: %llu bricks made (the BVH has %u leaves and %u interior nodes)\n", options.name.c_str(),
                    (unsigned long long)space.cpuBricksProduced(), bvh->leafCount(), bvh->interiorCount());
    };
    return gvexample::runSpaceExample(options, scene);
}
