#include "gv/plan_executor.hpp"

#include "gv/clock.hpp"
#include "gv/error.hpp"
#include "gv/gpu_pools.hpp"
#include "gv/node_words.hpp"
#include "gv/worker_pool.hpp"

#include <algorithm>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

namespace gv {

using namespace layout;

namespace {

uint32_t floatBits(float f) {
    uint32_t w;
    std::memcpy(&w, &f, 4);
    return w;
}

// Node words for an oracle answer: the function produce_nodes.comp calls (gv/node_words.glsl).
void nodeWordsFor(const NodeAnswer& a, uint32_t level, uint32_t maxDepth, uint32_t& x, uint32_t& y) {
    const uint32_t answer = uint32_t(a.kind) | (a.kind == NodeKind::Data && a.terminal ? GV_ANSWER_TERMINAL_FLAG : 0u);
    gv_node_words_for_answer(answer, a.constantValue, level, maxDepth, x, y);
}

// node_ops.comp's work for pools the CPU maps directly, with the same function.
void applyNodeOp(uint32_t* nodes, uint32_t node, uint32_t op, uint32_t a, uint32_t b) {
    uint32_t* w = nodes + size_t(node) * GV_NODE_WORDS;
    gv_apply_node_op(op, a, b, w[0], w[1]);
}

// One producer / upload job, laid out as GV_JOB_WORDS in gv/layout.glsl.
void encodeJob(uint32_t* j, uint32_t nodeOrTile, uint32_t slot, uint32_t level, uint32_t extra,
               const glm::vec3& boxMin, float size) {
    j[GV_JOB_NODE] = nodeOrTile;
    j[GV_JOB_SLOT] = slot;
    j[GV_JOB_LEVEL] = level;
    j[GV_JOB_EXTRA] = extra;
    j[GV_JOB_BOX_MIN + 0] = floatBits(boxMin.x);
    j[GV_JOB_BOX_MIN + 1] = floatBits(boxMin.y);
    j[GV_JOB_BOX_MIN + 2] = floatBits(boxMin.z);
    j[GV_JOB_BOX_SIZE] = floatBits(size);
}

} // namespace

bool isEmptyWord(ChannelFormat format, uint32_t word) {
    return format == ChannelFormat::RGBA8 ? (word >> 24) == 0u : word == 0u;
}

PlanExecutor::PlanExecutor(const PlanExecutorDesc& desc)
    : layout_(*desc.layout), pools_(*desc.pools), cpuProducer_(desc.cpuProducer), gpuProducer_(desc.gpuProducer),
      checkBounds_(desc.checkBounds), opsProgram_(desc.opsProgram), scatterProgram_(desc.scatterProgram),
      occupancyProgram_(desc.occupancyProgram),
      produceNodesProgram_(desc.produceNodesProgram), produceBrickProgram_(desc.produceBrickProgram),
      bindPools_(desc.bindPools), checkAnswer_(desc.checkAnswer) {
    if (cpuProducer_) workers_ = std::make_unique<WorkerPool>(desc.workerThreads);
    if (cpuProducer_ && !pools_.bricksMapped())
        staging_ = makeMappedBuffer(size_t(layout_.desc.stagingBricks) * layout_.bytesPerBrick(), false, "gv-staging");
    if (gpuProducer_) {
        // Device-local: every node answer is an atomic on it, which in a mapped (host) buffer
        // would cross the bus on a discrete GPU. Read back only when asked (totals).
        oracleCounts_ = gl::Buffer({4 * 4, gl::BufferMapping::None, false, nullptr, true, "gv-oracle-counts"});
        oracleCounts_.clearToZero();
    }
    tileBox_.assign(layout_.tileCount, glm::vec4(0.0f));
    tileLevel_.assign(layout_.tileCount, 0);
}

PlanExecutor::~PlanExecutor() = default;

void PlanExecutor::waitForGpu(const char* what) { waitFor(fence_, what); }

// A fence inserted after the last pass that read a buffer: already signalled (the render's fence
// came after it) costs no round trip to the GPU, unlike a fresh fence.
void PlanExecutor::waitFor(gl::Fence& fence, const char* what) {
    if (!fence.wait(30'000'000'000ull))
        throw Error(ErrorCode::GlError, std::string(what) + " did not finish within 30 s (driver hang?)");
}

NodeBox PlanExecutor::nodeBox(NodeId node) const {
    const uint32_t npt = layout_.nodesPerTile, n = layout_.desc.branching;
    const uint32_t tile = node.index / npt;
    const float b = float(layout_.desc.brickSize);
    if (tile == 0) return NodeBox{glm::vec3(0.0f), 1.0f, 0u, 1.0f / b};  // the root (node 0 of tile 0)
    const uint32_t child = node.index % npt;
    const glm::vec4 t = tileBox_[tile];
    const glm::vec3 c(float(child % n), float((child / n) % n), float(child / (n * n)));
    return NodeBox{glm::vec3(t) + c * t.w, t.w, tileLevel_[tile], t.w / b};
}

NodeBox PlanExecutor::parentBox(const NodeBox& box) const {
    const float parentSize = box.size * float(layout_.desc.branching);
    return NodeBox{glm::floor(box.min / parentSize + 1e-3f) * parentSize, parentSize, box.level - 1,
                   parentSize / float(layout_.desc.brickSize)};
}

bool PlanExecutor::cpuBrickHolds(const NodeBox& grid, const NodeBox& box, float reach, uint32_t expected, bool empty,
                                 uint32_t& found, glm::vec3& where) const {
    const ChannelFormat format = layout_.desc.channels[0].format;
    thread_local std::vector<uint32_t> scratch;
    scratch.assign(layout_.brickWordsAllChannels, 0u);
    uint32_t* channel[GV_MAX_CHANNELS] = {};
    size_t offset = 0;
    for (uint32_t c = 0; c < layout_.channelCount; ++c) {
        channel[c] = scratch.data() + offset;
        offset += layout_.wordsPerBrick[c];
    }
    BrickVoxels voxels(layout_, grid, channel);
    const BrickResult r = cpuProducer_->produceBrick(grid, voxels);
    const uint32_t side = voxels.side();
    for (uint32_t z = 0; z < side; ++z)
        for (uint32_t y = 0; y < side; ++y)
            for (uint32_t x = 0; x < side; ++x) {
                const glm::vec3 p = voxels.centre(x, y, z);
                const glm::vec3 outside = glm::max(glm::max(box.min - p, p - (box.min + box.size)), glm::vec3(0.0f));
                if (outside.x >= reach || outside.y >= reach || outside.z >= reach) continue;
                const uint32_t word = r.answer == BrickAnswer::Data       ? voxels.word(0, x + side * (y + side * z))
                                      : r.answer == BrickAnswer::Constant ? r.constantValue
                                                                          : 0u;
                if (empty ? !isEmptyWord(format, word) : word != expected) {
                    found = word;
                    where = p;
                    return false;
                }
            }
    return true;
}

ProducerTotals PlanExecutor::totals() const {
    ProducerTotals t = totals_;
    if (oracleCounts_.id()) {
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
        uint32_t c[4] = {};
        oracleCounts_.download(0, sizeof c, c);
        t.nodesEmpty += c[0];
        t.nodesConstant += c[1];
        t.nodesData += c[2];
    }
    return t;
}

// The root is classified once: its node word says whether it has data at all.
void PlanExecutor::produceRoot() {
    uint64_t ignored = 0;
    const uint32_t maxDepth = layout_.desc.maxDepth;
    if (cpuProducer_) {
        uint32_t x = 0, y = 0;
        const NodeAnswer answer = cpuProducer_->classify(nodeBox(kRootNode));
        if (checkAnswer_ && answer.kind != NodeKind::Data)
            checkAnswer_(kRootNode, nodeBox(kRootNode), answer.kind,
                         answer.kind == NodeKind::Constant ? answer.constantValue : 0u);
        nodeWordsFor(answer, 0, maxDepth, x, y);
        ops_.push_back({GV_ROOT_NODE, GV_OP_SET_NODE, x, y});
        publishOps(ignored);
    } else {
        // Node job for "tile 0" with child side 1: its child 0 is the root box.
        jobWords_.assign(GV_JOB_WORDS, 0u);
        encodeJob(jobWords_.data(), GV_NULL_TILE, 0, 0, 0, glm::vec3(0.0f), 1.0f);
        uploadJobs(jobWords_.data(), jobWords_.size(), ignored);
        bindPools_();
        jobsBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_JOBS);
        oracleCounts_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_ORACLE_COUNTS);
        bindNodeAnswers(layout_.nodesPerTile);
        produceNodesProgram_->use();
        gpuProducer_->setUniforms(*produceNodesProgram_);
        glUniform1ui(produceNodesProgram_->uniform("u_job_count"), 1u);
        glUniform1ui(produceNodesProgram_->uniform("u_max_depth"), maxDepth);
        glDispatchCompute(1, 1, 1);
        jobsRead_.insert();
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    }
}

void PlanExecutor::queueUnlinks(const Plan& plan) {
    for (NodeId n : plan.unlinkChild) ops_.push_back({n.index, GV_OP_SET_CHILD, 0u, 0u});
    for (NodeId n : plan.unlinkBrick) ops_.push_back({n.index, GV_OP_SET_BRICK, 0u, 0u});
}

void PlanExecutor::publishOps() {
    uint64_t ignored = 0;
    publishOps(ignored);
}

// GPU bricks of the previous execution that turned out uniform: their slots go back to the cache.
std::vector<NodeId> PlanExecutor::collectGpuResults() {
    std::vector<NodeId> uniform;
    if (pendingGpu_.empty()) return uniform;
    const uint32_t* results = resultsBuffer_.mappedAs<const uint32_t>();
    for (const PendingGpuBrick& p : pendingGpu_)
        if (results[p.resultIndex] == GV_BRICK_RESULT_CONSTANT) uniform.push_back(p.node);
        else if (results[p.resultIndex] == GV_BRICK_RESULT_EMPTY) {
            uniform.push_back(p.node);
            ++totals_.bricksFoundEmpty;
        } else if (results[p.resultIndex] == GV_BRICK_RESULT_KEPT_EMPTY) ++totals_.bricksKeptEmpty;
    totals_.bricksUniform += uniform.size();
    totals_.bricksData += pendingGpu_.size() - uniform.size();
    pendingGpu_.clear();
    return uniform;
}

// [SECTION] execution
ExecuteOutcome PlanExecutor::execute(const Plan& plan, const ExecuteOptions& options) {
    ExecuteOutcome out;
    const double deadline = options.timeBudget ? nowMs() + options.budgetMs : 1e300;
    occupancySlots_.clear();
    wantChildWords_ = options.childWords;
    if (wantChildWords_) out.childWords.assign(plan.subdivisions.size() * layout_.nodesPerTile, 0u);
    // An error part way (a GL failure, a GPU that does not finish) ends the execution with what
    // was cut so far in the outcome, so that the caller still gives those jobs back.
    try {
        run(plan, deadline, options.maxDepth, options.deferBricks, out);
    } catch (...) {
        out.error = std::current_exception();
    }
    finishOccupancy(out);
    return out;
}

ExecuteOutcome PlanExecutor::executeDeferredBricks() {
    ExecuteOutcome out;
    occupancySlots_.clear();
    Plan bricks;
    bricks.loads.swap(deferredLoads_);
    try {
        runBricks(bricks, deferredDeadline_, out);
    } catch (...) {
        out.error = std::current_exception();
    }
    finishOccupancy(out);
    return out;
}

void PlanExecutor::finishOccupancy(ExecuteOutcome& out) {
    // Also after an error: a slot given a brick keeps the bits of whatever it held before, and a
    // stale clear bit would hide the new brick's voxels.
    if (occupancyProgram_ && !occupancySlots_.empty()) {
        try {
            computeOccupancy(out.bytesUploaded);
        } catch (...) {
            if (!out.error) out.error = std::current_exception();
        }
    }
}

// Nothing here allocates from the cache (the executor cannot reach it), so a job cut here keeps
// its tile or slot to itself until the caller cancels it after the execution.
void PlanExecutor::run(const Plan& plan, double deadline, uint32_t maxDepth, bool deferBricks, ExecuteOutcome& out) {
    queueUnlinks(plan);

    // Record where each new tile sits before any producer runs (children boxes derive from it).
    const uint32_t n = layout_.desc.branching;
    for (const Subdivision& s : plan.subdivisions) {
        const NodeBox parent = nodeBox(s.parent);
        tileBox_[s.tile.index] = glm::vec4(parent.min, parent.size / float(n));
        tileLevel_[s.tile.index] = s.level;
    }

    std::vector<uint8_t> done(plan.subdivisions.size(), 1);
    if (cpuProducer_) produceNodesCpu(plan, maxDepth, deadline, done, out);
    else produceNodesGpu(plan, maxDepth, out);
    for (size_t i = 0; i < plan.subdivisions.size(); ++i) {
        const Subdivision& s = plan.subdivisions[i];
        if (done[i]) ops_.push_back({s.parent.index, GV_OP_SET_CHILD, s.tile.index, 0u});
        else out.cancelledSubdivisions.push_back(s);
    }
    if (deferBricks) {
        deferredLoads_.insert(deferredLoads_.end(), plan.loads.begin(), plan.loads.end());
        deferredDeadline_ = deadline;
        publishOps(out.bytesUploaded);
        return;
    }
    runBricks(plan, deadline, out);
}

void PlanExecutor::runBricks(const Plan& plan, double deadline, ExecuteOutcome& out) {
    if (cpuProducer_) produceBricksCpu(plan, deadline, out);
    publishOps(out.bytesUploaded);  // node ops first: GPU producers then write brick pointers over fresh words
    if (gpuProducer_) produceBricksGpu(plan, deadline, out);
}

// The sub-block bits of every brick this execution wrote (occupancy.comp), before any ray reads
// them: the next render follows on the same queue (execute() calls it after run()).
void PlanExecutor::computeOccupancy(uint64_t& bytesUploaded) {
    const size_t bytes = occupancySlots_.size() * 4;
    if (occupancySlotsBuffer_.size() < bytes)
        occupancySlotsBuffer_ = makeMappedBuffer(std::max<size_t>(bytes * 2, 4096), false, "gv-occupancy-slots");
    std::memcpy(occupancySlotsBuffer_.mapped(), occupancySlots_.data(), bytes);
    bytesUploaded += bytes;
    bindPools_();
    occupancySlotsBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_JOBS);
    occupancyProgram_->use();
    const GLint first = occupancyProgram_->uniform("u_first");
    // The bricks were written by image stores, storage writes or the CPU through a mapping.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                    GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    for (size_t done = 0; done < occupancySlots_.size(); done += 65535) {
        glUniform1ui(first, GLuint(done));
        glDispatchCompute(GLuint(std::min<size_t>(65535, occupancySlots_.size() - done)), 1, 1);
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

// Runs CPU producer jobs on the worker pool until the deadline. done[i] = 1 for the jobs that
// completed; a job that throws stays not done (it is handed back like a job cut by the time
// budget, so the cache stays whole) and the first exception goes to the outcome.
void PlanExecutor::runCpuJobs(size_t count, double deadline, std::vector<uint8_t>& done, ExecuteOutcome& out,
                              const std::function<void(size_t)>& job) {
    std::fill(done.begin(), done.end(), 0);
    std::mutex errorMutex;
    workers_->parallelFor(count, [&](size_t i) {
        if (nowMs() > deadline) return false;
        try {
            job(i);
        } catch (...) {
            std::lock_guard<std::mutex> lock(errorMutex);
            if (!out.error) out.error = std::current_exception();
            return false;
        }
        done[i] = 1;
        return true;
    });
}

void PlanExecutor::produceNodesCpu(const Plan& plan, uint32_t maxDepth, double deadline, std::vector<uint8_t>& done,
                                   ExecuteOutcome& out) {
    const uint32_t npt = layout_.nodesPerTile;
    const size_t count = plan.subdivisions.size();
    std::vector<uint32_t> words(count * npt * 2);
    runCpuJobs(count, deadline, done, out, [&](size_t i) {
        const Subdivision& s = plan.subdivisions[i];
        for (uint32_t c = 0; c < npt; ++c) {
            const NodeBox box = nodeBox(NodeId{s.tile.index * npt + c});
            const NodeAnswer answer = cpuProducer_->classify(box);
            if (checkAnswer_ && answer.kind != NodeKind::Data)
                checkAnswer_(NodeId{s.tile.index * npt + c}, box, answer.kind,
                             answer.kind == NodeKind::Constant ? answer.constantValue : 0u);
            nodeWordsFor(answer, box.level, maxDepth, words[(i * npt + c) * 2], words[(i * npt + c) * 2 + 1]);
        }
    });
    for (size_t i = 0; i < count; ++i) {
        if (!done[i]) continue;
        const uint32_t first = plan.subdivisions[i].tile.index * npt;
        for (uint32_t c = 0; c < npt; ++c) {
            const uint32_t x = words[(i * npt + c) * 2], y = words[(i * npt + c) * 2 + 1];
            ops_.push_back({first + c, GV_OP_SET_NODE, x, y});
            if (wantChildWords_) out.childWords[i * npt + c] = x;
            if (x & GV_NODE_HAS_DATA_BIT) ++totals_.nodesData;
            else if (y != 0u) ++totals_.nodesConstant;
            else ++totals_.nodesEmpty;
        }
        out.nodesProduced += npt;
    }
}

void PlanExecutor::produceNodesGpu(const Plan& plan, uint32_t maxDepth, ExecuteOutcome& out) {
    const size_t count = plan.subdivisions.size();
    if (count == 0) return;
    jobWords_.assign(count * GV_JOB_WORDS, 0u);
    for (size_t i = 0; i < count; ++i) {
        const Subdivision& s = plan.subdivisions[i];
        const glm::vec4 t = tileBox_[s.tile.index];
        encodeJob(&jobWords_[i * GV_JOB_WORDS], s.tile.index, 0, s.level, 0, glm::vec3(t), t.w);
    }
    uploadJobs(jobWords_.data(), jobWords_.size(), out.bytesUploaded);
    bindPools_();
    jobsBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_JOBS);
    oracleCounts_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_ORACLE_COUNTS);
    bindNodeAnswers(count * layout_.nodesPerTile);
    produceNodesProgram_->use();
    gpuProducer_->setUniforms(*produceNodesProgram_);
    glUniform1ui(produceNodesProgram_->uniform("u_job_count"), uint32_t(count));
    glUniform1ui(produceNodesProgram_->uniform("u_max_depth"), maxDepth);
    const uint32_t invocations = uint32_t(count) * layout_.nodesPerTile;
    glDispatchCompute((invocations + 63) / 64, 1, 1);
    // Later passes of this frame (node ops, brick producers), the next render and, with mapped
    // pools, the CPU's node ops read these words.
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    out.nodesProduced += invocations;
    // The jobs buffer is reused by the brick producer below: wait until this pass has read it.
    fence_.insert();
    waitForGpu("node production");
    if (wantChildWords_)
        std::memcpy(out.childWords.data(), nodeAnswers_.mappedAs<const uint32_t>(), size_t(invocations) * 4);
}

