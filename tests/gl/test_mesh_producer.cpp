// gv::MeshProducer and glsl/gv/mesh/mesh_query.glsl (issue 23): the GLSL queries against the
// CPU MeshBvh on many points, and the producer's oracle under the checking mode.
#include "common/gl_fixture.hpp"

#include "harness.hpp"
#include "mesh_scene.hpp"

#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/mesh_bvh.hpp"
#include "gv/mesh_layout.hpp"
#include "gv/mesh_producer.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <cstring>
#include <random>
#include <vector>

namespace {

const char* kQueryProbe = R"GLSL(
layout(std430, binding = 5) readonly buffer Mesh { uint gv_mesh_words[]; };
#include "gv/mesh/mesh_query.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 6) readonly buffer Points { vec4 points[]; };  // xyz, w = box half size
layout(std430, binding = 7) writeonly buffer Values { vec4 values[]; };
void main() {
    uint i = gl_GlobalInvocationID.x;
    vec3 p = points[i].xyz;
    float h = points[i].w;
    GvMeshClosest c = gv_mesh_closest(0u, p, 1e30);
    values[i] = vec4(c.distance, gv_mesh_winding_number(0u, p, 2.0),
                     gv_mesh_any_within(0u, p - h, p + h, h) ? 1.0 : 0.0, gv_mesh_inside_by_nearest(0u, p, c, 2.0) ? 1.0 : 0.0);
}
)GLSL";

} // namespace

TEST_CASE("mesh queries: GLSL closest, winding number, side and anyWithin equal MeshBvh on the CPU") {
    GV_REQUIRE_CONTEXT();
    gv::gl::ProgramCache cache(gvtest::assembler());
    const gv::gl::Program& program = cache.computeFromText("mesh_query_probe.comp", kQueryProbe);
    // A torus, and a coarse sphere whose inside points are far from its nearest features.
    const gv::Mesh meshes[] = {gv::makeTorusMesh(glm::vec3(0.5f), 0.3f, 0.1f, 48, 16),
                               gv::makeSphereMesh(glm::vec3(0.5f), 0.35f, 32)};
    for (const gv::Mesh& mesh : meshes) {
        gv::MeshBvh bvh(mesh);
        const std::vector<uint32_t> words = bvh.packGpu();
        constexpr size_t kPoints = 2048;
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> coordinate(-0.1f, 1.1f), half(0.001f, 0.05f);
        std::vector<glm::vec4> points(kPoints);
        for (glm::vec4& p : points) p = glm::vec4(coordinate(rng), coordinate(rng), coordinate(rng), half(rng));
        points[0] = glm::vec4(0.3320312f, 0.3945312f, 0.6445312f, 0.01f);  // deep inside the sphere

        gv::gl::Buffer gpuMesh({words.size() * 4, gv::gl::BufferMapping::None, false, words.data(), false, "mesh"});
        gv::gl::Buffer in({kPoints * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, points.data(), false, "points"});
        gv::gl::Buffer out({kPoints * sizeof(glm::vec4), gv::gl::BufferMapping::Coherent, true, nullptr, true, "values"});
        program.use();
        gpuMesh.bindBase(GL_SHADER_STORAGE_BUFFER, 5);
        in.bindBase(GL_SHADER_STORAGE_BUFFER, 6);
        out.bindBase(GL_SHADER_STORAGE_BUFFER, 7);
        glDispatchCompute(GLuint(kPoints / 64), 1, 1);
        glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
        gv::gl::Fence fence;
        fence.insert();
        REQUIRE(fence.wait());
        gv::gl::checkGlError("mesh query probe");

        const glm::vec4* got = out.mappedAs<const glm::vec4>();
        float worstDistance = 0.0f, worstWinding = 0.0f;
        size_t anyMismatches = 0, anyTrue = 0, sideMismatches = 0, sideAgainstWinding = 0, inside = 0;
        for (size_t i = 0; i < kPoints; ++i) {
            const glm::vec3 p(points[i]);
            const float h = points[i].w;
            const gv::MeshBvh::Closest c = bvh.closest(p);
            worstDistance = std::max(worstDistance, std::abs(got[i].x - c.distance));
            worstWinding = std::max(worstWinding, std::abs(got[i].y - bvh.windingNumber(p)));
            const bool cpuAny = bvh.anyWithin(p - h, p + h, h);
            anyTrue += cpuAny;
            anyMismatches += cpuAny != (got[i].z > 0.5f);
            const bool side = bvh.insideByNearest(p, c);
            inside += side;
            sideMismatches += side != (got[i].w > 0.5f);
            sideAgainstWinding += c.distance > 1e-4f && side != bvh.inside(p);
        }
        MESSAGE(mesh.source << ": GLSL vs CPU over " << kPoints << " points: closest distance within " << worstDistance
                            << ", winding number within " << worstWinding << ", anyWithin " << anyMismatches << " different ("
                            << anyTrue << " true), side " << sideMismatches << " different (" << inside
                            << " inside; the pseudonormal side against the winding number: " << sideAgainstWinding << ")");
        // Float rounding only (the same operations; llvmpipe may fuse multiply-adds).
        CHECK(worstDistance < 1e-5f);
        CHECK(worstWinding < 1e-4f);
        CHECK(anyMismatches <= 2);  // a box exactly at the threshold may round either way
        CHECK(anyTrue > 50);
        CHECK(sideMismatches <= 2);  // a point as near two features as rounding tells apart
        const bool deepPointInside = got[0].w > 0.5f;
        CHECK(deepPointInside == (mesh.source == "sphere mesh"));
        CHECK(sideAgainstWinding == 0);
        CHECK(inside > 50);
    }
}

