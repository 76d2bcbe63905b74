#include "gv/space_triangles.hpp"

#include "gv/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace gv {

using namespace layout;

void fitToUnitCube(TriangleMesh& mesh, float margin) {
    if (mesh.positions.empty()) return;
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : mesh.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const glm::vec3 extent = hi - lo;
    const float longest = std::max(extent.x, std::max(extent.y, extent.z));
    const float scale = longest > 0.0f ? (1.0f - 2.0f * margin) / longest : 1.0f;
    const glm::vec3 centre = (lo + hi) * 0.5f;
    for (glm::vec3& p : mesh.positions) p = glm::clamp((p - centre) * scale + glm::vec3(0.5f), glm::vec3(0.0f), glm::vec3(1.0f));
}

BrickType triangleBrickType(uint32_t maxTriangles) {
    if (maxTriangles < 1 || maxTriangles > 256)
        throw Error(ErrorCode::BadArgument, "triangleBrickType: maxTriangles " + std::to_string(maxTriangles) + " is outside [1, 256]");
    return {"triangles", 1 + maxTriangles * kTriangleBrickStride,
            "#define GV_TRIANGLE_BRICK_MAX " + std::to_string(maxTriangles) + "u\n#include \"gv/space/bricks/triangles.glsl\"\n"};
}

TriangleBvh::TriangleBvh(const TriangleMesh& mesh, uint32_t width, uint32_t leafSize)
    : mesh_(mesh), width_(width), leafSize_(leafSize) {
    auto bad = [](const std::string& what) { throw Error(ErrorCode::BadArgument, "TriangleBvh: " + what); };
    if (width < 2 || width > 8) bad("width " + std::to_string(width) + " is outside [2, 8] (a tile holds 8 nodes)");
    if (leafSize < 1 || leafSize > 256) bad("leafSize " + std::to_string(leafSize) + " is outside [1, 256]");
    if (mesh.triangles.empty()) bad("the mesh has no triangles");
    if (!mesh.colors.empty() && mesh.colors.size() != mesh.triangles.size())
        bad("the mesh has " + std::to_string(mesh.colors.size()) + " colours for " + std::to_string(mesh.triangles.size()) +
            " triangles; give one per triangle, or none");
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
        const glm::vec3& p = mesh.positions[v];
        for (int i = 0; i < 3; ++i)
            if (!(p[i] >= 0.0f && p[i] <= 1.0f))
                bad("vertex " + std::to_string(v) + " (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " +
                    std::to_string(p.z) + ") is outside the unit cube; call gv::fitToUnitCube(mesh) first");
    }
    centroids_.resize(mesh.triangles.size());
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
        const glm::uvec3& tri = mesh.triangles[t];
        for (int i = 0; i < 3; ++i)
            if (tri[i] >= mesh.positions.size())
                bad("triangle " + std::to_string(t) + " names vertex " + std::to_string(tri[i]) + " of " +
                    std::to_string(mesh.positions.size()));
        centroids_[t] = (mesh.positions[tri.x] + mesh.positions[tri.y] + mesh.positions[tri.z]) / 3.0f;
    }
    order_.resize(mesh.triangles.size());
    for (uint32_t t = 0; t < order_.size(); ++t) order_[t] = t;
    nodes_.emplace_back();
    build(0, 0, uint32_t(order_.size()), 0);
    centroids_.clear();
    centroids_.shrink_to_fit();
}

