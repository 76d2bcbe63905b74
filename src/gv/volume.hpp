// A Volume is one GigaVoxels tree on the GPU with its cache and producer: the object a user
// renders. renderFrame() runs the frame protocol of docs/architecture.md ("The idea"):
//
//   render (compute cone tracer; usage stamps + requests)  ->  fence
//   CPU: read requests/usage -> CacheManager::plan -> producers -> publish node/brick updates
//
// Progressive mode does one such round per call (missing data shows as the coarser ancestor
// until it arrives); Quality mode repeats rounds until rays ask for nothing (bounded);
// TimeBudget mode stops production when its budget is spent and cancels the rest.
#pragma once

#include "gv/cache_manager.hpp"
#include "gv/frame_uniforms.hpp"
#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/producer.hpp"
#include "gv/shading.hpp"
#include "gv/spectral.hpp"
#include "gv/tree.hpp"

#include <glm/glm.hpp>

#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace gv {

class GpuPools;      // gv/gpu_pools.hpp: the tree's GPU memory
class PlanExecutor;  // gv/plan_executor.hpp: carries out the cache manager's plans
struct ExecuteOutcome;  // gv/plan_executor.hpp: what one execution of a plan did
struct ExecuteOptions;

// Where the volume sits and how it is seen. `model` maps tree space [0,1]^3 to world space.
struct Camera {
    glm::mat4 model{1.0f};
    glm::mat4 view{1.0f};
    glm::mat4 projection{1.0f};
};

// Whether a tree -> world model stretches some direction more than another (anisotropic voxels),
// rather than being a rotation (or mirror) times a uniform scale. Such a model needs shading in
// world space: the library's renderer then compiles with GV_STRETCHED_MODEL, and a user's shader
// drawing that volume should define it too (docs/glsl-api.md).
bool modelStretches(const glm::mat4& model);

enum class RenderMode { Progressive, Quality, TimeBudget };

// A renderer feature whose worth depends on the GL implementation it runs on. Auto takes the
// choice measured for that kind (docs/performance.md, "Beam pre-pass and faster convergence" and
// "Measured on the GPU machine"): on for software rasterizers (llvmpipe), whose cost is the rays
// they trace, off on GPUs, where a pass of few invocations costs more than the descents it
// saves. On and Off force it (Volume::featureOn says what a switch means here).
enum class FeatureSwitch { Auto, Off, On };

// The bounds checking mode (VolumeDesc::checkBounds, GV_CHECK_BOUNDS in glsl/gv/bounds.glsl):
// what an index found out of range indexed (GV_BOUNDS_KIND_* of gv/layout.glsl).
enum class BoundsKind : uint32_t {
    None = layout::GV_BOUNDS_KIND_NONE,
    Node = layout::GV_BOUNDS_KIND_NODE,              // node index read or written
    ChildTile = layout::GV_BOUNDS_KIND_CHILD_TILE,   // child tile of a node word, node op or node job
    BrickSlot = layout::GV_BOUNDS_KIND_BRICK_SLOT,   // brick slot of a node word, job or node op
    BrickWord = layout::GV_BOUNDS_KIND_BRICK_WORD,   // brick-pool word outside its channel's region
    AtlasTexel = layout::GV_BOUNDS_KIND_ATLAS_TEXEL, // atlas texel coordinate
    Voxel = layout::GV_BOUNDS_KIND_VOXEL,            // voxel index or coordinate inside a brick
    Channel = layout::GV_BOUNDS_KIND_CHANNEL,        // brick channel
    Usage = layout::GV_BOUNDS_KIND_USAGE,            // tile or slot whose usage stamp is written
    Request = layout::GV_BOUNDS_KIND_REQUEST,        // request buffer word written
    RequestStamp = layout::GV_BOUNDS_KIND_REQUEST_STAMP,  // node (or kind) of a request stamp
    Job = layout::GV_BOUNDS_KIND_JOB,                // producer job or node op word read
    Staging = layout::GV_BOUNDS_KIND_STAGING,        // staging ring word read
    Result = layout::GV_BOUNDS_KIND_RESULT,          // GPU producer result index
    ClipPlanes = layout::GV_BOUNDS_KIND_CLIP_PLANES, // the frame block's clip plane count
    SampleCoord = layout::GV_BOUNDS_KIND_SAMPLE_COORD,  // non-finite brick coordinate of a sample
    ImageTexel = layout::GV_BOUNDS_KIND_IMAGE_TEXEL, // render pixel outside the target or a depth input
};
// Which pass found it (GV_BOUNDS_PASS_*).
enum class BoundsPass : uint32_t {
    Draw = layout::GV_BOUNDS_PASS_DRAW,              // a user's shader between beginFrame / endFrame
    Render = layout::GV_BOUNDS_PASS_RENDER,          // render.comp
    NodeOps = layout::GV_BOUNDS_PASS_NODE_OPS,       // node_ops.comp
    Nodes = layout::GV_BOUNDS_PASS_NODES,            // produce_nodes.comp
    Bricks = layout::GV_BOUNDS_PASS_BRICKS,          // produce_brick.comp
    Scatter = layout::GV_BOUNDS_PASS_SCATTER,        // scatter_bricks.comp
    HostOps = layout::GV_BOUNDS_PASS_HOST_OPS,       // the CPU's node updates of a mapped pool
    Occupancy = layout::GV_BOUNDS_PASS_OCCUPANCY,    // occupancy.comp
};
// "node index", "child tile", "brick slot", ... ("unknown kind N" beyond the list).
std::string boundsKindName(BoundsKind kind);
std::string boundsPassName(BoundsPass pass);