// The buffer produce_nodes.comp writes each node's child word to, for `words` nodes.
void PlanExecutor::bindNodeAnswers(size_t words) {
    if (nodeAnswers_.size() < words * 4)
        nodeAnswers_ = makeMappedBuffer(std::max<size_t>(words * 8, 4096), true, "gv-node-answers");
    nodeAnswers_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_RESULTS);
}

void PlanExecutor::produceBricksCpu(const Plan& plan, double deadline, ExecuteOutcome& out) {
    const size_t count = plan.loads.size();
    if (count == 0) return;
    const bool mapped = pools_.bricksMapped();
    const uint32_t ring = layout_.desc.stagingBricks;
    const size_t brickWords = layout_.brickWordsAllChannels;
    std::vector<BrickResult> results(count);
    std::vector<uint8_t> done(count);
    std::vector<uint32_t> stagingBrick(count, 0);
    std::vector<uint8_t> keptEmpty(count, 0);  // empty bricks kept for the parent's blend
    for (size_t i = 0; i < count; ++i) stagingBrick[i] = uint32_t((stagingCursor_ + i) % ring);

    runCpuJobs(count, deadline, done, out, [&](size_t i) {
        const BrickLoad& load = plan.loads[i];
        // Producers write a cached scratch brick: the mapped destinations are write-combined
        // on discrete GPUs (reading them back for the uniformity check or an R16F half-word
        // update would be uncached), and a throwing producer leaves no half-written slot.
        thread_local std::vector<uint32_t> scratch;
        scratch.assign(brickWords, 0u);
        uint32_t* channel[GV_MAX_CHANNELS] = {};
        size_t offset = 0;
        for (uint32_t c = 0; c < layout_.channelCount; ++c) {
            channel[c] = scratch.data() + offset;
            offset += layout_.wordsPerBrick[c];
        }
        BrickVoxels voxels(layout_, nodeBox(load.node), channel);
        BrickResult r = cpuProducer_->produceBrick(voxels.box(), voxels);
        if (r.answer == BrickAnswer::Data) {
            // A uniform brick is kept as a constant node, exactly like the GPU producer does.
            bool uniform = true;
            for (uint32_t c = 0; c < layout_.channelCount && uniform; ++c)
                for (uint32_t v = 1; v < layout_.voxelsPerBrick && uniform; ++v)
                    uniform = voxels.word(c, v) == voxels.word(c, 0);
            if (uniform) r = {BrickAnswer::Constant, voxels.word(0, 0)};
        }
        // An empty node is skipped by the renderer without the level blend (cone_march.glsl): a
        // brick that is empty becomes an empty node only where the parent's brick is empty too
        // over the voxels samples inside the node read (one parent voxel around it), else it is
        // kept as the brick of zeros it is (docs/architecture.md, "Constant and empty nodes"),
        // exactly as glsl/gv/produce_brick.comp does.
        const ChannelFormat format0 = layout_.desc.channels[0].format;
        if (r.answer != BrickAnswer::Data && load.level > 0 &&
            (r.answer == BrickAnswer::Empty || isEmptyWord(format0, r.constantValue))) {
            uint32_t found = 0;
            glm::vec3 where(0.0f);
            const NodeBox parent = parentBox(voxels.box());
            const std::optional<bool> known = cpuProducer_->parentEmptyNear(voxels.box());
            if (!(known ? *known : cpuBrickHolds(parent, voxels.box(), parent.voxelSize, 0u, true, found, where))) {
                if (r.answer == BrickAnswer::Constant) {  // answered without voxels: write them
                    const uint32_t v = r.constantValue;
                    std::fill_n(channel[0], layout_.wordsPerBrick[0], format0 == ChannelFormat::R16F ? v | (v << 16) : v);
                }
                r = {};  // Data
                keptEmpty[i] = 1;
            }
        }
        if (r.answer == BrickAnswer::Data) {
            for (uint32_t c = 0; c < layout_.channelCount; ++c) {
                uint32_t* target = mapped ? pools_.bricks().mappedAs<uint32_t>() + layout_.channelOffset[c] +
                                                size_t(load.slot.index) * layout_.wordsPerBrick[c]
                                          : staging_.mappedAs<uint32_t>() + size_t(stagingBrick[i]) * brickWords +
                                                size_t(channel[c] - scratch.data());
                std::memcpy(target, channel[c], size_t(layout_.wordsPerBrick[c]) * 4);
            }
        }
        results[i] = r;
    });

    scatterJobs_.clear();
    for (size_t i = 0; i < count; ++i) {
        const BrickLoad& load = plan.loads[i];
        if (!done[i]) {
            out.cancelledLoads.push_back(load);
            continue;
        }
        const BrickResult& r = results[i];
        if (r.answer == BrickAnswer::Data) {
            ops_.push_back({load.node.index, GV_OP_SET_BRICK, load.slot.index, 0u});
            occupancySlots_.push_back(load.slot.index);
            if (!mapped) {
                scatterJobs_.resize(scatterJobs_.size() + GV_JOB_WORDS);
                encodeJob(&scatterJobs_[scatterJobs_.size() - GV_JOB_WORDS], load.node.index, load.slot.index, load.level,
                          uint32_t(stagingBrick[i] * brickWords), glm::vec3(0.0f), 0.0f);
                out.bytesUploaded += brickWords * 4;
            }
            ++out.bricksProduced;
            ++totals_.bricksData;
            totals_.bricksKeptEmpty += keptEmpty[i];
        } else {
            ++totals_.bricksUniform;
            totals_.bricksFoundEmpty += r.answer == BrickAnswer::Empty;
            lateOps_.push_back({load.node.index, GV_OP_MAKE_CONSTANT, r.answer == BrickAnswer::Constant ? r.constantValue : 0u, 0u});
            out.uniformBricks.push_back(load.node);
        }
    }
    stagingCursor_ = uint32_t((stagingCursor_ + count) % ring);
}

