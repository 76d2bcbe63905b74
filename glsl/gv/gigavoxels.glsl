// GigaVoxels-GL: the one include for your own shaders (compute or fragment), in the manner of
// PNanoVDB.h. docs/glsl-api.md has a minimal fragment shader to copy.
//
// ---- Configuration (define before this include; defaults in gv/config.glsl) -----------------
//   Tree shape and pools   GV_BRANCHING, GV_BRICK_SIZE, GV_BRICK_BORDER, GV_CHANNEL_COUNT,
//                          GV_CHANNELc_FORMAT/OFFSET/WORDS, GV_TILE_COUNT, GV_BRICK_ATLAS,
//                          GV_ATLAS_BRICKS_X/Y/Z: take them with the shading and their hash
//                          GV_DEFINES_HASH from gv::Volume::glslDefines() (ShaderAssembler
//                          defines) so they match the Volume; gv/pools.glsl refuses others.
//   Feedback               GV_NO_FEEDBACK: read-only traversal (no usage stamps, no requests).
//                          Without it, your draws feed the cache between Volume::beginFrame
//                          and Volume::endFrame.
//   Shading                GV_NORMALS, GV_GRADIENT_SIGN, GV_TRANSFER_FUNCTION.
//   Bindings               GV_USER_POOLS to declare the pools yourself; otherwise the binding
//                          points are GV_BINDING_* / GV_TEXTURE_* of gv/layout.glsl (set by
//                          gv::Volume::bindPools()).
//
// ---- Hooks (define the macro, then the function anywhere in your shader) -------------------
//   GV_CUSTOM_SHADE     vec4 gv_shade(GvSample s)          sample colour + opacity per voxel
//                                                           (gv_shade_default(s) is available)
//   GV_CUSTOM_APERTURE  float gv_cone_diameter(GvRay r, float t)   cone footprint (depth of
//                                                           field, soft shadows); after the include
//   GV_CUSTOM_STOP      bool gv_stop(GvMarchResult r)      stop criterion (default: opacity
//                                                           >= gv_opacity_threshold)
//   GV_CUSTOM_BRICK_MARCH  void gv_march_brick(inout GvMarchResult r, GvRay ray, inout float t,
//                          GvBrickSegment b, inout vec3 lastNormal)   brick types of your own
//                          (default: gv_march_voxel_brick, the voxel brick type)
//
// ---- Entry points ---------------------------------------------------------------------------
//   Rays      GvRay gv_pixel_ray(vec2 fragCoord)                     frame block camera
//             GvRay gv_pixel_ray_with(vec2 fragCoord, mat4 treeFromNdc, vec2 invViewport)
//             GvRay gv_ray(vec3 origin, vec3 dir, float coneNear, float coneSlope)   tree space
//             void  gv_clip_ray_to_depth(inout GvRay, vec2 fragCoord, float windowDepth)
//             void  gv_start_ray_at_depth(inout GvRay, vec2 fragCoord, float windowDepth)
//             (and *_with(..., mat4 treeFromNdc, vec2 invViewport) for your own matrices)
//             void  gv_clip_ray_to_box(inout GvRay, vec3 boxMin, vec3 boxMax)      tree space
//   Tracing   GvMarchResult gv_cone_trace(GvRay ray)   premultiplied colour, hitT, statistics
//             float gv_window_depth(GvRay, float t) / gv_window_depth_with(..., clipFromTree)
//   Sampling  vec4 gv_sample_lod(vec3 p, float lod, bool ask)       premultiplied colour +
//             vec4 gv_sample_region(vec3 centre, float size, bool ask)   opacity per voxel
//   Queries   GvQueryAnswer gv_query_value(vec3 p, float level, uint channel, bool ask)
//             GvQueryAnswer gv_query_region(vec3 centre, float size, uint channel, bool ask)
//             GvQueryAnswer gv_query_occupancy(vec3 p, float level, bool ask)   (normal, occupancy)
//             GvQueryAnswer gv_query_first_hit(vec3 a, vec3 b, float level, float threshold, bool ask)
//             (gv/query.glsl: value, level read, exact; batches: gv::Volume::query)
//   Shadows   float gv_shadow_cone(vec3 p, vec3 lightCentre, float lightRadius,
//                                  float startDiameter, bool ask)  visibility of a sphere light
#ifndef GV_GIGAVOXELS_GLSL
#define GV_GIGAVOXELS_GLSL