struct BoundsViolation {
    BoundsKind kind = BoundsKind::None;
    uint32_t value = 0;   // the index (SampleCoord: the coordinate's float bits)
    uint32_t limit = 0;   // valid values are < limit (BrickWord: the end of the channel's region)
    BoundsPass pass = BoundsPass::Render;
    // "child tile 5000 read from a node word is out of range: the node pool has 4096 tiles (found
    // by the render pass, render.comp); the access was skipped", with what usually causes it.
    std::string describe() const;
};

struct BoundsReport {
    bool enabled = false;
    uint64_t violations = 0;                          // since the volume was made
    // Indexed by BoundsKind: the shader invocations (rays, fragments, job invocations) that met
    // that kind at least once, plus the CPU's node ops that broke it (a violation is noted in
    // registers and written out once per invocation, glsl/gv/bounds.glsl).
    uint64_t perKind[layout::GV_BOUNDS_KINDS] = {};
    bool hasFirst = false;
    BoundsViolation first;                            // valid when hasFirst
};

// Where each pixel's ray comes from, instead of the camera's projection (seed §6.3.3, lens
// effects; RenderOptions::lensMap, gv_lens_ray in glsl/gv/camera.glsl). Every kind's cone is as
// wide as the map's footprint at that pixel (the spread of the neighbouring pixels' rays), so
// magnified regions read finer levels and compressed ones coarser. The depth image holds the
// camera projection's window depth of each hit: meaningful for the magnifier, not for rays
// beside or behind the view axis.
struct LensMap {
    enum class Kind {
        None,       // the camera's projection
        Fisheye,    // equidistant fisheye from the eye (Camera::view), over the largest centred
                    // circle of the image; fieldOfView across it (default 180 degrees)
        Panorama,   // equirectangular 360 x 180 degrees around the eye (a 2:1 image keeps angles)
        Magnifier,  // the projection, magnified by `zoom` over a disc of the image
        Texture,    // the user's map: `directions` (and `origins`)
    };
    Kind kind = Kind::None;
    float fieldOfView = 3.14159265f;       // Fisheye: radians, (0, 2 pi]
    glm::vec2 magnifierCentre{0.0f};       // Magnifier: NDC, x scaled by width / height
    float magnifierRadius = 0.3f;          // Magnifier: in the same units (1 = half the image height)
    float zoom = 2.0f;                     // Magnifier: [1/16, 16]; < 1 shrinks the view instead
    // Texture: RGBA32F, the render target's size (it is read at each pixel's centre, GL_LINEAR
    // for the coarse rounds of RenderOptions::coarseFirst): xyz the eye-space direction (the
    // camera looks down -z; any length; 0 = no ray there), w the cone's full angle in radians
    // (0 = from the neighbouring texels' directions).
    const gl::Texture* directions = nullptr;
    // Texture, optional: RGBA32F of the same size, xyz eye-space origins (null: the eye).
    const gl::Texture* origins = nullptr;
};

