#include "gv/volume.hpp"

#include "gv/clock.hpp"
#include "gv/error.hpp"
#include "gv/gl/context.hpp"
#include "gv/gpu_pools.hpp"
#include "gv/log.hpp"
#include "gv/plan_executor.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <utility>

namespace gv {

using namespace layout;

namespace {

// Whether a tree's hook, not channel 0, says what is empty: the checking mode then checks only
// constant answers. A linear-blend hook shows channel 0's zero as nothing (ShadingDesc).
bool hookDecidesEmpty(const ShadingDesc& shading) {
    return !shading.hookGlsl.empty() && shading.hookShades && !shading.linearLevelBlend;
}

// FNV-1a over "NAME=VALUE\n" of each define, in order: GV_DEFINES_HASH. Never 0, which the
// request header's defines word means "no mismatch".
uint32_t hashDefines(const gl::Defines& defines) {
    uint32_t h = 2166136261u;
    auto mix = [&h](const std::string& text) {
        for (unsigned char c : text) h = (h ^ c) * 16777619u;
    };
    for (const auto& [name, value] : defines) {
        mix(name);
        mix("=");
        mix(value);
        mix("\n");
    }
    return h == 0u ? 1u : h;
}

bool currentRendererIsSoftware() {
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    return gl::isSoftwareRenderer(renderer ? renderer : "");
}

PoolPlacement choosePlacement(PoolPlacement wanted) {
    if (wanted != PoolPlacement::Auto) return wanted;
    // Measured (docs/architecture.md, "Measured so far"): on a discrete GPU, rays reading a mapped (host) pool are
    // ~6x slower on gathers, so the pools stay device-local behind a scatter pass. On a software
    // rasterizer all memory is host memory and a mapping saves the extra copy.
    return currentRendererIsSoftware() ? PoolPlacement::Mapped : PoolPlacement::DeviceLocal;
}

uint32_t max3DTextureSize() {
    GLint size = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &size);
    return uint32_t(std::max(size, 64));
}

} // namespace

RenderTarget::RenderTarget(int width, int height)
    : color({GL_TEXTURE_2D, GL_RGBA8, width, height, 1, 1, GL_NEAREST, "gv-color"}),
      depth({GL_TEXTURE_2D, GL_R32F, width, height, 1, 1, GL_NEAREST, "gv-depth"}) {}

// [SECTION] construction
Volume::Volume(const VolumeDesc& desc, std::shared_ptr<const Producer> producer,
               const gl::ShaderAssembler* assembler)
    : layout_(TreeLayout::make(desc.tree, max3DTextureSize())), placement_(choosePlacement(desc.tree.placement)),
      producer_(std::move(producer)), assembler_(assembler ? *assembler : gl::ShaderAssembler()),
      programs_(assembler_) {
    if (!producer_) throw Error(ErrorCode::BadArgument, "Volume needs a producer (got null)");
    if (desc.renderGroupWidth == 0 || desc.renderGroupHeight == 0 ||
        uint64_t{desc.renderGroupWidth} * desc.renderGroupHeight > 1024)
        throw Error(ErrorCode::BadArgument, "VolumeDesc::renderGroupWidth x renderGroupHeight = " +
                                                std::to_string(desc.renderGroupWidth) + " x " +
                                                std::to_string(desc.renderGroupHeight) +
                                                ": each must be >= 1 and their product <= 1024 (OpenGL's guaranteed "
                                                "workgroup size); the default is 8 x 8");
    const ShadingDesc& sd = desc.shading;
    if (!sd.hookGlsl.empty() && !(sd.hookShades || sd.hookStops || sd.hookAperture || sd.hookMarchesBricks || sd.hookSpectrum))
        throw Error(ErrorCode::BadArgument, "VolumeDesc::shading.hookGlsl is set but hookShades, hookStops, hookAperture, "
                                            "hookMarchesBricks and hookSpectrum are all false: say which functions the hook defines");
    if (sd.hookGlsl.empty() && (sd.hookStops || sd.hookAperture || sd.hookMarchesBricks || sd.hookSpectrum))
        throw Error(ErrorCode::BadArgument, std::string("VolumeDesc::shading.") +
                                                (sd.hookStops      ? "hookStops"
                                                 : sd.hookAperture ? "hookAperture"
                                                 : sd.hookSpectrum ? "hookSpectrum"
                                                                   : "hookMarchesBricks") +
                                                " is true but hookGlsl is empty: give the hook's GLSL");
    if (sd.linearLevelBlend && (sd.hookGlsl.empty() || !sd.hookShades))
        throw Error(ErrorCode::BadArgument, "VolumeDesc::shading.linearLevelBlend is true without a hook that shades "
                                            "(hookGlsl with hookShades): the library's shading reads channel 0's alpha as "
                                            "opacity, which must blend per voxel length");
    softwareRenderer_ = currentRendererIsSoftware();
    renderGroupWidth_ = desc.renderGroupWidth;
    renderGroupHeight_ = desc.renderGroupHeight;
    if (desc.traversal != Traversal::Restart && desc.traversal != Traversal::ParentRestart &&
        desc.traversal != Traversal::AncestorStack)
        throw Error(ErrorCode::BadArgument,
                    "VolumeDesc::traversal is not a Traversal value: use Restart, ParentRestart or AncestorStack");
    traversal_ = desc.traversal;
    const char* validateEnv = std::getenv("GV_VALIDATE_PRODUCERS");
    validate_ = desc.validateProducers || (validateEnv && std::strcmp(validateEnv, "1") == 0);
    validation_.enabled = validate_;
    const char* boundsEnv = std::getenv("GV_CHECK_BOUNDS");
    checkBounds_ = desc.checkBounds || (boundsEnv && std::strcmp(boundsEnv, "1") == 0);
    bounds_.enabled = checkBounds_;
    const GpuProducer* gpuProducer = producer_->isGpu() ? static_cast<const GpuProducer*>(producer_.get()) : nullptr;
    readsParentBricks_ = gpuProducer && gpuProducer->readsParentBrick();
    const CpuProducer* cpuProducer = gpuProducer ? nullptr : static_cast<const CpuProducer*>(producer_.get());

    CacheDesc cd;
    cd.branching = layout_.desc.branching;
    cd.tileCapacity = layout_.tileCount;
    cd.slotCapacity = layout_.brickCount;
    cd.maxSubdivisionsPerFrame = desc.maxSubdivisionsPerFrame;
    cd.maxLoadsPerFrame = desc.maxLoadsPerFrame;
    cd.scatterTiles = desc.scatterTiles;
    // CPU bricks go through the staging ring unless the pool is mapped: one ring per frame.
    const bool bricksMapped = placement_ == PoolPlacement::Mapped && layout_.storage == BrickStorage::Buffer;
    if (cpuProducer && !bricksMapped) {
        const uint32_t ring = layout_.desc.stagingBricks;
        cd.maxLoadsPerFrame = cd.maxLoadsPerFrame ? std::min(cd.maxLoadsPerFrame, ring) : ring;
    }
    cd.policy = desc.policy;
    cache_ = std::make_unique<CacheManager>(cd);

    const bool mapped = placement_ == PoolPlacement::Mapped;
    pools_ = std::make_unique<GpuPools>(layout_, mapped);

    shading_ = desc.shading;
    if (shading_.normals == NormalSource::Auto)
        shading_.normals = layout_.channelCount >= 2 && layout_.desc.channels[1].format == ChannelFormat::RGBA8
                               ? NormalSource::Stored
                               : NormalSource::None;
    if (shading_.normals == NormalSource::Stored &&
        (layout_.channelCount < 2 || layout_.desc.channels[1].format != ChannelFormat::RGBA8))
        throw Error(ErrorCode::BadArgument, "VolumeDesc::shading.normals = Stored needs channel 1 in RGBA8 (the normal); "
                                            "add that channel or choose NormalSource::Gradient");
    if (shading_.transferFunction) {
        transfer_ = TransferFunction::preset("grey");
        transferLut_ = gl::Texture({GL_TEXTURE_2D, GL_RGBA32F, int(transfer_.table.size()), 1, 1, 1, GL_LINEAR, "gv-transfer"});
        setTransferFunction(transfer_);
    }
    // The assembler resolves includes before the preprocessor runs: the file always exists.
    assembler_.addVirtualFile("gv_render_hook.glsl", shading_.hookGlsl, "the renderer hook (ShadingDesc::hookGlsl)");

    // The library's own shaders carry the hash too: they include gv/pools.glsl like the user's.
    definesHash_ = hashDefines(definesWithoutHash());
    const gl::Defines defines = glslDefines();
    if (checkBounds_) {
        boundsBuffer_ = gl::Buffer({GV_BOUNDS_WORDS * 4, gl::BufferMapping::None, false, nullptr, true, "gv-bounds"});
        boundsBuffer_.clearToZero();
        logInfo("volume: bounds checking on: every pool index the shaders compute is checked before use "
                "(VolumeDesc::checkBounds)");
    }
    if (validate_) {
        if (gpuProducer) {
            validationBuffer_ = gl::Buffer({GV_VALIDATION_WORDS * 4, gl::BufferMapping::None, false, nullptr, true, "gv-validation"});
            validationBuffer_.clearToZero();
        }
        logInfo("volume: checking mode on: every empty and constant answer of " + producer_->name() +
                " is checked against its bricks (VolumeDesc::validateProducers)");
    }
    const gl::Defines producerDefines = [&] {
        gl::Defines d = defines;
        if (validate_) d.emplace_back("GV_VALIDATE_PRODUCERS", "1");
        if (validate_ && hookDecidesEmpty(desc.shading)) d.emplace_back("GV_VALIDATE_CONSTANTS_ONLY", "1");
        return d;
    }();
    renderPrograms_[0] = &programs_.compute("gv/render.comp", renderDefines());
    PlanExecutorDesc ed;
    ed.layout = &layout_;
    ed.pools = pools_.get();
    ed.cpuProducer = cpuProducer;
    ed.gpuProducer = gpuProducer;
    ed.workerThreads = desc.workerThreads;
    ed.checkBounds = checkBounds_;
    ed.opsProgram = &programs_.compute("gv/node_ops.comp", defines);
    requestAheadProgram_ = &programs_.compute("gv/request_ahead.comp", defines);
    ed.scatterProgram = &programs_.compute("gv/scatter_bricks.comp", defines);
    if (layout_.occupancy) ed.occupancyProgram = &programs_.compute("gv/occupancy.comp", defines);
    ed.bindPools = [this] { bindPools(); };
    if (validate_)
        ed.checkAnswer = [this](NodeId node, const NodeBox& box, NodeKind kind, uint32_t expected) {
            checkCpuAnswer(node, box, kind, expected);
        };
    if (gpuProducer) {
        // Messages name the user's text by the producer's name, with the lines of its glsl().
        const std::string name = gpuProducer->name();
        assembler_.addVirtualFile("gv_producer.glsl", gpuProducer->glsl(), "producer \"" + name + "\" (GpuProducer::glsl)");
        try {
            ed.produceNodesProgram = &programs_.compute("gv/produce_nodes.comp", producerDefines);
            ed.produceBrickProgram = &programs_.compute("gv/produce_brick.comp", producerDefines);
        } catch (const Error& e) {
            if (e.code() != ErrorCode::ShaderCompile) throw;
            std::string log = e.what();
            if (log.rfind("GLSL compile of ", 0) == 0 && log.find('\n') != std::string::npos) log.erase(0, log.find('\n') + 1);
            throw Error(ErrorCode::ShaderCompile,
                        "the GPU producer \"" + name + "\" does not compile (line numbers are those of its glsl() text):\n" +
                            log + "A producer defines gv_produce_node and gv_produce_voxel "
                                  "(docs/tutorials/making-a-producer.md).");
        }
    }
    executor_ = std::make_unique<PlanExecutor>(ed);
    executor_->produceRoot();
    // No frame is open until the first beginFrame: a frame block that says so, a request header
    // of zeros (its outside-ray counter included), and the pools bound, so that a draw made
    // too early counts itself instead of reading whatever is bound.
    {
        FrameUniforms closed{};
        closed.flags = frameFlags_ = GV_FRAME_FLAG_NO_FEEDBACK | GV_FRAME_FLAG_CLOSED;
        closed.definesCheck = glm::uvec4(definesHash_, 0u, 0u, 0u);
        std::memcpy(pools_->frameBlock(), &closed, sizeof closed);
        resetRequestHeader(GV_REQUEST_HEADER_WORDS);  // the outside-ray counter and the defines word too
        bindPools();
    }
    gl::checkGlError("Volume creation");
    logDebug("volume: " + producer_->name() + ", N=" + std::to_string(layout_.desc.branching) + ", " +
             std::to_string(layout_.tileCount) + " tiles, " + std::to_string(layout_.brickCount) + " bricks, " +
             (mapped ? "mapped" : "device-local") + " pools, " +
             (layout_.storage == BrickStorage::Atlas ? "atlas" : "buffer") + " bricks");
}