#include "gv/camera.glsl"
#include "gv/query.glsl"

// Public: cone-traces a ray through the volume (the library's renderer calls the same).
GvMarchResult gv_cone_trace(GvRay ray) { return gv_cone_march(ray); }

vec4 gv_sample_descent_(GvDescent d, vec3 p, float lod, uint target);

// Public: the volume's colour + opacity (premultiplied, opacity per voxel of level ceil(lod))
// at tree-space point p and a continuous level of detail (0 = the root's voxels), blended
// between the two levels around lod like the renderer does. Missing data gives the nearest
// loaded ancestor; with `ask` the missing level is requested (seen by the next endFrame).
#ifdef GV_CHECK_BOUNDS
vec4 gv_sample_lod_unflushed_(vec3 p, float lod, bool ask) {
#else
vec4 gv_sample_lod(vec3 p, float lod, bool ask) {
#endif
    if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) return vec4(0.0);
    uint target = uint(clamp(ceil(lod), 0.0, float(gv_max_depth)));
    return gv_sample_descent_(gv_descend(p, target, 0.0, ask), p, lod, target);
}

// Internal: gv_sample_lod's value at p from the descent d towards level `target` there.
vec4 gv_sample_descent_(GvDescent d, vec3 p, float lod, uint target) {
    if ((d.words.x & GV_NODE_CONSTANT_BIT) != 0u) return gv_constant_value(d.words.y);
    if (d.slot == 0u) return vec4(0.0);
    vec4 fine = gv_sample_brick(0u, d.slot, gv_brick_coord(p, d.slotMin, d.slotSize));
    bool exact = d.slotLevel == target;
    float fineWeight = exact && d.parentSlot != 0u ? clamp(lod - float(target) + 1.0, 0.0, 1.0) : 1.0;
    if (fineWeight >= 1.0) return fine;
    vec4 coarse = gv_sample_brick(0u, d.parentSlot, gv_brick_coord(p, d.parentMin, d.parentSize));
    // Opacity is per voxel of its own level: restate the coarse one per fine voxel.
    float perFine = 1.0 - pow(max(1.0 - coarse.a, 0.0), 1.0 / float(GV_BRANCHING));
    coarse = coarse.a > 1e-6 ? vec4(coarse.rgb * (perFine / coarse.a), perFine) : vec4(0.0);
    return mix(coarse, fine, fineWeight);
}
#ifdef GV_CHECK_BOUNDS
vec4 gv_sample_lod(vec3 p, float lod, bool ask) {
    vec4 r = gv_sample_lod_unflushed_(p, lod, ask);
    gv_bounds_flush();
    return r;
}
#endif

// Public: the volume pre-filtered over a cube of side `size` around `centre` (tree space): the
// level whose voxels are that large (collision and visibility queries, ambient occlusion).
vec4 gv_sample_region(vec3 centre, float size, bool ask) {
    float lod = log2(1.0 / (float(GV_BRICK_SIZE) * max(size, 1e-7))) / log2(float(GV_BRANCHING));
    return gv_sample_lod(centre, max(lod, 0.0), ask);
}

