// The library's compute renderer: a thin main() around gv_pixel_ray and gv_cone_march.
// Writes premultiplied RGBA and GL window-space depth (1 = nothing hit).
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_RENDER
#ifdef GV_SHADOWS
#define GV_SHADOW_RESOLVE_BY_CALLER 1  // the rays of a pixel quad share their deferred cone (below)
#endif
#include "gv/camera.glsl"
#ifdef GV_SHADOWS
#include "gv/gigavoxels.glsl"  // gv_shadow_cone, which gv_light_visibility calls
#endif
#ifdef GV_RENDER_HOOK
#include "gv_render_hook.glsl"  // gv::ShadingDesc::hookGlsl: gv_shade and its uniforms
#endif
#ifdef GV_SHADOW_DEFER_
#define GV_SHADOW_QUADS_ 1  // the library's shading defers the first cone of each ray (gv/cone_march.glsl)
#endif

// Pixels per workgroup: VolumeDesc::renderGroupWidth / renderGroupHeight.
#ifndef GV_RENDER_GROUP_X
#define GV_RENDER_GROUP_X 8
#define GV_RENDER_GROUP_Y 8
#endif
layout(local_size_x = GV_RENDER_GROUP_X, local_size_y = GV_RENDER_GROUP_Y) in;
layout(rgba8, binding = GV_IMAGE_COLOR) uniform writeonly image2D gv_out_color;
layout(r32f, binding = GV_IMAGE_DEPTH) uniform writeonly image2D gv_out_depth;
layout(binding = GV_TEXTURE_INPUT_DEPTH) uniform sampler2D gv_in_depth;
layout(binding = GV_TEXTURE_INPUT_NEAR_DEPTH) uniform sampler2D gv_in_near_depth;
layout(r32f, binding = GV_IMAGE_BEAM) uniform readonly image2D gv_in_beam;  // beam.comp's starts
// Per tile of GV_BEAM_TILE^2 pixels, the last frame where one of its rays met missing data
// (GV_FRAME_FLAG_TRACK_TILES writes it; GV_FRAME_FLAG_REDO_TILES draws only those of the last round).
layout(r32ui, binding = GV_IMAGE_TILE_ROUNDS) uniform coherent uimage2D gv_tile_rounds;
#ifdef GV_SPECTRAL_BANDS
layout(rgba32f, binding = GV_IMAGE_BANDS) uniform writeonly image2DArray gv_out_bands;
#endif
#ifdef GV_RENDER_STATS
layout(std430, binding = GV_BINDING_RENDER_STATS) buffer GvRenderStats { uint gv_render_stats[]; };
#endif

// Internal: the pixel's ray and its march; false for a pixel this pass does not draw (outside
// the viewport, or in a tile whose rays had all they wanted in the last round).
bool gv_trace_pixel_(ivec2 pixel, out GvRay ray, out GvMarchResult r, out bool inVolume) {
    r = gv_march_result_empty();
    if (any(greaterThanEqual(pixel, ivec2(gv_viewport.xy)))) return false;
#ifdef GV_CHECK_BOUNDS
    // The frame block's viewport must fit the target and the depth inputs.
    ivec2 size = imageSize(gv_out_color);
    bool inside = gv_in_bounds_(GV_BOUNDS_KIND_IMAGE_TEXEL, uint(pixel.x), uint(size.x)) &&
                  gv_in_bounds_(GV_BOUNDS_KIND_IMAGE_TEXEL, uint(pixel.y), uint(size.y));
    if (inside && (gv_flags & GV_FRAME_FLAG_INPUT_DEPTH) != 0u) {
        size = textureSize(gv_in_depth, 0);
        inside = gv_in_bounds_(GV_BOUNDS_KIND_IMAGE_TEXEL, uint(pixel.x), uint(size.x)) &&
                 gv_in_bounds_(GV_BOUNDS_KIND_IMAGE_TEXEL, uint(pixel.y), uint(size.y));
    }
    if (inside && (gv_flags & GV_FRAME_FLAG_INPUT_NEAR_DEPTH) != 0u) {
        size = textureSize(gv_in_near_depth, 0);
        inside = gv_in_bounds_(GV_BOUNDS_KIND_IMAGE_TEXEL, uint(pixel.x), uint(size.x)) &&
                 gv_in_bounds_(GV_BOUNDS_KIND_IMAGE_TEXEL, uint(pixel.y), uint(size.y));
    }
    if (!inside) {
        gv_bounds_flush();
        return false;
    }
#endif
    ivec2 tile = pixel / int(GV_BEAM_TILE);
    if ((gv_flags & GV_FRAME_FLAG_REDO_TILES) != 0u) {
        // The tile's rays had all they wanted in the last round: so they have now, and its
        // pixels stay. gv_frame: a ray of the tile that ran before this one wrote it already.
        uint last = imageLoad(gv_tile_rounds, tile).r;
        if (last != gv_frame - 1u && last != gv_frame) return false;
    }
    vec2 centre = vec2(pixel) + 0.5;
#ifdef GV_RAY_MAP
    ray = gv_lens_ray(centre);  // RenderOptions::lensMap (no depth inputs, no beam with it)
#else
    ray = gv_pixel_ray(centre);
#endif
    // An OpenGL depth buffer ends the ray: opaque geometry hides what lies behind it.
    if ((gv_flags & GV_FRAME_FLAG_INPUT_DEPTH) != 0u)
        gv_clip_ray_to_depth(ray, centre, texelFetch(gv_in_depth, pixel, 0).r);
    // A front layer starts it: depth peeling / clip pairs (several passes between layers).
    if ((gv_flags & GV_FRAME_FLAG_INPUT_NEAR_DEPTH) != 0u)
        gv_start_ray_at_depth(ray, centre, texelFetch(gv_in_near_depth, pixel, 0).r);

    // The beam pre-pass (RenderOptions::beamPrepass) found where the tile's rays may start: past
    // the empty nodes in front, which their march would have skipped one by one.
    inVolume = ray.tMin < ray.tMax;
    if ((gv_flags & GV_FRAME_FLAG_BEAM) != 0u)
        ray.tMin = max(ray.tMin, imageLoad(gv_in_beam, tile).r);

    if (ray.tMin < ray.tMax) r = gv_cone_march(ray);
    if ((gv_flags & GV_FRAME_FLAG_TRACK_TILES) != 0u && r.incomplete) imageStore(gv_tile_rounds, tile, uvec4(gv_frame));
    return true;
}