Volume::~Volume() {
    if (timerQuery_) glDeleteQueries(1, &timerQuery_);
    if (productionQuery_) glDeleteQueries(1, &productionQuery_);
    if (queryTimer_) glDeleteQueries(1, &queryTimer_);
    for (GLuint& q : overlapTimerQueries_)
        if (q) glDeleteQueries(1, &q);
}

void Volume::bindPools() const {
    pools_->bind();
    if (validationBuffer_.id()) validationBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_VALIDATION);
    if (boundsBuffer_.id()) boundsBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_BOUNDS);
}

std::vector<uint32_t> Volume::readBrick(SlotId slot, uint32_t channel) const { return pools_->readBrick(slot.index, channel); }
const gl::Buffer& Volume::nodePool() const { return pools_->nodes(); }
const gl::Buffer& Volume::brickPool() const { return pools_->bricks(); }
const gl::Texture& Volume::atlas(uint32_t channel) const { return pools_->atlas(channel); }
uint32_t Volume::lastUsedFrame(SlotId slot) const { return pools_->usageCpu()[layout_.tileCount + slot.index]; }
uint32_t Volume::lastUsedFrame(TileId tile) const { return pools_->usageCpu()[tile.index]; }

NodeBox Volume::nodeBox(NodeId node) const { return executor_->nodeBox(node); }

void Volume::clearCache() {
    drainOverlapped();
    const Plan plan = cache_->clear();
    executor_->forgetGpuResults();
    executor_->queueUnlinks(plan);
    executor_->publishOps();
}

InvalidationStats Volume::invalidate(const glm::vec3& boxMin, const glm::vec3& boxMax, float reachVoxels, LevelRange levels) {
    for (int a = 0; a < 3; ++a)
        if (!std::isfinite(boxMin[a]) || !std::isfinite(boxMax[a]) || boxMin[a] > boxMax[a])
            throw Error(ErrorCode::BadArgument, "Volume::invalidate: the box must be finite with boxMin <= boxMax "
                                                "on every axis (tree space)");
    if (!(reachVoxels >= 0.0f && reachVoxels <= 1e6f))
        throw Error(ErrorCode::BadArgument, "Volume::invalidate: reachVoxels must be a finite number >= 0 (voxels of each node's level)");
    if (levels.minLevel > levels.maxLevel)
        throw Error(ErrorCode::BadArgument, "Volume::invalidate: levels.minLevel (" + std::to_string(levels.minLevel) +
                                                ") is above levels.maxLevel (" + std::to_string(levels.maxLevel) + ")");
    InvalidationStats stats;
    const float rootReach = reachVoxels / float(layout_.desc.brickSize);  // in the root's voxels, tree units
    if (glm::any(glm::greaterThan(boxMin - rootReach, glm::vec3(1.0f))) ||
        glm::any(glm::lessThan(boxMax + rootReach, glm::vec3(0.0f))) || levels.minLevel > layout_.desc.maxDepth)
        return stats;
    drainOverlapped();
    // Settle the GPU first: bricks of the last round report "uniform" only once they ran, and a
    // brick dropped below must not be released again by that report.
    glFinish();
    collectGpuResults();
    const std::vector<uint32_t> words = readNodes();
    auto meets = [&](const NodeBox& b) {
        const float reach = reachVoxels * b.voxelSize;
        return glm::all(glm::lessThanEqual(b.min - reach, boxMax)) &&
               glm::all(glm::greaterThanEqual(b.min + b.size + reach, boxMin));
    };
    auto isConstant = [&](uint32_t node) { return (words[size_t(node) * GV_NODE_WORDS] & GV_NODE_CONSTANT_BIT) != 0u; };
    auto emit = [&](const Plan& plan) { executor_->queueUnlinks(plan); };
    uint32_t bricksDropped = 0, subtreesDropped = 0, nodesReopened = 0;
    const uint32_t npt = layout_.nodesPerTile;
    std::vector<uint32_t> stack{kRootNode.index};
    bool reclassifyRoot = isConstant(kRootNode.index) && levels.contains(0);
    while (!stack.empty() && !reclassifyRoot) {
        const NodeId node{stack.back()};
        stack.pop_back();
        const uint32_t level = nodeBox(node).level;
        if (cache_->brickSlot(node) != kNoSlot && levels.contains(level)) {
            emit(cache_->dropBrick(node));
            ++bricksDropped;
        }
        const TileId tile = cache_->childTile(node);
        if (tile == kNoTile || level + 1 > levels.maxLevel) continue;  // finer than the range: left as they are
        for (uint32_t c = 0; c < npt; ++c) {
            const NodeId child{tile.index * npt + c};
            const NodeBox box = nodeBox(child);
            if (!meets(box)) continue;
            if (!isConstant(child.index)) {
                stack.push_back(child.index);
                continue;
            }
            if (!levels.contains(box.level)) continue;  // a coarser uniform node stays what it is
            // An empty or constant child that meets the box may hold data now. The oracle
            // classifies whole tiles, and classifying this one again would drop its siblings'
            // subtrees too (at coarse levels, most of the cache). So it becomes a data node with
            // neither brick nor children: rays ask for its brick, whose fill tells what it is now
            // (a uniform one turns it constant or empty again, as any brick does), and for its
            // children if they need finer levels.
            if (cache_->childTile(child) != kNoTile) {
                emit(cache_->dropChildren(child));
                ++subtreesDropped;
            }
            if (cache_->brickSlot(child) != kNoSlot) emit(cache_->dropBrick(child));
            const uint32_t terminal = box.level >= layout_.desc.maxDepth ? GV_NODE_TERMINAL_BIT : 0u;
            executor_->queueNodeOp(child, GV_OP_SET_NODE, GV_NODE_HAS_DATA_BIT | terminal, GV_NULL_SLOT);
            ++nodesReopened;
        }
    }
    executor_->publishOps();
    if (reclassifyRoot) {  // the whole tree was one empty or constant node
        emit(cache_->dropChildren(kRootNode));
        executor_->publishOps();
        executor_->produceRoot();
    }
    logDebug("invalidate: " + std::to_string(bricksDropped) + " bricks and " + std::to_string(subtreesDropped) +
             " subtrees dropped, " + std::to_string(nodesReopened) + " empty or constant nodes made data nodes again" +
             (reclassifyRoot ? ", root classified again" : ""));
    stats.bricksDropped = bricksDropped;
    stats.subtreesDropped = subtreesDropped;
    stats.nodesReopened = nodesReopened;
    stats.rootReclassified = reclassifyRoot;
    return stats;
}

// The beam pre-pass bounds the rays of a tile by the cone of gv_cone_diameter's default; a hook's
// own cone (hookAperture) may be anything.
bool Volume::beamApplies(const RenderOptions& options) const {
    return featureOn(options.beamPrepass) && !shading_.hookAperture && options.lensRadius <= 0.0f &&
           options.lensMap.kind == LensMap::Kind::None;
}

gl::Defines Volume::renderDefines() const {
    gl::Defines d = glslDefines();
    if (!shading_.hookGlsl.empty()) {
        d.emplace_back("GV_RENDER_HOOK", "1");
        if (shading_.hookShades) d.emplace_back("GV_CUSTOM_SHADE", "1");
        if (shading_.hookStops) d.emplace_back("GV_CUSTOM_STOP", "1");
        if (shading_.hookAperture) d.emplace_back("GV_CUSTOM_APERTURE", "1");
        if (shading_.hookMarchesBricks) d.emplace_back("GV_CUSTOM_BRICK_MARCH", "1");
        if (shading_.hookSpectrum) d.emplace_back("GV_CUSTOM_SPECTRUM", "1");
        if (shading_.linearLevelBlend) d.emplace_back("GV_LINEAR_LEVEL_BLEND", "1");
    }
    if (traversal_ == Traversal::ParentRestart) d.emplace_back("GV_PARENT_RESTART", "1");
    if (traversal_ == Traversal::AncestorStack) d.emplace_back("GV_ANCESTOR_STACK", "1");
    d.emplace_back("GV_RENDER_GROUP_X", std::to_string(renderGroupWidth_));
    d.emplace_back("GV_RENDER_GROUP_Y", std::to_string(renderGroupHeight_));
    return d;
}

gl::Defines Volume::glslDefines() const {
    gl::Defines d = definesWithoutHash();
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%08Xu", unsigned(definesHash_));
    d.emplace_back("GV_DEFINES_HASH", hex);
    return d;
}

gl::Defines Volume::definesWithoutHash() const {
    gl::Defines d = layout_.glslDefines();
    const uint32_t normals = shading_.normals == NormalSource::Stored     ? GV_NORMALS_STORED
                             : shading_.normals == NormalSource::Gradient ? GV_NORMALS_GRADIENT
                                                                          : GV_NORMALS_NONE;
    d.emplace_back("GV_NORMALS", std::to_string(normals) + "u");
    d.emplace_back("GV_GRADIENT_SIGN", std::string("(") + (shading_.gradientSign < 0.0f ? "-1.0" : "1.0") + ")");
    if (shading_.transferFunction) d.emplace_back("GV_TRANSFER_FUNCTION", "1");
    addBoundsDefines(d);
    return d;
}

// GV_CHECK_BOUNDS and the pool size the checks need that the layout's defines lack (the tiles are
// GV_TILE_COUNT). Nothing when off: the shaders are then the unchecked ones.
void Volume::addBoundsDefines(gl::Defines& defines) const {
    if (!checkBounds_) return;
    defines.emplace_back("GV_CHECK_BOUNDS", "1");
    defines.emplace_back("GV_BRICK_COUNT", std::to_string(layout_.brickCount) + "u");
}

void Volume::setHookUniforms(const gl::Program& program) const {
    if (shading_.setHookUniforms) shading_.setHookUniforms(program);
}

void Volume::setTransferFunction(const TransferFunction& tf) {
    if (!shading_.transferFunction)
        throw Error(ErrorCode::BadArgument, "Volume::setTransferFunction: this tree was made without "
                                            "VolumeDesc::shading.transferFunction = true");
    tf.validate();
    if (transferLut_.width() != int(tf.table.size()))
        transferLut_ = gl::Texture({GL_TEXTURE_2D, GL_RGBA32F, int(tf.table.size()), 1, 1, 1, GL_LINEAR, "gv-transfer"});
    glTextureSubImage2D(transferLut_.id(), 0, 0, 0, GLsizei(tf.table.size()), 1, GL_RGBA, GL_FLOAT, tf.table.data());
    gl::checkGlError("Volume::setTransferFunction");
    transfer_ = tf;
}

ProducerTotals Volume::producerTotals() const { return executor_->totals(); }