void PlanExecutor::produceBricksGpu(const Plan& plan, double deadline, ExecuteOutcome& out) {
    const size_t count = plan.loads.size();
    if (count == 0) return;
    // Producers that read their parent's brick get the jobs level by level (coarse first), each
    // level one pass behind a barrier; the rest keep the plan's priority order.
    const bool byLevel = gpuProducer_->readsParentBrick();
    std::vector<uint32_t> order(count);
    for (size_t i = 0; i < count; ++i) order[i] = uint32_t(i);
    if (byLevel)
        std::stable_sort(order.begin(), order.end(),
                         [&](uint32_t a, uint32_t b) { return plan.loads[a].level < plan.loads[b].level; });
    jobWords_.assign(count * GV_JOB_WORDS, 0u);
    for (size_t k = 0; k < count; ++k) {
        const BrickLoad& l = plan.loads[order[k]];
        const NodeBox box = nodeBox(l.node);
        encodeJob(&jobWords_[k * GV_JOB_WORDS], l.node.index, l.slot.index, l.level, order[k], box.min, box.size);
    }
    if (resultsBuffer_.size() < count * 4) resultsBuffer_ = makeMappedBuffer(count * 8, true, "gv-results");
    uploadJobs(jobWords_.data(), jobWords_.size(), out.bytesUploaded);
    bindPools_();
    jobsBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_JOBS);
    resultsBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_RESULTS);
    pools_.bindAtlasImages();
    produceBrickProgram_->use();
    gpuProducer_->setUniforms(*produceBrickProgram_);
    const GLint jobBase = produceBrickProgram_->uniform("u_job_base");
    // Batches, so a time budget can stop between them; without a budget one dispatch does all
    // (up to the 65535 work groups GL guarantees per dimension).
    const bool budgeted = deadline < 1e299;
    const size_t batch = budgeted ? 64 : 65535;
    size_t issued = 0;
    while (issued < count) {
        if (budgeted && issued > 0) {
            fence_.insert();
            waitForGpu("brick production batch");
            if (nowMs() > deadline) break;
        }
        size_t n = std::min(batch, count - issued);
        if (byLevel) {
            const uint32_t level = plan.loads[order[issued]].level;
            size_t sameLevel = 1;
            while (sameLevel < n && plan.loads[order[issued + sameLevel]].level == level) ++sameLevel;
            n = sameLevel;
        }
        glUniform1ui(jobBase, uint32_t(issued));
        glDispatchCompute(GLuint(n), 1, 1);
        jobsRead_.insert();
        issued += n;
        // The next level samples the bricks (and node words) this pass wrote.
        if (byLevel && issued < count)
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT |
                    GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    for (size_t k = 0; k < count; ++k) {
        const BrickLoad& l = plan.loads[order[k]];
        if (k < issued) {
            pendingGpu_.push_back({l.node, order[k]});
            occupancySlots_.push_back(l.slot.index);
            ++out.bricksProduced;
        } else {
            out.cancelledLoads.push_back(l);
        }
    }
}

