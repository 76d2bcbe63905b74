// GigaVoxels-GL data layout: the single source of truth for every constant, mask and offset
// shared by the host and the shaders. Included by C++ (through src/gv/layout.hpp, inside
// namespace gv::layout) and by GLSL. A GL test writes the GLSL-side values into a buffer and
// compares them with C++ (tests/gl/test_layout.cpp).
//
// Coordinate frame: tree space is the unit cube [0,1]^3. A node at level L covers a cube of
// side N^-L; its brick holds B^3 voxels at the node's resolution plus a border of b voxels on
// each side (stored side S = B + 2b), so trilinear sampling anywhere inside the node reads only
// that brick.
//
//  Node pool (binding GV_BINDING_NODES), one uvec2 per node, tiles of N^3 consecutive nodes:
//
//     node index = tile * N^3 + child,  child = x + N*y + N*N*z   (x,y,z in [0,N))
//     tile 0 is the null tile (child index 0 = "no children"); node 0 in it is the ROOT (level 0).
//
//     .x  child word   [31] TERMINAL  never subdivide (max depth or producer says leaf)
//                      [30] CONSTANT  uniform region: .y holds the value, no brick, no children
//                      [29] HAS_DATA  node has a brick (.y = slot, 0 while not yet loaded)
//                      [28:0] child tile index (0 = not subdivided)
//     .y  data word    brick slot (HAS_DATA) | packed constant value (CONSTANT)
//
//  Usage (binding GV_BINDING_USAGE): uint[tileCapacity] tile stamps, then uint[slotCapacity]
//      brick slot stamps; rays store the frame number (plain stores, races are benign).
//  Requests (binding GV_BINDING_REQUESTS): GV_REQUEST_HEADER_WORDS header words
//      ([0] count, atomically incremented, may exceed capacity: the excess is "overflowed";
//       [1] capacity in entries; [2] rays that gave up at the visit bound; [3] 1 once the open
//       frame made a ray - words 0..3 are reset by each pass - then [4] rays made while no frame
//       was open; [5] GV_DEFINES_HASH of a shader whose defines are not this volume's;
//       [6] a gv::Space pass: its nearest hit; [7] reserved), then entries of
//       GV_REQUEST_ENTRY_WORDS words:
//       (node | levels ahead | kind, floatBitsToUint(distance along the ray)). Levels ahead
//       (subdivisions only, 0..3): how many levels below the node's children the rays that
//       asked want (the CPU subdivides that far in one round); the largest any ray asked for
//       (request_ahead.comp copies it from the stamp after the pass).
//  Request stamps (binding GV_BINDING_REQUEST_STAMPS): uint[2 * nodeCapacity]; word 2n+kind
//      holds the last frame node n asked for that kind, so each node asks once per frame:
//      frame & GV_REQUEST_STAMP_FRAME_MASK for loads, (frame << 2) | levels ahead for
//      subdivisions (an atomicMax keeps the largest; the host clears the stamps before the
//      frame number's low 30 bits wrap).
//  Brick pool (binding GV_BINDING_BRICKS): uint words; channel c occupies a region starting at
//      word GV_CHANNELc_OFFSET; slot s of channel c starts at OFFSET + s * wordsPerBrick(c).
#ifndef GV_LAYOUT_GLSL
#define GV_LAYOUT_GLSL

#ifdef __cplusplus
#define GV_CONST constexpr uint32_t
#else
#define GV_CONST const uint
#endif

// ---- node words --------------------------------------------------------------------------
GV_CONST GV_NODE_CHILD_MASK = 0x1FFFFFFFu;
GV_CONST GV_NODE_HAS_DATA_BIT = 0x20000000u;
GV_CONST GV_NODE_CONSTANT_BIT = 0x40000000u;
GV_CONST GV_NODE_TERMINAL_BIT = 0x80000000u;
GV_CONST GV_NODE_FLAGS_MASK = 0xE0000000u;
GV_CONST GV_NODE_WORDS = 2u;          // uvec2 per node, 8 bytes
GV_CONST GV_ROOT_NODE = 0u;
GV_CONST GV_NULL_TILE = 0u;
GV_CONST GV_NULL_SLOT = 0u;