std::vector<uint32_t> Volume::readNodes() const { return pools_->readNodes(); }

std::vector<uint32_t> Volume::readRequestStamps() const {
    std::vector<uint32_t> stamps = pools_->readRequestStamps();
    // A subdivision's stamp is (frame << 2) | levels ahead (gv/layout.glsl): its frame's low 30
    // bits, completed with those of the latest frame (never newer than it; 0 stays "never").
    const uint32_t low = GV_REQUEST_STAMP_FRAME_MASK;
    for (size_t i = 0; i < stamps.size(); i += 2) {
        if (stamps[i] == 0u) continue;
        uint32_t frame = (frame_ & ~low) | (stamps[i] >> 2);
        if (frame > frame_) frame -= low + 1u;
        stamps[i] = frame;
    }
    return stamps;
}

void Volume::waitForGpu(const char* what) {
    if (!fence_.wait(30'000'000'000ull))
        throw Error(ErrorCode::GlError, std::string(what) + " did not finish within 30 s (driver hang?)");
}

// [SECTION] checking mode
namespace {

std::string hexWord(uint32_t w) {
    char text[16];
    std::snprintf(text, sizeof text, "0x%08x", w);
    return text;
}

std::string vecText(const glm::vec3& v) {
    char text[96];
    std::snprintf(text, sizeof text, "(%.7g, %.7g, %.7g)", double(v.x), double(v.y), double(v.z));
    return text;
}

} // namespace

std::string ProducerInconsistency::describe(const std::string& producerName) const {
    const bool empty = answer == NodeKind::Empty || expected == 0u;
    std::string s = "producer '" + producerName + "': node " + std::to_string(node) + " (level " + std::to_string(box.level) +
                    ", box " + vecText(box.min) + " + " + std::to_string(box.size) + ") " +
                    "answered " + (empty ? "EMPTY" : "CONSTANT " + hexWord(expected)) + ", but its brick at level " +
                    std::to_string(atParentLevel ? box.level - 1 : box.level) + (atParentLevel ? " (the parent's)" : "") +
                    " holds " + hexWord(found) + " at " + vecText(where) + ". ";
    if (atParentLevel)
        s += "An empty node is skipped without the level blend, so the voxels of the parent's brick that samples "
             "inside it read must be empty too: answer DATA here, or widen the oracle's empty margin to one parent "
             "voxel (docs/architecture.md, \"Constant and empty nodes\").";
    else
        s += "A constant or empty answer stands for the node's whole brick, border included: answer DATA where "
             "the brick fill is not uniform (docs/architecture.md, \"Constant and empty nodes\").";
    return s;
}

// CPU producers' twin of gv_validate_answer (gv/validate.glsl). Called from worker threads.
void Volume::checkCpuAnswer(NodeId node, const NodeBox& box, NodeKind kind, uint32_t expected) {
    const bool empty = kind == NodeKind::Empty || isEmptyWord(layout_.desc.channels[0].format, expected);
    if (empty && hookDecidesEmpty(shading_)) return;  // its hook, not channel 0, says what is empty
    ++cpuChecked_;
    ProducerInconsistency bad;
    bool ok = executor_->cpuBrickHolds(box, box, 1e30f, expected, empty, bad.found, bad.where);
    if (ok && empty && box.level > 0) {
        const NodeBox parent = executor_->parentBox(box);
        ok = executor_->cpuBrickHolds(parent, box, parent.voxelSize, expected, true, bad.found, bad.where);
        bad.atParentLevel = !ok;
    }
    if (ok) return;
    ++cpuInconsistent_;
    std::lock_guard<std::mutex> lock(validationMutex_);
    if (validation_.hasFirst) return;
    bad.node = node.index;
    bad.box = box;
    bad.answer = kind;
    bad.expected = expected;
    validation_.first = bad;
    validation_.hasFirst = true;
    logWarning(bad.describe(producer_->name()));
}

// Brings the checking mode's counts up to date and adds what is new to `stats`.
void Volume::collectValidation(FrameStats* stats) {
    std::lock_guard<std::mutex> lock(validationMutex_);
    uint64_t checked = cpuChecked_, inconsistent = cpuInconsistent_;
    if (validationBuffer_.id()) {
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
        uint32_t w[GV_VALIDATION_WORDS] = {};
        validationBuffer_.download(0, sizeof w, w);
        checked += w[GV_VALIDATION_CHECKED];
        inconsistent += w[GV_VALIDATION_INCONSISTENT];
        if (w[GV_VALIDATION_CLAIMED] && !validation_.hasFirst) {
            ProducerInconsistency& f = validation_.first;
            f.node = w[GV_VALIDATION_NODE];
            f.box = nodeBox(NodeId{f.node});
            f.box.level = w[GV_VALIDATION_LEVEL];
            f.answer = (w[GV_VALIDATION_ANSWER] & 3u) == GV_ANSWER_CONSTANT ? NodeKind::Constant : NodeKind::Empty;
            f.expected = w[GV_VALIDATION_EXPECTED];
            f.found = w[GV_VALIDATION_FOUND];
            f.atParentLevel = w[GV_VALIDATION_AT_PARENT] != 0u;
            float p[3];
            std::memcpy(p, &w[GV_VALIDATION_POSITION], sizeof p);
            f.where = glm::vec3(p[0], p[1], p[2]);
            validation_.hasFirst = true;
            logWarning(f.describe(producer_->name()));
        }
    }
    validation_.checked = checked;
    validation_.inconsistent = inconsistent;
    if (stats) {
        stats->answersChecked += checked - reportedChecked_;
        stats->answersInconsistent += inconsistent - reportedInconsistent_;
    }
    reportedChecked_ = checked;
    reportedInconsistent_ = inconsistent;
}

// [SECTION] bounds checking mode
std::string boundsKindName(BoundsKind kind) {
    switch (kind) {
    case BoundsKind::None: return "none";
    case BoundsKind::Node: return "node index";
    case BoundsKind::ChildTile: return "child tile";
    case BoundsKind::BrickSlot: return "brick slot";
    case BoundsKind::BrickWord: return "brick-pool word";
    case BoundsKind::AtlasTexel: return "atlas texel";
    case BoundsKind::Voxel: return "voxel";
    case BoundsKind::Channel: return "brick channel";
    case BoundsKind::Usage: return "usage stamp";
    case BoundsKind::Request: return "request entry";
    case BoundsKind::RequestStamp: return "request stamp";
    case BoundsKind::Job: return "job word";
    case BoundsKind::Staging: return "staging word";
    case BoundsKind::Result: return "result index";
    case BoundsKind::ClipPlanes: return "clip plane count";
    case BoundsKind::SampleCoord: return "sample coordinate";
    case BoundsKind::ImageTexel: return "image texel";
    }
    return "unknown kind " + std::to_string(uint32_t(kind));
}

std::string boundsPassName(BoundsPass pass) {
    switch (pass) {
    case BoundsPass::Draw: return "a user's shader (gv/gigavoxels.glsl in a draw or pass of yours)";
    case BoundsPass::Render: return "the render pass (render.comp)";
    case BoundsPass::NodeOps: return "the node update pass (node_ops.comp)";
    case BoundsPass::Nodes: return "the GPU node oracle (produce_nodes.comp)";
    case BoundsPass::Bricks: return "the GPU brick producer (produce_brick.comp)";
    case BoundsPass::Scatter: return "the brick upload pass (scatter_bricks.comp)";
    case BoundsPass::HostOps: return "the CPU's node updates of the mapped pool";
    case BoundsPass::Occupancy: return "the brick occupancy pass (occupancy.comp)";
    }
    return "unknown pass " + std::to_string(uint32_t(pass));
}

std::string BoundsViolation::describe() const {
    const std::string v = std::to_string(value), l = std::to_string(limit);
    std::string what;
    switch (kind) {
    case BoundsKind::Node: what = "node index " + v + " is out of range: the node pool has " + l + " nodes"; break;
    case BoundsKind::ChildTile:
        what = "child tile " + v + " (of a node word, node op or node job) is out of range: the node pool has " + l +
               " tiles";
        break;
    case BoundsKind::BrickSlot: what = "brick slot " + v + " is out of range: the brick pool has " + l + " slots"; break;
    case BoundsKind::BrickWord:
        what = "brick-pool word " + v + " lies outside its channel's region, which ends at word " + l;
        break;
    case BoundsKind::AtlasTexel: what = "atlas texel coordinate " + v + " is out of range: the atlas is " + l + " texels along that axis"; break;
    case BoundsKind::Voxel: what = "voxel " + v + " is out of range: a brick has " + l + " (per axis, or in all)"; break;
    case BoundsKind::Channel: what = "brick channel " + v + " is out of range: the tree has " + l + " channels"; break;
    case BoundsKind::Usage: what = "the usage stamp of tile or slot " + v + " is out of range: there are " + l; break;
    case BoundsKind::Request: what = "request buffer word " + v + " is out of range: the buffer has " + l + " words"; break;
    case BoundsKind::RequestStamp:
        what = "the request stamp of node (or request kind) " + v + " is out of range: the limit is " + l;
        break;
    case BoundsKind::Job: what = "job or node-op word " + v + " is out of range: the buffer has " + l + " words"; break;
    case BoundsKind::Staging: what = "staging word " + v + " is out of range: the ring has " + l + " words"; break;
    case BoundsKind::Result: what = "result index " + v + " is out of range: the buffer has " + l + " entries"; break;
    case BoundsKind::ClipPlanes:
        what = "the frame block's clip plane count " + v + " is out of range: at most " + std::to_string(limit - 1);
        break;
    case BoundsKind::SampleCoord: what = "a sample's brick coordinate is not finite (float bits " + hexWord(value) + ")"; break;
    case BoundsKind::ImageTexel: what = "pixel coordinate " + v + " is out of range: the image is " + l + " pixels along that axis"; break;
    default: what = boundsKindName(kind) + " " + v + " is out of range (limit " + l + ")"; break;
    }
    return what + ", found by " + boundsPassName(pass) +
           "; the access was skipped or clamped into range. Node words and jobs come from the cache manager "
           "and the producers: a corrupt node word, a wrong job or a shader indexing past a pool "
           "(docs/architecture.md, \"Bounds checking\").";
}

// Brings the bounds checking mode's counts up to date, logs the first violation once and adds
// what is new to `stats`.
void Volume::collectBounds(FrameStats* stats) {
    uint32_t w[GV_BOUNDS_WORDS] = {};
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    boundsBuffer_.download(0, sizeof w, w);
    const bool hadFirst = bounds_.hasFirst;
    const HostOpBounds& host = executor_->hostBounds();
    bounds_.violations = w[GV_BOUNDS_VIOLATIONS] + host.violations;
    for (uint32_t k = 0; k < GV_BOUNDS_KINDS; ++k) bounds_.perKind[k] = w[GV_BOUNDS_PER_KIND + k] + host.perKind[k];
    if (!bounds_.hasFirst && w[GV_BOUNDS_CLAIMED]) {
        bounds_.first = BoundsViolation{BoundsKind(w[GV_BOUNDS_FIRST_KIND]), w[GV_BOUNDS_FIRST_VALUE],
                                        w[GV_BOUNDS_FIRST_LIMIT], BoundsPass(w[GV_BOUNDS_FIRST_PASS])};
        bounds_.hasFirst = true;
    } else if (!bounds_.hasFirst && host.hasFirst) {
        bounds_.first = host.first;
        bounds_.hasFirst = true;
    }
    if (bounds_.hasFirst && !hadFirst)
        logWarning("volume (producer '" + producer_->name() + "'): bounds check: " + bounds_.first.describe() + " " +
                   std::to_string(bounds_.violations) +
                   " out-of-range indices so far; later ones are counted (FrameStats::boundsViolations, "
                   "Volume::boundsReport()), not logged.");
    if (stats) {
        stats->boundsViolations += bounds_.violations - reportedBounds_;
        stats->boundsFirstKind = bounds_.hasFirst ? bounds_.first.kind : BoundsKind::None;
        stats->boundsFirstValue = bounds_.hasFirst ? bounds_.first.value : 0u;
    }
    reportedBounds_ = bounds_.violations;
}

BoundsReport Volume::boundsReport() {
    if (checkBounds_) collectBounds(nullptr);
    return bounds_;
}

ProducerValidation Volume::producerValidation() {
    if (validate_) collectValidation(nullptr);
    std::lock_guard<std::mutex> lock(validationMutex_);
    return validation_;
}

// [SECTION] frame
bool modelStretches(const glm::mat4& model) {
    // Conformal: M^T M = s^2 I (then tree-space dot products of unit vectors are the world's).
    const glm::mat3 m(model);
    const glm::mat3 gram = glm::transpose(m) * m;
    const float scale2 = (gram[0][0] + gram[1][1] + gram[2][2]) / 3.0f;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (std::abs(gram[i][j] - (i == j ? scale2 : 0.0f)) > 1e-4f * scale2) return true;
    return false;
}

namespace {

// The GvSpectral block (glsl/gv/spectral_params.glsl), std430.
struct SpectralBlock {
    glm::vec4 params;
    float absorption[kMaxSpectralBands];
    float backlight[kMaxSpectralBands];
    glm::vec4 toRgb[kMaxSpectralBands];
};
static_assert(sizeof(SpectralBlock) == 16 + 64 + 64 + 256, "GvSpectral in std430: float arrays of stride 4");

static_assert(uint32_t(SpectralOptions::Display::Cie1931) == GV_SPECTRAL_DISPLAY_CIE &&
                  uint32_t(SpectralOptions::Display::RgbGroups) == GV_SPECTRAL_DISPLAY_GROUPS &&
                  uint32_t(SpectralOptions::Display::LogOpticalDepth) == GV_SPECTRAL_DISPLAY_LOG_DEPTH,
              "SpectralOptions::Display is the display pass's GV_SPECTRAL_DISPLAY_* value");

bool sameSpectrum(const SpectralOptions& a, const SpectralOptions& b) {
    return a.bands == b.bands && a.wavelengthMin == b.wavelengthMin && a.wavelengthMax == b.wavelengthMax &&
           a.absorption == b.absorption && a.emission == b.emission && a.backlight == b.backlight &&
           a.display == b.display && a.logDepthBand == b.logDepthBand;
}

// Writes the block when the options changed since `uploaded` (the display weights integrate the
// matching functions per band: not work for every quality round), and binds it.
void uploadSpectralParams(const SpectralOptions& o, gl::Buffer& buffer, SpectralOptions& uploaded) {
    if (buffer.id() && sameSpectrum(o, uploaded)) {
        buffer.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_SPECTRAL);
        return;
    }
    uploaded = o;
    SpectralBlock b{};
    b.params = glm::vec4(o.emission, o.backlight.empty() ? 0.0f : 1.0f, float(int(o.display)), float(o.logDepthBand));
    const std::vector<glm::vec4> toRgb = spectralDisplayWeights(o);
    for (uint32_t k = 0; k < o.bands; ++k) {
        b.absorption[k] = o.absorption.empty() ? 1.0f : o.absorption[k];
        b.backlight[k] = o.backlight.empty() ? 0.0f : o.backlight[k];
        b.toRgb[k] = toRgb[k];
    }
    if (!buffer.id()) buffer = gl::Buffer({sizeof b, gl::BufferMapping::None, false, nullptr, true, "gv-spectral-params"});
    buffer.upload(0, sizeof b, &b);
    buffer.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_SPECTRAL);
}

std::string sizeText(const gl::Texture& t) { return std::to_string(t.width()) + " x " + std::to_string(t.height()); }

void checkRayMapTexture(const gl::Texture* texture, const char* field) {
    if (texture->desc().format != GL_RGBA32F || texture->desc().target != GL_TEXTURE_2D)
        throw Error(ErrorCode::BadArgument, std::string("RenderOptions::lensMap.") + field +
                                            " must be a 2D RGBA32F texture (xyz eye-space vectors" +
                                            (std::string(field) == "directions" ? ", w cone angle" : "") + ")");
}

static_assert(uint32_t(LensMap::Kind::Fisheye) == GV_RAY_MAP_FISHEYE && uint32_t(LensMap::Kind::Panorama) == GV_RAY_MAP_PANORAMA &&
                  uint32_t(LensMap::Kind::Magnifier) == GV_RAY_MAP_MAGNIFIER && uint32_t(LensMap::Kind::Texture) == GV_RAY_MAP_TEXTURE,
              "LensMap::Kind is the GV_RAY_MAP value of its render variant");

void checkLensMap(const RenderOptions& options) {
    const LensMap& m = options.lensMap;
    using Kind = LensMap::Kind;
    if (m.kind != Kind::None && m.kind != Kind::Fisheye && m.kind != Kind::Panorama && m.kind != Kind::Magnifier &&
        m.kind != Kind::Texture)
        throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap.kind = " + std::to_string(int(m.kind)) +
                                            " is not a LensMap::Kind: use None, Fisheye, Panorama, Magnifier or Texture");
    if (m.kind == Kind::None) return;
    if (options.lensRadius > 0.0f)
        throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap with lensRadius " + std::to_string(options.lensRadius) +
                                            ": a lens map and a thin lens do not combine; set one of them off");
    if (options.inputDepth || options.inputNearDepth)
        throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap with inputDepth / inputNearDepth: depth images are "
                                            "the camera projection's, which a lens map's rays do not follow; drop them");
    if (m.kind == Kind::Fisheye && !(std::isfinite(m.fieldOfView) && m.fieldOfView > 0.0f && m.fieldOfView <= 6.2832f))
        throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap.fieldOfView = " + std::to_string(m.fieldOfView) +
                                            ": give the fisheye's field of view in (0, 2 pi] radians (pi = 180 degrees)");
    if (m.kind == Kind::Magnifier) {
        if (!(std::isfinite(m.magnifierRadius) && m.magnifierRadius > 0.0f))
            throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap.magnifierRadius = " + std::to_string(m.magnifierRadius) +
                                                ": give a radius > 0 (1 = half the image height)");
        if (!(std::isfinite(m.zoom) && m.zoom >= 1.0f / 16.0f && m.zoom <= 16.0f))
            throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap.zoom = " + std::to_string(m.zoom) +
                                                ": give a zoom in [1/16, 16] (2 = twice as large)");
        if (!std::isfinite(m.magnifierCentre.x) || !std::isfinite(m.magnifierCentre.y))
            throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap.magnifierCentre must be finite (NDC)");
    }
    if (m.kind == Kind::Texture) {
        if (!m.directions)
            throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap.directions is null with kind Texture: give an "
                                                "RGBA32F texture of eye-space ray directions");
        checkRayMapTexture(m.directions, "directions");
        if (m.origins) {
            checkRayMapTexture(m.origins, "origins");
            if (m.origins->width() != m.directions->width() || m.origins->height() != m.directions->height())
                throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap.origins is " + sizeText(*m.origins) +
                                                    ", directions " + sizeText(*m.directions) + ": give both the same size");
        }
    }
}