// Copies jobs into the mapped jobs buffer, growing it. A pass that read it and was not waited for
// (the root's node job, a brick or scatter pass) is waited for first: the next round's uploads
// come after its render's fence, but predicted subdivisions (Volume::produce) execute another
// plan right after a brick pass.
void PlanExecutor::uploadJobs(const uint32_t* words, size_t count, uint64_t& bytesUploaded) {
    waitFor(jobsRead_, "the last pass that read the jobs buffer");
    const size_t bytes = count * 4;
    if (jobsBuffer_.size() < bytes) jobsBuffer_ = makeMappedBuffer(std::max<size_t>(bytes * 2, 4096), false, "gv-jobs");
    std::memcpy(jobsBuffer_.mapped(), words, bytes);
    bytesUploaded += bytes;
}

// The CPU's twin of node_ops.comp's checks, for pools the CPU writes directly (mapped).
bool PlanExecutor::hostOpInBounds(const Op& o) {
    uint32_t value = 0, limit = 0;
    const uint32_t kind = gv_node_op_bad_index(o.node, o.op, o.a, o.b, layout_.nodeCount, layout_.tileCount,
                                               layout_.brickCount, value, limit);
    if (kind == GV_BOUNDS_KIND_NONE) return true;
    ++hostBounds_.violations;
    ++hostBounds_.perKind[std::min<uint32_t>(kind, GV_BOUNDS_KINDS - 1)];
    if (!hostBounds_.hasFirst) {
        hostBounds_.hasFirst = true;
        hostBounds_.first = BoundsViolation{BoundsKind(kind), value, limit, BoundsPass::HostOps};
    }
    return false;
}

