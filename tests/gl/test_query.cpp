// Spatial queries (gv/query.glsl, Volume::query) on the simple sphere: values against the stored
// voxels read back and interpolated on the CPU, the lazy path (misses ask, coarser answers until
// the data is there), occupancy normals and first hits against the analytic sphere, regions
// against values, and bad batches refused by field.
#include "common/gl_fixture.hpp"
#include "harness.hpp"
#include "sphere.hpp"

#include "gv/error.hpp"
#include "gv/gl/objects.hpp"
#include "gv/volume.hpp"

#include <doctest/doctest.h>

#include <glm/glm.hpp>
#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

namespace {

using gvexample::SphereParams;

gv::VolumeDesc sphereTree(gv::BrickStorage storage) {
    gv::VolumeDesc d;
    d.tree.maxDepth = 8;
    d.tree.brickPoolBytes = size_t(24) << 20;
    d.tree.nodePoolBytes = size_t(2) << 20;
    d.tree.brickStorage = storage;
    d.workerThreads = 2;
    return d;
}

gv::gl::Buffer vec4Buffer(const std::vector<glm::vec4>& data, const char* label) {
    return gv::gl::Buffer({data.size() * sizeof(glm::vec4), gv::gl::BufferMapping::None, false, data.data(), true, label});
}

template <class T> std::vector<T> download(const gv::gl::Buffer& b, size_t count) {
    std::vector<T> out(count);
    b.download(0, count * sizeof(T), out.data());
    return out;
}

// Runs query() rounds until every answer is exact (at most `rounds`); returns the last counts.
gv::QueryCounts converge(gv::Volume& volume, const gv::QueryBatch& batch, int rounds, int* used = nullptr) {
    gv::QueryCounts c;
    int r = 0;
    for (; r < rounds; ++r) {
        c = volume.query(batch);
        if (c.coarser == 0) break;
    }
    if (used) *used = r + 1;
    return c;
}

// Points in a shell around the sphere's surface (and a few well inside and outside).
std::vector<glm::vec4> shellPoints(size_t n, float level, uint32_t seed) {
    const SphereParams sp;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), shell(-0.06f, 0.06f);
    std::vector<glm::vec4> points;
    while (points.size() < n) {
        glm::vec3 d(u(rng), u(rng), u(rng));
        if (glm::dot(d, d) > 1.0f || glm::dot(d, d) < 1e-4f) continue;
        const float r = points.size() % 16 == 0 ? sp.radius * (0.5f + 0.7f * std::abs(u(rng))) : sp.radius + shell(rng);
        points.emplace_back(sp.centre + glm::normalize(d) * r, level);
    }
    return points;
}

// The CPU's own reading of the pools: the node of `level` holding p (integer coordinates, the
// children of a node clamped into it, as gv_descend_int_), and its brick's trilinear value from
// the voxels read back (buffer storage: the same arithmetic as gv_sample_brick's buffer path).
struct CpuReader {
    const gv::Volume& volume;
    std::vector<uint32_t> nodes = volume.readNodes();