// A ray map is read per pixel: one of another size would stretch over the image unnoticed.
void checkLensMapSize(const RenderOptions& options, int width, int height) {
    const LensMap& m = options.lensMap;
    if (m.kind == LensMap::Kind::Texture && m.directions && (m.directions->width() != width || m.directions->height() != height))
        throw Error(ErrorCode::BadArgument, "RenderOptions::lensMap.directions is " + sizeText(*m.directions) +
                                            " for a " + std::to_string(width) + " x " + std::to_string(height) +
                                            " render: give a ray map of the target's size");
}

// What a render cannot check later without having started: refused before the frame counter moves.
void checkRenderOptions(const RenderOptions& options) {
    if (options.clipPlanes.size() > GV_MAX_CLIP_PLANES)
        throw Error(ErrorCode::BadArgument, "RenderOptions::clipPlanes has " + std::to_string(options.clipPlanes.size()) +
                                            " planes; at most " + std::to_string(GV_MAX_CLIP_PLANES) +
                                            " (a box) are supported: merge or drop some");
    for (size_t i = 0; i < options.clipPlanes.size(); ++i) {
        const glm::vec4& p = options.clipPlanes[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.w) ||
            glm::length(glm::vec3(p)) == 0.0f)
            throw Error(ErrorCode::BadArgument, "RenderOptions::clipPlanes[" + std::to_string(i) +
                                                "] needs a non-zero, finite normal and a finite offset (nx, ny, nz, d)");
    }
    if (!std::isfinite(options.lensRadius) || options.lensRadius < 0.0f)
        throw Error(ErrorCode::BadArgument, "RenderOptions::lensRadius = " + std::to_string(options.lensRadius) +
                                            ": the lens radius must be finite and >= 0 (world units; 0 = pinhole, no depth of field)");
    if (options.lensRadius > 0.0f && !(std::isfinite(options.focusDistance) && options.focusDistance > 0.0f))
        throw Error(ErrorCode::BadArgument, "RenderOptions::focusDistance = " + std::to_string(options.focusDistance) +
                                            " with lensRadius " + std::to_string(options.lensRadius) +
                                            ": a lens needs a focus distance > 0 (world units in front of the eye)");
    if (!std::isfinite(options.opacityLod) || options.opacityLod < 0.0f || options.opacityLod > 4.0f)
        throw Error(ErrorCode::BadArgument, "RenderOptions::opacityLod = " + std::to_string(options.opacityLod) +
                                            ": give a strength in [0, 4] (0 = off, 1 = a level coarser per halving of the light left)");
    if (!std::isfinite(options.lightAngularRadius) || options.lightAngularRadius < 0.0f || options.lightAngularRadius > 0.5f)
        throw Error(ErrorCode::BadArgument, "RenderOptions::lightAngularRadius = " + std::to_string(options.lightAngularRadius) +
                                            ": give the light's angular radius in [0, 0.5] radians (0 = hard shadows)");
    checkLensMap(options);
    validateSpectralOptions(options.spectral);
    if (options.adaptiveResolution < 1 || options.adaptiveResolution > 8)
        throw Error(ErrorCode::BadArgument, "RenderOptions::adaptiveResolution = " + std::to_string(options.adaptiveResolution) +
                                            ": give 1 (off) to 8, the factor the width and height shrink by in motion");
    if (options.levelsAhead > GV_REQUEST_AHEAD_MASK)
        throw Error(ErrorCode::BadArgument, "RenderOptions::levelsAhead = " + std::to_string(options.levelsAhead) +
                                            ": give 0 (one level per round) to 3, the levels a round may subdivide "
                                            "below the nodes rays asked to subdivide");

    const FeatureSwitch beam = options.beamPrepass;
    if (beam != FeatureSwitch::Auto && beam != FeatureSwitch::Off && beam != FeatureSwitch::On)
        throw Error(ErrorCode::BadArgument, "RenderOptions::beamPrepass = " + std::to_string(int(beam)) +
                                            " is not a FeatureSwitch value: use Auto, Off or On");
}

// A thin lens needs an eye: an orthographic projection (w of clip space constant) has none.
void checkLens(const Camera& camera, const RenderOptions& options) {
    if (options.lensRadius > 0.0f && camera.projection[2][3] == 0.0f)
        throw Error(ErrorCode::BadArgument, "RenderOptions::lensRadius = " + std::to_string(options.lensRadius) +
                                            " with an orthographic projection: depth of field needs a perspective "
                                            "camera (set lensRadius to 0)");
}

} // namespace