uint32_t TriangleBvh::build(uint32_t index, uint32_t first, uint32_t count, uint32_t level) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (uint32_t i = first; i < first + count; ++i) {
        const glm::uvec3& tri = mesh_.triangles[order_[i]];
        for (int k = 0; k < 3; ++k) {
            lo = glm::min(lo, mesh_.positions[tri[k]]);
            hi = glm::max(hi, mesh_.positions[tri[k]]);
        }
    }
    nodes_[index].boxMin = lo;
    nodes_[index].boxMax = hi;
    nodes_[index].level = level;
    nodes_[index].first = first;
    nodes_[index].count = count;
    depth_ = std::max(depth_, level);
    if (count <= leafSize_) {
        ++leafCount_;
        return index;
    }
    // Up to `width` clusters: split the largest one that is not a leaf yet at the median of its
    // centroids along their longest extent.
    struct Range { uint32_t first, count; };
    std::vector<Range> clusters{{first, count}};
    while (clusters.size() < width_) {
        size_t pick = clusters.size();
        for (size_t c = 0; c < clusters.size(); ++c)
            if (clusters[c].count > leafSize_ && (pick == clusters.size() || clusters[c].count > clusters[pick].count)) pick = c;
        if (pick == clusters.size()) break;
        const Range r = clusters[pick];
        glm::vec3 clo(INFINITY), chi(-INFINITY);
        for (uint32_t i = r.first; i < r.first + r.count; ++i) {
            clo = glm::min(clo, centroids_[order_[i]]);
            chi = glm::max(chi, centroids_[order_[i]]);
        }
        const glm::vec3 e = chi - clo;
        const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
        const uint32_t half = r.count / 2;
        auto begin = order_.begin() + r.first;
        std::nth_element(begin, begin + half, begin + r.count,
                         [&](uint32_t a, uint32_t b) { return centroids_[a][axis] < centroids_[b][axis]; });
        clusters[pick] = {r.first, half};
        clusters.push_back({r.first + half, r.count - half});
    }
    const uint32_t childFirst = uint32_t(nodes_.size());
    nodes_.resize(nodes_.size() + clusters.size());
    nodes_[index].childFirst = childFirst;
    nodes_[index].childCount = uint32_t(clusters.size());
    for (size_t c = 0; c < clusters.size(); ++c) build(childFirst + uint32_t(c), clusters[c].first, clusters[c].count, level + 1);
    return index;
}

SpaceChild TriangleBvhProducer::child(uint32_t index) const {
    const TriangleBvh::Node& n = bvh_->nodes()[index];
    SpaceChild c;
    c.key = index;
    c.boxMin = n.boxMin;
    c.boxMax = n.boxMax;
    if (n.leaf()) c.answer = GV_ANSWER_DATA | GV_ANSWER_TERMINAL_FLAG | (0u << GV_SPACE_ANSWER_TYPE_SHIFT);
    else if (aggregateSide_) c.answer = GV_ANSWER_DATA | (1u << GV_SPACE_ANSWER_TYPE_SHIFT);
    else c.answer = GV_ANSWER_DATA | GV_SPACE_ANSWER_NO_BRICK;
    return c;
}

SpaceChild TriangleBvhProducer::root() const { return child(0); }

void TriangleBvhProducer::produceChildren(const SpaceNodeInfo& parent, SpaceChild* children) const {
    const TriangleBvh::Node& n = bvh_->nodes()[size_t(parent.key)];
    for (uint32_t c = 0; c < n.childCount; ++c) children[c] = child(n.childFirst + c);
}

void TriangleBvhProducer::produceBrick(const SpaceNodeInfo& node, uint32_t type, uint32_t* words) const {
    const TriangleBvh::Node& n = bvh_->nodes()[size_t(node.key)];
    const uint32_t needed = type == 1 ? aggregateSide_ * aggregateSide_ * aggregateSide_ : 1 + n.count * kTriangleBrickStride;
    if ((type == 1 && aggregateSide_ == 0) || needed > node.brickWords)
        throw Error(ErrorCode::BadArgument,
                    "brick type " + std::to_string(type) + " holds " + std::to_string(node.brickWords) + " words, this " +
                        (type == 1 ? "aggregate" : "leaf") + " needs " + std::to_string(needed) +
                        "; make the space with triangleSpaceDesc of the same BVH and the same aggregateSide");
    if (type == 1) {
        produceAggregate(n, words);
        return;
    }
    const TriangleMesh& mesh = bvh_->mesh();
    words[0] = n.count;
    for (uint32_t i = 0; i < n.count; ++i) {
        const uint32_t t = bvh_->order()[n.first + i];
        uint32_t* w = words + 1 + i * kTriangleBrickStride;
        for (int k = 0; k < 3; ++k) std::memcpy(&w[3 * k], &mesh.positions[mesh.triangles[t][k]], 12);
        w[9] = mesh.colors.empty() ? 0xFFFFFFFFu : mesh.colors[t];
        w[10] = t;
    }
}

