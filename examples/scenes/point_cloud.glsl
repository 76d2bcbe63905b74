// Visibility-driven culling and sorting of a large point set (examples/21-vbo-culling; seed
// §8.3.2, "GigaVoxels as a dynamic VBO culler and sorter"). The points are stored in chunks (cells
// of a grid, each a contiguous range of the vertex buffer). After the cone pass has drawn the
// voxel scene, its depth (where each pixel's ray became opaque) says what the voxels hide:
//   PC_HIZ    a max-depth pyramid of that depth, one level per dispatch
//   PC_CULL   per chunk: in the frustum, and not behind the pyramid's depth over its screen rect
//             (conservative: a chunk that touches the near plane is kept); the kept ones are
//             packed into (key, chunk) pairs, the key their distance from the eye reversed so that
//             an ascending sort puts the farthest first
//   PC_SORT   one bitonic merge step over the pairs (the kept ones, padded to a power of two)
//   PC_EMIT   the indirect draw list in that order, one command per kept chunk
//   (else)    the points themselves: vertex (GLS_VERTEX_STAGE) and fragment stages
#if defined(PC_HIZ)
layout(local_size_x = 8, local_size_y = 8) in;
layout(r32f, binding = 0) uniform readonly image2D u_finer;
layout(r32f, binding = 1) uniform writeonly image2D u_coarser;
void main() {
    ivec2 c = ivec2(gl_GlobalInvocationID.xy), size = imageSize(u_coarser), finer = imageSize(u_finer);
    if (any(greaterThanEqual(c, size))) return;
    // 2 x 2 texels, and the third row / column where the finer level's size is odd.
    float d = 0.0;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) {
            ivec2 f = 2 * c + ivec2(x, y);
            if ((x < 2 || finer.x > 2 * size.x) && (y < 2 || finer.y > 2 * size.y) && all(lessThan(f, finer)))
                d = max(d, imageLoad(u_finer, f).r);
        }
    imageStore(u_coarser, c, vec4(d));
}

#elif defined(PC_CULL) || defined(PC_EMIT)
struct Chunk {
    vec4 boxMin;  // xyz, w: first point (uint bits)
    vec4 boxMax;  // xyz, w: point count (uint bits)
};
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Chunks { Chunk chunks[]; };
layout(std430, binding = 1) buffer Pairs { uvec2 pairs[]; };  // (key, chunk)
uniform uint u_chunk_count;      // PC_CULL: chunks; PC_EMIT: kept chunks
#ifdef PC_CULL
layout(std430, binding = 2) buffer Counts { uint counts[]; };  // [0] chunks kept, [1] their points
uniform mat4 u_clip_from_world;
uniform vec3 u_eye;
uniform sampler2D u_hiz;        // max window depth, mip levels
uniform vec2 u_viewport;        // pixels
uniform int u_hiz_levels;
uniform int u_occlusion;        // 0: frustum only

bool hidden(vec3 lo, vec3 hi) {
    vec2 rectMin = vec2(1e30), rectMax = vec2(-1e30);
    float nearest = 1.0;
    for (int i = 0; i < 8; ++i) {
        vec3 corner = vec3((i & 1) != 0 ? hi.x : lo.x, (i & 2) != 0 ? hi.y : lo.y, (i & 4) != 0 ? hi.z : lo.z);
        vec4 clip = u_clip_from_world * vec4(corner, 1.0);
        if (clip.w <= 1e-6) return false;  // reaches behind the eye: kept
        vec3 ndc = clip.xyz / clip.w;
        rectMin = min(rectMin, ndc.xy);
        rectMax = max(rectMax, ndc.xy);
        nearest = min(nearest, ndc.z * 0.5 + 0.5);
    }
    if (any(greaterThan(rectMin, vec2(1.0))) || any(lessThan(rectMax, vec2(-1.0))) || nearest > 1.0) return true;  // outside the frustum
    if (u_occlusion == 0) return false;
    vec2 p0 = clamp((rectMin * 0.5 + 0.5) * u_viewport, vec2(0.0), u_viewport - 1.0);
    vec2 p1 = clamp((rectMax * 0.5 + 0.5) * u_viewport, vec2(0.0), u_viewport - 1.0);
    // The level where the rect spans at most two texels a side: four fetches cover it.
    float span = max(p1.x - p0.x, p1.y - p0.y);
    int level = clamp(int(ceil(log2(max(span, 1.0)))), 0, u_hiz_levels - 1);
    ivec2 size = textureSize(u_hiz, level);
    ivec2 t0 = min(ivec2(p0) >> level, size - 1), t1 = min(ivec2(p1) >> level, size - 1);
    float farthest = 0.0;
    for (int y = t0.y; y <= t1.y; ++y)
        for (int x = t0.x; x <= t1.x; ++x) farthest = max(farthest, texelFetch(u_hiz, ivec2(x, y), level).r);
    return nearest > farthest;  // all of the box behind what the voxels hide there
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_chunk_count) return;
    Chunk c = chunks[i];
    if (hidden(c.boxMin.xyz, c.boxMax.xyz)) return;
    // Kept chunks are packed at the front (the CPU clears the rest to the largest key), so that
    // the sort covers them alone. ~bits of a positive float: the farther, the smaller the key
    // (back to front ascending).
    float distance = length(0.5 * (c.boxMin.xyz + c.boxMax.xyz) - u_eye);
    uint slot = atomicAdd(counts[0], 1u);
    pairs[slot] = uvec2(~floatBitsToUint(distance), i);
    atomicAdd(counts[1], floatBitsToUint(c.boxMax.w));
}
#else
struct DrawArraysCommand { uint count, instanceCount, first, baseInstance; };
layout(std430, binding = 2) writeonly buffer Commands { DrawArraysCommand commands[]; };
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_chunk_count) return;
    Chunk c = chunks[pairs[i].y];
    commands[i] = DrawArraysCommand(floatBitsToUint(c.boxMax.w), 1u, floatBitsToUint(c.boxMin.w), 0u);
}
#endif

#elif defined(PC_SORT)
layout(local_size_x = 64) in;
layout(std430, binding = 1) buffer Pairs { uvec2 pairs[]; };
uniform uint u_k, u_j;  // the bitonic network's block and distance
uniform uint u_size;    // the power of two sorted
void main() {
    uint i = gl_GlobalInvocationID.x, l = i ^ u_j;
    if (i >= u_size || l <= i) return;
    uvec2 a = pairs[i], b = pairs[l];
    bool ascending = (i & u_k) == 0u;
    // Ties by chunk index, so that the order (and the image) is the same every run.
    bool greater = a.x > b.x || (a.x == b.x && a.y > b.y);
    if (greater == ascending) {
        pairs[i] = b;
        pairs[l] = a;
    }
}

#elif defined(GLS_VERTEX_STAGE)
layout(location = 0) in vec3 a_position;   // world space
layout(location = 1) in vec4 a_colour;     // straight RGBA8
uniform mat4 u_clip_from_world;
uniform float u_point_size;
out vec4 v_colour;
void main() {
    gl_Position = u_clip_from_world * vec4(a_position, 1.0);
    gl_PointSize = u_point_size;
    v_colour = a_colour;
}

#else
in vec4 v_colour;
layout(location = 0) out vec4 o_colour;
void main() { o_colour = vec4(v_colour.rgb * v_colour.a, v_colour.a); }  // premultiplied "over", back to front
#endif