TEST_CASE("mesh producer: the oracle obeys the constant and empty rule, answers EMPTY wherever the brick would be, and counts its answers per level") {
    GV_REQUIRE_CONTEXT();
    gv::Mesh sphere = gv::makeSphereMesh(glm::vec3(0.5f), 0.35f, 32, glm::vec4(1, 0.5f, 0.2f, 1), glm::vec4(0.2f, 0.5f, 1, 1));
    // Coverage mode, whose empty answers the checking mode checks (signed distance: its hook says
    // what shows, and the acceptance bunny checks its bricks found empty).
    {
        gvexample::MeshSceneParams params;
        params.mode = gv::MeshVoxelization::Coverage;
        auto producer = gvexample::makeMeshProducer(params, &sphere);
        gvexample::ExampleOptions options;
        options.width = options.height = 48;
        options.maxDepth = 5;
        gv::VolumeDesc desc = gvexample::volumeDescFor(options);
        desc.tree.brickPoolBytes = size_t(24) << 20;
        desc.tree.nodePoolBytes = size_t(2) << 20;
        gvexample::Scene scene = gvexample::meshScene(producer, "test");
        scene.configure(desc);
        // The checking mode fills a node's whole brick (and its parent's) in one invocation: one
        // nearest-point search per voxel. llvmpipe ends an invocation's loops after about 65 000
        // iterations in all (Mesa 22.3 gallivm's loop limiter: the searches then find nothing and
        // deep voxels read as outside; at 8^3 bricks one invocation needs about 150 000). Bricks of
        // 4^3 keep the check within it; production itself spreads a brick over 64 invocations.
        desc.tree.brickSize = 4;
        desc.validateProducers = true;
        gv::Volume volume(desc, producer);
        gv::RenderTarget target(options.width, options.height);
        gv::RenderOptions ro;
        ro.mode = gv::RenderMode::Quality;
        volume.renderFrame(gvexample::orbitCamera(30.0f, 20.0f, 2.0f, 1.0f), target, ro);
        volume.renderFrame(gvexample::orbitCamera(30.0f, 20.0f, 2.0f, 1.0f), target, ro);  // reads the checks' feedback
        const gv::ProducerValidation v = volume.producerValidation();
        MESSAGE("mesh producer: " << v.checked << " empty/constant answers checked, " << v.inconsistent << " inconsistent"
                                  << (v.hasFirst ? ", first: " + v.first.describe(producer->name()) : std::string()));
        CHECK(v.enabled);
        CHECK(v.checked > 20);
        CHECK(v.inconsistent == 0);
        // The other side of the rule: no DATA answer whose brick comes out empty with the parent's
        // brick empty near it (an answer the oracle could have given EMPTY). Near the shell the
        // oracle evaluates the rule's voxels itself (gv_mesh_rule_needs_data_), so there are none.
        const gv::ProducerTotals totals = volume.producerTotals();
        const uint64_t filled = totals.bricksData + totals.bricksUniform;
        MESSAGE("mesh producer: " << filled << " bricks filled, " << totals.bricksFoundEmpty
                                  << " found empty where the oracle could have answered so, " << totals.bricksKeptEmpty
                                  << " empty but kept for the parent's blend");
        CHECK(filled > 0);
        CHECK(totals.bricksFoundEmpty == 0);
        const std::vector<gv::MeshOracleCounts> levels = producer->oracleCountsByLevel();
        REQUIRE(levels.size() >= 4);
        uint64_t empty = 0, constant = 0, data = 0;
        for (const gv::MeshOracleCounts& c : levels) {
            empty += c.empty;
            constant += c.constant;
            data += c.data;
        }
        CHECK(empty > 0);
        CHECK(constant > 0);
        CHECK(data > 0);
        CHECK(levels[0].data == levels[0].total());  // the root's children all touch the sphere
    }
}