// Default configuration: progressive, early termination at 0.99 opacity, one-pixel cones,
// half-voxel steps, light from the upper right front with 0.25 ambient.
struct RenderOptions {
    RenderMode mode = RenderMode::Progressive;
    uint32_t maxQualityRounds = 64;        // Quality: bound on render/produce rounds
    double productionBudgetMs = 8.0;       // TimeBudget: CPU+GPU production time per frame
    float opacityThreshold = 0.99f;
    float lodBias = 0.0f;                  // +1 = one level finer than the pixel footprint
    float stepFactor = 0.5f;               // march step in voxels of the sampled level
    float apertureScale = 1.0f;            // cone diameter = apertureScale * pixel footprint
    // Depth of field, thin lens (perspective cameras): a lens of this radius (world units; 0 =
    // pinhole) focused on the plane at focusDistance (world units in front of the eye, along the
    // view axis). Each pixel's cone becomes the wider of its footprint and the lens's bi-cone,
    // whose apex lies on the focal plane: out-of-focus regions read coarser levels, which are
    // blurred and cheaper (GV_LENS in glsl/gv/cone_march.glsl, gv_lens_diameter).
    float lensRadius = 0.0f;
    float focusDistance = 0.0f;
    // Lens effects: fisheye, panorama, magnifier or the user's ray map (LensMap). Not with depth
    // inputs or a thin lens (lensRadius); renders with one go without the beam pre-pass.
    LensMap lensMap;
    // Spectral rendering (SpectralOptions, gv/spectral.hpp): bands > 0 marches that many
    // wavelength bands instead of RGB, and a display pass writes the colour image from them.
    SpectralOptions spectral;
    // Opacity-driven level of detail (seed §11.4): behind what a ray already holds, its cone is
    // read wider by transmittance^-opacityLod, one level coarser (N = 2) per halving of the light
    // left at 1, so semi-transparent depths cost fewer samples and bricks. 0 = off (the default);
    // at most 4.
    float opacityLod = 0.0f;
    // Self-shadowing (trees with normals, models that keep angles): every lit sample's diffuse
    // term and highlight are scaled by how much of the light it sees, one cone towards it
    // (gv_light_visibility, GLSL). The light lies along lightDirection and subtends
    // lightAngularRadius (radians; 0 = hard shadows, at most 0.5): wider lights, softer
    // penumbrae. Off by default.
    bool shadows = false;
    float lightAngularRadius = 0.05f;
    glm::vec3 lightDirection{0.4f, 0.7f, 0.6f};  // tree space, towards the light (a stretched
                                           // model is shaded in world space: the light turned by
                                           // the model, normals by its inverse transpose)
    float ambient = 0.25f;
    float specular = 0.0f;                 // Blinn-Phong highlight strength (trees with normals)
    float shininess = 32.0f;               // Blinn-Phong exponent
    uint32_t maxDepth = 0;                 // 0 = the tree's maxDepth
    const gl::Texture* inputDepth = nullptr;  // GL depth texture (window-space) that ends rays
    const gl::Texture* inputNearDepth = nullptr;  // GL depth texture where rays start (front layer
                                              // of a proxy or of a clip pair; 0 = near plane)
    // Half-spaces cut away, world space of the camera (Camera::model maps tree space there):
    // (nx, ny, nz, d) removes the side n.p > d. Rays start and stop at the planes, so what they
    // cut away is never sampled, asked for or produced. At most GV_MAX_CLIP_PLANES (6: a box).
    std::vector<glm::vec4> clipPlanes;
    bool freezeCache = false;              // render what is cached: no requests, no production
    // Rays go on asking for missing regions past the first while what they drew so far (coarser
    // levels included) is nearly transparent (GV_ASK_AHEAD_OPACITY): fewer rounds to converge,
    // the same bricks, nothing hidden asked for. Off: the first missing region only, less
    // production per progressive frame in motion (docs/performance.md, "Asking ahead").
    bool askAhead = true;
    // Predicted subdivisions: a ray that asks to subdivide a node also says how many levels below
    // the node's children its cone wants (up to 3), and a round subdivides that far at once: the
    // children of each new tile that hold data are subdivided in the same round, before the next
    // render, until the levels wanted are made, at most levelsAhead of them. So a view converges
    // in about one round per levelsAhead + 1 levels instead of one per level. Only nodes are made
    // ahead (no bricks: rays ask for those where they land, and for the one below the deepest
    // brick on their path, so bricks still come from the coarse end), only from free tiles
    // (nothing cached is recycled for them); left out in RenderMode::TimeBudget (its production
    // is cut by time), under CacheDesc budgets and for producers that read their parent's brick.
    // 0 = one level per round (docs/performance.md, "Several levels per round"). At most 3.
    uint32_t levelsAhead = 3;
    // The compute renderer first marches one wide cone per 4x4 pixels through the empty space in
    // front (glsl/gv/beam.comp), and the pixels' rays start where it found something: the same
    // image, without every ray descending the tree through that space. Renders with a hook's
    // cone (ShadingDesc::hookAperture) go without. Auto: on llvmpipe (1.05-1.24x faster), off on
    // GPUs (an H100's converged 1080p sphere took 1.48x the time with it: one invocation per
    // tile is a long serial march the GPU cannot hide).
    FeatureSwitch beamPrepass = FeatureSwitch::Auto;
    // Each sample blends the level its cone wants with the one above by the fraction of the
    // level of detail, so the image changes continuously with distance (GigaVoxels' quadrilinear
    // filtering). Off, a sample reads its level alone: a change of level shows as a seam that
    // moves with the camera, and the second brick fetch per sample goes (GV_NO_LEVEL_BLEND;
    // docs/performance.md, "Level blend off": the H100's converged 1080p sphere).
    bool levelBlend = true;
    // Quality mode first converges an image of a quarter of the target's width and height whose
    // rays ask for the levels the target's pixels want, then renders the target until it asks
    // for nothing more (FrameStats::coarseRounds): the same data, most rounds at a sixteenth of
    // the rays. The coarse image ends early once a round asks for less than 1/64 of its busiest
    // round (the target's first round asks for that tail anyway, in one render). Off, or left out
    // by renders with depth inputs or a hook's own cone, every round
    // renders the target. With redoTiles: 2.1x faster to converge on llvmpipe, about even on an
    // H100 (docs/performance.md, "Measured on the GPU machine").
    bool coarseFirst = true;
    // Quality mode renders again, after a round that produced, only the tiles of 4x4 pixels where
    // a ray met missing data (FrameStats::partialRounds); the others keep their pixels, and a
    // whole render ends the frame. Off: every round renders every pixel.
    bool redoTiles = true;
    // Progressive mode with device-local pools (GPUs): the call dispatches this frame's render,
    // then reads, plans and produces the previous frame's feedback while the GPU renders, so the
    // CPU's plan and the GPU's render run side by side instead of one after the other. What the
    // rays of frame k ask for is produced during frame k + 1 and drawn from frame k + 2 (one
    // frame later than without), and a call's FrameStats feedback fields (requests, production,
    // converged, renderGpuMs) are the previous frame's. Left out (the frame runs as without it)
    // for mapped pools (software rasterizers), other modes, freezeCache, collectRenderStats and
    // the checking modes; anything else that needs the cache first finishes the pending frame.
    bool overlapProduction = false;
    bool collectRenderStats = false;       // count samples and node descents per ray (slower)
    // Adaptive resolution (seed §11.4): while the camera moves (its matrices differ from those
    // of this volume's last renderFrame), the frame is rendered at 1 / adaptiveResolution of the
    // target's width and height, its cones as wide as those pixels (coarser levels: fewer rays,
    // samples and bricks), and upsampled into the target with depth-aware weights
    // (glsl/gv/upsample.comp); a frame whose camera stands still is rendered at full size.
    // FrameStats::renderScale says which. 1 = off (the default), at most 8. Renders with depth
    // inputs or a ray-map texture (both the target's size) are left at full size.
    uint32_t adaptiveResolution = 1;
};

