// The compute renderer's beam pre-pass (RenderOptions::beamPrepass): for each tile of
// GV_BEAM_TILE x GV_BEAM_TILE pixels, how far every ray of the tile may start, past the empty
// space in front of it, so that the rays do not each descend the tree through it.
//
// The tile's rays, at the same parameter t, lie in a ball around the tile's centre ray: radius
// R(t) = a + b t, a the largest distance of a corner ray's origin from the centre's, b that of
// its direction (triangle inequality; every ray of the tile lies between its corner pixels').
// The pass marches that growing ball. At each step it descends the tree at the 8 corners of the
// ball's bounding box, to level `bound`: the finest level whose nodes are at least as wide as
// the box. The box then overlaps at most two nodes of that level per axis, each of them holding
// one of the corners, so the box is empty when the 8 descents end in empty constant nodes (at
// `bound` or above). It stays empty until the first corner leaves its node, or the box outgrows
// the level: the next step starts there. Past a step that is not empty, or past the cube, the
// tile's start is the last parameter found empty.
//
// The image does not change: `bound` is also at most the level every ray of the tile descends
// to (the cone's level of detail, floor of the smallest over the tile), so a ray started at the
// tile's start finds there the same empty constant node that its march would have reached, and
// leaves it as it would have: from then on it is the same march. Only the descents through the
// empty space in front are saved. The descents stamp the tiles they end in, as the rays' would
// have (empty nodes in front stay cached), and ask for nothing: what is missing is asked for by
// the rays, which start before it.
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_RENDER
#include "gv/camera.glsl"
#ifdef GV_RENDER_HOOK
#include "gv_render_hook.glsl"  // the hook's functions, declared by the march (not called here)
#endif

layout(local_size_x = 8, local_size_y = 8) in;
layout(r32f, binding = GV_IMAGE_BEAM) uniform writeonly image2D gv_out_beam;
layout(r32ui, binding = GV_IMAGE_TILE_ROUNDS) uniform readonly uimage2D gv_tile_rounds;  // render.comp's

// Origin and unit direction of the ray through a pixel centre, as gv_pixel_ray makes it.
void gv_beam_line_(vec2 pixel, out vec3 origin, out vec3 dir, out vec2 cone) {
    vec2 ndc = pixel * gv_viewport.zw * 2.0 - 1.0;
    vec2 ndcNext = ndc + vec2(2.0 * gv_viewport.z, 0.0);
    vec3 near0 = gv_unproject_(ndc, -1.0), far0 = gv_unproject_(ndc, 1.0);
    vec3 near1 = gv_unproject_(ndcNext, -1.0), far1 = gv_unproject_(ndcNext, 1.0);
    float length0 = length(far0 - near0);
    origin = near0;
    dir = (far0 - near0) / length0;
    float coneNear = distance(near0, near1);
    cone = vec2(coneNear, (distance(far0, far1) - coneNear) / length0);
}

// Parameter where a point moving as o + d t (d without zero components) leaves the box.
float gv_beam_exit_(vec3 o, vec3 d, vec3 boxMin, float boxSize) {
    return gv_box_exit(o, 1.0 / d, boxMin, boxSize);
}

// Largest t with c0 + c1 t <= limit (c1 >= 0): where a growing width reaches a limit.
float gv_beam_until_(float c0, float c1, float limit) {
    return c1 > 0.0 ? (limit - c0) / c1 : (c0 <= limit ? 3.0e38 : -1.0);
}