// Coarse rounds read no depth inputs (their texels are the target's) and need the default cone,
// which apertureScale scales (a hook's own cone may ignore it); a target of a few coarse pixels
// gains nothing.
bool Volume::coarseFirstApplies(const RenderOptions& options, const RenderTarget& target) const {
    return options.mode == RenderMode::Quality && options.coarseFirst && !options.inputDepth && !options.inputNearDepth &&
           !options.freezeCache && !shading_.hookAperture && target.width() >= 8 * kCoarseFactor &&
           target.height() >= 8 * kCoarseFactor && options.maxQualityRounds >= 2;
}

FrameStats Volume::renderFrame(const Camera& camera, RenderTarget& target, const RenderOptions& options) {
    if (externalFrameOpen_)
        throw Error(ErrorCode::BadArgument, "Volume::renderFrame inside beginFrame/endFrame; call endFrame first");
    checkRenderOptions(options);
    checkLens(camera, options);
    checkLensMapSize(options, target.width(), target.height());
    const bool moved = !haveLastCamera_ || camera.model != lastCamera_.model || camera.view != lastCamera_.view ||
                       camera.projection != lastCamera_.projection;
    lastCamera_ = camera;
    haveLastCamera_ = true;
    // Depth inputs and a ray-map texture are the target's size, which the reduced frame is not.
    const bool reducible = !options.inputDepth && !options.inputNearDepth && options.lensMap.kind != LensMap::Kind::Texture;
    if (options.adaptiveResolution > 1 && moved && reducible) {
        // In motion: the frame at the reduced size (the cones follow its wider pixels), then
        // upsampled. The reduced render is an ordinary frame of this volume: production, stats.
        const uint32_t f = options.adaptiveResolution;
        const int w = int((uint32_t(target.width()) + f - 1) / f), h = int((uint32_t(target.height()) + f - 1) / f);
        if (!adaptiveTarget_ || adaptiveTarget_->width() != w || adaptiveTarget_->height() != h)
            adaptiveTarget_ = std::make_unique<RenderTarget>(w, h);
        RenderOptions reduced = options;
        reduced.adaptiveResolution = 1;
        FrameStats stats = renderFrame(camera, *adaptiveTarget_, reduced);
        const double start = nowMs();
        upsample(camera, *adaptiveTarget_, target);
        stats.renderMs += nowMs() - start;
        stats.renderScale = f;
        return stats;
    }
    const uint32_t maxDepth = options.maxDepth ? std::min(options.maxDepth, layout_.desc.maxDepth) : layout_.desc.maxDepth;
    if (overlapApplies(options)) return renderOverlapped(camera, target, options, maxDepth);
    drainOverlapped();
    const double start = nowMs();
    FrameStats stats;
    const uint32_t rounds = options.mode == RenderMode::Quality ? std::max(1u, options.maxQualityRounds) : 1u;
    uint32_t round = 0;
    // One round: render (partial: only the tiles whose rays met missing data in the last round),
    // then read its feedback, plan and produce; false when it asked for nothing or could serve
    // nothing. A partial round stamps only the tiles it draws: what the kept pixels use was
    // stamped by the last whole round (lastWhole) and counts as used for the cache manager
    // (usedSince_, feedbackRound), or the LRU would evict it to serve the tiles drawn and the
    // next whole round would ask for it again.
    const auto runRound = [&](RenderTarget& t, const RenderOptions& o, bool tracks, bool partialRound, uint32_t& lastWhole) {
        advanceFrame();
        if (!partialRound) lastWhole = frame_;
        usedSince_ = lastWhole;
        stats.converged = stats.starvedOnly = false;  // said of each round anew
        const double renderStart = nowMs();
        render(camera, t, o, maxDepth, stats,
               (tracks ? GV_FRAME_FLAG_TRACK_TILES : 0u) | (partialRound ? GV_FRAME_FLAG_REDO_TILES : 0u));
        stats.renderMs += nowMs() - renderStart;
        return feedbackRound(o, stats);
    };
    // Quality mode converges a coarse image first (RenderOptions::coarseFirst): a pixel of it
    // covers kCoarseFactor^2 of the target's, and its cones are the target's pixel footprints
    // (apertureScale / kCoarseFactor), so its rays ask for the levels the target's rays want,
    // for a sixteenth of the rays per round. The target's rounds then ask only for what the
    // coarse rays passed between (a half-size step between the two measured no faster).
    if (coarseFirstApplies(options, target)) {
        const int w = (target.width() + kCoarseFactor - 1) / kCoarseFactor,
                  h = (target.height() + kCoarseFactor - 1) / kCoarseFactor;
        if (!coarseTarget_ || coarseTarget_->width() != w || coarseTarget_->height() != h)
            coarseTarget_ = std::make_unique<RenderTarget>(w, h);
        RenderOptions coarse = options;
        // The cone is measured from the horizontal neighbour: a coarse pixel is target.width() / w
        // target pixels wide (a little under kCoarseFactor where the width is no multiple of it).
        coarse.apertureScale = options.apertureScale * float(w) / float(target.width());
        coarse.collectRenderStats = false;
        // After its first round, the coarse image too renders only the tiles that met missing
        // data; it is not shown, so a partial round that asks for nothing ends it.
        const bool coarseTracks = options.redoTiles;
        bool coarsePartial = false;
        // At most half the rounds: the target's own must still fit a tight maxQualityRounds.
        uint32_t coarseWholeFrame = 0;
        // It also ends once a round asks for less than 1/kCoarseTailDivisor of its busiest round:
        // the tail of a convergence is a few regions a round (rays near the silhouette that
        // finer data lets pass further), which the target's first round asks for anyway, in the
        // same render. On a 1080p sphere that cut 10 of 23 coarse rounds, for the same bricks.
        uint32_t mostAsked = 0;
        while (round + 1 < rounds && 2 * round < rounds) {
            ++stats.coarseRounds;
            ++round;
            if (!runRound(*coarseTarget_, coarse, coarseTracks, coarsePartial, coarseWholeFrame)) break;
            coarsePartial = coarseTracks;
            mostAsked = std::max(mostAsked, stats.lastRequests);
            if (uint64_t(stats.lastRequests) * kCoarseTailDivisor < mostAsked) break;
        }
        stats.converged = false;  // said of the coarse image: the target's rounds say it again
    }
    // The target's rounds. In quality mode a pixel whose ray met nothing missing asks for
    // nothing in the next round either (production only adds, and what the kept pixels use stays
    // cached: runRound), so a round after one that produced renders only the tiles (GV_BEAM_TILE^2 pixels)
    // where some ray met missing data (GV_FRAME_FLAG_REDO_TILES); the others keep their pixels.
    // Convergence is said by a whole render that asks for nothing: a partial round that asks
    // for nothing is followed by a whole one.
    bool partial = false;
    const bool tracksTiles = options.mode == RenderMode::Quality && options.redoTiles && !options.freezeCache;
    uint32_t wholeFrame = 0;
    for (; round < rounds; ++round) {
        if (partial) ++stats.partialRounds;
        if (!runRound(target, options, tracksTiles, partial, wholeFrame)) {
            // A partial round that asked for nothing (and could serve, so not starved): the
            // whole image says whether it is converged.
            if (partial && stats.converged && round + 1 < rounds) {
                partial = false;
                continue;
            }
            break;
        }
        partial = tracksTiles;
    }
    reportOutsideRays(stats);
    stats.tilesUsed = cache_->stats().tilesUsed;
    stats.slotsUsed = cache_->stats().slotsUsed;
    stats.totalMs = nowMs() - start;
    return stats;
}

// [SECTION] overlapped frames (RenderOptions::overlapProduction)
// Device-local pools only: there the rays' feedback is copied to mapped readbacks after the pass,
// so the CPU can read one frame's feedback while the GPU writes the next one's. (Mapped pools
// are written by the rays themselves.) The checking modes and render statistics read their
// results with the pass's own fence, and the other modes render several rounds per call.
bool Volume::overlapApplies(const RenderOptions& options) const {
    return options.overlapProduction && options.mode == RenderMode::Progressive && !options.freezeCache &&
           !options.collectRenderStats && !pools_->mapped() && !validate_ && !checkBounds_;
}

// Frame k: its render goes out on ring slot 1 + k % 2 of the frame block; then, while the GPU
// renders, the CPU reads frame k - 1's feedback, plans and produces (queued after this render,
// so this frame draws the cache as it was); then frame k's feedback copy and fence go out for
// the next call. The GPU runs: render k-1, production k-2, copy k-1, | render k, production k-1,
// copy k, | ... A plan may recycle what the render in flight reads: that render ends before
// the production that overwrites it starts (the render's barrier), and the rays of frame k that
// asked for what plan k - 1 served find it stale in plan k (the node has it by then).
FrameStats Volume::renderOverlapped(const Camera& camera, RenderTarget& target, const RenderOptions& options, uint32_t maxDepth) {
    const double start = nowMs();
    FrameStats stats;
    advanceFrame();
    usedSince_ = frame_;
    const double renderStart = nowMs();
    render(camera, target, options, maxDepth, stats, 0u, 1u + (frame_ & 1u));
    stats.renderMs = nowMs() - renderStart;  // the dispatch: the pass runs behind what follows
    if (overlapPending_) finishOverlapped(stats);
    finishRequests(options);
    pools_->copyFeedbackForCpu(cache_->tileEnd(), cache_->slotEnd());
    overlapFence_.insert();
    overlapPending_ = true;
    overlapFrame_ = frame_;
    overlapOptions_ = options;
    stats.rounds = 1;
    stats.frame = frame_;
    reportOutsideRays(stats);
    stats.tilesUsed = cache_->stats().tilesUsed;
    stats.slotsUsed = cache_->stats().slotsUsed;
    stats.totalMs = nowMs() - start;
    return stats;
}