// ---- requests ------------------------------------------------------------------------------
GV_CONST GV_REQUEST_KIND_SUBDIVIDE = 0u;
GV_CONST GV_REQUEST_KIND_LOAD_BRICK = 1u;
GV_CONST GV_REQUEST_KIND_SHIFT = 31u;   // entry word 0 = node | (levels ahead << 29) | (kind << 31)
GV_CONST GV_REQUEST_NODE_MASK = 0x1FFFFFFFu;  // node indices stay below 2^29 (GV_NODE_CHILD_MASK)
GV_CONST GV_REQUEST_AHEAD_SHIFT = 29u;
GV_CONST GV_REQUEST_AHEAD_MASK = 3u;    // levels ahead, 0..3
GV_CONST GV_REQUEST_STAMP_FRAME_MASK = 0x3FFFFFFFu;  // frame bits a subdivision stamp keeps
GV_CONST GV_REQUEST_HEADER_WORDS = 8u;  // count, capacity, truncated rays, a ray made, rays made outside a frame, defines mismatch, 2 reserved (32 bytes)
GV_CONST GV_REQUEST_TRUNCATED_WORD = 2u;// rays that hit the march's visit bound this frame
GV_CONST GV_REQUEST_RAYS_WORD = 3u;     // 1 once a ray was made in the open frame (a draw that covers no pixel makes none)
GV_CONST GV_REQUEST_RESET_WORDS = 4u;   // words 0..3: what each pass starts from
GV_CONST GV_REQUEST_OUTSIDE_WORD = 4u;  // rays made while no frame was open (GV_FRAME_FLAG_CLOSED): a counter that runs on; the host reads its growth after each pass
GV_CONST GV_REQUEST_DEFINES_WORD = 5u;  // GV_DEFINES_HASH of a shader that marched with another volume's frame block (0: none); kept until the host reads it
GV_CONST GV_REQUEST_ENTRY_WORDS = 2u;   // node|kind, distance bits (8 bytes)

// ---- brick channels -------------------------------------------------------------------------
GV_CONST GV_FORMAT_RGBA8 = 0u;          // 1 word per voxel, unorm
GV_CONST GV_FORMAT_R32F = 1u;           // 1 word per voxel
GV_CONST GV_FORMAT_R16F = 2u;           // half a word per voxel (packHalf2x16 pairs)
GV_CONST GV_MAX_CHANNELS = 4u;

// ---- producer jobs (GPU producers and the CPU upload scatter) --------------------------------
// One job = GV_JOB_WORDS words (32 bytes), at these word offsets (tree-space floats as
// floatBitsToUint); the C++ encoder (Volume's encodeJob) and the kernels name them alike:
GV_CONST GV_JOB_WORDS = 8u;
GV_CONST GV_JOB_NODE = 0u;       // node index (brick jobs) or tile index (node jobs)
GV_CONST GV_JOB_SLOT = 1u;       // brick slot (brick jobs)
GV_CONST GV_JOB_LEVEL = 2u;      // level of the node(s) produced
GV_CONST GV_JOB_EXTRA = 3u;      // staging word offset (scatter) / result index (GPU bricks)
GV_CONST GV_JOB_BOX_MIN = 4u;    // 3 words: box minimum, tree space
GV_CONST GV_JOB_BOX_SIZE = 7u;   // box side (brick jobs) or child side (node jobs)
// Node oracle answers (CPU and GPU producers): one of EMPTY / CONSTANT / DATA, DATA may carry
// the TERMINAL flag (max resolution reached: never subdivide).
GV_CONST GV_ANSWER_EMPTY = 0u;
GV_CONST GV_ANSWER_CONSTANT = 1u;
GV_CONST GV_ANSWER_DATA = 2u;
GV_CONST GV_ANSWER_TERMINAL_FLAG = 4u;
// Brick results written by GPU producers, one word per job.
GV_CONST GV_BRICK_RESULT_DATA = 0u;     // keep the slot
GV_CONST GV_BRICK_RESULT_CONSTANT = 1u; // the brick was uniform: node made CONSTANT, slot free
GV_CONST GV_BRICK_RESULT_KEPT_EMPTY = 2u; // empty, kept: the parent's brick is not empty near it
GV_CONST GV_BRICK_RESULT_EMPTY = 3u;      // empty, and the parent's brick near it too: node made EMPTY,
                                          // slot free (an answer the node oracle could have given)