    struct Found { uint32_t node = 0, level = 0; glm::vec3 boxMin{0.0f}; float boxSize = 1.0f; bool complete = true; };
    Found find(glm::vec3 p, uint32_t level) const {
        Found f;
        glm::uvec3 coord(0u);
        while (f.level < level) {
            const uint32_t w = nodes[2 * f.node];
            if (w & (gv::layout::GV_NODE_CONSTANT_BIT | gv::layout::GV_NODE_TERMINAL_BIT)) break;
            const uint32_t child = w & gv::layout::GV_NODE_CHILD_MASK;
            if (child == 0) { f.complete = false; break; }
            const float scale = std::ldexp(1.0f, int(f.level + 1));
            const glm::ivec3 first(coord * 2u);
            const glm::ivec3 q = glm::clamp(glm::ivec3(glm::floor(p * scale)), first, first + 1);
            const glm::uvec3 digit(q - first);
            coord = glm::uvec3(q);
            f.node = child * 8 + digit.x + 2 * (digit.y + 2 * digit.z);
            ++f.level;
        }
        f.boxSize = std::ldexp(1.0f, -int(f.level));
        f.boxMin = glm::vec3(coord) * f.boxSize;
        return f;
    }
    glm::vec4 value(glm::vec3 p, uint32_t level) const {
        const Found f = find(p, level);
        const uint32_t w = nodes[2 * f.node], data = nodes[2 * f.node + 1];
        if (w & gv::layout::GV_NODE_CONSTANT_BIT) return gv::unpackUnorm4x8(data);
        if (!(w & gv::layout::GV_NODE_HAS_DATA_BIT)) return glm::vec4(0.0f);
        REQUIRE(data != 0u);  // converged: the node's own brick is there
        const gv::TreeLayout& l = volume.layout();
        const std::vector<uint32_t> brick = volume.readBrick(gv::SlotId{data}, 0);
        const float S = float(l.brickSide);
        const glm::vec3 u = (p - f.boxMin) / f.boxSize * float(l.desc.brickSize) + (float(l.desc.brickBorder) - 0.5f);
        const glm::vec3 c = glm::clamp(u, glm::vec3(0.0f), glm::vec3(S - 1.0f));
        const glm::uvec3 i0 = glm::uvec3(glm::min(glm::floor(c), glm::vec3(S - 2.0f)));
        const glm::vec3 t = c - glm::vec3(i0);
        const auto at = [&](uint32_t x, uint32_t y, uint32_t z) {
            return gv::unpackUnorm4x8(brick[x + l.brickSide * (y + l.brickSide * z)]);
        };
        const glm::vec4 x00 = glm::mix(at(i0.x, i0.y, i0.z), at(i0.x + 1, i0.y, i0.z), t.x);
        const glm::vec4 x10 = glm::mix(at(i0.x, i0.y + 1, i0.z), at(i0.x + 1, i0.y + 1, i0.z), t.x);
        const glm::vec4 x01 = glm::mix(at(i0.x, i0.y, i0.z + 1), at(i0.x + 1, i0.y, i0.z + 1), t.x);
        const glm::vec4 x11 = glm::mix(at(i0.x, i0.y + 1, i0.z + 1), at(i0.x + 1, i0.y + 1, i0.z + 1), t.x);
        return glm::mix(glm::mix(x00, x10, t.y), glm::mix(x01, x11, t.y), t.z);
    }
};

float maxAbs(glm::vec4 a) { return std::max(std::max(std::abs(a.x), std::abs(a.y)), std::max(std::abs(a.z), std::abs(a.w))); }

}  // namespace

TEST_CASE("query: point values ask for what they miss and, converged, equal the stored voxels") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(sphereTree(gv::BrickStorage::Buffer), std::make_shared<gvexample::SphereGpuProducer>());
    const uint32_t level = 4;
    const std::vector<glm::vec4> points = shellPoints(2048, float(level), 7);
    const gv::gl::Buffer in = vec4Buffer(points, "query-in");
    const gv::gl::Buffer out = vec4Buffer(std::vector<glm::vec4>(points.size()), "query-out");
    const gv::gl::Buffer levels({points.size() * 4, gv::gl::BufferMapping::None, false, nullptr, true, "query-levels"});
    gv::QueryBatch batch;
    batch.count = uint32_t(points.size());
    batch.input = in.id();
    batch.answers = out.id();
    batch.levels = levels.id();

    // A fresh cache holds the root only: the first batch answers from it and asks for the rest.
    const gv::QueryCounts first = volume.query(batch);
    MESSAGE("first batch: " << first.exact << " exact, " << first.coarser << " coarser, " << first.round.subdivisions
                            << " subdivisions, " << first.round.loads << " loads");
    CHECK(first.exact + first.coarser == points.size());
    CHECK(first.coarser > 0);
    CHECK(first.round.rounds == 1);
    CHECK(first.round.subdivisions + first.round.loads > 0);
    const std::vector<uint32_t> firstLevels = download<uint32_t>(levels, points.size());
    CHECK(std::count_if(firstLevels.begin(), firstLevels.end(), [&](uint32_t w) {
              return (w & gv::layout::GV_QUERY_EXACT_BIT) == 0 && (w & 0xFFu) < level;
          }) == ptrdiff_t(first.coarser));  // coarser answers come from a coarser level

    int rounds = 0;
    const gv::QueryCounts last = converge(volume, batch, 16, &rounds);
    MESSAGE("converged in " << rounds << " batches: " << last.exact << " exact");
    REQUIRE(last.coarser == 0);
    CHECK(last.exact == points.size());

    const std::vector<glm::vec4> answers = download<glm::vec4>(out, points.size());
    const std::vector<uint32_t> answerLevels = download<uint32_t>(levels, points.size());
    const CpuReader cpu{volume};
    float worst = 0.0f;
    size_t nonZero = 0;
    for (size_t i = 0; i < points.size(); ++i) {
        const glm::vec4 expected = cpu.value(glm::vec3(points[i]), level);
        worst = std::max(worst, maxAbs(answers[i] - expected));
        nonZero += answers[i].a > 0.0f;
        CHECK((answerLevels[i] & gv::layout::GV_QUERY_EXACT_BIT) != 0u);
    }
    MESSAGE("largest difference to the CPU's trilinear read of the stored voxels: " << worst << " (" << nonZero
                                                                                    << " answers not empty)");
    CHECK(worst <= 1e-5f);
    CHECK(nonZero > points.size() / 4);  // the shell straddles the surface: many answers hold matter

    // A second batch of the same points needs nothing: no request, the same answers.
    const gv::QueryCounts again = volume.query(batch);
    CHECK(again.round.requests == 0);
    CHECK(again.round.converged);
    CHECK(download<glm::vec4>(out, points.size()) == answers);
}

