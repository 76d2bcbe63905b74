// Issue 23, acceptance "Against an independent mesh renderer": a mesh voxelized by
// gv::MeshProducer, converged in quality mode at 256^2, against the same mesh and camera ray
// traced by Embree (tests/common/mesh_reference.hpp). The voxelizer's own checks (GLSL queries,
// the oracle's rule) are in test_mesh_producer.cpp; gv_mesh_check (tests/tools/mesh_check.cpp)
// makes the same comparison at other sizes and on the GPU machine's images.
//
// Finest voxel at a pixel: the voxel side of the deepest level that pixel's centre ray samples at
// the mesh's surface. Its cone is D(t) = coneNear + coneSlope * t wide at parameter t from the
// near plane (glsl/gv/camera.glsl, gv_pixel_ray_with, apertureScale 1); the march reads level
// L = clamp(ceil(log_N(1 / (B D(t)))), 0, maxDepth) there (lodBias 0), blended with L - 1
// (glsl/gv/cone_march.glsl, gv_lod_for_diameter_). So the finest voxel is 1 / (B N^L), between
// D / N and D, evaluated at the reference's hit t; the depth check uses each pixel's own. Also
// reported: the depth within one cone diameter D, the voxel of the continuous level the blend
// stands for (D is the finest voxel where the blend reads that level alone, the coarser one
// where it reads the level above alone).
//
// Measured (llvmpipe, 256^2; the issue asks >= 99 % of the silhouettes' union, depth within 1
// finest voxel on >= 99 % of shared pixels, interior colour within mean 2 / 255):
//   SignedDistance (SdfRender's ramp: from the surface, 0.1 voxel wide): bunny 99.38 %, 99.89 %;
//     torus 99.64 %, 99.98 %, colour 0.12 / 255. The ramp is made after the distance is
//     interpolated, so it can be that steep: the hit lies within a march step of the surface.
//   Coverage, sharpened (the default: stored ramp (1, 2), read back as a distance by
//     glsl/gv/mesh/coverage_shading.glsl, which remakes the SDF mode's steep ramp): bunny 99.38 %,
//     99.63 %, interior colour (lit) 1.41 / 255 (SDF 1.40).
//   Coverage, not sharpened (sharpenCoverage false: rampOffset 0.1, rampWidth 1, composited as
//     stored): bunny 99.29 %, 59 % (within 2 finest voxels 99.5 %), colour (lit) 7.6 / 255; torus
//     99.22 %, 65 %. With the library's compositing no stored ramp meets both: interpolated, it is
//     at least a voxel wide, and composited as opacity per voxel length a ray reaches 0.5 about
//     0.91 ramp widths after the ramp starts; starting it that far out fattens silhouettes,
//     because rays grazing them gather the outer ramp over a long path. Bunny (silhouette, depth
//     within 1 finest voxel) by rampOffset and rampWidth: (-0.25, 1) 98.76 %, 25 %; (0, 1)
//     99.29 %, 52 %; (0.25, 1) 99.11 %, 75 %; (0.5, 1) 98.63 %, 95 %; (0.25, 0.5) 98.87 %, 93 %;
//     (0.5, 0.5) 98.15 %, 99.5 %; torus (0.25, 1) 98.69 %. That is why the mode sharpens by
//     default; these cases test the default.
#include "common/gl_fixture.hpp"
#include "common/mesh_reference.hpp"
#include "common/sphere_scene.hpp"

#include "gl_scene.hpp"
#include "harness.hpp"

#include "gv/data/mesh_file.hpp"
#include "gv/mesh.hpp"
#include "gv/mesh_bvh.hpp"
#include "gv/mesh_producer.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr int kSize = 256;
// At 256^2 this view reads levels 5 and 6 at the mesh (finest voxel 1/512 to 1/256): a deeper
// tree changes no pixel (depth 10 gave the same numbers), only the SDF band R, 2 voxels of the
// deepest level.
constexpr uint32_t kMaxDepth = 7;