// ---- producer checking mode (VolumeDesc::validateProducers, glsl/gv/validate.glsl) -----------
// Words of the validation buffer: counts, then the first inconsistent answer found.
GV_CONST GV_VALIDATION_CHECKED = 0u;     // empty/constant answers checked
GV_CONST GV_VALIDATION_INCONSISTENT = 1u;// of which inconsistent with the producer's bricks
GV_CONST GV_VALIDATION_CLAIMED = 2u;     // 1 once the first inconsistency below is written
GV_CONST GV_VALIDATION_NODE = 3u;        // its node index
GV_CONST GV_VALIDATION_LEVEL = 4u;       // its level
GV_CONST GV_VALIDATION_ANSWER = 5u;      // GV_ANSWER_EMPTY / CONSTANT
GV_CONST GV_VALIDATION_EXPECTED = 6u;    // the packed value answered
GV_CONST GV_VALIDATION_FOUND = 7u;       // the packed channel-0 word the brick fill gave instead
GV_CONST GV_VALIDATION_AT_PARENT = 8u;   // 0: the node's own level, 1: the level above it
GV_CONST GV_VALIDATION_POSITION = 9u;    // 3 words: tree-space centre of that voxel (float bits)
GV_CONST GV_VALIDATION_WORDS = 12u;

