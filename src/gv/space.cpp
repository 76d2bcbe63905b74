#include "gv/space.hpp"

#include "gv/clock.hpp"
#include "gv/error.hpp"
#include "gv/gpu_pools.hpp"
#include "gv/layout.hpp"
#include "gv/log.hpp"
#include "gv/node_words.hpp"
#include "gv/space_frame.hpp"

namespace gv::layout {
#include "gv/space/node_answer.glsl"
}

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace gv {

using namespace layout;

namespace {

// A GLSL double literal that reads back as exactly `v` (17 significant digits).
std::string exactDoubleLiteral(double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17gLF", v);
    return text;
}

bool isIdentifier(const std::string& s) {
    if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
    return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

void encodeJob(uint32_t* w, uint32_t node, uint32_t slot, uint32_t level, const glm::dvec3& boxMin, double size) {
    w[GV_JOB_NODE] = node;
    w[GV_JOB_SLOT] = slot;
    w[GV_JOB_LEVEL] = level;
    w[GV_JOB_EXTRA] = 0;
    for (int i = 0; i < 3; ++i) {
        const float f = float(boxMin[i]);
        std::memcpy(&w[GV_JOB_BOX_MIN + i], &f, 4);
    }
    const float s = float(size);
    std::memcpy(&w[GV_JOB_BOX_SIZE], &s, 4);
}

void checkDesc(const SpaceDesc& d) {
    auto bad = [](const std::string& what) { throw Error(ErrorCode::BadArgument, "SpaceDesc: " + what); };
    if (d.branching < 2 || d.branching > 8) bad("branching " + std::to_string(d.branching) + " is outside [2, 8]");
    if (d.maxDepth < 1 || d.maxDepth > 40)
        bad("maxDepth " + std::to_string(d.maxDepth) + " is outside [1, 40] (double coordinates end near level 40 of an octree)");
    if (d.nodeType == SpaceNodeType::Bvh && d.branching != 2)
        bad("nodeType Bvh with branching " + std::to_string(d.branching) +
            ": a BVH tile holds the up to 8 children of one node; set branching to 2");
    if (d.tileCount < 2) bad("tileCount must be at least 2 (tile 0 is the null tile)");
    if (d.brickCount < 2) bad("brickCount must be at least 2 (slot 0 is the null slot)");
    if (uint64_t(d.tileCount) * d.branching * d.branching * d.branching > kMaxNodeCount)
        bad("tileCount * branching^3 exceeds 2^29 nodes; lower tileCount");
    if (d.brickWords == 0) bad("brickWords must be at least 1");
    if (uint64_t(d.brickCount) * d.brickWords > (uint64_t(1) << 32) / 4)
        bad("brickCount * brickWords exceeds 2^30 words; lower brickCount or brickWords");
    if (!(d.lodResolution > 0.0f)) bad("lodResolution must be positive");
    if (d.brickTypes.empty() || d.brickTypes.size() > GV_SPACE_MAX_BRICK_TYPES)
        bad("brickTypes has " + std::to_string(d.brickTypes.size()) + " types; give 1 to " +
            std::to_string(GV_SPACE_MAX_BRICK_TYPES));
    for (size_t i = 0; i < d.brickTypes.size(); ++i) {
        const BrickType& t = d.brickTypes[i];
        const std::string which = "brickTypes[" + std::to_string(i) + "] (\"" + t.name + "\")";
        if (!isIdentifier(t.name)) bad(which + ": the name must be a GLSL identifier (letters, digits, '_')");
        if (t.words == 0 || t.words > d.brickWords)
            bad(which + ": words = " + std::to_string(t.words) + " must be in [1, brickWords = " + std::to_string(d.brickWords) +
                "]; raise SpaceDesc::brickWords");
        for (size_t j = 0; j < i; ++j)
            if (d.brickTypes[j].name == t.name) bad(which + ": the name is also brickTypes[" + std::to_string(j) + "]'s");
    }
}

} // namespace

BrickType voxelBrickType(uint32_t side) {
    if (side < 1 || side > 64) throw Error(ErrorCode::BadArgument, "voxelBrickType: side " + std::to_string(side) + " is outside [1, 64]");
    return {"voxels", side * side * side,
            "#define GV_VOXEL_BRICK_SIDE " + std::to_string(side) + "u\n#include \"gv/space/bricks/voxels.glsl\"\n"};
}

BrickType fogBrickType(uint32_t side) {
    if (side < 1 || side > 64) throw Error(ErrorCode::BadArgument, "fogBrickType: side " + std::to_string(side) + " is outside [1, 64]");
    return {"fog", side * side * side, "#define GV_FOG_BRICK_SIDE " + std::to_string(side) + "u\n#include \"gv/space/bricks/fog.glsl\"\n"};
}

BrickType sphereBrickType(uint32_t maxSpheres) {
    if (maxSpheres < 1 || maxSpheres > 1024)
        throw Error(ErrorCode::BadArgument, "sphereBrickType: maxSpheres " + std::to_string(maxSpheres) + " is outside [1, 1024]");
    return {"spheres", 1 + maxSpheres * kSphereBrickStride,
            "#define GV_SPHERE_BRICK_MAX " + std::to_string(maxSpheres) + "u\n#include \"gv/space/bricks/spheres.glsl\"\n"};
}

SpaceTarget::SpaceTarget(int width, int height)
    : color({GL_TEXTURE_2D, GL_RGBA8, width, height, 1, 1, GL_NEAREST, "gv-space-color"}),
      hit({GL_TEXTURE_2D, GL_RGBA32F, width, height, 1, 1, GL_NEAREST, "gv-space-hit"}) {}

uint32_t Space::dataWord(SlotId slot, uint32_t type) { return (slot.index & GV_SPACE_SLOT_MASK) | (type << GV_SPACE_TYPE_SHIFT); }

Space::Space(const SpaceDesc& desc, std::shared_ptr<const SpaceGpuProducer> producer, const gl::ShaderAssembler* assembler)
    : desc_(desc), producer_(std::move(producer)), assembler_(assembler ? *assembler : gl::ShaderAssembler()),
      programs_(assembler_) {
    init();
}

Space::Space(const SpaceDesc& desc, std::shared_ptr<const SpaceCpuProducer> producer, const gl::ShaderAssembler* assembler)
    : desc_(desc), cpuProducer_(std::move(producer)), assembler_(assembler ? *assembler : gl::ShaderAssembler()),
      programs_(assembler_) {
    if (!cpuProducer_) throw Error(ErrorCode::BadArgument, "Space: the SpaceCpuProducer is null");
    init();
}

void Space::init() {
    checkDesc(desc_);
    if (desc_.nodeType == SpaceNodeType::Bvh && !cpuProducer_)
        throw Error(ErrorCode::BadArgument,
                    "SpaceDesc: nodeType Bvh needs a SpaceCpuProducer (node boxes come from the producer); "
                    "construct the Space with one");
    nodesPerTile_ = desc_.branching * desc_.branching * desc_.branching;
    CacheDesc cd;
    cd.branching = desc_.branching;
    cd.tileCapacity = desc_.tileCount;
    cd.slotCapacity = desc_.brickCount;
    cd.maxLoadsPerFrame = desc_.maxLoadsPerFrame;
    cd.maxSubdivisionsPerFrame = desc_.maxSubdivisionsPerFrame;
    cd.policy = desc_.policy;
    cache_ = std::make_unique<CacheManager>(cd);

    PoolSizes sizes;
    sizes.tileCount = desc_.tileCount;
    sizes.nodesPerTile = nodesPerTile_;
    sizes.brickCount = desc_.brickCount;
    sizes.brickPoolWords = uint64_t(desc_.brickCount) * desc_.brickWords;
    sizes.requestCapacity = desc_.requestCapacity;
    sizes.frameBlockBytes = sizeof(SpaceFrameUniforms);
    sizes.owner = "Space";
    sizes.fixNodes = "lower SpaceDesc::tileCount";
    sizes.fixBricks = "lower SpaceDesc::brickCount or brickWords";
    pools_ = std::make_unique<GpuPools>(sizes, false);
    tileBox_.assign(desc_.tileCount, glm::dvec4(0.0));

    // The brick types' marchers and the dispatch over them: gv/space/brick_types.glsl.
    std::string types = "// Written by gv::Space from SpaceDesc::brickTypes.\n";
    for (const BrickType& t : desc_.brickTypes) types += "// brick type \"" + t.name + "\"\n" + t.glsl + "\n";
    types += "bool gv_space_march_brick(uint type, GvBrickRay ray, uint base, inout GvSpaceHit hit) {\n";
    for (size_t i = 0; i < desc_.brickTypes.size(); ++i)
        types += "    if (type == " + std::to_string(i) + "u) return gv_brick_march_" + desc_.brickTypes[i].name + "(ray, base, hit);\n";
    types += "    return false;\n}\n";
    assembler_.addVirtualFile("gv/space/brick_types.glsl", types, "the space's brick types (SpaceDesc::brickTypes)");
    if (producer_)
        assembler_.addVirtualFile("gv/space/producer.glsl", producer_->glsl(), "the space producer " + producer_->name());
    const bool bvh = desc_.nodeType == SpaceNodeType::Bvh;
    assembler_.addVirtualFile("gv/space/node_type.glsl",
                              bvh ? "#include \"gv/space/bvh.glsl\"\n" : "#include \"gv/space/tree.glsl\"\n",
                              "the space's node type (SpaceDesc::nodeType)");
    const size_t nodeCount = size_t(desc_.tileCount) * nodesPerTile_;
    if (cpuProducer_) {
        nodeKey_.assign(nodeCount, 0u);
        nodeBrickType_.assign(nodeCount, 0u);
    }
    if (bvh) {
        boxesCpu_.assign(nodeCount * GV_SPACE_BOX_VEC4S, glm::vec4(0.0f));
        boxes_ = gl::Buffer({boxesCpu_.size() * sizeof(glm::vec4), gl::BufferMapping::None, false, nullptr, true, "gv-space-boxes"});
        for (size_t n = 0; n < nodeCount; ++n) setEmptyNodeBox(uint32_t(n));
        boxes_.upload(0, boxesCpu_.size() * sizeof(glm::vec4), boxesCpu_.data());
    }

    const gl::Defines defines = glslDefines();
    renderProgram_ = &programs_.compute("gv/space/render.comp", defines);
    opsProgram_ = &programs_.compute("gv/space/ops.comp", defines);
    if (producer_) produceProgram_ = &programs_.compute("gv/space/produce.comp", defines);
    glCreateQueries(GL_TIME_ELAPSED, 1, &timerQuery_);

    // The root: a data-less interior node the first frame asks to subdivide (a GPU producer's),
    // what the caller writes (a pinned structure), or what a CPU producer says it is.
    if (!cpuProducer_) {
        writeNode(kRootNode, 0u, 0u);
        return;
    }
    const SpaceChild root = cpuProducer_->root();
    try {
        checkChildren({root});
    } catch (const Error& e) {
        throw Error(ErrorCode::BadArgument, "Space: the root of the CPU producer \"" + cpuProducer_->name() + "\": " + e.what());
    }
    uint32_t childWord = 0, dataWord = 0;
    gv_space_node_words_for_answer(root.answer, 0u, desc_.maxDepth, childWord, dataWord);
    nodeKey_[kRootNode.index] = root.key;
    nodeBrickType_[kRootNode.index] = uint8_t(dataWord >> GV_SPACE_TYPE_SHIFT);
    writeNode(kRootNode, childWord, dataWord);
    if (bvh) {
        for (int i = 0; i < 3; ++i)
            if (!(root.boxMin[i] >= 0.0f && root.boxMax[i] <= 1.0f && root.boxMin[i] <= root.boxMax[i]))
                throw Error(ErrorCode::BadArgument, "Space: the root box of the CPU producer " + cpuProducer_->name() +
                                                        " is not inside the unit cube; scale the data into [0, 1]^3");
        setNodeBox(kRootNode.index, root.boxMin, root.boxMax);
        boxes_.upload(0, GV_SPACE_BOX_VEC4S * sizeof(glm::vec4), &boxesCpu_[0]);
    }
}

void Space::setNodeBox(uint32_t node, const glm::vec3& lo, const glm::vec3& hi) {
    boxesCpu_[size_t(node) * GV_SPACE_BOX_VEC4S] = glm::vec4(lo, 0.0f);
    boxesCpu_[size_t(node) * GV_SPACE_BOX_VEC4S + 1] = glm::vec4(hi, 0.0f);
}

// A box no ray enters (GV_SPACE_BOX_EMPTY in the first vec4's w): no min/max pair can say so to
// a slab test, which swaps an inverted pair back into a real box.
void Space::setEmptyNodeBox(uint32_t node) {
    boxesCpu_[size_t(node) * GV_SPACE_BOX_VEC4S] = glm::vec4(0.0f, 0.0f, 0.0f, float(GV_SPACE_BOX_EMPTY));
    boxesCpu_[size_t(node) * GV_SPACE_BOX_VEC4S + 1] = glm::vec4(0.0f);
}

SpaceNodeInfo Space::nodeInfo(NodeId node, uint32_t level) const {
    SpaceNodeInfo info;
    info.node = node;
    info.level = level;
    info.key = nodeKey_[node.index];
    if (desc_.nodeType == SpaceNodeType::Bvh) {
        info.boxMin = glm::dvec3(boxesCpu_[size_t(node.index) * GV_SPACE_BOX_VEC4S]);
        info.boxMax = glm::dvec3(boxesCpu_[size_t(node.index) * GV_SPACE_BOX_VEC4S + 1]);
    } else {
        const glm::dvec4 box = nodeBox(node);
        info.boxMin = glm::dvec3(box);
        info.boxMax = glm::dvec3(box) + box.w;
    }
    return info;
}

Space::~Space() {
    if (timerQuery_) glDeleteQueries(1, &timerQuery_);
}

gl::Defines Space::glslDefines() const {
    return {{"GV_SPACE_BRANCHING", std::to_string(desc_.branching) + "u"},
            {"GV_SPACE_NODES_PER_TILE", std::to_string(nodesPerTile_) + "u"},
            {"GV_SPACE_TILE_COUNT", std::to_string(desc_.tileCount) + "u"},
            {"GV_SPACE_BRICK_COUNT", std::to_string(desc_.brickCount) + "u"},
            {"GV_SPACE_BRICK_WORDS", std::to_string(desc_.brickWords) + "u"},
            {"GV_SPACE_CHILD_SCALE", exactDoubleLiteral(1.0 / double(desc_.branching))}};
}

void Space::writeNode(NodeId node, uint32_t childWord, uint32_t dataWord) {
    if (node.index >= desc_.tileCount * nodesPerTile_)
        throw Error(ErrorCode::BadArgument, "Space::writeNode: node " + std::to_string(node.index) + " is outside the node pool");
    const uint32_t words[2] = {childWord, dataWord};
    pools_->nodes().upload(size_t(node.index) * GV_NODE_WORDS * 4, sizeof words, words);
}

void Space::writeBrick(SlotId slot, const std::vector<uint32_t>& words) {
    if (slot.index == 0 || slot.index >= desc_.brickCount || words.size() > desc_.brickWords)
        throw Error(ErrorCode::BadArgument, "Space::writeBrick: slot " + std::to_string(slot.index) + " with " +
                                                std::to_string(words.size()) + " words does not fit the brick pool (" +
                                                std::to_string(desc_.brickCount) + " slots of " +
                                                std::to_string(desc_.brickWords) + " words)");
    pools_->bricks().upload(size_t(slot.index) * desc_.brickWords * 4, words.size() * 4, words.data());
}

std::vector<uint32_t> Space::readBrick(SlotId slot) const {
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<uint32_t> words(desc_.brickWords);
    pools_->bricks().download(size_t(slot.index) * desc_.brickWords * 4, words.size() * 4, words.data());
    return words;
}

std::vector<uint32_t> Space::readNodes() const { return pools_->readNodes(); }

glm::dvec4 Space::nodeBox(NodeId node) const {
    const uint32_t tile = node.index / nodesPerTile_, c = node.index % nodesPerTile_, n = desc_.branching;
    if (tile == 0) return glm::dvec4(0.0, 0.0, 0.0, 1.0);
    const glm::dvec4 t = tileBox_[tile];
    return glm::dvec4(glm::dvec3(t) + glm::dvec3(c % n, (c / n) % n, c / (n * n)) * t.w, t.w);
}

// The anchor: the deepest node, by the cache's own mirror of the tree (links to pinned tiles
// included), that holds the eye's nearest point in the space (the eye itself when it is
// inside), and the chain of its ancestors. A descent starts at the deepest node of the chain
// that holds its point: a view 20 levels deep then descends a few levels per step, not 20.
void Space::chooseAnchor(const glm::dvec3& eye, bool enabled, uint32_t maxDepth) {
    chainNode_.assign(1, kRootNode.index | (7u << GV_SPACE_CHAIN_FAR_SHIFT));
    chainBox_.assign(1, glm::dvec4(0.0, 0.0, 0.0, 1.0));
    if (!enabled) return;
    const glm::dvec3 q = glm::clamp(eye, glm::dvec3(0.0), glm::dvec3(1.0));
    uint32_t node = kRootNode.index, level = 0;
    glm::dvec3 boxMin(0.0);
    double side = 1.0;
    const uint32_t n = desc_.branching;
    const double childScale = 1.0 / double(n);  // GV_SPACE_CHILD_SCALE: the same double
    uint32_t far = 7u;  // the box's far faces that are the cube's (x, y, z bits)
    while (level < std::min(maxDepth, GV_SPACE_CHAIN_LEVELS - 1)) {
        const TileId child = cache_->childTile(NodeId{node});
        if (child == kNoTile) break;
        // The descent's operations (gv/space/tree.glsl gv_space_child_box): a product with one
        // exact constant and a sum, no division, which round alike on the GPU.
        side *= childScale;
        glm::uvec3 c;
        for (int i = 0; i < 3; ++i) {
            c[i] = uint32_t(std::clamp(std::floor((q[i] - boxMin[i]) / side), 0.0, double(n - 1)));
            boxMin[i] = boxMin[i] + double(c[i]) * side;
        }
        node = child.index * nodesPerTile_ + c.x + n * (c.y + n * c.z);
        ++level;
        for (int i = 0; i < 3; ++i)
            if (c[i] != n - 1) far &= ~(1u << i);
        chainNode_.push_back(node | (far << GV_SPACE_CHAIN_FAR_SHIFT));
        chainBox_.push_back(glm::dvec4(boxMin, side));
    }
}

void Space::render(const SpaceCamera& camera, SpaceTarget& target, const SpaceRenderOptions& options, SpaceFrameStats& stats) {
    const uint32_t maxDepth = options.maxDepth ? std::min(options.maxDepth, desc_.maxDepth) : desc_.maxDepth;
    ++frame_;
    SpaceFrameUniforms u{};
    const glm::dvec3 forward = glm::normalize(camera.target - camera.eye);
    const glm::dvec3 right = glm::normalize(glm::cross(forward, camera.up));
    const glm::dvec3 up = glm::cross(right, forward);
    const double tanY = std::tan(glm::radians(camera.fovYDegrees) * 0.5);
    const double aspect = double(target.width()) / double(target.height());
    u.eye = glm::dvec4(camera.eye, 1.0);
    chooseAnchor(camera.eye, options.useAnchor && desc_.nodeType == SpaceNodeType::Tree, maxDepth);
    for (size_t l = 0; l < chainNode_.size(); ++l) {
        u.chainNode[l / 4][l % 4] = chainNode_[l];
        u.chainBox[l] = chainBox_[l];
    }
    u.right = glm::vec4(glm::vec3(right), float(tanY * aspect));
    u.up = glm::vec4(glm::vec3(up), float(tanY));
    u.forward = glm::vec4(glm::vec3(forward), float(2.0 * tanY / double(target.height())));
    u.viewport = glm::vec4(float(target.width()), float(target.height()), 1.0f / float(target.width()),
                           1.0f / float(target.height()));
    u.light = glm::vec4(glm::normalize(options.lightDirection), options.ambient);
    u.frame = frame_;
    u.maxDepth = maxDepth;
    u.requestCapacity = desc_.requestCapacity;
    u.flags = options.freezeCache ? GV_FRAME_FLAG_NO_FEEDBACK : 0u;
    u.anchorLevel = uint32_t(chainNode_.size() - 1);
    u.lodBias = options.lodBias;
    u.lodResolution = desc_.lodResolution;
    stats.anchorLevel = u.anchorLevel;

    if (fence_.pending() && !fence_.wait(30'000'000'000ull))
        throw Error(ErrorCode::GlError, "Space: the previous frame did not finish within 30 s (driver hang?)");
    std::memcpy(pools_->frameBlockBytes(), &u, sizeof u);
    uint32_t header[GV_REQUEST_HEADER_WORDS] = {};
    header[1] = desc_.requestCapacity;
    pools_->requests().upload(0, sizeof header, header);
    pools_->bind();
    if (boxes_.id()) boxes_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_SPACE_BOXES);
    target.color.bindImage(GV_SPACE_IMAGE_COLOR, GL_WRITE_ONLY);
    target.hit.bindImage(GV_SPACE_IMAGE_HIT, GL_WRITE_ONLY);
    renderProgram_->use();
    const double renderStart = nowMs();
    glBeginQuery(GL_TIME_ELAPSED, timerQuery_);
    glDispatchCompute(GLuint((target.width() + 7) / 8), GLuint((target.height() + 7) / 8), 1);
    glEndQuery(GL_TIME_ELAPSED);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                    GL_BUFFER_UPDATE_BARRIER_BIT);
    pools_->copyFeedbackForCpu(cache_->tileEnd(), cache_->slotEnd());
    fence_.insert();
    if (!fence_.wait(30'000'000'000ull))
        throw Error(ErrorCode::GlError, "Space: the render pass did not finish within 30 s (driver hang?)");
    stats.renderMs = nowMs() - renderStart;
    gl::checkGlError("Space render pass");
    GLuint64 ns = 0;
    glGetQueryObjectui64v(timerQuery_, GL_QUERY_RESULT, &ns);
    stats.renderGpuMs = double(ns) * 1e-6;
    stats.frame = frame_;
    stats.nodeVisits = pools_->requestsCpu()[GV_SPACE_FEEDBACK_VISITS_WORD];
    ++stats.rounds;
}

bool Space::feedbackRound(const SpaceRenderOptions& options, SpaceFrameStats& stats) {
    const uint32_t* req = pools_->requestsCpu();
    const uint32_t count = req[0];
    stats.raysTruncated = req[GV_REQUEST_TRUNCATED_WORD];
    if (options.freezeCache || (count == 0 && stats.raysTruncated == 0)) {
        stats.converged = count == 0 && stats.raysTruncated == 0;
        return false;
    }
    const uint32_t kept = std::min(count, desc_.requestCapacity);
    requestScratch_.resize(kept);
    for (uint32_t i = 0; i < kept; ++i) {
        const uint32_t w0 = req[GV_REQUEST_HEADER_WORDS + i * GV_REQUEST_ENTRY_WORDS];
        float distance;
        std::memcpy(&distance, &req[GV_REQUEST_HEADER_WORDS + i * GV_REQUEST_ENTRY_WORDS + 1], 4);
        requestScratch_[i] = {NodeId{w0 & GV_REQUEST_NODE_MASK}, RequestKind(w0 >> GV_REQUEST_KIND_SHIFT), distance};
    }
    const uint32_t* usage = pools_->usageCpu();
    const FrameInput input{frame_, requestScratch_.data(), requestScratch_.size(), count - kept, usage, usage + desc_.tileCount};
    const Plan& plan = cache_->plan(input);
    const CacheStats& cs = cache_->stats();
    stats.requests += cs.requests;
    stats.subdivisions += cs.subdivisions;
    stats.loads += cs.loads;
    stats.starved += cs.starved;
    if (cpuProducer_) {
        produceOnCpu(plan);
        return cs.served > 0;
    }
    if (!producer_) return false;  // a structure the caller built: nothing to produce
    produce(plan);
    return cs.served > 0;
}

// The job list of the next pass (node ops or producer jobs), grown as needed, bound with the
// pools.
void Space::bindJobs(const void* data, size_t bytes) {
    if (jobs_.size() < bytes)
        jobs_ = gl::Buffer({std::max(bytes, size_t(64) << 10), gl::BufferMapping::None, false, nullptr, true, "gv-space-jobs"});
    jobs_.upload(0, bytes, data);
    pools_->bind();
    jobs_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_JOBS);
}

void Space::runOps(const std::vector<Op>& ops) {
    if (ops.empty()) return;
    bindJobs(ops.data(), ops.size() * sizeof(Op));
    opsProgram_->use();
    glUniform1ui(opsProgram_->uniform("u_op_count"), uint32_t(ops.size()));
    glDispatchCompute(GLuint((ops.size() + 63) / 64), 1, 1);
    // Node words written by CPU producers next (glBufferSubData) land after these.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

// Carries a plan out on the GPU: unlinks, the new tiles' node words, the bricks, then the links
// to the new tiles (after their words, so no ray follows a link into a tile not yet written).
void Space::produce(const Plan& plan) {
    std::vector<Op> ops;
    for (NodeId n : plan.unlinkChild) ops.push_back({n.index, GV_OP_SET_CHILD, 0u, 0u});
    for (NodeId n : plan.unlinkBrick) ops.push_back({n.index, GV_OP_SET_BRICK, 0u, 0u});
    runOps(ops);

    auto dispatch = [&](uint32_t mode, const std::vector<uint32_t>& words, uint32_t invocations) {
        const uint32_t count = uint32_t(words.size() / GV_JOB_WORDS);
        if (count == 0) return;
        bindJobs(words.data(), words.size() * 4);
        produceProgram_->use();
        producer_->setUniforms(*produceProgram_);
        glUniform1ui(produceProgram_->uniform("u_mode"), mode);
        glUniform1ui(produceProgram_->uniform("u_count"), count);
        glUniform1ui(produceProgram_->uniform("u_max_depth"), desc_.maxDepth);
        glDispatchCompute((invocations + 63) / 64, 1, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    };

    std::vector<uint32_t> words(plan.subdivisions.size() * GV_JOB_WORDS);
    std::vector<Op> links;
    for (size_t i = 0; i < plan.subdivisions.size(); ++i) {
        const Subdivision& s = plan.subdivisions[i];
        const glm::dvec4 parent = nodeBox(s.parent);
        tileBox_[s.tile.index] = glm::dvec4(glm::dvec3(parent), parent.w / desc_.branching);
        encodeJob(&words[i * GV_JOB_WORDS], s.tile.index, 0, s.level, glm::dvec3(parent), parent.w / desc_.branching);
        links.push_back({s.parent.index, GV_OP_SET_CHILD, s.tile.index, 0u});
    }
    dispatch(0, words, uint32_t(plan.subdivisions.size()) * nodesPerTile_);

    words.assign(plan.loads.size() * GV_JOB_WORDS, 0u);
    for (size_t i = 0; i < plan.loads.size(); ++i) {
        const BrickLoad& l = plan.loads[i];
        const glm::dvec4 box = nodeBox(l.node);
        encodeJob(&words[i * GV_JOB_WORDS], l.node.index, l.slot.index, l.level, glm::dvec3(box), box.w);
    }
    dispatch(1, words, uint32_t(plan.loads.size()));
    runOps(links);
}

// A plan carried out by a CPU producer: unlinks; each new tile's node words (and boxes) as the
// producer answers for its children; the bricks; then the links to the new tiles and the
// bricks' slots, as ops after every word they point at is written.
void Space::produceOnCpu(const Plan& plan) {
    std::vector<Op> ops;
    for (NodeId n : plan.unlinkChild) ops.push_back({n.index, GV_OP_SET_CHILD, 0u, 0u});
    for (NodeId n : plan.unlinkBrick) ops.push_back({n.index, GV_OP_SET_BRICK, 0u, 0u});
    runOps(ops);
    ops.clear();

    const bool bvh = desc_.nodeType == SpaceNodeType::Bvh;
    // A job whose producer call throws (or answers what cannot be) is given back to the cache,
    // the others are published, and the first failure is rethrown: the space stays whole and
    // asks for the job again next frame.
    std::vector<Subdivision> cancelledTiles;
    std::vector<BrickLoad> cancelledBricks;
    std::string failure;
    // Runs one producer call; a throw is noted (the first one becomes the error) and gives false.
    auto attempt = [&](const char* what, NodeId node, uint32_t level, uint64_t key, const auto& call) {
        std::string why;
        try {
            call();
            return true;
        } catch (const std::exception& e) {
            why = e.what();
        } catch (...) {
            why = "an exception that is not a std::exception";
        }
        if (failure.empty())
            failure = "Space: the CPU producer \"" + cpuProducer_->name() + "\" failed in " + what + " for node " +
                      std::to_string(node.index) + " (level " + std::to_string(level) + ", key " + std::to_string(key) +
                      "): " + why;
        return false;
    };
    std::vector<SpaceChild> children(nodesPerTile_);
    std::vector<uint32_t> tileWords(size_t(nodesPerTile_) * GV_NODE_WORDS);
    for (const Subdivision& s : plan.subdivisions) {
        const SpaceNodeInfo parent = nodeInfo(s.parent, s.level - 1);
        if (!bvh) {
            const glm::dvec4 box = nodeBox(s.parent);
            tileBox_[s.tile.index] = glm::dvec4(glm::dvec3(box), box.w / desc_.branching);
        }
        std::fill(children.begin(), children.end(), SpaceChild{});
        if (!attempt("produceChildren", s.parent, parent.level, parent.key, [&] {
                cpuProducer_->produceChildren(parent, children.data());
                checkChildren(children);
            })) {
            cancelledTiles.push_back(s);
            continue;
        }
        const uint32_t first = s.tile.index * nodesPerTile_;
        for (uint32_t c = 0; c < nodesPerTile_; ++c) {
            const SpaceChild& child = children[c];
            uint32_t childWord = 0, dataWord = 0;
            gv_space_node_words_for_answer(child.answer, s.level, desc_.maxDepth, childWord, dataWord);
            tileWords[c * GV_NODE_WORDS] = childWord;
            tileWords[c * GV_NODE_WORDS + 1] = dataWord;
            nodeKey_[first + c] = child.key;
            nodeBrickType_[first + c] = uint8_t(dataWord >> GV_SPACE_TYPE_SHIFT);
            if (bvh) {
                if (childWord & GV_NODE_CONSTANT_BIT) setEmptyNodeBox(first + c);
                else setNodeBox(first + c, child.boxMin, child.boxMax);
            }
        }
        pools_->nodes().upload(size_t(first) * GV_NODE_WORDS * 4, tileWords.size() * 4, tileWords.data());
        if (bvh)
            boxes_.upload(size_t(first) * GV_SPACE_BOX_VEC4S * sizeof(glm::vec4),
                          size_t(nodesPerTile_) * GV_SPACE_BOX_VEC4S * sizeof(glm::vec4),
                          &boxesCpu_[size_t(first) * GV_SPACE_BOX_VEC4S]);
        ops.push_back({s.parent.index, GV_OP_SET_CHILD, s.tile.index, 0u});
        ++cpuTilesProduced_;
    }
    std::vector<uint32_t> brick(desc_.brickWords);
    for (const BrickLoad& l : plan.loads) {
        std::fill(brick.begin(), brick.end(), 0u);
        SpaceNodeInfo info = nodeInfo(l.node, l.level);
        const uint32_t type = nodeBrickType_[l.node.index];
        info.brickWords = desc_.brickTypes[type].words;
        if (!attempt("produceBrick", l.node, l.level, info.key, [&] { cpuProducer_->produceBrick(info, type, brick.data()); })) {
            cancelledBricks.push_back(l);
            continue;
        }
        pools_->bricks().upload(size_t(l.slot.index) * desc_.brickWords * 4, brick.size() * 4, brick.data());
        ops.push_back({l.node.index, GV_OP_SET_BRICK, l.slot.index, 0u});
        ++cpuBricksProduced_;
    }
    runOps(ops);
    if (failure.empty()) return;
    cache_->cancel(cancelledTiles, cancelledBricks);
    throw Error(ErrorCode::ProducerFailed, failure);
}

// What a CPU producer answered for a tile's children, checked before it becomes node words.
void Space::checkChildren(const std::vector<SpaceChild>& children) const {
    for (size_t c = 0; c < children.size(); ++c) {
        const SpaceChild& child = children[c];
        const std::string which = "child " + std::to_string(c);
        const uint32_t kind = gv_answer_kind(child.answer & 7u);
        if (kind != GV_ANSWER_DATA) continue;
        const uint32_t type = (child.answer >> GV_SPACE_ANSWER_TYPE_SHIFT) & 7u;
        if ((child.answer & GV_SPACE_ANSWER_NO_BRICK) == 0u && type >= desc_.brickTypes.size())
            throw Error(ErrorCode::BadArgument, which + " has brick type " + std::to_string(type) + ", but the space has " +
                                                    std::to_string(desc_.brickTypes.size()) + " (SpaceDesc::brickTypes)");
        if (desc_.nodeType != SpaceNodeType::Bvh) continue;
        for (int i = 0; i < 3; ++i)
            if (!(child.boxMin[i] >= 0.0f && child.boxMax[i] <= 1.0f && child.boxMin[i] <= child.boxMax[i]))
                throw Error(ErrorCode::BadArgument, which + "'s box (" + std::to_string(child.boxMin[i]) + " .. " +
                                                        std::to_string(child.boxMax[i]) + " on axis " + std::to_string(i) +
                                                        ") is inverted or outside the unit cube; boxes lie in [0, 1]^3");
    }
}

SpaceFrameStats Space::renderFrame(const SpaceCamera& camera, SpaceTarget& target, const SpaceRenderOptions& options) {
    const double start = nowMs();
    SpaceFrameStats stats;
    const uint32_t rounds = std::max(options.maxRounds, 1u);
    for (uint32_t r = 0; r < rounds; ++r) {
        render(camera, target, options, stats);
        if (!feedbackRound(options, stats)) break;
        if (r + 1 == rounds) stats.converged = false;
    }
    const CacheStats& cs = cache_->stats();
    stats.tilesUsed = cs.tilesUsed;
    stats.slotsUsed = cs.slotsUsed;
    stats.tilesPinned = cs.tilesPinned;
    stats.slotsPinned = cs.slotsPinned;
    stats.totalMs = nowMs() - start;
    return stats;
}

} // namespace gv