// Colour (RGBA8, premultiplied) and depth (R32F, GL window-space, 1 = empty) images.
class RenderTarget {
public:
    RenderTarget(int width, int height);
    int width() const { return color.width(); }
    int height() const { return color.height(); }
    gl::Texture color, depth;
};

struct FrameStats {
    uint32_t frame = 0;          // frame number of the last round
    uint32_t rounds = 0;         // render passes this call made
    uint32_t coarseRounds = 0;   // of which at the coarse size (RenderOptions::coarseFirst)
    uint32_t partialRounds = 0;  // and of the target's, those that rendered only tiles with missing data (redoTiles)
    uint32_t renderScale = 1;    // 1: rendered at the target's size; N: at 1/N, upsampled (RenderOptions::adaptiveResolution)
    bool converged = false;      // the last render asked for nothing (and no ray gave up)
    // The last round could serve nothing: every request starved because the pools are full of
    // what this view uses. More rounds cannot help; the view needs a larger cache (the volume
    // logs a warning once with the numbers, Volume::cacheTooSmall()). A loop of frames until
    // `converged` should also stop here.
    bool starvedOnly = false;
    // Rays made for this volume (gv_ray and the functions built on it) while no frame was open (a user's draw after endFrame or
    // renderFrame, or before the first beginFrame), seen by this call: they asked for nothing and
    // drew stale or missing data. Logged once; debug builds throw instead. Shaders that draw the
    // cache on purpose define GV_NO_FEEDBACK and are not counted.
    uint64_t raysOutsideFrame = 0;
    // The last pass made at least one ray (gv_ray and the functions built on it, GV_NO_FEEDBACK
    // shaders excepted). False after beginFrame/endFrame means the draws covered no pixel - no
    // glViewport set, another framebuffer bound, a proxy out of view - so nothing was asked for
    // and `converged` says only that; the volume warns once.
    bool raysMade = false;
    // Sums over the rounds of this call (see CacheStats for the meaning of each).
    uint64_t requests = 0, served = 0, subdivisions = 0, loads = 0, starved = 0, deferred = 0,
             overflowed = 0, cancelled = 0, tilesEvicted = 0, slotsEvicted = 0;
    uint64_t nodesProduced = 0;       // node words written by oracles
    uint64_t predictedSubdivisions = 0;  // of subdivisions: made ahead of the rays (RenderOptions::levelsAhead)
    uint64_t bricksProduced = 0;      // bricks filled and kept, except that a GPU producer's bricks
                                      // are counted when filled, before they may turn out uniform
                                      // (exact totals: Volume::producerTotals())
    uint64_t bricksConstant = 0;      // bricks found uniform/empty: no slot kept (GPU producers:
                                      // known one round later, so counted in the next round)
    uint64_t bytesUploaded = 0;       // CPU -> GPU bytes (ops, jobs, staging)
    uint32_t lastRequests = 0;        // requests of the last render
    uint32_t raysTruncated = 0;       // rays of the last render that hit the march's visit bound
    uint32_t tilesUsed = 0, slotsUsed = 0;  // occupancy after the call
    double renderMs = 0.0, productionMs = 0.0, totalMs = 0.0;  // wall clock, CPU side
    double planMs = 0.0;              // CacheManager::plan, all rounds
    double renderGpuMs = 0.0;         // GL_TIME_ELAPSED of the last render pass (0 where the
                                      // driver reports none, e.g. llvmpipe)
    double productionGpuMs = 0.0;     // GL_TIME_ELAPSED of production passes, read after the next
                                      // render's fence: a call reports the rounds produced since
                                      // the previous call's last render
    // RenderOptions::collectRenderStats only, last round: rays that met the volume's box, and
    // their mean samples, node descents and nodes those descents passed through.
    uint64_t statRays = 0;
    double samplesPerRay = 0.0, descentsPerRay = 0.0, nodeVisitsPerRay = 0.0;
    // VolumeDesc::validateProducers only: empty/constant answers checked against the producer's
    // bricks since the previous call, and how many of them were inconsistent (the first one is
    // in Volume::producerValidation()). GPU producers' checks are counted when the next render's
    // feedback is read.
    uint64_t answersChecked = 0, answersInconsistent = 0;
    // VolumeDesc::checkBounds only: pool indices found out of range since the previous call (each
    // access was skipped or clamped, never made), and the volume's first one (None while there is
    // none); the rest is in Volume::boundsReport(). GPU producers' passes are counted when the
    // next render's feedback is read.
    uint64_t boundsViolations = 0;
    BoundsKind boundsFirstKind = BoundsKind::None;
    uint32_t boundsFirstValue = 0;
};

// Levels [minLevel, maxLevel] of the tree (Volume::invalidate).
struct LevelRange {
    uint32_t minLevel = 0, maxLevel = 0xFFFFFFFFu;
    bool contains(uint32_t level) const { return level >= minLevel && level <= maxLevel; }
};

// What Volume::invalidate dropped.
struct InvalidationStats {
    uint32_t bricksDropped = 0;     // bricks of data nodes meeting the box (produced again when rays next need them)
    uint32_t subtreesDropped = 0;   // subtrees below empty or constant nodes that met the box
    uint32_t nodesReopened = 0;     // empty or constant nodes made data nodes again (their next brick says what they are)
    bool rootReclassified = false;  // the whole tree was one empty or constant node: the root was classified again
};