void PlanExecutor::publishOps(uint64_t& bytesUploaded) {
    auto run = [&](std::vector<Op>& ops) {
        if (ops.empty()) return;
        if (pools_.mapped()) {
            uint32_t* words = pools_.nodes().mappedAs<uint32_t>();
            for (const Op& o : ops)
                if (!checkBounds_ || hostOpInBounds(o)) applyNodeOp(words, o.node, o.op, o.a, o.b);
        } else {
            const size_t bytes = ops.size() * sizeof(Op);
            if (opsBuffer_.size() < bytes) opsBuffer_ = makeMappedBuffer(std::max<size_t>(bytes * 2, 4096), false, "gv-ops");
            // The ops buffer may still be read by the previous batch.
            waitFor(opsRead_, "node update batch");
            std::memcpy(opsBuffer_.mapped(), ops.data(), bytes);
            bytesUploaded += bytes;
            bindPools_();
            opsBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_JOBS);
            opsProgram_->use();
            glUniform1ui(opsProgram_->uniform("u_op_count"), uint32_t(ops.size()));
            glDispatchCompute(GLuint((ops.size() + 63) / 64), 1, 1);
            opsRead_.insert();
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        }
        ops.clear();
    };
    static_assert(sizeof(Op) == GV_OP_WORDS * 4, "Op mirrors the 4-word node op of gv/layout.glsl");
    run(ops_);
    run(lateOps_);
    if (!scatterJobs_.empty()) {
        uploadJobs(scatterJobs_.data(), scatterJobs_.size(), bytesUploaded);
        bindPools_();
        jobsBuffer_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_JOBS);
        staging_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_STAGING);
        pools_.bindAtlasImages();
        scatterProgram_->use();
        glDispatchCompute(GLuint(scatterJobs_.size() / GV_JOB_WORDS), 1, 1);
        jobsRead_.insert();
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        scatterJobs_.clear();
    }
}

} // namespace gv