// Public: how much of a spherical light (tree-space centre and radius) point p sees, in [0, 1]
// (the seed's soft shadows). A cone from p that holds the light is marched through the volume's
// pre-filtered levels (the one whose voxels are half its width): its diameter grows from startDiameter at p by 2 * lightRadius per
// distance to the light, so its far, wide part reads coarse levels, already cached and few.
// lightRadius 0 gives a hard shadow (a thin cone of startDiameter, which should be about the
// voxel p is drawn at: its own voxel is stepped over). With `ask`, what the cone misses is
// requested like a primary ray's (seen by the next endFrame); until it arrives the nearest
// loaded ancestor stands in. Steps of the cone's width (or of a voxel of its level), each
// sample's opacity restated for the step's length, one descent per node crossed, empty nodes
// crossed at once; it stops once the light is 99 % hidden.
float gv_shadow_cone(vec3 p, vec3 lightCentre, float lightRadius, float startDiameter, bool ask) {
    vec3 toLight = lightCentre - p;
    float dist = max(length(toLight), 1e-7);
    float slope = 2.0 * max(lightRadius, 0.0) / dist;
    GvRay ray = gv_ray(p, toLight, startDiameter, slope);
    // One exit, no early return: inlined into a caller's loop, an early return made llvmpipe
    // (Mesa 22.3) leave the caller's loop after some iterations.
    float tEnd = min(ray.tMax, dist - lightRadius);  // inside the light: tEnd <= 0, fully visible
    float t = max(ray.tMin, startDiameter);
    float transmittance = 1.0;
    vec3 invDir = 1.0 / ray.dir;
    for (uint i = 0u; i < 1024u && t < tEnd && transmittance > 0.01; ++i) {
        float diameter = max(startDiameter + slope * t, 1e-7);
        // The level for half the cone's width, as for depth of field (gv_lens_diameter): a level's
        // trilinear sample spreads over about two of its voxels. For the whole width the cone
        // read a blurred, too transparent rim: against 64 thin cones 0.0077 / 0.013 / 0.028 /
        // 0.070 for light radii 0.05-0.4, against 0.0027 / 0.0061 / 0.0099 / 0.027 now
        // (tests/gl/test_shadows.cpp), its penumbra then wider than the true one, now narrower.
        float lod = max(gv_lod_for_diameter_(0.5 * diameter), 0.0);
        uint target = uint(min(ceil(lod), float(gv_max_depth)));
        vec3 p = ray.origin + t * ray.dir;
        GvDescent d = gv_descend(p, target, 0.0, ask);
        if ((d.words.x & GV_NODE_CONSTANT_BIT) == 0u && (d.slot == 0u || (d.words.x & GV_NODE_HAS_DATA_BIT) == 0u)) {
            // Nothing stored here (an empty node, empty at the level above too, or nothing loaded
            // on the path yet): every sample in the node's box would read 0, so the cone crosses
            // it in one step, as primary rays do. Stepping through empty space by half the cone's
            // width made a cone towards a light two units away cost about 17 primary rays on
            // llvmpipe (docs/performance.md, "Soft shadows").
            float tExit = max(gv_box_exit(ray.origin, invDir, d.boxMin, d.boxSize), t);
            t = tExit + gv_exit_nudge_(ray.origin + tExit * ray.dir, tExit, d.boxSize);
            continue;
        }
        // The node's brick serves every step inside its box while the cone wants the same level:
        // one descent per node crossed, not per step.
        // At least one step: a point that rounding put on the box's exit face (its exit at or
        // behind t) would otherwise descend to the same node again and again without moving.
        float tExit = min(max(gv_box_exit(ray.origin, invDir, d.boxMin, d.boxSize), t + 1e-7), tEnd);
        for (; i < 1024u && t < tExit && transmittance > 0.01; ++i) {
            float voxel = 1.0 / (float(GV_BRICK_SIZE) * pow(float(GV_BRANCHING), float(target)));
            // Steps of the cone's width: half of it measured the same visibility against 64 thin
            // cones (tests/gl/test_shadows.cpp) at 1.4x the cost.
            float dt = max(diameter, voxel);
            float alpha = gv_sample_descent_(d, ray.origin + t * ray.dir, lod, target).a;  // per voxel of `target`
            transmittance *= pow(max(1.0 - alpha, 0.0), min(dt, tEnd - t) / voxel);
            t += dt;
            diameter = max(startDiameter + slope * t, 1e-7);
            lod = max(gv_lod_for_diameter_(0.5 * diameter), 0.0);
            if (uint(min(ceil(lod), float(gv_max_depth))) != target) break;  // a coarser level: descend again
        }
    }
    GV_BOUNDS_FLUSH_  // the checks of its descents and samples (gv/bounds.glsl)
    return transmittance;
}

#endif // GV_GIGAVOXELS_GLSL
