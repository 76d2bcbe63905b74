// The library's compute renderer: a thin main() around gv_pixel_ray and gv_cone_march.
// Writes premultiplied RGBA and GL window-space depth (1 = nothing hit).
#define GV_BOUNDS_THIS_PASS GV_BOUNDS_PASS_RENDER
#include "gv/camera.glsl"
#ifdef GV_SHADOWS
#include "gv/gigavoxels.glsl"  // gv_shadow_cone, which gv_light_visibility calls
#endif
#ifdef GV_RENDER_HOOK
#include "gv_render_hook.glsl"  // gv::ShadingDesc::hookGlsl: gv_shade and its uniforms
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

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(gv_viewport.xy)))) return;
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
        return;
    }
#endif
    ivec2 tile = pixel / int(GV_BEAM_TILE);
    if ((gv_flags & GV_FRAME_FLAG_REDO_TILES) != 0u) {
        // The tile's rays had all they wanted in the last round: so they have now, and its
        // pixels stay. gv_frame: a ray of the tile that ran before this one wrote it already.
        uint last = imageLoad(gv_tile_rounds, tile).r;
        if (last != gv_frame - 1u && last != gv_frame) return;
    }
    vec2 centre = vec2(pixel) + 0.5;
#ifdef GV_RAY_MAP
    GvRay ray = gv_lens_ray(centre);  // RenderOptions::lensMap (no depth inputs, no beam with it)
#else
    GvRay ray = gv_pixel_ray(centre);
#endif
    // An OpenGL depth buffer ends the ray: opaque geometry hides what lies behind it.
    if ((gv_flags & GV_FRAME_FLAG_INPUT_DEPTH) != 0u)
        gv_clip_ray_to_depth(ray, centre, texelFetch(gv_in_depth, pixel, 0).r);
    // A front layer starts it: depth peeling / clip pairs (several passes between layers).
    if ((gv_flags & GV_FRAME_FLAG_INPUT_NEAR_DEPTH) != 0u)
        gv_start_ray_at_depth(ray, centre, texelFetch(gv_in_near_depth, pixel, 0).r);

    // The beam pre-pass (RenderOptions::beamPrepass) found where the tile's rays may start: past
    // the empty nodes in front, which their march would have skipped one by one.
    bool inVolume = ray.tMin < ray.tMax;
    if ((gv_flags & GV_FRAME_FLAG_BEAM) != 0u)
        ray.tMin = max(ray.tMin, imageLoad(gv_in_beam, tile).r);

    GvMarchResult r = gv_march_result_empty();
    if (ray.tMin < ray.tMax) r = gv_cone_march(ray);
    if ((gv_flags & GV_FRAME_FLAG_TRACK_TILES) != 0u && r.incomplete) imageStore(gv_tile_rounds, tile, uvec4(gv_frame));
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