gv::Camera acceptanceCamera() { return gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f); }

struct Converged {
    gv::Image image;
    std::vector<float> depth;
    gv::FrameStats stats;
    gv::TreeDesc tree;
    double wallMs = 0.0;
    uint64_t bricksKept = 0;
    uint64_t bricksFoundEmpty = 0;  // filled for a node the oracle could have answered empty
};

Converged renderConverged(const gv::Mesh& mesh, gv::MeshVoxelization mode, const gv::RenderOptions& ro) {
    gv::MeshProducerDesc pd;
    pd.mode = mode;
    auto producer = std::make_shared<gv::MeshProducer>(
        std::vector<gv::MeshInstance>{{std::make_shared<const gv::MeshBvh>(mesh), glm::mat4(1.0f)}}, pd);
    gvexample::ExampleOptions options;
    options.width = options.height = kSize;
    options.maxDepth = kMaxDepth;
    gv::VolumeDesc desc = gvexample::volumeDescFor(options);  // the cache the examples give 256^2
    desc.tree = producer->treeDesc(desc.tree);
    desc.shading = producer->shadingDesc();
    gv::Volume volume(desc, producer);
    gv::RenderTarget target(kSize, kSize);
    Converged c;
    c.tree = desc.tree;
    const gvtest::Stopwatch watch;
    c.image = gvtest::renderImage(volume, target, acceptanceCamera(), ro, &c.stats);
    c.wallMs = watch.wallMs();
    c.depth = gvexample::readDepth(target.depth);
    c.bricksKept = volume.producerTotals().bricksData;
    c.bricksFoundEmpty = volume.producerTotals().bricksFoundEmpty;
    const std::string modeName = mode == gv::MeshVoxelization::Coverage ? "coverage" : "signed distance";
    const std::string converged = c.stats.converged ? "converged" : "NOT converged";
    MESSAGE(mesh.source << " (" << mesh.triangles.size() << " triangles, " << modeName << "): " << converged << " in " << c.stats.rounds << " rounds, "
                        << c.bricksKept << " bricks kept, " << c.wallMs << " ms (production " << c.stats.productionMs
                        << " ms)");
    return c;
}

// Depth against each pixel's finest voxel: the distance from the image's hit to the plane of
// the reference's triangle, as compareWithMeshReference measures it.
struct DepthInVoxels {
    size_t shared = 0, within = 0, withinTwo = 0;
    size_t withinCone = 0;  // within one cone diameter D (gvtest::PixelVoxels::cone)
    double finest = 1.0, coarsest = 0.0;  // the finest voxel's range over the shared pixels
    double meanSigned = 0.0;              // in finest voxels, > 0: the image's surface behind the mesh's
    double agreement() const { return shared ? double(within) / double(shared) : 0.0; }
    double agreementTwo() const { return shared ? double(withinTwo) / double(shared) : 0.0; }
    double agreementCone() const { return shared ? double(withinCone) / double(shared) : 0.0; }
};