TEST_CASE("query: occupancy normals, first hits and regions agree with the analytic sphere") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(sphereTree(gv::BrickStorage::Auto), std::make_shared<gvexample::SphereGpuProducer>());
    const SphereParams sp;
    const uint32_t level = 5;
    const float voxel = std::ldexp(1.0f, -int(level)) / 8.0f;
    // Where the producer's coverage ramp crosses one half at this level (sphereCoverage).
    const float halfCovered = sp.radius + (sp.rampOffset - 0.5f) * voxel;
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<glm::vec3> dirs;
    while (dirs.size() < 512) {
        glm::vec3 d(u(rng), u(rng), u(rng));
        if (glm::dot(d, d) <= 1.0f && glm::dot(d, d) > 1e-3f) dirs.push_back(glm::normalize(d));
    }

    SUBCASE("segments from outside towards the centre hit the surface within a voxel") {
        std::vector<glm::vec4> in;
        for (const glm::vec3& d : dirs) {
            in.emplace_back(sp.centre + 0.49f * d, float(level));
            in.emplace_back(sp.centre, 0.5f);  // threshold: half covered
        }
        // And segments that miss: along a tangent outside the sphere.
        in.emplace_back(0.02f, 0.02f, 0.5f, float(level));
        in.emplace_back(0.02f, 0.98f, 0.5f, 0.5f);
        const gv::gl::Buffer inBuf = vec4Buffer(in, "hit-in");
        const gv::gl::Buffer outBuf = vec4Buffer(std::vector<glm::vec4>(in.size() / 2), "hit-out");
        gv::QueryBatch batch;
        batch.kind = gv::QueryKind::FirstHit;
        batch.count = uint32_t(in.size() / 2);
        batch.input = inBuf.id();
        batch.answers = outBuf.id();
        const gv::QueryCounts c = converge(volume, batch, 20);
        REQUIRE(c.coarser == 0);
        const std::vector<glm::vec4> hits = download<glm::vec4>(outBuf, batch.count);
        float worst = 0.0f;
        for (size_t i = 0; i < dirs.size(); ++i) {
            REQUIRE(hits[i].w >= 0.0f);
            const float expected = 0.49f - halfCovered;  // from the start to the half-covered radius
            worst = std::max(worst, std::abs(hits[i].w - expected));
            CHECK(glm::length(glm::vec3(hits[i]) - (sp.centre + 0.49f * dirs[i] - hits[i].w * dirs[i])) < 1e-4f);
        }
        MESSAGE("first hit: largest distance error " << worst / voxel << " voxels of level " << level);
        CHECK(worst <= 0.25f * voxel);
        CHECK(hits.back().w == -1.0f);  // the tangent misses
    }

    SUBCASE("occupancy at the surface points outwards along the radius") {
        std::vector<glm::vec4> in;
        for (const glm::vec3& d : dirs) in.emplace_back(sp.centre + halfCovered * d, float(level));
        in.emplace_back(sp.centre, float(level));               // deep inside: full
        in.emplace_back(0.02f, 0.02f, 0.02f, float(level));     // outside: empty
        const gv::gl::Buffer inBuf = vec4Buffer(in, "occ-in");
        const gv::gl::Buffer outBuf = vec4Buffer(std::vector<glm::vec4>(in.size()), "occ-out");
        gv::QueryBatch batch;
        batch.kind = gv::QueryKind::Occupancy;
        batch.count = uint32_t(in.size());
        batch.input = inBuf.id();
        batch.answers = outBuf.id();
        REQUIRE(converge(volume, batch, 20).coarser == 0);
        const std::vector<glm::vec4> occ = download<glm::vec4>(outBuf, batch.count);
        double angleSum = 0.0, angleMax = 0.0;
        for (size_t i = 0; i < dirs.size(); ++i) {
            CHECK(occ[i].w > 0.3f);  // half covered, up to the trilinear read of a one-voxel ramp
            CHECK(occ[i].w < 0.7f);
            const double angle = std::acos(std::clamp(double(glm::dot(glm::vec3(occ[i]), dirs[i])), -1.0, 1.0)) * 180.0 / M_PI;
            angleSum += angle;
            angleMax = std::max(angleMax, angle);
        }
        MESSAGE("occupancy normals against the radius: mean " << angleSum / double(dirs.size()) << " deg, max " << angleMax);
        CHECK(angleSum / double(dirs.size()) < 3.0);
        CHECK(angleMax < 10.0);
        CHECK(occ[dirs.size()].w > 0.99f);
        CHECK(occ[dirs.size() + 1].w == 0.0f);
    }

    SUBCASE("a region as wide as a level's voxel reads that level's value") {
        std::vector<glm::vec4> values, regions;
        for (const glm::vec3& d : dirs) {
            values.emplace_back(sp.centre + sp.radius * d, float(level - 1));
            regions.emplace_back(sp.centre + sp.radius * d, 2.0f * voxel);  // the voxel of level - 1
        }
        const gv::gl::Buffer vIn = vec4Buffer(values, "v-in"), rIn = vec4Buffer(regions, "r-in");
        const gv::gl::Buffer vOut = vec4Buffer(std::vector<glm::vec4>(values.size()), "v-out");
        const gv::gl::Buffer rOut = vec4Buffer(std::vector<glm::vec4>(values.size()), "r-out");
        gv::QueryBatch v;
        v.count = uint32_t(values.size());
        v.input = vIn.id();
        v.answers = vOut.id();
        gv::QueryBatch r = v;
        r.kind = gv::QueryKind::Region;
        r.input = rIn.id();
        r.answers = rOut.id();
        REQUIRE(converge(volume, v, 20).coarser == 0);
        REQUIRE(converge(volume, r, 20).coarser == 0);
        const std::vector<glm::vec4> a = download<glm::vec4>(vOut, v.count), b = download<glm::vec4>(rOut, v.count);
        float worst = 0.0f;
        for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, maxAbs(a[i] - b[i]));
        CHECK(worst <= 1e-5f);
    }
}