void Volume::finishOverlapped(FrameStats& stats) {
    overlapPending_ = false;
    if (!overlapFence_.wait(30'000'000'000ull))
        throw Error(ErrorCode::GlError, "an overlapped render pass did not finish within 30 s (driver hang?)");
    gl::checkGlError("overlapped render pass");
    readPassWords(stats);
    GLuint64 elapsedNs = 0;
    glGetQueryObjectui64v(overlapTimerQueries_[overlapFrame_ & 1u], GL_QUERY_RESULT, &elapsedNs);
    stats.renderGpuMs = double(elapsedNs) * 1e-6;
    // The plan reads the stamps of the frame that wrote them.
    const uint32_t current = frame_;
    frame_ = overlapFrame_;
    usedSince_ = frame_;
    try {
        feedbackRound(overlapOptions_, stats);
    } catch (...) {
        frame_ = current;
        usedSince_ = current;
        throw;
    }
    frame_ = current;
    usedSince_ = current;
}

// The drained frame is planned and produced; its statistics are not reported (the call that
// drains it reports its own).
void Volume::drainOverlapped() {
    if (!overlapPending_) return;
    FrameStats drained;
    finishOverlapped(drained);
}

void Volume::beginFrame(const Camera& camera, int width, int height, const RenderOptions& options) {
    if (externalFrameOpen_) throw Error(ErrorCode::BadArgument, "Volume::beginFrame called twice; call endFrame in between");
    checkRenderOptions(options);
    checkLens(camera, options);
    if (width <= 0 || height <= 0)
        throw Error(ErrorCode::BadArgument, "Volume::beginFrame: the viewport must be at least 1 x 1 pixels");
    drainOverlapped();
    externalOptions_ = options;
    externalStart_ = nowMs();
    advanceFrame();
    usedSince_ = frame_;
    const uint32_t maxDepth = options.maxDepth ? std::min(options.maxDepth, layout_.desc.maxDepth) : layout_.desc.maxDepth;
    beginFrameBlock(camera, width, height, options, maxDepth, 0u);
    externalFrameOpen_ = true;
}

FrameStats Volume::endFrame() {
    if (!externalFrameOpen_) throw Error(ErrorCode::BadArgument, "Volume::endFrame without beginFrame");
    externalFrameOpen_ = false;
    FrameStats stats;
    // The user's draws wrote usage stamps and requests through image/buffer stores.
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    finishFeedback(stats, "the frame's draws", externalOptions_);
    reportOutsideRays(stats);
    if (!stats.raysMade && !warnedNoRays_) {
        logWarning("volume: the draws between beginFrame and endFrame made no ray, so they asked for nothing and the frame "
                   "counts as converged: they covered no pixel. Set glViewport to the width x height given to beginFrame "
                   "(a fresh EGL context without a surface has a 0 x 0 viewport) and bind your framebuffer before drawing; "
                   "a volume out of view makes no ray either (warned once; FrameStats::raysMade)");
        warnedNoRays_ = true;
    }
    stats.renderMs = nowMs() - externalStart_;
    feedbackRound(externalOptions_, stats);
    stats.tilesUsed = cache_->stats().tilesUsed;
    stats.slotsUsed = cache_->stats().slotsUsed;
    stats.totalMs = nowMs() - externalStart_;
    return stats;
}

// One round's CPU side after a pass: read the feedback, plan, produce. False when the frame is
// done (converged, frozen, or nothing could be served).
bool Volume::feedbackRound(const RenderOptions& options, FrameStats& stats) {
    ++stats.rounds;
    stats.frame = frame_;
    stats.bricksConstant += collectGpuResults();
    if (validate_) collectValidation(&stats);
    if (checkBounds_) collectBounds(&stats);
    if (options.freezeCache) {
        stats.converged = true;
        return false;
    }

    // Requests and usage, straight from the mapped buffers (the fence made them visible).
    const uint32_t* req = pools_->requestsCpu();
    const uint32_t count = req[0];
    const uint32_t capacity = layout_.desc.requestCapacity;
    const uint32_t kept = std::min(count, capacity);
    requestScratch_.resize(kept);
    for (uint32_t i = 0; i < kept; ++i) {
        const uint32_t w0 = req[GV_REQUEST_HEADER_WORDS + i * GV_REQUEST_ENTRY_WORDS];
        float distance;
        std::memcpy(&distance, &req[GV_REQUEST_HEADER_WORDS + i * GV_REQUEST_ENTRY_WORDS + 1], 4);
        requestScratch_[i] = {NodeId{w0 & GV_REQUEST_NODE_MASK}, RequestKind(w0 >> GV_REQUEST_KIND_SHIFT), distance,
                              (w0 >> GV_REQUEST_AHEAD_SHIFT) & GV_REQUEST_AHEAD_MASK};
    }
    stats.lastRequests = count;
    stats.raysTruncated = req[GV_REQUEST_TRUNCATED_WORD];
    if (count == 0 && stats.raysTruncated == 0) {
        stats.converged = true;
        return false;
    }
    if (usedSince_ != frame_) {
        // A partial round (renderFrame): stamps since the last whole round count as this frame's.
        uint32_t* u = pools_->usageCpuWritable();
        const uint32_t window = frame_ - usedSince_;
        const auto carry = [&](uint32_t* first, uint32_t n) {
            for (uint32_t i = 0; i < n; ++i)
                if (frame_ - first[i] <= window) first[i] = frame_;
        };
        carry(u, cache_->tileEnd());
        carry(u + layout_.tileCount, cache_->slotEnd());
    }
    usedSince_ = frame_ + 1;  // one round only: renderFrame sets it for each
    const uint32_t* usage = pools_->usageCpu();
    FrameInput input{frame_, requestScratch_.data(), requestScratch_.size(), count - kept, usage, usage + layout_.tileCount};
    const double planStart = nowMs();
    const Plan& plan = cache_->plan(input);
    const double roundPlanMs = nowMs() - planStart;
    const CacheStats cs = cache_->stats();  // this round's plan (predicted subdivisions re-plan: produce)
    const PlanTimings planTimings = cache_->timings();
    stats.planMs += roundPlanMs;
    const double productionStart = nowMs();
    if (!productionQuery_) glCreateQueries(GL_TIME_ELAPSED, 1, &productionQuery_);
    glBeginQuery(GL_TIME_ELAPSED, productionQuery_);
    // Oracles mark nodes TERMINAL at the tree's depth, never at this call's maxDepth (a
    // per-render limit must not become a permanent property of the nodes).
    try {
        produce(plan, options, layout_.desc.maxDepth, stats);
    } catch (...) {
        glEndQuery(GL_TIME_ELAPSED);
        throw;
    }
    glEndQuery(GL_TIME_ELAPSED);
    stats.productionMs += nowMs() - productionStart;
    // Read after the next pass's fence, not here: waiting for the result now would make
    // every frame wait for its own production instead of overlapping it with the caller.
    productionQueryPending_ = true;

    stats.requests += cs.requests;
    stats.served += cs.served;
    stats.subdivisions += cs.subdivisions;
    stats.loads += cs.loads;
    stats.starved += cs.starved;
    stats.deferred += cs.deferred;
    stats.overflowed += cs.overflowed;
    stats.tilesEvicted += cs.tilesEvicted;
    stats.slotsEvicted += cs.slotsEvicted;
    // Nothing could be served (cache full of this frame's data): more rounds cannot help.
    if (logEnabled(LogLevel::Debug))  // one line per round: where a convergence's rounds go
        logDebug("round " + std::to_string(stats.rounds) + " (frame " + std::to_string(frame_) + "): " +
                 std::to_string(cs.requests) + " requests, " + std::to_string(cs.subdivisions) + " subdivisions, " +
                 std::to_string(cs.loads) + " loads, " + std::to_string(cs.stale) + " stale, " +
                 std::to_string(cs.starved) + " starved; plan " + std::to_string(roundPlanMs) + " ms (usage scan " +
                 std::to_string(planTimings.usageScan) + ", classify " + std::to_string(planTimings.classify) +
                 ", sort " + std::to_string(planTimings.sort) + ", serve " + std::to_string(planTimings.serve) +
                 "), production " +
                 std::to_string(nowMs() - productionStart) + " ms (CPU side)");
    if (cs.served == 0 && cs.starved != 0) {
        stats.starvedOnly = true;
        noteShortfall(cs);
    }
    return cs.served != 0;
}

// A round that served nothing: the view needs more than the pools hold. Warned once (a frame
// loop would otherwise starve silently for ever), with what was held and what was refused.
void Volume::noteShortfall(const CacheStats& cs) {
    const bool first = !shortfall_.happened;
    shortfall_.happened = true;
    shortfall_.slotCapacity = layout_.brickCount - 1;  // slot 0 is the null brick
    shortfall_.tileCapacity = layout_.tileCount - 1;   // tile 0 is the null tile
    shortfall_.slotsUsed = std::max(shortfall_.slotsUsed, cs.slotsUsed);
    shortfall_.tilesUsed = std::max(shortfall_.tilesUsed, cs.tilesUsed);
    shortfall_.loadsRefused = std::max(shortfall_.loadsRefused, cs.starvedLoads);
    shortfall_.subdivisionsRefused = std::max(shortfall_.subdivisionsRefused, cs.starvedSubdivisions);
    if (!first) return;
    std::string what;
    if (cs.starvedLoads)
        what += "the view holds " + std::to_string(cs.slotsUsed) + " of " + std::to_string(shortfall_.slotCapacity) +
                " brick slots and asked for " + std::to_string(cs.starvedLoads) +
                " more (raise TreeDesc::brickPoolBytes or brickCount to at least " +
                std::to_string(uint64_t(cs.slotsUsed) + cs.starvedLoads + 1) + " slots)";
    if (cs.starvedSubdivisions)
        what += std::string(what.empty() ? "" : "; ") + "it holds " + std::to_string(cs.tilesUsed) + " of " +
                std::to_string(shortfall_.tileCapacity) + " node tiles and asked for " +
                std::to_string(cs.starvedSubdivisions) + " more (raise TreeDesc::nodePoolBytes or tileCount)";
    logWarning("volume: the cache is too small for this view, requests starve and the frame cannot converge: " + what +
               ". FrameStats::starvedOnly marks such rounds; a lower RenderOptions::maxDepth or lodBias also needs less");
}

// After a pass (the GPU idle): the frame block says no frame is open, which turns feedback off
// and makes each ray made on it count itself (GV_FRAME_FLAG_CLOSED). Only the flags word changes, so
// a GV_NO_FEEDBACK shader still draws the last frame's camera.
void Volume::closeFrameBlock() {
    // From the CPU's copy: the mapping is write-only (and write-combined) for the CPU.
    frameFlags_ |= GV_FRAME_FLAG_NO_FEEDBACK | GV_FRAME_FLAG_CLOSED;
    std::memcpy(reinterpret_cast<uint8_t*>(pools_->frameBlock()) + offsetof(FrameUniforms, flags), &frameFlags_, 4);
}

// The first `words` words of the request header: no requests, the capacity, no truncated rays,
// then zeros.
void Volume::resetRequestHeader(uint32_t words) {
    uint32_t header[GV_REQUEST_HEADER_WORDS] = {};
    header[1] = layout_.desc.requestCapacity;
    pools_->requests().upload(0, size_t(words) * 4, header);
}

// A march whose GV_DEFINES_HASH is not this volume's left its hash in the request header (since
// the last pass: in this frame's draws, or outside a frame): its rays drew nothing. Always an
// error - unlike a draw outside a frame, it never draws what the user meant.
void Volume::checkShaderDefines() {
    const uint32_t compiled = pools_->requestsCpu()[GV_REQUEST_DEFINES_WORD];
    if (compiled == 0u) return;
    const uint32_t zero = 0u;
    pools_->requests().upload(GV_REQUEST_DEFINES_WORD * 4, 4, &zero);  // reported once
    char hashes[64];
    std::snprintf(hashes, sizeof hashes, "0x%08X, but this volume's is 0x%08X", unsigned(compiled), unsigned(definesHash_));
    throw Error(ErrorCode::BadArgument,
                std::string("volume: a shader marched this volume's pools with GV_DEFINES_HASH ") + hashes +
                    ": it was compiled with another volume's defines (or with defines from before a change), or "
                    "drawn while this volume's pools were bound in place of its own volume's (another volume's "
                    "beginFrame or bindPools came last), so its rays would misread the pools and drew nothing. "
                    "Compile it with the Volume::glslDefines() of the volume it draws, and draw it between that "
                    "volume's beginFrame and endFrame (docs/glsl-api.md, Defines)");
}

// Moves the rays counted outside a frame into `stats`; the first time, says what happened.
void Volume::reportOutsideRays(FrameStats& stats) {
    stats.raysOutsideFrame = raysOutsideFrame_;
    if (raysOutsideFrame_ == 0) return;
    const std::string message =
        "volume: " + std::to_string(raysOutsideFrame_) +
        " rays were made for this volume while no frame was open (a draw after endFrame or renderFrame, or "
        "before the first beginFrame): they asked for nothing and drew stale or missing data. Draw between "
        "Volume::beginFrame and endFrame, or compile the shader with GV_NO_FEEDBACK to draw what is cached";
    raysOutsideFrame_ = 0;
#ifndef NDEBUG
    throw Error(ErrorCode::BadArgument, message);  // debug builds: at the first frame that sees it
#else
    if (!warnedOutside_) logWarning(message + " (warned once; FrameStats::raysOutsideFrame counts them)");
    warnedOutside_ = true;
#endif
}

// Writes the frame block for a camera and a viewport, resets the request buffer and binds the
// pools: what any pass that runs the GLSL library needs, the library's own or the user's.
void Volume::beginFrameBlock(const Camera& camera, int width, int height, const RenderOptions& options,
                             uint32_t maxDepth, uint32_t passFlags, uint32_t frameSlot) {
    const glm::mat4 clipFromTree = camera.projection * camera.view * camera.model;
    FrameUniforms u{};
    // For the world-space shading of a model that stretches an axis (GV_STRETCHED_MODEL):
    // stretching tilts tree-space gradients, which only the inverse transpose turns back into
    // surface normals.
    u.worldFromTree = camera.model;
    const glm::mat3 m3(camera.model);
    u.normalFromTree = glm::determinant(m3) != 0.0f ? glm::mat4(glm::transpose(glm::inverse(m3))) : glm::mat4(1.0f);
    u.treeFromNdc = glm::inverse(clipFromTree);
    u.clipFromTree = clipFromTree;
    const float w = float(width), h = float(height);
    u.viewport = glm::vec4(w, h, 1.0f / w, 1.0f / h);
    u.lightDir = glm::vec4(glm::normalize(options.lightDirection), options.ambient);
    u.frame = frame_;
    u.maxDepth = maxDepth;
    u.requestCapacity = layout_.desc.requestCapacity;
    u.definesCheck = glm::uvec4(definesHash_, 0u, 0u, 0u);
    u.flags = (options.inputDepth ? GV_FRAME_FLAG_INPUT_DEPTH : 0u) |
              (options.inputNearDepth ? GV_FRAME_FLAG_INPUT_NEAR_DEPTH : 0u) |
              (options.freezeCache ? GV_FRAME_FLAG_NO_FEEDBACK : 0u) |
              (options.askAhead ? 0u : GV_FRAME_FLAG_NO_ASK_AHEAD) |
              (beamApplies(options) ? GV_FRAME_FLAG_BEAM : 0u) | passFlags;  // these two read by render.comp only
    u.opacityThreshold = options.opacityThreshold;
    u.lodBias = options.lodBias;
    u.stepFactor = options.stepFactor;
    u.apertureScale = options.apertureScale;
    u.shading = glm::vec4(options.specular, options.shininess, options.opacityLod, std::tan(options.lightAngularRadius));
    u.transfer = glm::vec4(transfer_.domainMin, 1.0f / (transfer_.domainMax - transfer_.domainMin), transfer_.opacityLength, 0.0f);
    // World planes as (n, -d): a point is cut where dot(plane, (x, 1)) > 0. They stay in world
    // space so that every draw turns them into its own tree space (gv_clip_ray_to_world_planes
    // with its model: the frame camera's, or an instance's).
    u.clipInfo = glm::uvec4(uint32_t(options.clipPlanes.size()), 0u, 0u, 0u);
    if (options.lensRadius > 0.0f) {
        // The focal plane: perpendicular to the view axis, focusDistance in front of the eye
        // (world), turned into tree space (a point x_w = M x_t is on it where dot(M^T n, x_t) +
        // w = 0). The radius in tree units: world lengths shrink by the model's scale (the cube
        // root of its volume change, for a model that stretches an axis).
        const glm::mat4 worldFromView = glm::inverse(camera.view);
        const glm::vec3 eye(worldFromView[3]);
        const glm::vec3 forward = -glm::normalize(glm::vec3(worldFromView[2]));
        const glm::vec3 onPlane = eye + options.focusDistance * forward;
        const glm::vec4 worldPlane(forward, -glm::dot(forward, onPlane));
        u.lensPlane = glm::transpose(camera.model) * worldPlane;
        const float scale = std::cbrt(std::abs(glm::determinant(glm::mat3(camera.model))));
        u.lens = glm::vec4(options.lensRadius / scale, 0.0f, 0.0f, 0.0f);
    }
    for (size_t i = 0; i < options.clipPlanes.size(); ++i) {
        const glm::vec4& p = options.clipPlanes[i];
        u.clipPlanes[i] = glm::vec4(glm::vec3(p), -p.w);
    }
    const LensMap& lensMap = options.lensMap;
    u.treeFromEye = glm::inverse(camera.view * camera.model);
    if (lensMap.kind == LensMap::Kind::Fisheye) u.rayMap = glm::vec4(0.5f * lensMap.fieldOfView, 0.0f, 0.0f, 0.0f);
    if (lensMap.kind == LensMap::Kind::Magnifier)
        u.rayMap = glm::vec4(lensMap.magnifierCentre, lensMap.magnifierRadius, lensMap.zoom);
    if (lensMap.kind == LensMap::Kind::Texture) {
        if (lensMap.directions) lensMap.directions->bindUnit(GV_TEXTURE_RAY_MAP);
        if (lensMap.origins) {
            lensMap.origins->bindUnit(GV_TEXTURE_RAY_ORIGINS);
            u.flags |= GV_FRAME_FLAG_RAY_ORIGINS;
        }
    }
    if (frameSlot == 0) {
        // The user's own GL work may still read the frame block or the pools (gv/frame.glsl in
        // their shaders): wait for it before the CPU writes the mapped buffers.
        fence_.insert();
        waitForGpu("work queued before the render pass");
        std::memcpy(pools_->frameBlock(), &u, sizeof u);
        frameFlags_ = u.flags;
    } else {
        // An overlapped frame's ring slot: the render that read it last, two frames ago, ended
        // before the fence the previous call waited for (renderOverlapped). Slot 0, which user
        // draws see, stays closed.
        std::memcpy(pools_->frameBlock(frameSlot), &u, sizeof u);
    }
    // Words 0..3 only: the outside-ray counter runs on (finishFeedback reads how far), and a
    // defines mismatch reported since the last pass stays for checkShaderDefines. (Device-local
    // pools: an upload, ordered after the copy of the last pass's requests.)
    resetRequestHeader(GV_REQUEST_RESET_WORDS);
    bindPools();
    if (frameSlot != 0) pools_->bindFrameBlock(frameSlot);
    if (transferLut_.id()) transferLut_.bindUnit(GV_TEXTURE_TRANSFER);
}

// The next frame number. A subdivision's request stamp keeps the frame's low 30 bits (beside the
// levels ahead, gv/layout.glsl), so before they wrap to 0 - which the stamps' cleared value
// would match - the stamps are cleared and the frame skips two numbers (an overlapped frame's
// ring slot follows the frame's parity).
void Volume::advanceFrame() {
    ++frame_;
    if ((frame_ & GV_REQUEST_STAMP_FRAME_MASK) != 0u) return;
    drainOverlapped();
    pools_->clearRequestStamps();
    frame_ += 2;
}

// Whether a round of these options may make levels ahead: not in time-budget mode (its production
// is cut by time), not for producers that read their parent's brick (readsParentBricks_), nor under
// per-frame subdivision budgets (CacheDesc: each re-plan would serve another budget's worth).
bool Volume::predictsLevels(const RenderOptions& options) const {
    return options.levelsAhead > 0 && options.mode != RenderMode::TimeBudget && !readsParentBricks_ &&
           cache_->desc().maxSubdivisionsPerFrame == 0;
}

// After a pass that asked, for rounds that may make levels ahead: the largest levels ahead any ray
// wanted, from each subdivision's stamp into its request entry (request_ahead.comp), so what the
// CPU predicts does not depend on which ray won the entry.
void Volume::finishRequests(const RenderOptions& options) {
    if (!predictsLevels(options)) return;
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    bindPools();
    requestAheadProgram_->use();
    glDispatchCompute((layout_.desc.requestCapacity + 63) / 64, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

// After the pass that wrote requests and usage stamps: brings them to the CPU and waits for them.
void Volume::finishFeedback(FrameStats& stats, const char* what, const RenderOptions& options) {
    finishRequests(options);
    pools_->copyFeedbackForCpu(cache_->tileEnd(), cache_->slotEnd());
    fence_.insert();
    waitForGpu(what);
    gl::checkGlError(what);
    closeFrameBlock();
    readPassWords(stats);
}

// What a finished pass left in the request header, and the production timer of the round before.
void Volume::readPassWords(FrameStats& stats) {
    // Rays made on the closed frame block before this pass (user draws outside beginFrame /
    // endFrame) counted themselves in a word that only runs on: what it gained since the last
    // look, reported by this frame's stats. From the feedback just read, with no extra readback.
    const uint32_t outside = pools_->requestsCpu()[GV_REQUEST_OUTSIDE_WORD];
    raysOutsideFrame_ += uint32_t(outside - outsideSeen_);  // wraps like the counter
    outsideSeen_ = outside;
    stats.raysMade = pools_->requestsCpu()[GV_REQUEST_RAYS_WORD] != 0u;
    checkShaderDefines();
    if (productionQueryPending_) {  // the previous round's production, done before this pass
        GLuint64 productionNs = 0;
        glGetQueryObjectui64v(productionQuery_, GL_QUERY_RESULT, &productionNs);
        stats.productionGpuMs += double(productionNs) * 1e-6;
        productionQueryPending_ = false;
    }
}

void Volume::render(const Camera& camera, RenderTarget& target, const RenderOptions& options, uint32_t maxDepth,
                    FrameStats& stats, uint32_t passFlags, uint32_t frameSlot) {
    beginFrameBlock(camera, target.width(), target.height(), options, maxDepth, passFlags, frameSlot);
    // The renderer in variants made when first needed, so that what a render does not use is
    // compiled out (on llvmpipe, unused code behind a uniform branch still cost 12 %): with
    // statistics, lit in world space for a model that stretches an axis (GV_STRETCHED_MODEL),
    // with clip planes (GV_CLIP_PLANES).
    const bool withStats = options.collectRenderStats, stretched = modelStretches(camera.model),
               clipped = !options.clipPlanes.empty(), lens = options.lensRadius > 0.0f, opacityLod = options.opacityLod > 0.0f,
               shadows = options.shadows && !stretched;  // a stretched model is lit in world space: not yet shadowed
    const uint32_t rayMap = uint32_t(options.lensMap.kind);  // LensMap::Kind = GV_RAY_MAP_* (0 = none)
    const uint32_t bands = options.spectral.bands;  // 0 = RGB
    const uint32_t key = (withStats ? 1u : 0u) | (stretched ? 2u : 0u) | (clipped ? 4u : 0u) | (lens ? 8u : 0u) |
                         (opacityLod ? 16u : 0u) | (shadows ? 32u : 0u) | rayMap << 6 | bands << 9 |
                         (options.levelBlend ? 0u : 1u << 14);
    const gl::Program*& program = renderPrograms_[key];
    if (!program) {
        gl::Defines defines = renderDefines();
        if (withStats) defines.emplace_back("GV_RENDER_STATS", "1");
        if (stretched) defines.emplace_back("GV_STRETCHED_MODEL", "1");
        if (clipped) defines.emplace_back("GV_CLIP_PLANES", "1");
        if (lens) defines.emplace_back("GV_LENS", "1");
        if (opacityLod) defines.emplace_back("GV_OPACITY_LOD", "1");
        if (shadows) defines.emplace_back("GV_SHADOWS", "1");
        if (rayMap) defines.emplace_back("GV_RAY_MAP", std::to_string(rayMap) + "u");
        if (bands) defines.emplace_back("GV_SPECTRAL_BANDS", std::to_string(bands) + "u");
        if (!options.levelBlend) defines.emplace_back("GV_NO_LEVEL_BLEND", "1");
        program = &programs_.compute("gv/render.comp", defines);
    }
    gl::Texture* spectralBands = nullptr;
    if (bands) {
        // The bands four to a layer, radiance layers first, then transmittance.
        const int layers = int(2 * ((bands + 3) / 4));
        spectralBands = &spectralBands_[&target == coarseTarget_.get() ? 1 : 0];
        const gl::TextureDesc& have = spectralBands->desc();
        if (!spectralBands->id() || have.width != target.width() || have.height != target.height() || have.depth != layers)
            *spectralBands = gl::Texture({GL_TEXTURE_2D_ARRAY, GL_RGBA32F, target.width(), target.height(), layers, 1,
                                          GL_NEAREST, "gv-spectral-bands"});
        spectralBands->bindImage(GV_IMAGE_BANDS, GL_WRITE_ONLY);
        uploadSpectralParams(options.spectral, spectralParams_, spectralUploaded_);
    }
    if (withStats) {
        if (!renderStats_.id()) renderStats_ = makeMappedBuffer(4 * 4, true, "gv-render-stats");
        std::memset(renderStats_.mapped(), 0, 4 * 4);
        renderStats_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_RENDER_STATS);
    }
    program->use();
    setHookUniforms(*program);
    target.color.bindImage(GV_IMAGE_COLOR, GL_WRITE_ONLY);
    target.depth.bindImage(GV_IMAGE_DEPTH, GL_WRITE_ONLY);
    if (options.inputDepth) options.inputDepth->bindUnit(GV_TEXTURE_INPUT_DEPTH);
    if (options.inputNearDepth) options.inputNearDepth->bindUnit(GV_TEXTURE_INPUT_NEAR_DEPTH);
    const int tilesX = int((uint32_t(target.width()) + GV_BEAM_TILE - 1) / GV_BEAM_TILE),
              tilesY = int((uint32_t(target.height()) + GV_BEAM_TILE - 1) / GV_BEAM_TILE);
    if (passFlags & (GV_FRAME_FLAG_TRACK_TILES | GV_FRAME_FLAG_REDO_TILES)) {
        // One image for the coarse target, one for the others, so they do not take turns.
        gl::Texture& tileRounds = tileRounds_[&target == coarseTarget_.get() ? 1 : 0];
        if (tileRounds.width() != tilesX || tileRounds.height() != tilesY) {
            tileRounds = gl::Texture({GL_TEXTURE_2D, GL_R32UI, tilesX, tilesY, 1, 1, GL_NEAREST, "gv-tile-rounds"});
            const GLuint zero = 0;
            glClearTexImage(tileRounds.id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
        }
        tileRounds.bindImage(GV_IMAGE_TILE_ROUNDS, GL_READ_WRITE);
    }
    GLuint& query = frameSlot == 0 ? timerQuery_ : overlapTimerQueries_[frame_ & 1u];
    if (!query) glCreateQueries(GL_TIME_ELAPSED, 1, &query);
    glBeginQuery(GL_TIME_ELAPSED, query);  // the beam pre-pass included: it is the render's
    if (beamApplies(options)) {
        if (beamStarts_.width() != tilesX || beamStarts_.height() != tilesY)
            beamStarts_ = gl::Texture({GL_TEXTURE_2D, GL_R32F, tilesX, tilesY, 1, 1, GL_NEAREST, "gv-beam-starts"});
        if (!beamProgram_) beamProgram_ = &programs_.compute("gv/beam.comp", renderDefines());
        beamProgram_->use();
        setHookUniforms(*beamProgram_);
        beamStarts_.bindImage(GV_IMAGE_BEAM, GL_WRITE_ONLY);
        glDispatchCompute(GLuint((tilesX + 7) / 8), GLuint((tilesY + 7) / 8), 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        program->use();
        beamStarts_.bindImage(GV_IMAGE_BEAM, GL_READ_ONLY);
    }
    glDispatchCompute(GLuint((uint32_t(target.width()) + renderGroupWidth_ - 1) / renderGroupWidth_),
                      GLuint((uint32_t(target.height()) + renderGroupHeight_ - 1) / renderGroupHeight_), 1);
    if (spectralBands) {
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        runSpectralDisplay(options, target, *spectralBands);
    }
    glEndQuery(GL_TIME_ELAPSED);
    // Outputs are read next by texture fetches (another volume's input depth, user shaders),
    // framebuffer blits, readbacks and the feedback copies below.
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                    GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT |
                    GL_BUFFER_UPDATE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
    if (frameSlot != 0) {
        // Overlapped: the next call reads this pass's feedback. User draws see slot 0, closed.
        pools_->bindFrameBlock(0);
        return;
    }
    finishFeedback(stats, "render pass", options);
    GLuint64 elapsedNs = 0;
    glGetQueryObjectui64v(timerQuery_, GL_QUERY_RESULT, &elapsedNs);  // ready: the fence passed
    stats.renderGpuMs = double(elapsedNs) * 1e-6;
    if (options.collectRenderStats) {
        const uint32_t* c = renderStats_.mappedAs<const uint32_t>();
        stats.statRays = c[0];
        stats.samplesPerRay = c[0] ? double(c[1]) / c[0] : 0.0;
        stats.descentsPerRay = c[0] ? double(c[2]) / c[0] : 0.0;
        stats.nodeVisitsPerRay = c[0] ? double(c[3]) / c[0] : 0.0;
    }
}

// Adaptive resolution's upsampling (gv/upsample.comp): the reduced frame into the target.
void Volume::upsample(const Camera& camera, const RenderTarget& from, RenderTarget& to) {
    if (!upsampleProgram_) upsampleProgram_ = &programs_.compute("gv/upsample.comp", {});
    upsampleProgram_->use();
    const glm::mat4 viewFromNdc = glm::inverse(camera.projection);
    glUniformMatrix4fv(upsampleProgram_->uniform("u_view_from_ndc"), 1, GL_FALSE, &viewFromNdc[0][0]);
    from.color.bindUnit(GV_TEXTURE_UPSAMPLE_COLOR);
    from.depth.bindUnit(GV_TEXTURE_UPSAMPLE_DEPTH);
    to.color.bindImage(GV_IMAGE_COLOR, GL_WRITE_ONLY);
    to.depth.bindImage(GV_IMAGE_DEPTH, GL_WRITE_ONLY);
    glDispatchCompute(GLuint((to.width() + 7) / 8), GLuint((to.height() + 7) / 8), 1);
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                    GL_FRAMEBUFFER_BARRIER_BIT);
    gl::checkGlError("adaptive resolution upsampling");
}

// The spectral display pass (gv/spectral_display.comp): the bands into the target's colour.
void Volume::runSpectralDisplay(const RenderOptions& options, RenderTarget& target, gl::Texture& bands) {
    const uint32_t k = options.spectral.bands;
    const gl::Program*& program = spectralDisplay_[k];
    if (!program)
        program = &programs_.compute("gv/spectral_display.comp", {{"GV_SPECTRAL_BANDS", std::to_string(k) + "u"}});
    program->use();
    bands.bindImage(GV_IMAGE_BANDS, GL_READ_ONLY);
    target.color.bindImage(GV_IMAGE_COLOR, GL_WRITE_ONLY);
    glDispatchCompute(GLuint((target.width() + 7) / 8), GLuint((target.height() + 7) / 8), 1);
}

// GPU bricks of the previous round that turned out uniform: their slots go back to the cache.
// Returns how many (they were counted as produced when their job ran).
uint32_t Volume::collectGpuResults() {
    const std::vector<NodeId> uniform = executor_->collectGpuResults();
    for (NodeId n : uniform) cache_->releaseBrick(n);
    return uint32_t(uniform.size());
}

// [SECTION] production
void Volume::produce(const Plan& plan, const RenderOptions& options, uint32_t maxDepth, FrameStats& stats) {
    ExecuteOptions eo;
    eo.maxDepth = maxDepth;
    eo.timeBudget = options.mode == RenderMode::TimeBudget;
    eo.budgetMs = options.productionBudgetMs;
    const bool predicts = predictsLevels(options) &&
                          std::any_of(plan.subdivisions.begin(), plan.subdivisions.end(),
                                      [](const Subdivision& s) { return s.levelsAhead > 0; });
    if (!predicts) {
        takeOutcome(executor_->execute(plan, eo), stats);
        return;
    }
    // The plan's nodes first, then the levels made ahead, each a plan of nodes whose node pass the
    // next one waits for, then the first plan's bricks: so those waits do not queue behind them.
    eo.childWords = eo.deferBricks = true;
    predictedFrom_.assign(plan.subdivisions.begin(), plan.subdivisions.end());
    ExecuteOutcome out = executor_->execute(plan, eo);
    std::exception_ptr error;
    try {
        takeOutcome(out, stats);
        if (out.cancelledSubdivisions.empty()) predictLevels(options, out, eo, stats);
    } catch (...) {
        error = std::current_exception();
    }
    takeOutcome(executor_->executeDeferredBricks(), stats);  // also after an error: the loads were planned
    if (error) std::rethrow_exception(error);
}

// Predicted subdivisions (RenderOptions::levelsAhead): the data children of the tiles just made
// (`made`'s outcome) are subdivided now, while the rays that asked wanted levels below them,
// instead of waiting a round each for a ray to find them childless. Nodes only, from free tiles only.
void Volume::predictLevels(const RenderOptions& options, ExecuteOutcome made, const ExecuteOptions& eo, FrameStats& stats) {
    const uint32_t npt = layout_.nodesPerTile;
    for (uint32_t step = 0; step < options.levelsAhead; ++step) {
        predictedScratch_.clear();
        for (size_t i = 0; i < predictedFrom_.size(); ++i) {
            const Subdivision& s = predictedFrom_[i];
            if (s.levelsAhead == 0) continue;
            for (uint32_t c = 0; c < npt; ++c) {
                const uint32_t word = made.childWords[i * npt + c];
                const bool subdividable = (word & GV_NODE_HAS_DATA_BIT) != 0u &&
                                          (word & (GV_NODE_TERMINAL_BIT | GV_NODE_CONSTANT_BIT)) == 0u;
                if (subdividable)
                    predictedScratch_.push_back({NodeId{s.tile.index * npt + c}, RequestKind::Subdivide, 0.0f, s.levelsAhead - 1});
            }
        }
        if (predictedScratch_.empty()) return;
        FrameInput input{frame_, predictedScratch_.data(), predictedScratch_.size(), 0, nullptr, nullptr, true};
        const double planStart = nowMs();
        const Plan& next = cache_->plan(input);
        stats.planMs += nowMs() - planStart;
        const CacheStats& cs = cache_->stats();
        stats.predictedSubdivisions += cs.subdivisions;
        stats.subdivisions += cs.subdivisions;
        stats.served += cs.served;
        if (logEnabled(LogLevel::Debug))
            logDebug("  predicted level " + std::to_string(step + 1) + ": " + std::to_string(predictedScratch_.size()) +
                     " nodes, " + std::to_string(cs.subdivisions) + " subdivided, " + std::to_string(cs.deferred) +
                     " without a free tile");
        if (next.subdivisions.empty()) return;
        predictedFrom_.assign(next.subdivisions.begin(), next.subdivisions.end());
        made = executor_->execute(next, eo);
        takeOutcome(made, stats);
        if (!made.cancelledSubdivisions.empty()) return;
    }
}

// What one execution leaves for the cache and the frame's statistics. The executor cannot reach
// the cache, so nothing took a cut job's tile or slot while it ran: giving them back now, after
// the execution, is as safe as giving each back when it was cut.
void Volume::takeOutcome(const ExecuteOutcome& out, FrameStats& stats) {
    cache_->cancel(out.cancelledSubdivisions, out.cancelledLoads);
    stats.cancelled += out.cancelledSubdivisions.size() + out.cancelledLoads.size();
    for (NodeId n : out.uniformBricks) cache_->releaseBrick(n);
    stats.nodesProduced += out.nodesProduced;
    stats.bricksProduced += out.bricksProduced;
    stats.bricksConstant += out.uniformBricks.size();
    stats.bytesUploaded += out.bytesUploaded;
    // A producer that threw had its jobs cancelled like unfinished ones and the rest published,
    // so the volume stays consistent; the caller still learns about the failure.
    if (out.error) std::rethrow_exception(out.error);
}

} // namespace gv