// Spatial queries on the tree (gv/query.glsl; Volume::query runs a batch of them on the GPU).
enum class QueryKind : uint32_t {
    Value = 0,      // in: vec4 (point, level)      answer: the channel's value there (trilinear)
    Region = 1,     // in: vec4 (centre, size)      answer: the channel averaged over that cube
    Occupancy = 2,  // in: vec4 (point, level)      answer: (unit normal, occupancy = channel 0's scalar)
    FirstHit = 3,   // in: two vec4 per query, (a, level) and (b, threshold)
                    // answer: (first point of a -> b where the scalar reaches threshold, its
                    // distance from a), or (b, -1) for none
};

// A batch of queries in GL buffers of yours: the points (or segments) in, the answers out, one
// vec4 per answer, all on the GPU (std430 arrays of vec4; the buffers' ids, offsets in bytes).
struct QueryBatch {
    QueryKind kind = QueryKind::Value;
    uint32_t count = 0;            // queries
    GLuint input = 0;              // count vec4 (2 * count for FirstHit)
    GLuint answers = 0;            // count vec4
    GLuint levels = 0;             // optional (0: none): count uint, level read | 0x80000000 if exact
    uint32_t channel = 0;          // Value and Region: the channel read
    bool ask = true;               // request what the queries miss (produced by this round, or the open frame's endFrame)
};

// What a batch found. Exact answers were read at the level asked for; coarser ones came from the
// deepest loaded ancestor because the data was still missing (asked for when QueryBatch::ask).
struct QueryCounts {
    uint64_t exact = 0, coarser = 0;
    double gpuMs = 0.0;            // GL_TIME_ELAPSED of the batch's pass (0 where the driver reports none)
    // Outside a frame the batch is a round of its own: its requests are planned and produced at
    // once (these statistics). Inside beginFrame/endFrame they join the frame's (rounds == 0 here).
    FrameStats round;
};

enum class Traversal { Restart, ParentRestart, AncestorStack };

struct VolumeDesc {
    TreeDesc tree;
    PriorityPolicy policy = PriorityPolicy::CoarseFirst;
    uint32_t maxSubdivisionsPerFrame = 0;  // 0 = unlimited
    uint32_t maxLoadsPerFrame = 0;         // 0 = unlimited (CPU producers: capped by the staging ring)
    unsigned workerThreads = 0;            // CPU producers; 0 = hardware concurrency
    ShadingDesc shading;                   // render-time shading of this tree (gv/shading.hpp)
    // Pixels per workgroup of the compute renderer (render.comp), width x height; at most 1024
    // in all. 8 x 8 measured best of the shapes in docs/performance.md ("Workgroup shape").
    uint32_t renderGroupWidth = 8, renderGroupHeight = 8;
    // How the compute renderer finds the next node after leaving one: from the root every time
    // (Restart), from the left node's parent while the ray is still inside it (ParentRestart, a
    // short stack of depth one), or from the deepest node of the last path that still holds the
    // point (AncestorStack: each level's node index kept per ray, ESVO's stack; the common
    // ancestor found from integer node coordinates). All three find the same nodes and give the
    // same image. The stacks read a third and a half fewer nodes, yet measured slower than
    // Restart on the GPU machine (1.35x and 1.28x the time, 1080p sphere, H200) and on llvmpipe
    // (1.11x, 1.06-1.13x), so Restart stays the default (docs/performance.md, "Integer descents").
    Traversal traversal = Traversal::Restart;
    // The producer checking mode: every empty or constant answer of the node oracle is checked
    // against the producer's own brick fill at the node's level and, for empty ones, the level
    // above it (the rule in docs/architecture.md, "Constant and empty nodes"); counts in
    // FrameStats, the first inconsistent node in Volume::producerValidation() and the log.
    // Empty answers of trees whose shading hook decides opacity (ShadingDesc::hookShades, unless
    // linearLevelBlend) are not checked: what is empty there is the hook's to say.
    // Costs a brick fill or two per such answer: for tests and for developing producers. The
    // environment variable GV_VALIDATE_PRODUCERS=1 turns it on for every volume (the examples).
    bool validateProducers = false;
    // The bounds checking mode: every pool index and brick address the library's GLSL computes
    // from data it read (node words, child pointers, brick slots and words, usage and request
    // stamps, request entries, producer jobs, staging and results) is checked before use; one out
    // of range is skipped or clamped into range, and counted (FrameStats::boundsViolations, the
    // first logged once, details in Volume::boundsReport()). Users' shaders get it through
    // Volume::glslDefines() (GV_CHECK_BOUNDS). Off, the shaders are the unchecked ones, token for
    // token. The environment variable GV_CHECK_BOUNDS=1 turns it on for every volume.
    bool checkBounds = false;
    // Measurement only (CacheDesc::scatterTiles): new node tiles scattered over the pool instead of
    // the lowest free ones, to measure what the node pool's layout costs the traversal.
    bool scatterTiles = false;
};

// Running totals of what the producer answered since the volume was made.
struct ProducerTotals {
    uint64_t nodesEmpty = 0, nodesConstant = 0, nodesData = 0;  // node oracle answers
    uint64_t bricksData = 0;       // bricks kept
    uint64_t bricksUniform = 0;    // bricks found empty or uniform after production: no slot kept
    uint64_t bricksFoundEmpty = 0; // of bricksUniform: empty, and so was the parent's brick near
                                   // them, so the node oracle could have answered EMPTY (an exact
                                   // oracle makes none; a conservative one wastes a brick fill each)
    uint64_t bricksKeptEmpty = 0;  // of bricksData: empty, yet kept because the parent's brick is
                                   // not empty near them (an empty node would lose that blend)
};