// ---- bounds checking mode (VolumeDesc::checkBounds, GV_CHECK_BOUNDS, glsl/gv/bounds.glsl) ------
// Every pool index and brick address the GLSL computes from data it read is checked before use;
// one out of range is not used (the access is skipped or clamped into range) and is counted here.
// Words of the bounds buffer (binding GV_BINDING_BOUNDS): counts, the first violation, then one
// count per kind.
GV_CONST GV_BOUNDS_VIOLATIONS = 0u;     // out-of-range indices found (each skipped or clamped)
GV_CONST GV_BOUNDS_CLAIMED = 1u;        // 1 once the first violation below is written
GV_CONST GV_BOUNDS_FIRST_KIND = 2u;     // its GV_BOUNDS_KIND_*
GV_CONST GV_BOUNDS_FIRST_VALUE = 3u;    // the offending value
GV_CONST GV_BOUNDS_FIRST_LIMIT = 4u;    // the bound it broke: valid values are < limit
GV_CONST GV_BOUNDS_FIRST_PASS = 5u;     // GV_BOUNDS_PASS_* of the pass that found it
GV_CONST GV_BOUNDS_PER_KIND = 8u;       // GV_BOUNDS_KINDS words: violations of each kind
GV_CONST GV_BOUNDS_KINDS = 24u;
GV_CONST GV_BOUNDS_WORDS = 32u;         // GV_BOUNDS_PER_KIND + GV_BOUNDS_KINDS
// What was out of range (value < limit is valid):
GV_CONST GV_BOUNDS_KIND_NONE = 0u;
GV_CONST GV_BOUNDS_KIND_NODE = 1u;        // node index read or written (limit: tiles * N^3)
GV_CONST GV_BOUNDS_KIND_CHILD_TILE = 2u;  // child tile of a node word, node op or node job (limit: tiles)
GV_CONST GV_BOUNDS_KIND_BRICK_SLOT = 3u;  // brick slot of a node word, job or node op (limit: slots)
GV_CONST GV_BOUNDS_KIND_BRICK_WORD = 4u;  // brick-pool word outside its channel's region (limit: the region's end)
GV_CONST GV_BOUNDS_KIND_ATLAS_TEXEL = 5u; // atlas texel coordinate, the axis out of range (limit: its size)
GV_CONST GV_BOUNDS_KIND_VOXEL = 6u;       // voxel index or coordinate in a brick (limit: S^3, or S per axis)
GV_CONST GV_BOUNDS_KIND_CHANNEL = 7u;     // brick channel (limit: GV_CHANNEL_COUNT)
GV_CONST GV_BOUNDS_KIND_USAGE = 8u;       // tile or brick slot whose usage stamp is written (limit: tiles, or slots)
GV_CONST GV_BOUNDS_KIND_REQUEST = 9u;     // request buffer word written (limit: the buffer's length)
GV_CONST GV_BOUNDS_KIND_REQUEST_STAMP = 10u; // node whose request stamp is read (limit: nodes), or a kind >= 2
GV_CONST GV_BOUNDS_KIND_JOB = 11u;        // producer job / node op word read (limit: the buffer's length)
GV_CONST GV_BOUNDS_KIND_STAGING = 12u;    // staging ring word read (limit: the ring's length)
GV_CONST GV_BOUNDS_KIND_RESULT = 13u;     // GPU producer result index (limit: the buffer's length)
GV_CONST GV_BOUNDS_KIND_CLIP_PLANES = 14u;// frame block's plane count (limit: GV_MAX_CLIP_PLANES + 1)
GV_CONST GV_BOUNDS_KIND_SAMPLE_COORD = 15u; // non-finite brick coordinate of a sample (value: its float bits, limit 0)
GV_CONST GV_BOUNDS_KIND_IMAGE_TEXEL = 16u; // render.comp pixel outside its output or input image (limit: that axis' size)
// Which pass found it:
GV_CONST GV_BOUNDS_PASS_DRAW = 0u;      // a user's shader (gv/gigavoxels.glsl between beginFrame / endFrame)
GV_CONST GV_BOUNDS_PASS_RENDER = 1u;    // the library's renderer (render.comp)
GV_CONST GV_BOUNDS_PASS_NODE_OPS = 2u;  // node_ops.comp
GV_CONST GV_BOUNDS_PASS_NODES = 3u;     // produce_nodes.comp (GPU node oracle)
GV_CONST GV_BOUNDS_PASS_BRICKS = 4u;    // produce_brick.comp (GPU brick producer)
GV_CONST GV_BOUNDS_PASS_SCATTER = 5u;   // scatter_bricks.comp (CPU bricks into the pool)
GV_CONST GV_BOUNDS_PASS_HOST_OPS = 6u;  // the CPU's node updates of a mapped pool (the C++ twin of node_ops.comp)
GV_CONST GV_BOUNDS_PASS_OCCUPANCY = 7u; // occupancy.comp (the bricks' sub-block bits)

// ---- node update ops (the CPU publishes structure changes through one compute pass) ----------
// One op = 4 words (16 bytes): node index, op, a, b. Ops on one node in one batch touch
// different words (SET_CHILD: .x, SET_BRICK: .y); MAKE_CONSTANT rewrites both words and so runs
// in a second batch after the others.
GV_CONST GV_OP_WORDS = 4u;
GV_CONST GV_OP_SET_CHILD = 0u;          // child bits = a, flags kept (a = 0 unlinks a subtree)
GV_CONST GV_OP_SET_BRICK = 1u;          // data word = a (slot, or 0 to unlink a brick)
GV_CONST GV_OP_SET_NODE = 2u;           // child word = a, data word = b (fresh node from the oracle)
GV_CONST GV_OP_MAKE_CONSTANT = 3u;      // brick was uniform: flags = CONSTANT|TERMINAL, child
                                        // bits kept, data word = a