// The voxels of the node's box its triangles pass through: each triangle is sampled on a
// barycentric grid fine enough for the voxels (at least its corners, edge midpoints and
// centroid), and a voxel any sample falls in is opaque, in the mean colour of its samples.
void TriangleBvhProducer::produceAggregate(const TriangleBvh::Node& node, uint32_t* words) const {
    const uint32_t side = aggregateSide_;
    const glm::vec3 lo = node.boxMin, extent = glm::max(node.boxMax - node.boxMin, glm::vec3(1e-30f));
    const glm::vec3 cells = glm::vec3(float(side)) / extent;  // voxels per unit length, per axis
    // The sampling step: the smallest voxel side among the box's axes that are not flat (a
    // subtree of a floor is flat on one axis: one voxel holds all of that axis).
    const float longestSide = std::max(extent.x, std::max(extent.y, extent.z));
    float voxel = longestSide / float(side);
    for (int i = 0; i < 3; ++i)
        if (extent[i] > 1e-4f * longestSide) voxel = std::min(voxel, extent[i] / float(side));
    std::vector<glm::vec4> sum(size_t(side) * side * side, glm::vec4(0.0f));
    const TriangleMesh& mesh = bvh_->mesh();
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
        const uint32_t t = bvh_->order()[i];
        const glm::vec3 a = mesh.positions[mesh.triangles[t].x], b = mesh.positions[mesh.triangles[t].y],
                        c = mesh.positions[mesh.triangles[t].z];
        const float longest = std::max(glm::length(b - a), std::max(glm::length(c - b), glm::length(a - c)));
        // Two samples a voxel along the longest edge, at most 4 per voxel of the brick's side.
        const float wanted = std::ceil(2.0f * longest / std::max(voxel, 1e-30f));
        const uint32_t steps = uint32_t(std::clamp(wanted, 2.0f, float(4 * side)));
        const uint32_t rgba = mesh.colors.empty() ? 0xFFFFFFFFu : mesh.colors[t];
        const glm::vec4 color(float(rgba & 0xFFu), float((rgba >> 8) & 0xFFu), float((rgba >> 16) & 0xFFu), 1.0f);
        for (uint32_t u = 0; u <= steps; ++u)
            for (uint32_t v = 0; u + v <= steps; ++v) {
                const glm::vec3 p = a + (b - a) * (float(u) / float(steps)) + (c - a) * (float(v) / float(steps));
                const glm::uvec3 cell = glm::uvec3(glm::clamp(glm::ivec3((p - lo) * cells), glm::ivec3(0), glm::ivec3(int(side) - 1)));
                sum[cell.x + side * (cell.y + side * cell.z)] += color;
            }
    }
    for (size_t v = 0; v < sum.size(); ++v) {
        if (sum[v].w == 0.0f) {
            words[v] = 0u;  // transparent
            continue;
        }
        const glm::uvec3 rgb = glm::uvec3(glm::vec3(sum[v]) / sum[v].w + 0.5f);
        words[v] = rgb.r | (rgb.g << 8) | (rgb.b << 16) | 0xFF000000u;
    }
}

SpaceDesc triangleSpaceDesc(const TriangleBvh& bvh, uint32_t tileCount, uint32_t brickCount, uint32_t aggregateSide) {
    SpaceDesc d;
    d.nodeType = SpaceNodeType::Bvh;
    d.branching = 2;
    d.maxDepth = std::min(bvh.depth() + 1, 40u);
    if (bvh.depth() + 1 > 40)
        throw Error(ErrorCode::BadArgument, "triangleSpaceDesc: the BVH is " + std::to_string(bvh.depth()) +
                                                " levels deep, more than a Space's 40; raise its width or leafSize");
    d.tileCount = tileCount ? tileCount : bvh.interiorCount() + 2;
    d.brickCount = brickCount ? brickCount : bvh.leafCount() + 2;
    d.brickWords = 1 + bvh.leafSize() * kTriangleBrickStride;
    d.lodResolution = 1.0f;
    d.brickTypes = {triangleBrickType(bvh.leafSize())};
    if (aggregateSide) {
        d.brickTypes.push_back(voxelBrickType(aggregateSide));
        d.brickWords = std::max(d.brickWords, aggregateSide * aggregateSide * aggregateSide);
        d.lodResolution = float(aggregateSide);  // an aggregate stands for its subtree once its voxels fit the cone
        if (!brickCount) d.brickCount = bvh.leafCount() + bvh.interiorCount() + 2;
    }
    return d;
}

} // namespace gv