// The first answer the checking mode found inconsistent (VolumeDesc::validateProducers).
struct ProducerInconsistency {
    uint32_t node = 0;             // node index (NodeId)
    NodeBox box;                   // its box and level
    NodeKind answer = NodeKind::Empty;
    uint32_t expected = 0;         // packed channel-0 value answered (0 for empty)
    uint32_t found = 0;            // packed channel-0 word of the brick fill that differs
    bool atParentLevel = false;    // found in the parent's brick (level - 1), else the node's own
    glm::vec3 where{0.0f};         // tree-space centre of that voxel
    // "node 1234 (level 7, box (x, y, z) + s) answered CONSTANT 0x...: its brick at level 7 holds
    // 0x... at (x, y, z)", with what the rule says.
    std::string describe(const std::string& producerName) const;
};

struct ProducerValidation {
    bool enabled = false;
    uint64_t checked = 0, inconsistent = 0;
    bool hasFirst = false;
    ProducerInconsistency first;   // valid when hasFirst
};

class Volume {
public:
    // Needs a current GL context. `assembler` supplies user include paths (may be null).
    Volume(const VolumeDesc& desc, std::shared_ptr<const Producer> producer,
           const gl::ShaderAssembler* assembler = nullptr);
    ~Volume();
    Volume(const Volume&) = delete;
    Volume& operator=(const Volume&) = delete;

    FrameStats renderFrame(const Camera& camera, RenderTarget& target, const RenderOptions& options = {});

    // Rendering from your own shaders (docs/glsl-api.md): beginFrame writes the frame block for
    // `camera` and a width x height viewport, resets the requests and binds the pools and the
    // frame block; your draws call the GLSL API (gv/gigavoxels.glsl); endFrame reads the
    // requests and usage stamps they wrote and produces what they asked for (one round, as in
    // RenderMode::Progressive). Throws gv::Error (BadArgument) when the calls do not pair up.
    void beginFrame(const Camera& camera, int width, int height, const RenderOptions& options = {});
    FrameStats endFrame();

    // Runs a batch of spatial queries (QueryKind) on the GPU: no per-query read back, only the
    // two counters. Between beginFrame and endFrame the batch's requests join the frame's; outside
    // a frame the call is a round of its own (frame block of the last camera, requests planned
    // and produced before it returns), so a loop of query() calls until `coarser == 0` converges
    // like rendering does. Throws gv::Error (BadArgument) naming the field for a buffer that is
    // missing or too small, a channel the tree lacks or an unknown kind. Waits for the pass.
    QueryCounts query(const QueryBatch& batch);

    // Drops every tile and brick but the root (the viewer's "clear cache" key, c).
    void clearCache();
    // The producer's data changed inside the tree-space box [boxMin, boxMax] (an edited
    // parameter, a moved primitive): every cached node whose box meets it is produced again
    // when rays next need it; data elsewhere stays. Coarse nodes covering the box lose their
    // brick (re-loaded on demand); an empty or constant node that meets the box becomes a data
    // node without brick or children (its subtree dropped), so its next brick fill tells what it
    // is now, and its siblings keep theirs. Stalls on the GPU once.
    // `reachVoxels`: a node counts as meeting the box when its box grown by that many of its own
    // voxels does: what a producer whose voxels depend on data near them, not only at them,
    // needs (a mesh's coverage ramp and search band; the brick border). Nodes of every level
    // then lose what they would draw differently, and no coarse margin spills over fine levels.
    // `levels`: only nodes of these levels lose their bricks or are reopened (a change that only
    // the finer levels show, such as a fine noise octave's amplitude: minLevel its first level);
    // coarser nodes in the box keep their bricks and finer nodes outside the range are left too.
    // Returns what was dropped; what is produced again shows in the next frames' FrameStats.
    InvalidationStats invalidate(const glm::vec3& boxMin, const glm::vec3& boxMax, float reachVoxels = 0.0f,
                                 LevelRange levels = {});

    // Uploads the LUT the renderer applies (ShadingDesc::transferFunction). Produces nothing:
    // the next frame shows it. Throws gv::Error (BadArgument) for an invalid table or when the
    // tree was made without ShadingDesc::transferFunction.
    void setTransferFunction(const TransferFunction& tf);
    const TransferFunction& transferFunction() const { return transfer_; }

    // Producer answers so far (waits for the GPU's counters).
    ProducerTotals producerTotals() const;
    // The checking mode's findings so far (VolumeDesc::validateProducers; waits for the GPU).
    ProducerValidation producerValidation();
    // The bounds checking mode's findings so far (VolumeDesc::checkBounds; waits for the GPU).
    BoundsReport boundsReport();
    bool checksBounds() const { return checkBounds_; }
    // Whether a round has starved (FrameStats::starvedOnly) since the volume was made, and the
    // largest such shortfall: the slots and tiles this view already
    // held when the requests that did not fit were refused.
    struct CacheShortfall {
        bool happened = false;
        uint32_t slotsUsed = 0, slotCapacity = 0, loadsRefused = 0;
        uint32_t tilesUsed = 0, tileCapacity = 0, subdivisionsRefused = 0;
    };
    const CacheShortfall& cacheTooSmall() const { return shortfall_; }