DepthInVoxels depthInFinestVoxels(const Converged& c, const gvtest::MeshReference& reference, const gv::Camera& cam) {
    DepthInVoxels d;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const size_t i = reference.index(x, y);
            if (c.depth[i] >= 1.0f || reference.hitT[i] < 0.0) continue;
            const gvtest::PixelVoxels pv = gvtest::pixelVoxels(cam, kSize, kSize, x, y, reference.hitT[i], c.tree.brickSize, c.tree.branching, c.tree.maxDepth);
            const double voxel = pv.finest;
            const glm::dvec3 origin = gvtest::treePointAtWindowDepth(cam, kSize, kSize, x, y, 0.0);
            const glm::dvec3 dir = glm::normalize(gvtest::treePointAtWindowDepth(cam, kSize, kSize, x, y, 1.0) - origin);
            const glm::dvec3 got = gvtest::treePointAtWindowDepth(cam, kSize, kSize, x, y, c.depth[i]);
            const double error =
                glm::dot(got - (origin + reference.hitT[i] * dir), dir) * std::abs(glm::dot(glm::dvec3(reference.hitFaceNormal[i]), dir));
            ++d.shared;
            d.within += std::abs(error) <= voxel;
            d.withinTwo += std::abs(error) <= 2.0 * voxel;
            d.withinCone += std::abs(error) <= pv.cone;
            d.meanSigned += error / voxel;
            d.finest = std::min(d.finest, voxel);
            d.coarsest = std::max(d.coarsest, voxel);
        }
    if (d.shared) d.meanSigned /= double(d.shared);
    MESSAGE("finest voxel 1/" << 1.0 / d.finest << " to 1/" << 1.0 / d.coarsest << " over " << d.shared
                              << " shared pixels; depth within 1 finest voxel on " << 100.0 * d.agreement()
                              << " %, within 2 on " << 100.0 * d.agreementTwo() << " %, within 1 cone diameter on "
                              << 100.0 * d.agreementCone() << " %, mean signed error "
                              << d.meanSigned << " finest voxels");
    return d;
}

gv::Mesh bunny() { return gv::loadMesh(gv::bundledMeshPath("bunny.ply")).mesh; }

// A torus whose vertex colours are an affine function of position (so their interpolation is the
// same function of the surface point); the same mesh as gv_mesh_check --torus.
gv::Mesh colouredTorus() {
    gv::Mesh m = gv::makeTorusMesh(glm::vec3(0.5f), 0.3f, 0.12f, 128, 48);
    m.source = "vertex-coloured torus";
    m.colors.clear();
    // The torus lies in [0.08, 0.92] x [0.08, 0.92] x [0.38, 0.62]: every channel stays in (0, 1).
    for (const glm::vec3& p : m.positions) m.colors.push_back(glm::vec4(0.2f + 0.7f * p.x, 0.9f - 0.6f * p.y, 0.6f * p.z, 1.0f));
    return m;
}

// The same torus with a base colour texture instead: texture coordinates a planar projection of
// the position (u = 2x, v = 2y, wrapping twice across the torus), a smooth 32^2 pattern, so that
// what is compared is the texture's bilinear lookup at the voxels' nearest points (the GPU's
// gv_mesh_sample_texture against gv::meshSurfaceColor in Embree's reference), not detail finer
// than the voxels.
gv::Mesh texturedTorus() {
    gv::Mesh m = gv::makeTorusMesh(glm::vec3(0.5f), 0.3f, 0.12f, 128, 48);
    m.source = "textured torus";
    m.colors.clear();
    m.uvs.clear();
    for (const glm::vec3& p : m.positions) m.uvs.push_back(glm::vec2(2.0f * p.x, 2.0f * p.y));
    const int side = 32;
    m.baseColorTexture = gv::Image(side, side);
    const float tau = 6.2831853f;
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            const float u = (float(x) + 0.5f) / float(side), v = (float(y) + 0.5f) / float(side);
            uint8_t* px = m.baseColorTexture.pixel(x, y);
            px[0] = uint8_t(std::lround(255.0f * (0.5f + 0.35f * std::sin(tau * u))));
            px[1] = uint8_t(std::lround(255.0f * (0.5f + 0.35f * std::cos(tau * v))));
            px[2] = uint8_t(std::lround(255.0f * (0.3f + 0.2f * std::sin(tau * (u + v)))));
            px[3] = 255;
        }
    m.baseColorFactor = glm::vec4(0.9f, 0.9f, 1.0f, 1.0f);
    return m;
}

} // namespace

// The thresholds (the union of the silhouettes, depth per finest voxel, colour in 8-bit
// steps).
constexpr double kSilhouette = 0.99, kDepth = 0.99, kColour = 2.0;