// ---- renderer frame flags (GvFrame.gv_flags, gv/frame.glsl) -------------------------------
GV_CONST GV_FRAME_FLAG_INPUT_DEPTH = 1u; // end rays at the input depth texture (GL interop)
GV_CONST GV_FRAME_FLAG_NO_FEEDBACK = 2u; // render only: no requests, no usage stamps
GV_CONST GV_FRAME_FLAG_INPUT_NEAR_DEPTH = 4u; // start rays at the input near-depth texture
GV_CONST GV_FRAME_FLAG_CLOSED = 8u;     // no frame open (after endFrame or renderFrame, before the first beginFrame): no feedback, and each ray made counts itself
GV_CONST GV_FRAME_FLAG_NO_ASK_AHEAD = 16u; // rays ask for the first missing region they meet only (RenderOptions::askAhead off)
GV_CONST GV_FRAME_FLAG_BEAM = 32u;      // the compute renderer's rays start at their tile's beam start (GV_IMAGE_BEAM)
GV_CONST GV_FRAME_FLAG_TRACK_TILES = 64u; // render.comp writes the frame into GV_IMAGE_TILE_ROUNDS where a ray met missing data
GV_CONST GV_FRAME_FLAG_REDO_TILES = 128u; // render.comp and beam.comp draw only tiles whose rays met missing data in the last round
GV_CONST GV_FRAME_FLAG_RAY_ORIGINS = 256u; // GV_RAY_MAP_TEXTURE: ray origins from GV_TEXTURE_RAY_ORIGINS (else the eye)
GV_CONST GV_MAX_CLIP_PLANES = 6u;       // GvFrame.gv_clip_planes (RenderOptions::clipPlanes)