    const TreeLayout& layout() const { return layout_; }
    // What a RenderOptions switch means on this volume's GL: On, Off, or Auto's choice for it
    // (on for a software rasterizer, off on a GPU).
    bool featureOn(FeatureSwitch s) const { return s == FeatureSwitch::On || (s == FeatureSwitch::Auto && softwareRenderer_); }
    // Defines for your own shaders (docs/glsl-api.md): the tree's layout (layout().glslDefines())
    // plus its shading (GV_NORMALS, GV_GRADIENT_SIGN, GV_TRANSFER_FUNCTION), when the volume
    // checks bounds GV_CHECK_BOUNDS with GV_BRICK_COUNT, and last GV_DEFINES_HASH, a hash of all
    // the others. gv/pools.glsl does not compile without the hash, and every march compares it
    // with this volume's frame block: a shader compiled for another volume draws nothing and the
    // next endFrame (or renderFrame) throws, naming both hashes. The render hook is the library
    // renderer's own and is not included.
    gl::Defines glslDefines() const;
    // What the library's renderer (gv/render.comp) compiles with besides a frame's options:
    // glslDefines(), the render hook's (GV_RENDER_HOOK, GV_CUSTOM_*, GV_LINEAR_LEVEL_BLEND), the
    // traversal and the workgroup shape. For tests and tools that build that shader themselves.
    gl::Defines renderDefines() const;
    uint32_t definesHash() const { return definesHash_; }  // the GV_DEFINES_HASH glslDefines() gives
    const ShadingDesc& shading() const { return shading_; }
    const CacheManager& cache() const { return *cache_; }
    PoolPlacement placement() const { return placement_; }
    BrickStorage brickStorage() const { return layout_.storage; }
    uint32_t frame() const { return frame_; }

    // Raw pools, for users binding them in their own shaders (gv/pools.glsl bindings).
    void bindPools() const;
    const gl::Buffer& nodePool() const;
    const gl::Buffer& brickPool() const;                 // Buffer storage only
    const gl::Texture& atlas(uint32_t channel) const;    // Atlas storage only
    // One brick of one channel as packed words (the layout of buffer storage, R16F two voxels a
    // word), whatever the storage (test and tool use; stalls).
    std::vector<uint32_t> readBrick(SlotId slot, uint32_t channel) const;
    // CPU copy of the node pool (test and tool use; stalls).
    std::vector<uint32_t> readNodes() const;
    // CPU copy of the request stamps (test and tool use, e.g. the viewer's node-status overlay;
    // stalls): word 2 * node + kind (RequestKind) holds the last frame() in which rays asked for
    // that node and kind, 0 = never.
    std::vector<uint32_t> readRequestStamps() const;
    // Tree-space box of a node that is live in the cache (the root: the unit cube).
    NodeBox nodeBox(NodeId node) const;
    // Last frame in which rays used a brick slot / node tile (for an "age of bricks" display).
    // (Valid for indices below CacheManager::tileEnd / slotEnd.)
    uint32_t lastUsedFrame(SlotId slot) const;
    uint32_t lastUsedFrame(TileId tile) const;

private:
    // passFlags: GV_FRAME_FLAG_TRACK_TILES / GV_FRAME_FLAG_REDO_TILES of a quality round.
    // frameSlot 0: the pass is finished and its feedback read before it returns. 1 or 2
    // (RenderOptions::overlapProduction): the pass only goes out, on that ring slot of the frame
    // block, and the next frame's call reads its feedback (finishOverlapped).
    void render(const Camera& camera, RenderTarget& target, const RenderOptions& options, uint32_t maxDepth,
                FrameStats& stats, uint32_t passFlags, uint32_t frameSlot = 0);
    void beginFrameBlock(const Camera& camera, int width, int height, const RenderOptions& options, uint32_t maxDepth,
                         uint32_t passFlags, uint32_t frameSlot = 0);
    void advanceFrame();
    bool predictsLevels(const RenderOptions& options) const;
    void finishRequests(const RenderOptions& options);
    void finishFeedback(FrameStats& stats, const char* what, const RenderOptions& options);
    void readPassWords(FrameStats& stats);  // finishFeedback's reads once the pass's fence passed
    // RenderOptions::overlapProduction: a progressive frame whose feedback is read, planned and
    // produced while the GPU renders the next one.
    bool overlapApplies(const RenderOptions& options) const;
    FrameStats renderOverlapped(const Camera& camera, RenderTarget& target, const RenderOptions& options, uint32_t maxDepth);
    // Reads, plans and produces the overlapped frame still pending, if any: before anything
    // that needs the cache as the GPU will see it (a sequential frame, beginFrame, clearCache,
    // invalidate).
    void drainOverlapped();
    void finishOverlapped(FrameStats& stats);  // reads, plans and produces the pending frame's feedback into stats
    bool overlapPending_ = false;
    uint32_t overlapFrame_ = 0;                // its frame number
    RenderOptions overlapOptions_;             // and options
    gl::Fence overlapFence_;                   // after its pass and its feedback copy
    GLuint overlapTimerQueries_[2] = {};       // its GL_TIME_ELAPSED, by frame parity
    bool feedbackRound(const RenderOptions& options, FrameStats& stats);
    bool externalFrameOpen_ = false;
    RenderOptions externalOptions_;
    double externalStart_ = 0.0;
    uint32_t collectGpuResults();
    void waitForGpu(const char* what);
    void produce(const Plan& plan, const RenderOptions& options, uint32_t maxDepth, FrameStats& stats);
    void takeOutcome(const ExecuteOutcome& out, FrameStats& stats);
    void predictLevels(const RenderOptions& options, ExecuteOutcome made, const ExecuteOptions& eo, FrameStats& stats);

    TreeLayout layout_;
    PoolPlacement placement_;
    std::shared_ptr<const Producer> producer_;
    std::unique_ptr<CacheManager> cache_;
    gl::ShaderAssembler assembler_;
    gl::ProgramCache programs_;
    // The renderer's variants made so far, by renderVariantKey (statistics, stretched model,
    // clip planes, lens, opacity LOD, shadows, lens map kind).
    std::unordered_map<uint32_t, const gl::Program*> renderPrograms_;

