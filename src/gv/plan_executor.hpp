// Internal (not installed): the production half of gv::Volume. A PlanExecutor carries out one
// CacheManager::Plan - unlinks, the node oracle for new tiles, brick producers for new slots, the
// node updates and brick uploads that publish them - and hands back, in one ExecuteOutcome, the
// jobs it did not finish and the bricks that turned out uniform. It never touches the cache
// manager: the caller gives those back (CacheManager::cancel of the batch, releaseBrick), so the
// cache changes only between executions, never while one runs. Volume keeps the frame protocol
// (render -> feedback -> plan) and GpuPools the memory.
#pragma once

#include "gv/cache_manager.hpp"
#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/producer.hpp"
#include "gv/tree.hpp"
#include "gv/volume.hpp"

#include <glm/glm.hpp>

#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <vector>

namespace gv {

class GpuPools;
class WorkerPool;

// Whether a packed channel-0 word is what the renderer skips as empty (gv/validate.glsl).
bool isEmptyWord(ChannelFormat format, uint32_t word);

struct PlanExecutorDesc {
    const TreeLayout* layout = nullptr;         // outlives the executor
    GpuPools* pools = nullptr;                  // outlives the executor
    const CpuProducer* cpuProducer = nullptr;   // exactly one of the two
    const GpuProducer* gpuProducer = nullptr;
    unsigned workerThreads = 0;                 // CPU producers; 0 = hardware concurrency
    bool checkBounds = false;                   // VolumeDesc::checkBounds: node ops the CPU applies are checked
    // Programs from the volume's cache (they outlive the executor); the producer's two for GPU
    // producers only.
    const gl::Program* opsProgram = nullptr;
    const gl::Program* scatterProgram = nullptr;
    const gl::Program* occupancyProgram = nullptr;  // TreeLayout::occupancy: occupancy.comp
    const gl::Program* produceNodesProgram = nullptr;
    const gl::Program* produceBrickProgram = nullptr;
    // Binds the pools and the checking modes' buffers before each pass (Volume::bindPools).
    std::function<void()> bindPools;
    // Checking mode only (VolumeDesc::validateProducers), else empty: each empty or constant
    // answer of the CPU oracle (expected: the constant's value, 0 for empty). Called from worker
    // threads.
    std::function<void(NodeId, const NodeBox&, NodeKind, uint32_t expected)> checkAnswer;
};

struct ExecuteOptions {
    uint32_t maxDepth = 0;      // where oracles mark nodes terminal (the tree's, not a render's limit)
    bool timeBudget = false;    // RenderMode::TimeBudget: stop producing once budgetMs is spent
    double budgetMs = 0.0;      // from the start of execute()
    bool childWords = false;    // fill ExecuteOutcome::childWords (the caller predicts subdivisions)
    // Produce the nodes now and keep the loads for executeDeferredBricks(): the caller executes
    // more plans of nodes first (predicted subdivisions), each waiting for its node pass, without
    // queueing that wait behind this plan's bricks.
    bool deferBricks = false;
};

struct ExecuteOutcome {
    // Jobs of the plan that were not carried out (time budget spent, or their producer threw), in
    // plan order: give them back with CacheManager::cancel(subdivisions, loads) before the next
    // plan. Only finished subdivisions were linked to their parent, only finished loads to their
    // node.
    std::vector<Subdivision> cancelledSubdivisions;
    std::vector<BrickLoad> cancelledLoads;
    // Nodes whose freshly produced brick was found empty or constant (CPU producers): their node
    // words were made constant, and their slots go back with CacheManager::releaseBrick.
    std::vector<NodeId> uniformBricks;
    // With ExecuteOptions::childWords: for each subdivision of the plan, in plan order, the child
    // words (GV_NODE_* flags, gv/layout.glsl) of its tile's N^3 nodes as the oracle answered; 0
    // for a subdivision that was not carried out.
    std::vector<uint32_t> childWords;
    // For FrameStats (see its fields).
    uint64_t nodesProduced = 0, bricksProduced = 0, bytesUploaded = 0;
    // The first exception of a CPU producer (its jobs are in the cancelled lists, everything else
    // was published), or the error that stopped the execution part way (the lists hold what was
    // cut before it). Rethrow it after giving the jobs back.
    std::exception_ptr error;
};

// Node ops the CPU applied itself to a mapped node pool and found out of range (checkBounds).
struct HostOpBounds {
    uint64_t violations = 0;
    uint64_t perKind[layout::GV_BOUNDS_KINDS] = {};
    bool hasFirst = false;
    BoundsViolation first;
};

class PlanExecutor {
public:
    // Needs a current GL context; allocates the staging ring of CPU producers (unless they write
    // the mapped pool directly) and the oracle counters of GPU producers.
    explicit PlanExecutor(const PlanExecutorDesc& desc);
    ~PlanExecutor();
    PlanExecutor(const PlanExecutor&) = delete;
    PlanExecutor& operator=(const PlanExecutor&) = delete;

    // Carries out `plan` (the latest CacheManager::plan) and publishes what was produced. Node
    // updates are published before GPU brick producers run: they write brick pointers over the
    // fresh node words.
    ExecuteOutcome execute(const Plan& plan, const ExecuteOptions& options);
    // The loads that executions with ExecuteOptions::deferBricks kept back, in their order and
    // under the first one's time budget; they fill the outcome's brick fields and cancelledLoads.
    ExecuteOutcome executeDeferredBricks();