TEST_CASE("query: inside a frame the batch's requests join the frame's, and bad batches are refused by field") {
    GV_REQUIRE_CONTEXT();
    gv::Volume volume(sphereTree(gv::BrickStorage::Auto), std::make_shared<gvexample::SphereGpuProducer>());
    const std::vector<glm::vec4> points = shellPoints(256, 4.0f, 3);
    const gv::gl::Buffer in = vec4Buffer(points, "in");
    const gv::gl::Buffer out = vec4Buffer(std::vector<glm::vec4>(points.size()), "out");
    gv::QueryBatch batch;
    batch.count = uint32_t(points.size());
    batch.input = in.id();
    batch.answers = out.id();

    volume.beginFrame(gvexample::orbitCamera(30.0f, 20.0f, 3.2f, 1.0f), 1, 1);
    const gv::QueryCounts inFrame = volume.query(batch);
    CHECK(inFrame.round.rounds == 0);  // no round of its own
    CHECK(inFrame.coarser > 0);
    const gv::FrameStats s = volume.endFrame();
    CHECK(s.raysMade);                 // the queries count as the frame's rays
    CHECK(s.requests > 0);             // and their requests are the frame's
    CHECK(s.subdivisions + s.loads > 0);

    const auto refused = [&](gv::QueryBatch b, const char* field) {
        try {
            volume.query(b);
            FAIL("accepted a bad " << field);
        } catch (const gv::Error& e) {
            CHECK_MESSAGE(std::string(e.what()).find(field) != std::string::npos, e.what());
        }
    };
    gv::QueryBatch small = batch;
    small.count = batch.count + 1;
    refused(small, "QueryBatch::input");
    gv::QueryBatch noAnswers = batch;
    noAnswers.answers = 0;
    refused(noAnswers, "QueryBatch::answers");
    gv::QueryBatch segments = batch;
    segments.kind = gv::QueryKind::FirstHit;  // two vec4 a query: the input is half as long as needed
    refused(segments, "QueryBatch::input");
    gv::QueryBatch channel = batch;
    channel.channel = 7;
    refused(channel, "QueryBatch::channel");
    gv::QueryBatch kind = batch;
    kind.kind = gv::QueryKind(9);
    refused(kind, "QueryBatch::kind");
}