namespace {

const char* kColorProbe = R"GLSL(
layout(std430, binding = 5) readonly buffer Mesh { uint gv_mesh_words[]; };
#include "gv/mesh/mesh_query.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 6) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 7) writeonly buffer Values { vec4 values[]; };
layout(std430, binding = 8) writeonly buffer Nearest { uvec4 nearest[]; };  // source triangle, barycentric bits
void main() {
    uint i = gl_GlobalInvocationID.x;
    GvMeshClosest c = gv_mesh_closest(0u, points[i].xyz, 1e30);
    values[i] = gv_mesh_vertex_color(0u, c);
    uint t = gv_mesh_triangle_(0u, c.triangle);
    nearest[i] = uvec4(gv_mesh_words[t + GV_MESH_TRIANGLE_INDEX], floatBitsToUint(c.barycentric));
}
)GLSL";

} // namespace

TEST_CASE("mesh queries: the GLSL surface colour samples the base colour texture as gv::meshSurfaceColor does") {
    GV_REQUIRE_CONTEXT();
    gv::gl::ProgramCache cache(gvtest::assembler());
    const gv::gl::Program& program = cache.computeFromText("mesh_color_probe.comp", kColorProbe);
    // A box with texture coordinates past [0, 1] (wrapping), vertex colours and a base colour
    // factor over a 4x4 texture of distinct texels: vertex colour x texture x factor.
    gv::Mesh mesh = gv::makeBoxMesh(glm::vec3(0.2f), glm::vec3(0.8f));
    for (const glm::vec3& p : mesh.positions) {
        mesh.uvs.push_back(glm::vec2(1.7f * p.x - 0.9f * p.z + 0.13f, 1.3f * p.y + 0.6f * p.z - 0.4f));
        mesh.colors.push_back(glm::vec4(0.4f + p.x * 0.6f, 0.5f + 0.5f * p.y, 1.0f - 0.5f * p.z, 0.75f + 0.25f * p.x));
    }
    mesh.baseColorFactor = glm::vec4(0.9f, 1.0f, 0.8f, 1.0f);
    mesh.baseColorTexture = gv::Image(4, 3);  // not square: width and height kept apart
    for (int y = 0; y < mesh.baseColorTexture.height; ++y)
        for (int x = 0; x < mesh.baseColorTexture.width; ++x) {
            uint8_t* t = mesh.baseColorTexture.pixel(x, y);
            const bool dark = ((x + y) & 1) != 0;
            t[0] = uint8_t(dark ? 20 + 30 * x : 230 - 10 * y);
            t[1] = uint8_t(dark ? 40 + 50 * y : 200);
            t[2] = uint8_t(60 * x + 17 * y);
            t[3] = uint8_t(dark ? 128 : 255);
        }
    gv::validateMesh(mesh);
    gv::MeshBvh bvh(mesh);
    const std::vector<uint32_t> words = bvh.packGpu();
    REQUIRE((words[gv::mesh_layout::GV_MESH_HEADER_FLAGS] & gv::mesh_layout::GV_MESH_FLAG_TEXTURE) != 0u);

    constexpr size_t kPoints = 2048;
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> coordinate(0.0f, 1.0f);
    std::vector<glm::vec4> points(kPoints);
    for (glm::vec4& p : points) p = glm::vec4(coordinate(rng), coordinate(rng), coordinate(rng), 0.0f);
    gv::gl::Buffer gpuMesh({words.size() * 4, gv::gl::BufferMapping::None, false, words.data(), false, "mesh"});
    gv::gl::Buffer in({kPoints * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, points.data(), false, "points"});
    gv::gl::Buffer out({kPoints * sizeof(glm::vec4), gv::gl::BufferMapping::Coherent, true, nullptr, true, "colours"});
    gv::gl::Buffer nearest({kPoints * sizeof(glm::uvec4), gv::gl::BufferMapping::Coherent, true, nullptr, true, "nearest"});
    program.use();
    gpuMesh.bindBase(GL_SHADER_STORAGE_BUFFER, 5);
    in.bindBase(GL_SHADER_STORAGE_BUFFER, 6);
    out.bindBase(GL_SHADER_STORAGE_BUFFER, 7);
    nearest.bindBase(GL_SHADER_STORAGE_BUFFER, 8);
    glDispatchCompute(GLuint(kPoints / 64), 1, 1);
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    gv::gl::Fence fence;
    fence.insert();
    REQUIRE(fence.wait());
    gv::gl::checkGlError("mesh colour probe");

    const glm::vec4* got = out.mappedAs<const glm::vec4>();
    const glm::uvec4* where = nearest.mappedAs<const glm::uvec4>();
    float worst = 0.0f, worstAgainstCpuNearest = 0.0f, spread = 0.0f;
    size_t badTriangle = 0;
    for (size_t i = 0; i < kPoints; ++i) {
        // The colour at the GPU's own nearest point (the same triangle and weights on the CPU):
        // the sampling alone, no tie between equally near faces in the way.
        const uint32_t triangle = where[i].x;
        if (triangle >= mesh.triangles.size()) {
            ++badTriangle;
            continue;
        }
        glm::vec3 b;
        for (int k = 0; k < 3; ++k) std::memcpy(&b[k], &where[i][k + 1], 4);
        const glm::vec4 cpu = gv::meshSurfaceColor(mesh, triangle, b);
        const gv::MeshBvh::Closest c = bvh.closest(glm::vec3(points[i]));
        const glm::vec4 cpuNearest = gv::meshSurfaceColor(mesh, c.triangle, c.barycentric);
        for (int k = 0; k < 4; ++k) {
            worst = std::max(worst, std::abs(got[i][k] - cpu[k]));
            worstAgainstCpuNearest = std::max(worstAgainstCpuNearest, std::abs(got[i][k] - cpuNearest[k]));
            spread = std::max(spread, std::abs(got[i][k] - got[0][k]));
        }
    }
    MESSAGE("textured box: GLSL surface colour vs gv::meshSurfaceColor over " << kPoints << " points: within "
                                                                              << worst * 255.0f << "/255 at the GPU's nearest point, "
                                                                              << worstAgainstCpuNearest * 255.0f
                                                                              << "/255 at the CPU's (colour spread " << spread << ")");
    CHECK(badTriangle == 0);
    CHECK(worst <= 1.0f / 255.0f);
    CHECK(spread > 0.3f);  // the texture and vertex colours actually vary over the points
}