void main() {
    ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
    ivec2 tiles = (ivec2(gv_viewport.xy) + int(GV_BEAM_TILE) - 1) / int(GV_BEAM_TILE);
    if (any(greaterThanEqual(tile, tiles))) return;
    // A partial round draws only the tiles whose rays met missing data in the last round.
    if ((gv_flags & GV_FRAME_FLAG_REDO_TILES) != 0u && imageLoad(gv_tile_rounds, tile).r != gv_frame - 1u) return;
    // The tile's first and last pixel centres (the last tile of a row or column may be partial).
    vec2 first = vec2(tile * int(GV_BEAM_TILE)) + 0.5;
    vec2 last = min(first + float(GV_BEAM_TILE - 1u), gv_viewport.xy - 0.5);
    vec3 origin, dir;
    vec2 cone;
    gv_beam_line_(0.5 * (first + last), origin, dir, cone);
    float a = 0.0, b = 0.0;        // R(t) = a + b t
    vec2 widestCone = cone;        // the tile's widest pixel cone: (diameter at 0, growth)
    for (uint i = 0u; i < 4u; ++i) {
        vec2 corner = vec2((i & 1u) != 0u ? last.x : first.x, (i & 2u) != 0u ? last.y : first.y);
        vec3 o, d;
        vec2 c;
        gv_beam_line_(corner, o, d, c);
        a = max(a, distance(o, origin));
        b = max(b, distance(d, dir));
        widestCone = max(widestCone, c);
    }
    // Rounding of the rays' own arithmetic (gv_ray normalises again).
    a = a * 1.001 + 1e-6;
    b = b * 1.001 + 1e-6;
    widestCone *= 1.001;
    // The tile's rays descend to ceil(lod) >= floor(lodMin) >= bound, lodMin that of the widest
    // cone: lod >= bound while diameter <= N^(bias - bound) / B (gv_lod_for_diameter_).
    const float logN = log2(float(GV_BRANCHING));

    float t = 0.0;
    float start = 0.0;             // the tile's rays may start here (0: where they would)
    // Each corner moves on a line of its own, o + d t: what a descent found for it holds until
    // the corner leaves that node (cornerUntil), for every step whose level is not coarser than
    // the node's (cornerLevel). Only corners that left their node descend again. 3e38: outside
    // the cube for good (which still proves the box empty only while it is no wider than the
    // step's level: the covering argument above).
    float cornerUntil[8];
    uint cornerLevel[8];
    for (uint k = 0u; k < 8u; ++k) {
        cornerUntil[k] = -1.0;
        cornerLevel[k] = 0u;
    }
    for (uint step = 0u; step < GV_BEAM_MAX_STEPS; ++step) {
        float radius = a + b * t;
        float diameter = max((widestCone.x + widestCone.y * t) * gv_aperture_scale, 1e-7);
        float lodMin = log2(1.0 / (float(GV_BRICK_SIZE) * diameter)) / logN + gv_lod_bias;
        float widthLevel = floor(-log2(2.0 * radius) / logN);
        float boundF = min(min(widthLevel, floor(lodMin)), float(gv_max_depth));
        if (boundF < 0.0) break;   // the box is wider than the tree, or the rays want its root
        uint bound = uint(boundF);
        float side = exp2(-boundF * logN);
        // This step holds until the box outgrows the level or the cones' level falls below it.
        float until = min(gv_beam_until_(2.0 * a, 2.0 * b, side),
                          gv_beam_until_(widestCone.x * gv_aperture_scale, widestCone.y * gv_aperture_scale,
                                         exp2((gv_lod_bias - boundF) * logN) / float(GV_BRICK_SIZE)));
        bool empty = true;
        for (uint k = 0u; k < 8u; ++k) {
            if (cornerUntil[k] <= t || cornerLevel[k] > bound) {
                vec3 s = vec3((k & 1u) != 0u ? 1.0 : -1.0, (k & 2u) != 0u ? 1.0 : -1.0, (k & 4u) != 0u ? 1.0 : -1.0);
                vec3 o = origin + s * a;
                vec3 d = dir + s * b;
                d = mix(d, vec3(1e-8), lessThan(abs(d), vec3(1e-8)));
                vec3 q = o + d * t;
                cornerLevel[k] = 0u;
                if (any(lessThan(q, vec3(0.0))) || any(greaterThanEqual(q, vec3(1.0)))) {
                    // Outside the tree nothing is: empty until the corner enters the cube.
                    vec2 span = gv_unit_cube_span(o, 1.0 / d);
                    cornerUntil[k] = 3.0e38;
                    if (span.x < span.y && span.y > t) {
                        if (span.x <= t) { empty = false; break; }  // on the face: decided next to it
                        cornerUntil[k] = span.x;
                    }
                } else {
                    GvDescent n = gv_descend(q, bound, t, false);
                    if ((n.words.x & GV_NODE_CONSTANT_BIT) == 0u || gv_constant_value(n.words.y).a > 0.0) {
                        empty = false;
                        break;
                    }
                    cornerUntil[k] = gv_beam_exit_(o, d, n.boxMin, n.boxSize);
                    cornerLevel[k] = n.level;
                }
            }
            until = min(until, cornerUntil[k]);
        }
        // Corners outside the cube for good prove nothing past the step's caps: a box grown wider
        // than the cube can hold it between its corners. The caps end such steps; once the box is
        // wider than the tree the loop ends (boundF < 0), with everything before found empty.
        if (!empty || until <= t) break;
        // Empty over [t, until): start just short of `until`, well inside the nodes found.
        start = t + 0.99 * (until - t);
        // Past the exit face by the renderer's nudge, the farthest corner's: else a corner on the
        // face rounds back into the node it left.
        t = until + gv_exit_nudge_(abs(origin + until * dir) + vec3(radius + b * (until - t)), until, side);
    }
    imageStore(gv_out_beam, tile, vec4(start));
    GV_BOUNDS_FLUSH_
}