// The bunny converged in `mode` against Embree's render of it at kSize^2: the silhouette CHECKed
// at the thresholds by checkAgainstMeshReference, the depth returned in finest voxels.
DepthInVoxels checkBunny(gv::MeshVoxelization mode, const char* name) {
    const gv::Mesh mesh = bunny();
    const gv::Camera cam = acceptanceCamera();
    const Converged c = renderConverged(mesh, mode, gvtest::quality());
    REQUIRE(c.stats.converged);
    CHECK(c.bricksFoundEmpty == 0);  // the oracle's exact empty rule: no brick filled only to be dropped
    const gvtest::MeshReference reference = gvtest::renderMeshReference(mesh, cam, kSize, kSize);
    const DepthInVoxels d = depthInFinestVoxels(c, reference, cam);
    gvtest::MeshThresholds t;
    t.minSilhouetteUnion = kSilhouette;
    t.minSilhouetteAwayFromBoundary = 0.999;
    const gvtest::MeshComparison m = gvtest::checkAgainstMeshReference(c.image, c.depth, reference, cam, d.finest, t, name);
    CHECK(m.depthShared > 20000);
    return d;
}

TEST_CASE("mesh acceptance: the converged voxel bunny agrees with Embree's render of its mesh at 256^2 (sharpened coverage)") {
    GV_REQUIRE_CONTEXT();
    const DepthInVoxels d = checkBunny(gv::MeshVoxelization::Coverage, "mesh_acceptance_bunny_coverage");
    CHECK(d.agreement() >= kDepth);
}

TEST_CASE("mesh acceptance: the converged signed-distance bunny agrees with Embree's render of its mesh at 256^2") {
    GV_REQUIRE_CONTEXT();
    const DepthInVoxels d = checkBunny(gv::MeshVoxelization::SignedDistance, "mesh_acceptance_bunny_sdf");
    CHECK(d.agreement() >= kDepth);
}

// A coloured mesh converged in `mode` against Embree's render of it, both unlit (ambient 1:
// colour = the surface colour, whatever the normal), so that the colours compared are the
// surface's alone (the stored normals' effect on shading is the bunny's case above): silhouette,
// interior colour and depth at the thresholds.
void checkSurfaceColours(const gv::Mesh& mesh, gv::MeshVoxelization mode, const std::string& name) {
    const gv::Camera cam = acceptanceCamera();
    gv::RenderOptions ro = gvtest::quality();
    ro.ambient = 1.0f;
    const gvtest::MeshReference reference = gvtest::renderMeshReference(mesh, cam, kSize, kSize, ro);
    const Converged c = renderConverged(mesh, mode, ro);
    REQUIRE(c.stats.converged);
    const DepthInVoxels d = depthInFinestVoxels(c, reference, cam);
    gvtest::MeshThresholds t;
    t.minSilhouetteUnion = kSilhouette;
    t.maxMeanColourDifference = kColour;
    const gvtest::MeshComparison m = gvtest::checkAgainstMeshReference(c.image, c.depth, reference, cam, d.finest, t, name);
    CHECK(m.interiorPixels > 15000);
    CHECK(d.agreement() >= kDepth);
}

TEST_CASE("mesh acceptance: a vertex-coloured torus keeps its interpolated colours within 2/255 at 256^2 in both modes") {
    GV_REQUIRE_CONTEXT();
    const gv::Mesh mesh = colouredTorus();
    checkSurfaceColours(mesh, gv::MeshVoxelization::Coverage, "mesh_acceptance_torus_colour_coverage");
    checkSurfaceColours(mesh, gv::MeshVoxelization::SignedDistance, "mesh_acceptance_torus_colour_sdf");
}

TEST_CASE("mesh acceptance: a textured torus keeps its base colour texture within 2/255 at 256^2 (sharpened coverage)") {
    GV_REQUIRE_CONTEXT();
    checkSurfaceColours(texturedTorus(), gv::MeshVoxelization::Coverage, "mesh_acceptance_torus_texture");
}