    std::unique_ptr<GpuPools> pools_;  // the tree's GPU memory: pools, feedback, frame block
    // Production: producers, job buffers, staging, node updates (after pools_ and programs_,
    // which it uses: destroyed before them).
    std::unique_ptr<PlanExecutor> executor_;
    gl::Buffer renderStats_;
    const gl::Program* beamProgram_ = nullptr;  // beam.comp (RenderOptions::beamPrepass)
    gl::Texture beamStarts_;                     // its output: one start per GV_BEAM_TILE^2 pixels
    bool beamApplies(const RenderOptions& options) const;
    bool softwareRenderer_ = false;  // the context's GL is a software rasterizer (FeatureSwitch::Auto)
    static constexpr uint32_t kCoarseTailDivisor = 64;  // RenderOptions::coarseFirst: its rounds end below 1/64 of the busiest one's requests
    static constexpr int kCoarseFactor = 4;      // RenderOptions::coarseFirst: target pixels per coarse pixel, per axis
    std::unique_ptr<RenderTarget> coarseTarget_;
    // Adaptive resolution: the reduced target, the last renderFrame's camera (motion is a change
    // of it) and the upsampling pass.
    std::unique_ptr<RenderTarget> adaptiveTarget_;
    Camera lastCamera_;
    bool haveLastCamera_ = false;
    const gl::Program* upsampleProgram_ = nullptr;
    const gl::Program* requestAheadProgram_ = nullptr;  // request_ahead.comp, after each pass that asks
    const gl::Program* queryProgram_ = nullptr;         // query.comp (made on the first query())
    gl::Buffer queryCounts_;                             // its counters (GV_BINDING_QUERY_COUNTS)
    GLuint queryTimer_ = 0;                              // its GL_TIME_ELAPSED
    // GpuProducer::readsParentBrick: no levels made ahead (a level made ahead has no bricks yet, so
    // its children would compute afresh what they would otherwise inherit)
    bool readsParentBricks_ = false;
    std::vector<Request> predictedScratch_;             // the synthetic requests of a predicted level
    std::vector<Subdivision> predictedFrom_;            // the subdivisions they come from
    void upsample(const Camera& camera, const RenderTarget& from, RenderTarget& to);
    uint32_t usedSince_ = 0;  // feedbackRound: usage stamps from this frame on count as the round's (partial rounds)
    // Spectral renders: per target (the coarse one apart, as for tileRounds_) an RGBA32F array of
    // the bands' radiance and transmittance; the display pass and the parameters it and the march read.
    gl::Texture spectralBands_[2];
    gl::Buffer spectralParams_;
    SpectralOptions spectralUploaded_;  // what spectralParams_ holds
    const gl::Program* spectralDisplay_[kMaxSpectralBands + 1] = {};
    void runSpectralDisplay(const RenderOptions& options, RenderTarget& target, gl::Texture& bands);
    gl::Texture tileRounds_[2];  // R32UI per GV_BEAM_TILE^2 pixels: the last round a ray there met missing data
                                 // ([0] the targets, [1] the coarse target)
    bool coarseFirstApplies(const RenderOptions& options, const RenderTarget& target) const;
    ShadingDesc shading_;
    uint32_t renderGroupWidth_ = 8, renderGroupHeight_ = 8;
    Traversal traversal_ = Traversal::Restart;
    TransferFunction transfer_;
    gl::Texture transferLut_;
    void setHookUniforms(const gl::Program& program) const;
    gl::Fence fence_;
    GLuint timerQuery_ = 0, productionQuery_ = 0;
    bool productionQueryPending_ = false;

    uint32_t frame_ = 0;
    std::vector<Request> requestScratch_;

    // Checking mode (VolumeDesc::validateProducers).
    bool validate_ = false;
    gl::Buffer validationBuffer_;     // GPU producers: GV_BINDING_VALIDATION
    std::atomic<uint64_t> cpuChecked_{0}, cpuInconsistent_{0};
    std::mutex validationMutex_;
    ProducerValidation validation_;   // totals as last collected
    uint64_t reportedChecked_ = 0, reportedInconsistent_ = 0;
    void collectValidation(FrameStats* stats);
    void checkCpuAnswer(NodeId node, const NodeBox& box, NodeKind kind, uint32_t expected);

    // Bounds checking mode (VolumeDesc::checkBounds).
    bool checkBounds_ = false;
    CacheShortfall shortfall_;
    uint64_t raysOutsideFrame_ = 0;  // counted by the shaders while no frame was open
    uint32_t outsideSeen_ = 0;       // the shaders' outside-ray counter at the last pass
    bool warnedNoRays_ = false;
    bool warnedOutside_ = false;
    uint32_t definesHash_ = 0;       // GV_DEFINES_HASH: of glslDefines() without it (never 0)
    gl::Defines definesWithoutHash() const;
    void checkShaderDefines();       // throws when a march reported another volume's hash
    gl::Buffer boundsBuffer_;         // GV_BINDING_BOUNDS: GV_BOUNDS_WORDS words
    BoundsReport bounds_;             // totals as last collected
    uint64_t reportedBounds_ = 0;
    void addBoundsDefines(gl::Defines& defines) const;
    void collectBounds(FrameStats* stats);
    void noteShortfall(const CacheStats& cs);
    void closeFrameBlock();
    void resetRequestHeader(uint32_t words);
    uint32_t frameFlags_ = 0;        // the CPU's copy of the frame block's gv_flags
    void reportOutsideRays(FrameStats& stats);
};

} // namespace gv