// ---- bindings -------------------------------------------------------------------------------
GV_CONST GV_BINDING_NODES = 0u;
GV_CONST GV_BINDING_USAGE = 1u;
GV_CONST GV_BINDING_REQUESTS = 2u;
GV_CONST GV_BINDING_REQUEST_STAMPS = 3u;
GV_CONST GV_BINDING_BRICKS = 4u;
GV_CONST GV_BINDING_JOBS = 5u;          // producer job list / node ops
GV_CONST GV_BINDING_STAGING = 6u;       // CPU producers' staging ring (mapped)
GV_CONST GV_BINDING_RESULTS = 7u;       // GPU producer results: bricks' (produce_brick.comp), nodes' child words (produce_nodes.comp)
GV_CONST GV_BINDING_RENDER_STATS = 8u;  // renderer counters (GV_RENDER_STATS builds): rays, samples, descents, node visits
GV_CONST GV_BINDING_ORACLE_COUNTS = 9u; // GPU node oracle answers so far: [0] empty, [1] constant, [2] data
GV_CONST GV_BINDING_VALIDATION = 10u;  // VolumeDesc::validateProducers: checked answers (GV_VALIDATION_*)
GV_CONST GV_BINDING_BOUNDS = 11u;      // VolumeDesc::checkBounds: out-of-range indices (GV_BOUNDS_*)
GV_CONST GV_BINDING_OCCUPANCY = 13u;   // GV_BRICK_OCCUPANCY: per brick slot, GV_OCCUPANCY_WORDS words of sub-block bits (occupancy.comp)
GV_CONST GV_BINDING_SPECTRAL = 14u;    // GV_SPECTRAL_BANDS: the frame's spectral parameters (gv/spectral.glsl, GvSpectral)
GV_CONST GV_BINDING_MESH = 15u;       // gv::MeshProducer: the meshes, their instance table and oracle counters (gv/mesh/mesh_layout.glsl)
GV_CONST GV_BINDING_QUERY_INPUT = 16u;   // gv::Volume::query (gv/query.comp): the batch's vec4 inputs
GV_CONST GV_BINDING_QUERY_ANSWERS = 17u; // its vec4 answers
GV_CONST GV_BINDING_QUERY_LEVELS = 18u;  // optional: a uint per query, level read | GV_QUERY_EXACT_BIT
GV_CONST GV_BINDING_QUERY_COUNTS = 19u;  // [0] exact answers, [1] coarser ones (added to)
GV_CONST GV_OCCUPANCY_WORDS = 2u;       // 64 bits: 4 x 4 x 4 sub-blocks of a brick, bit x + 4 y + 16 z
GV_CONST GV_OCCUPANCY_CELLS = 4u;       // sub-blocks per brick axis (GV_BRICK_SIZE a multiple of it)
GV_CONST GV_BINDING_FRAME_UBO = 0u;     // uniform block binding of GvFrame
GV_CONST GV_IMAGE_COLOR = 0u;           // image units of the compute renderer
GV_CONST GV_IMAGE_DEPTH = 1u;
GV_CONST GV_IMAGE_BEAM = 2u;            // R32F, one texel per GV_BEAM_TILE^2 pixels: where the tile's rays may start (beam.comp)
GV_CONST GV_IMAGE_TILE_ROUNDS = 3u;     // R32UI, one texel per GV_BEAM_TILE^2 pixels: the last frame a ray there met missing data
GV_CONST GV_IMAGE_BANDS = 4u;           // GV_SPECTRAL_BANDS: RGBA32F 2D array, the bands' radiance then transmittance, 4 per layer
GV_CONST GV_BEAM_TILE = 4u;             // pixels per side of a beam pre-pass tile
GV_CONST GV_BEAM_MAX_STEPS = 64u;       // bound on a beam's steps (the tile's rays start at the last empty one found)
GV_CONST GV_TEXTURE_INPUT_DEPTH = 0u;   // texture unit of the optional input depth
GV_CONST GV_TEXTURE_ATLAS = 1u;         // atlas storage: channel c's 3D texture on unit 1 + c
GV_CONST GV_IMAGE_ATLAS = 0u;           // atlas storage: producers write channel c on image unit c
GV_CONST GV_TEXTURE_TRANSFER = 5u;      // transfer-function LUT (GV_TRANSFER_FUNCTION): after the atlas units
GV_CONST GV_TEXTURE_INPUT_NEAR_DEPTH = 6u; // texture unit of the optional near (start) depth
GV_CONST GV_TEXTURE_RAY_MAP = 7u;       // GV_RAY_MAP_TEXTURE: RGBA32F eye-space ray directions (xyz) and cone angles (w)
GV_CONST GV_TEXTURE_UPSAMPLE_COLOR = 9u;  // adaptive resolution (gv/upsample.comp): the reduced frame's colour
GV_CONST GV_TEXTURE_UPSAMPLE_DEPTH = 10u; // and its depth
GV_CONST GV_TEXTURE_RAY_ORIGINS = 8u;   // GV_RAY_MAP_TEXTURE: optional RGBA32F eye-space ray origins (xyz)

// ---- queries (gv::QueryKind, gv/query.comp) ------------------------------------------------
GV_CONST GV_QUERY_VALUE = 0u;       // in: (p, level)           out: the channel's value
GV_CONST GV_QUERY_REGION = 1u;      // in: (centre, size)       out: the channel's average
GV_CONST GV_QUERY_OCCUPANCY = 2u;   // in: (p, level)           out: (normal, occupancy)
GV_CONST GV_QUERY_FIRST_HIT = 3u;   // in: (a, level), (b, threshold)   out: (hit point, distance or -1)
GV_CONST GV_QUERY_EXACT_BIT = 0x80000000u;  // levels word: read at the level asked for