// Internal: the pixel's statistics and outputs.
void gv_write_pixel_(ivec2 pixel, GvRay ray, GvMarchResult r, bool inVolume) {
#ifdef GV_RENDER_STATS
    if (inVolume) {  // rays the beam sent past the volume count, with nothing marched
        atomicAdd(gv_render_stats[0], 1u);
        atomicAdd(gv_render_stats[1], r.steps);
        atomicAdd(gv_render_stats[2], r.visits);
        atomicAdd(gv_render_stats[3], r.nodeVisits);
    }
#endif
#ifdef GV_SPECTRAL_BANDS
    // The bands, four per layer: radiance in the first layers, transmittance in the next
    // (gv/spectral_display.comp turns them into the colour image after the pass).
    const uint layers = (GV_SPECTRAL_BANDS + 3u) / 4u;
    for (uint layer = 0u; layer < layers; ++layer) {
        vec4 radiance = vec4(0.0), transmittance = vec4(1.0);
        for (uint c = 0u; c < 4u && layer * 4u + c < GV_SPECTRAL_BANDS; ++c) {
            radiance[c] = r.radiance[layer * 4u + c];
            transmittance[c] = r.transmittance[layer * 4u + c];
        }
        imageStore(gv_out_bands, ivec3(pixel, int(layer)), radiance);
        imageStore(gv_out_bands, ivec3(pixel, int(layers + layer)), transmittance);
    }
#else
    imageStore(gv_out_color, pixel, r.color);
#endif
    imageStore(gv_out_depth, pixel, vec4(gv_window_depth(ray, r.hitT)));
    GV_BOUNDS_FLUSH_  // gv_pixel_ray's checks when the ray missed the volume (gv_cone_march flushes its own)
}

#ifdef GV_SHADOW_QUADS_
// The rays of a 2 x 2 pixel quad whose deferred shadow cones start within reach of one another
// share one cone: the one of the quad's first ray that has one (in the order of the quad's
// pixels), cast for all. Shadows are soft (a cone a voxel wide at its start), and neighbouring pixels' surface
// points are about a voxel apart, so the quad's rays see about the same light; a ray whose
// surface lies elsewhere (a silhouette) casts its own, after. On llvmpipe a shadowed frame's
// cones were most of its time (docs/performance.md, "Soft shadows").
shared vec4 gv_quad_origin_[GV_RENDER_GROUP_X * GV_RENDER_GROUP_Y];
shared vec4 gv_quad_cone_[GV_RENDER_GROUP_X * GV_RENDER_GROUP_Y];  // the leader's: xyz origin, w voxel
shared float gv_quad_visibility_[GV_RENDER_GROUP_X * GV_RENDER_GROUP_Y];

void gv_share_quad_shadow_(bool drawn, inout GvMarchResult r) {
    const uint quadsX = (uint(GV_RENDER_GROUP_X) + 1u) / 2u, quads = quadsX * ((uint(GV_RENDER_GROUP_Y) + 1u) / 2u);
    uvec2 local = gl_LocalInvocationID.xy;
    uint me = gl_LocalInvocationIndex, myQuad = (local.y / 2u) * quadsX + local.x / 2u;
    gv_quad_origin_[me] = drawn ? r.shadowOrigin : vec4(0.0);
    barrier();
    // The first invocations cast the quads' cones, one each: packed into whole SIMD groups, not
    // a quarter of the lanes of every group.
    if (me < quads) {
        uvec2 lead = 2u * uvec2(me % quadsX, me / quadsX);
        vec4 cone = vec4(0.0);
        for (uint i = 0u; i < 4u; ++i) {
            uvec2 m = lead + uvec2(i & 1u, i >> 1u);
            if (m.x < uint(GV_RENDER_GROUP_X) && m.y < uint(GV_RENDER_GROUP_Y) && cone.w == 0.0)
                cone = gv_quad_origin_[m.y * uint(GV_RENDER_GROUP_X) + m.x];
        }
        gv_quad_cone_[me] = cone;
        gv_quad_visibility_[me] = cone.w > 0.0 ? gv_deferred_visibility_(cone) : 1.0;
    }
    barrier();
    if (!drawn || r.shadowOrigin.w == 0.0) return;
    vec4 cone = gv_quad_cone_[myQuad];
    bool near = distance(cone.xyz, r.shadowOrigin.xyz) <= GV_SHADOW_REUSE_VOXELS * max(cone.w, r.shadowOrigin.w);
    gv_resolve_shadow(r, near ? gv_quad_visibility_[myQuad] : gv_deferred_visibility_(r.shadowOrigin));
}
#endif

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    GvRay ray;
    GvMarchResult r;
    bool inVolume;
    bool drawn = gv_trace_pixel_(pixel, ray, r, inVolume);
#ifdef GV_SHADOW_QUADS_
    gv_share_quad_shadow_(drawn, r);  // every invocation of the group: it has barriers
#endif
    if (drawn) gv_write_pixel_(pixel, ray, r, inVolume);
}