    // Classifies the root (once at start, again after an invalidation of a uniform tree).
    void produceRoot();
    // Queues the node updates of a plan's unlinks (clear, dropChildren, dropBrick) for publishOps.
    void queueUnlinks(const Plan& plan);
    // Queues one node op (GV_OP_*, operands a and b) for publishOps.
    void queueNodeOp(NodeId node, uint32_t op, uint32_t a, uint32_t b) { ops_.push_back({node.index, op, a, b}); }
    // Applies the queued node updates and uploads the staged bricks.
    void publishOps();

    // GPU bricks of the previous execution whose producer found them uniform (known once the GPU
    // ran them): give their slots back with CacheManager::releaseBrick. They were counted as
    // produced when their job ran.
    std::vector<NodeId> collectGpuResults();
    // After CacheManager::clear(): the previous execution's GPU bricks are gone with their slots.
    void forgetGpuResults() { pendingGpu_.clear(); }

    // Tree-space box of a node that is live in the cache (the root: the unit cube).
    NodeBox nodeBox(NodeId node) const;
    // The parent's box of a node that is not the root.
    NodeBox parentBox(const NodeBox& box) const;
    // CPU producers: fills the brick of `grid` (a scratch brick per thread) and looks at the voxels
    // whose centres lie within `reach` of `box` (per axis, open): true when channel 0 is `expected`
    // there (or empty, when `empty`), else false with the first other word and its centre.
    bool cpuBrickHolds(const NodeBox& grid, const NodeBox& box, float reach, uint32_t expected, bool empty,
                       uint32_t& found, glm::vec3& where) const;

    // Producer answers so far (waits for the GPU's counters).
    ProducerTotals totals() const;
    const HostOpBounds& hostBounds() const { return hostBounds_; }

private:
    struct Op { uint32_t node, op, a, b; };
    struct PendingGpuBrick { NodeId node; uint32_t resultIndex; };

    void run(const Plan& plan, double deadline, uint32_t maxDepth, bool deferBricks, ExecuteOutcome& out);
    void runBricks(const Plan& plan, double deadline, ExecuteOutcome& out);
    void finishOccupancy(ExecuteOutcome& out);
    void runCpuJobs(size_t count, double deadline, std::vector<uint8_t>& done, ExecuteOutcome& out,
                    const std::function<void(size_t)>& job);
    void produceNodesCpu(const Plan& plan, uint32_t maxDepth, double deadline, std::vector<uint8_t>& done,
                         ExecuteOutcome& out);
    void produceNodesGpu(const Plan& plan, uint32_t maxDepth, ExecuteOutcome& out);
    void produceBricksCpu(const Plan& plan, double deadline, ExecuteOutcome& out);
    void produceBricksGpu(const Plan& plan, double deadline, ExecuteOutcome& out);
    void publishOps(uint64_t& bytesUploaded);
    void uploadJobs(const uint32_t* words, size_t count, uint64_t& bytesUploaded);
    void waitForGpu(const char* what);
    void waitFor(gl::Fence& fence, const char* what);
    bool hostOpInBounds(const Op& op);

    const TreeLayout& layout_;
    GpuPools& pools_;
    const CpuProducer* cpuProducer_;
    const GpuProducer* gpuProducer_;
    bool checkBounds_;
    const gl::Program* opsProgram_;
    const gl::Program* scatterProgram_;
    const gl::Program* occupancyProgram_;
    std::vector<uint32_t> occupancySlots_;  // slots given a brick by this execution
    gl::Buffer occupancySlotsBuffer_;       // their list for occupancy.comp (its own: the jobs buffer may still be read)
    void computeOccupancy(uint64_t& bytesUploaded);
    const gl::Program* produceNodesProgram_;
    const gl::Program* produceBrickProgram_;
    std::function<void()> bindPools_;
    std::function<void(NodeId, const NodeBox&, NodeKind, uint32_t)> checkAnswer_;
    std::unique_ptr<WorkerPool> workers_;

    gl::Buffer staging_;
    gl::Buffer oracleCounts_;         // GPU producers: GV_BINDING_ORACLE_COUNTS (device-local)
    gl::Buffer opsBuffer_, jobsBuffer_, resultsBuffer_;  // grown on demand
    gl::Buffer nodeAnswers_;          // GPU producers: produce_nodes.comp's child words (mapped, grown on demand)
    bool wantChildWords_ = false;     // the current execution's ExecuteOptions::childWords
    gl::Fence jobsRead_, opsRead_;    // after the last pass that read jobsBuffer_ / opsBuffer_ (waited for before rewriting them)
    std::vector<BrickLoad> deferredLoads_;  // ExecuteOptions::deferBricks
    double deferredDeadline_ = 1e300;
    void bindNodeAnswers(size_t words);
    gl::Fence fence_;
    uint32_t stagingCursor_ = 0;      // next brick of the staging ring
    std::vector<glm::vec4> tileBox_;  // per tile: parent's box min (xyz) and child side (w)
    std::vector<uint32_t> tileLevel_;
    std::vector<Op> ops_, lateOps_;   // lateOps_: MAKE_CONSTANT, applied after ops_
    std::vector<uint32_t> jobWords_;
    std::vector<uint32_t> scatterJobs_;
    std::vector<PendingGpuBrick> pendingGpu_;
    ProducerTotals totals_;           // CPU-side counts (GPU node answers live in oracleCounts_)
    HostOpBounds hostBounds_;
};

} // namespace gv