// ---- spectral display (gv::SpectralOptions::Display, gv/spectral_display.comp) -----------------
GV_CONST GV_SPECTRAL_DISPLAY_CIE = 0u;   // CIE 1931 colour matching into sRGB
GV_CONST GV_SPECTRAL_DISPLAY_GROUPS = 1u; // each RGB channel the mean of its group of bands (K bands as RGB)
GV_CONST GV_SPECTRAL_DISPLAY_LOG_DEPTH = 2u; // log10 of the optical depth, -2..2 as black..white

// ---- lens maps (GV_RAY_MAP: gv::LensMap::Kind, gv_lens_ray in gv/camera.glsl) ---------------
GV_CONST GV_RAY_MAP_FISHEYE = 1u;       // equidistant fisheye: angle from the axis grows with the radius
GV_CONST GV_RAY_MAP_PANORAMA = 2u;      // equirectangular 360 x 180 degrees
GV_CONST GV_RAY_MAP_MAGNIFIER = 3u;     // the camera's projection, magnified over a disc of the image
GV_CONST GV_RAY_MAP_TEXTURE = 4u;       // the user's ray map (GV_TEXTURE_RAY_MAP)
// ---- GigaSpace: node and brick types of your own (gv::Space, glsl/gv/space/) ------------------
// The node words above, with one difference in the data word of a node that has a brick: its
// top bits say which of the space's brick types the brick is (SpaceDesc::brickTypes), so one
// cache holds several types and the renderer dispatches on it.
GV_CONST GV_SPACE_SLOT_MASK = 0x1FFFFFFFu;    // data word: brick slot (0 while not loaded)
GV_CONST GV_SPACE_TYPE_SHIFT = 29u;          // data word: brick type << 29
GV_CONST GV_SPACE_MAX_BRICK_TYPES = 8u;
// A GPU producer's node answer (GV_ANSWER_EMPTY / GV_ANSWER_DATA, GV_ANSWER_TERMINAL_FLAG) may
// add this flag: an interior node without a brick of its own (spheres and triangles live in
// the leaves only), which rays descend through whatever their cone.
GV_CONST GV_SPACE_ANSWER_NO_BRICK = 8u;
GV_CONST GV_SPACE_ANSWER_TYPE_SHIFT = 8u;    // answer bits 8..10: the brick type of a DATA node
GV_CONST GV_SPACE_IMAGE_COLOR = 0u;          // image units of the space renderer: RGBA8 colour,
GV_CONST GV_SPACE_IMAGE_HIT = 1u;            // RGBA32F (hit t, hit id bits, level, 0)
GV_CONST GV_SPACE_FEEDBACK_VISITS_WORD = 6u; // request header word 6 of a space: node visits of the pass's rays (sum)
GV_CONST GV_SPACE_CHAIN_LEVELS = 44u;        // the anchor's chain in the frame block: levels 0..40, a multiple of 4
GV_CONST GV_SPACE_CHAIN_NODE_MASK = 0x1FFFFFFFu; // a chain entry: the node,
GV_CONST GV_SPACE_CHAIN_FAR_SHIFT = 29u;     // and 3 bits: the box's far face on x, y, z is the cube's
// Node types with boxes of their own (SpaceNodeType::Bvh): two vec4 per node, (min xyz, 0) and
// (max xyz, 0), in space coordinates, written by the producer with the node's words.
GV_CONST GV_BINDING_SPACE_BOXES = 12u;
GV_CONST GV_SPACE_BOX_VEC4S = 2u;
GV_CONST GV_SPACE_BOX_EMPTY = 1u;            // the first vec4's w, as a float: no ray enters the box (an empty child)

// ---- render-time shading (gv/config.glsl GV_NORMALS) ------------------------------------------
GV_CONST GV_NORMALS_NONE = 0u;          // unlit: the stored colour as is
GV_CONST GV_NORMALS_STORED = 1u;        // channel 1 holds the normal (RGBA8, n * 0.5 + 0.5)
GV_CONST GV_NORMALS_GRADIENT = 2u;      // central differences of channel 0's scalar in the renderer

#undef GV_CONST
#endif // GV_LAYOUT_GLSL
