// Cone tracing through the tree: ray marching with 3D MIP-mapping, each sample read at the level
// of the cone's footprint (docs/architecture.md, "The renderer and the GLSL library").
//
// A ray carries a cone whose diameter at parameter t is ray.coneNear + ray.coneSlope * t
// (tree-space units; the pixel footprint by default). The level of detail is the level whose
// voxels are as large as the cone: lod = log_N(1 / (B * diameter)) + gv_lod_bias. Rays descend to
// ceil(lod) and blend that level with the one above by fract(lod), so the image changes
// continuously with distance. Samples are premultiplied colour + opacity per voxel length;
// compositing is front to back with opacity correction for the step length.
//
// Hooks (see gv/config.glsl): GV_CUSTOM_SHADE -> vec4 gv_shade(GvSample s) returns the
// straight (non-premultiplied) colour of a sample and its opacity per voxel of the sample's
// level; it may call gv_shade_default(s), the library's shading (transfer function, Lambert and
// Blinn-Phong specular), and define it before or after this file.
#ifndef GV_CONE_MARCH_GLSL
#define GV_CONE_MARCH_GLSL

#include "gv/brick.glsl"
#include "gv/traversal.glsl"

struct GvRay {
    vec3 origin;        // tree space
    vec3 dir;           // unit length, tree space
    float tMin, tMax;   // parameter range to march (already clipped to depth inputs)
    float coneNear;     // cone diameter at t = 0
    float coneSlope;    // growth of the diameter per unit t
};

struct GvSample {
    vec4 color;         // straight colour, opacity per voxel length of `level`
                        // (R16F/R32F channel 0: (value, 0, 0, 1), see GV_TRANSFER_FUNCTION)
    vec3 normal;        // unit shading normal (GV_NORMALS), 0 where there is none
    vec3 position;      // tree space
    vec3 viewDir;       // unit, tree space, towards the eye
    float t;            // ray parameter
    uint level;
    float voxelSize;    // tree-space voxel side of `level`
    uint slot;          // brick sampled (0 for constant regions), for hooks that read more
    vec3 brickCoord;    // brick coordinates of `position` in `slot` (gv_sample_brick)
};

struct GvMarchResult {
    vec4 color;         // premultiplied, front-to-back composited
    float hitT;         // parameter where opacity first reached 0.5, or -1
    uint steps;         // samples taken (for statistics / heat maps)
    uint visits;        // node descents (each walks root -> node, or parent -> node: GV_PARENT_RESTART)
    uint nodeVisits;    // nodes those descents passed through (each read once, the last one twice)
    bool incomplete;    // the ray met data missing at the level it wanted (asked for or not)
#ifdef GV_SPECTRAL_BANDS
    // gv/spectral.glsl: per band, what reached the eye and what of the light behind still
    // passes. color.a is then 1 - the largest transmittance (rays stop once every band is
    // opaque); color.rgb is not composited.
    float radiance[GV_SPECTRAL_BANDS];
    float transmittance[GV_SPECTRAL_BANDS];
#endif
#ifdef GV_SHADOWS
    // The ray's deferred shadow cone (GV_SHADOW_DEFER_: the library's shading, RGB): the lit
    // part its samples composited as if the light were seen (diffuse, and highlight, which stays
    // unless the light is hidden), and where the cone starts (xyz) and the voxel size there (w;
    // 0: no cone waits). gv_cone_march resolves it at its end (gv_resolve_shadow), unless the
    // caller defines GV_SHADOW_RESOLVE_BY_CALLER to cast or share the cone itself.
    vec3 shadowLit;
    vec3 shadowHighlight;
    vec4 shadowOrigin;
    vec4 shadowAnchor;  // the sample the cone's start is anchored to (w 1), or follows (w 0)
#endif
};

#ifdef GV_SPECTRAL_BANDS
#include "gv/spectral.glsl"
#endif

// Public: a march that has drawn nothing yet (what a ray that misses the volume returns).
GvMarchResult gv_march_result_empty() {
    GvMarchResult r;
    r.color = vec4(0.0);
    r.hitT = -1.0;
    r.steps = 0u;
    r.visits = 0u;
    r.nodeVisits = 0u;
    r.incomplete = false;
#ifdef GV_SPECTRAL_BANDS
    for (uint k = 0u; k < GV_SPECTRAL_BANDS; ++k) {
        r.radiance[k] = 0.0;
        r.transmittance[k] = 1.0;
    }
#endif
#ifdef GV_SHADOWS
    r.shadowLit = vec3(0.0);
    r.shadowHighlight = vec3(0.0);
    r.shadowOrigin = vec4(0.0);
    r.shadowAnchor = vec4(0.0);
#endif
    return r;
}

// Internal: how much wider the cone is read behind what the ray already holds
// (gv::RenderOptions::opacityLod, gv_shading.z; GV_OPACITY_LOD): by transmittance^-strength, so
// with strength 1 one level coarser (N = 2) each time the light left to the ray halves. What lies
// behind contributes in proportion to that light, so its detail matters that much less.
float gv_opacity_widening_(GvMarchResult r) {
#ifdef GV_OPACITY_LOD
    return pow(max(1.0 - r.color.a, 1e-3), -gv_shading.z);
#else
    return 1.0;
#endif
}

#ifdef GV_TRANSFER_FUNCTION
layout(binding = GV_TEXTURE_TRANSFER) uniform sampler2D gv_transfer_lut;

// Public: the scalar a transfer function reads from a sample: R16F/R32F channel 0's value,
// RGBA8 channel 0's opacity.
float gv_sample_scalar(GvSample s) {
    return GV_CHANNEL0_FORMAT == GV_FORMAT_RGBA8 ? s.color.a : s.color.r;
}

// Public: transfer function of a scalar: straight colour and opacity per voxel of a level whose
// voxels have side `voxelSize` (the LUT's opacity is given per gv_transfer.z tree units, so every
// level is equally opaque per unit length).
vec4 gv_apply_transfer(float value, float voxelSize) {
    float u = clamp((value - gv_transfer.x) * gv_transfer.y, 0.0, 1.0);
    vec4 lut = textureLod(gv_transfer_lut, vec2(u, 0.5), 0.0);
    float alpha = 1.0 - pow(max(1.0 - lut.a, 0.0), voxelSize / gv_transfer.z);
    return vec4(lut.rgb, alpha);
}
#endif

// Public: the library's shading: transfer function (GV_TRANSFER_FUNCTION), then Lambert from
// gv_light_dir (w = ambient) plus Blinn-Phong specular (gv_shading.x strength, .y exponent)
// when the tree has normals (GV_NORMALS). Lit in world space: the tree-space normal goes
// through gv_normal_from_tree (the inverse transpose of the model), the light and view
// directions through gv_world_from_tree, so a model that stretches an axis (anisotropic
// voxels) is lit like the object it shows. For rotations and uniform scales this is the
// tree-space dot product.
// Public: gv_shade_default with the matrices given: `normalFromTree` turns the sample's normal,
// `worldFromTree` the light (gv_light_dir) and view directions, into the space lit. Hooks that
// light in a space of their own (an instance's world) turn the sample themselves and pass
// mat3(1.0) for both.
vec4 gv_shade_lit(GvSample s, mat3 normalFromTree, mat3 worldFromTree) {
    vec4 c = s.color;
#ifdef GV_TRANSFER_FUNCTION
    c = gv_apply_transfer(gv_sample_scalar(s), s.voxelSize);
#endif
    if (GV_NORMALS == GV_NORMALS_NONE) return c;
    vec3 n = normalFromTree * s.normal;  // s.normal is unit or 0; a stretch changes its length
    float nLength = length(n);
    n = nLength > 1e-12 ? n / nLength : vec3(0.0);
    vec3 l = normalize(worldFromTree * gv_light_dir.xyz);
    float ambient = gv_light_dir.w;
    float diffuse = max(dot(n, l), 0.0);
    vec3 rgb = c.rgb * (ambient + (1.0 - ambient) * diffuse);
    if (gv_shading.x > 0.0 && diffuse > 0.0) {
        vec3 h = normalize(l + normalize(worldFromTree * s.viewDir));
        rgb += vec3(gv_shading.x * pow(max(dot(n, h), 0.0), gv_shading.y));
    }
    return vec4(rgb, c.a);
}

#ifdef GV_SHADOWS
// gv/gigavoxels.glsl defines it: a shader with GV_SHADOWS includes that file (the library's renderer does).
float gv_shadow_cone(vec3 p, vec3 lightCentre, float lightRadius, float startDiameter, bool ask);

// Public (GV_SHADOWS): how much of the light (gv_light_dir, angular radius atan(gv_shading.w))
// a lit sample sees: a shadow cone from two voxels off the surface along the normal, two voxels
// wide there, towards a light placed 2 tree units away (past the cube) and as wide as the angle
// says. It asks for what it misses, like the sample's own ray. (Starting one voxel wide cost
// 1.14x as much on llvmpipe.)
float gv_light_visibility_from_(vec3 origin, float voxelSize) {
    const float kFar = 2.0;
    return gv_shadow_cone(origin, origin + kFar * normalize(gv_light_dir.xyz), kFar * gv_shading.w, 2.0 * voxelSize, true);
}
float gv_light_visibility(GvSample s) {
    return gv_light_visibility_from_(s.position + s.normal * (2.0 * s.voxelSize), s.voxelSize);
}

// The ray's last shadow cone (an invocation marches one ray at a time: gv_cone_march resets it
// at its start): where it started, how far its answer reaches, the answer; reach < 0: none yet.
// A ray's samples across a surface lie within a few voxels of one another, and a cone a voxel
// wide sees about the same light from each: they share one cone (GV_SHADOW_REUSE_VOXELS voxels
// of the first one's level).
#ifndef GV_SHADOW_REUSE_VOXELS
#define GV_SHADOW_REUSE_VOXELS 4.0
#endif
vec3 gv_ray_shadow_origin_ = vec3(0.0);
float gv_ray_shadow_reach_ = -1.0;
float gv_ray_shadow_visibility_ = 1.0;

// Internal: gv_light_visibility(s), or the ray's last cone's answer where it reaches s.
float gv_light_visibility_of_ray_(GvSample s) {
    vec3 origin = s.position + s.normal * (2.0 * s.voxelSize);
    if (!(distance(origin, gv_ray_shadow_origin_) <= gv_ray_shadow_reach_)) {
        gv_ray_shadow_visibility_ = gv_light_visibility(s);
        gv_ray_shadow_origin_ = origin;
        gv_ray_shadow_reach_ = GV_SHADOW_REUSE_VOXELS * s.voxelSize;
    }
    return gv_ray_shadow_visibility_;
}

// With the library's shading and RGB compositing (GV_SHADOW_DEFER_), a ray casts one shadow
// cone, after its march: its lit samples composite their lit part apart
// (GvMarchResult::shadowLit), which the cone's answer scales afterwards, and the cone starts at
// the lit sample where the ray's opacity reaches GV_SHADOW_ANCHOR_OPACITY (until then, at the
// last lit one). For a surface that is the shadow of the surface; for translucent matter, the
// shadow at the depth of the ray's median contribution, given to all its samples. What is
// composited is linear in the visibility, so this is exact where that one cone holds for the
// samples, and the cones of neighbouring rays run together, after their marches. (Sharing one
// cone among the rays of a 2 x 2 pixel quad, through shared memory, was no faster on llvmpipe
// and made the H100's shadowed 512^2 frame 2.3x slower.) Cones cast during the
// march instead (gv_shade_default's, one per lit sample within a few voxels) made the march
// loop long enough, inlined at its three sample sites, that on llvmpipe a shadowed frame took
// 2.1x the unshadowed one with none of them cast (docs/performance.md, "Soft shadows"). Users'
// shaders with a hook of their own keep gv_shade_default's per-sample cones.
#if !defined(GV_CUSTOM_SHADE) && !defined(GV_SPECTRAL_BANDS) && !defined(GV_STRETCHED_MODEL)
#define GV_SHADOW_DEFER_ 1
#ifndef GV_SHADOW_ANCHOR_OPACITY
#define GV_SHADOW_ANCHOR_OPACITY 0.5
#endif
#endif

// Public (GV_SHADOWS): applies a deferred cone's answer to the march result it waited for.
void gv_resolve_shadow(inout GvMarchResult r, float visibility) {
    r.color.rgb -= (1.0 - visibility) * r.shadowLit + (visibility > 0.0 ? vec3(0.0) : r.shadowHighlight);
    r.shadowLit = vec3(0.0);
    r.shadowHighlight = vec3(0.0);
    r.shadowOrigin.w = 0.0;
}
#endif

// Internal: the library's shading (tree-space light) in parts: the ambient colour and the
// opacity (returned), the diffuse term and highlight as if the light were seen, and the cosine.
vec4 gv_shade_parts_(GvSample s, out vec3 lit, out vec3 highlight, out float diffuse) {
    lit = vec3(0.0);
    highlight = vec3(0.0);
    diffuse = 0.0;
    vec4 c = s.color;
#ifdef GV_TRANSFER_FUNCTION
    c = gv_apply_transfer(gv_sample_scalar(s), s.voxelSize);
#endif
    if (GV_NORMALS == GV_NORMALS_NONE) return c;
    vec3 l = normalize(gv_light_dir.xyz);
    float ambient = gv_light_dir.w;
    diffuse = max(dot(s.normal, l), 0.0);
    lit = c.rgb * ((1.0 - ambient) * diffuse);
    if (gv_shading.x > 0.0 && diffuse > 0.0) {
        vec3 h = normalize(l + s.viewDir);
        highlight = vec3(gv_shading.x * pow(max(dot(s.normal, h), 0.0), gv_shading.y));
    }
    return vec4(c.rgb * ambient, c.a);
}

vec4 gv_shade_default(GvSample s) {
#ifdef GV_STRETCHED_MODEL
    // A stretched model (anisotropic voxels) is lit in world space.
    return gv_shade_lit(s, mat3(gv_normal_from_tree), mat3(gv_world_from_tree));
#else
    // A rotation times a uniform scale keeps angles: tree-space normals and light give the
    // world's dot products. A compile-time choice: behind a uniform branch, the unused world path
    // still cost 12 % of a converged llvmpipe sphere frame (docs/performance.md).
    vec3 lit, highlight;
    float diffuse;
    vec4 c = gv_shade_parts_(s, lit, highlight, diffuse);
#ifdef GV_SHADOWS
    if (diffuse > 0.0) {
        float visibility = gv_light_visibility_of_ray_(s);
        lit *= visibility;
        if (visibility <= 0.0) highlight = vec3(0.0);  // the highlight needs some of the light
    }
#endif
    return vec4(c.rgb + lit + highlight, c.a);
#endif
}

#ifdef GV_CUSTOM_SHADE
vec4 gv_shade(GvSample s);  // the user's, defined before or after this file
#else
vec4 gv_shade(GvSample s) { return gv_shade_default(s); }
#endif

// Public: unit normal from central differences of channel 0's scalar around brick coordinates u
// of line l's brick (gv_brick_line; one voxel each way, the brick border keeps the taps inside
// the brick): six taps, each a multiply-add away (what the voxel march uses).
vec3 gv_gradient_normal_line(GvBrickLine l, vec3 u) {
    const vec3 e = vec3(1.0, 0.0, 0.0);
    bool rgba = GV_CHANNEL0_FORMAT == GV_FORMAT_RGBA8;
#define GV_SCALAR_AT_(o) (rgba ? gv_brick_line_sample(0u, l, u + (o)).a : gv_brick_line_sample(0u, l, u + (o)).r)
    vec3 g = vec3(GV_SCALAR_AT_(e.xyz) - GV_SCALAR_AT_(-e.xyz), GV_SCALAR_AT_(e.yxz) - GV_SCALAR_AT_(-e.yxz),
                  GV_SCALAR_AT_(e.zyx) - GV_SCALAR_AT_(-e.zyx));
#undef GV_SCALAR_AT_
    float len = length(g);
    return len > 1e-6 ? (GV_GRADIENT_SIGN / len) * g : vec3(0.0);
}

// Public: the same around brick coordinates u of brick `slot`.
vec3 gv_gradient_normal(uint slot, vec3 u) {
    return gv_gradient_normal_line(gv_brick_line(vec3(0.0), vec3(0.0), slot, vec3(0.0), 1.0), u);
}

#ifdef GV_CUSTOM_STOP
bool gv_stop(GvMarchResult r);  // the user's, defined before or after this file
#else
// Default stop criterion: early ray termination at gv_opacity_threshold.
bool gv_stop(GvMarchResult r) { return r.color.a >= gv_opacity_threshold; }
#endif

// Public: the cone width a thin lens asks of the level of detail at t (GV_LENS;
// gv::RenderOptions::lensRadius, focusDistance). Every ray from the lens through the pixel passes
// through a bi-cone whose apex is where the ray meets the focal plane (gv_lens_plane) and which is
// as wide as the lens (2 * gv_lens.x) at the eye, coneNear / coneSlope behind the ray's origin
// (where the pixel's cone has no width). The level is chosen for half that diameter: a level's
// sample is a voxel's average read trilinearly, which spreads it over about two voxels, so a voxel
// of half the circle of confusion blurs about as a disc of it does. Against the mean of 64
// pinhole renders through the lens (tests/gl/test_lens.cpp) the whole diameter measured
// 19.5-27.7 dB, half of it 26.6-30.7 dB. 0 for a ray parallel to the focal plane or an
// orthographic cone (coneSlope 0).
float gv_lens_diameter(GvRay ray, float t) {
    float towards = dot(gv_lens_plane.xyz, ray.dir);
    if (abs(towards) < 1e-12 || ray.coneSlope <= 0.0) return 0.0;
    float tFocus = -(dot(gv_lens_plane.xyz, ray.origin) + gv_lens_plane.w) / towards;
    float eyeToFocus = tFocus + ray.coneNear / ray.coneSlope;
    return eyeToFocus > 0.0 ? gv_lens.x * abs(t - tFocus) / eyeToFocus : 0.0;  // half of 2 * radius * ...
}

#ifdef GV_CUSTOM_APERTURE
float gv_cone_diameter(GvRay ray, float t);  // the user's, defined after this file (GvRay is declared here)
#else
// Default cone: the pixel footprint times gv_aperture_scale; with GV_LENS (depth of field) the
// wider of that and the lens's bi-cone, so out-of-focus regions read coarser levels.
float gv_cone_diameter(GvRay ray, float t) {
    float diameter = (ray.coneNear + ray.coneSlope * t) * gv_aperture_scale;
#ifdef GV_LENS
    diameter = max(diameter, gv_lens_diameter(ray, t));
#endif
    return max(diameter, 1e-7);
}
#endif

// Internal: continuous level of detail for a cone diameter.
float gv_lod_for_diameter_(float diameter) {
    return log2(1.0 / (float(GV_BRICK_SIZE) * diameter)) / log2(float(GV_BRANCHING)) + gv_lod_bias;
}

// Internal: front-to-back compositing of one shaded sample over a segment of length dt.
void gv_composite_(inout GvMarchResult r, vec4 straight, float dt, float voxelSize, float t) {
    float alpha = 1.0 - pow(max(1.0 - straight.a, 0.0), dt / voxelSize);
    r.color.rgb += (1.0 - r.color.a) * alpha * straight.rgb;
    r.color.a += (1.0 - r.color.a) * alpha;
    if (r.hitT < 0.0 && r.color.a >= 0.5) r.hitT = t;
}

#ifdef GV_SPECTRAL_BANDS
// Internal: the spectral twin of gv_composite_, for a shaded sample over a segment of length dt.
void gv_composite_spectral_(inout GvMarchResult r, GvSample s, vec4 shaded, float dt) {
    float extinction[GV_SPECTRAL_BANDS], source[GV_SPECTRAL_BANDS];
    gv_spectrum(s, shaded, extinction, source);
    float clearest = 0.0;
    for (uint k = 0u; k < GV_SPECTRAL_BANDS; ++k) {
        float absorbed = 1.0 - exp(-max(extinction[k], 0.0) * dt);
        r.radiance[k] += r.transmittance[k] * absorbed * source[k];
        r.transmittance[k] *= 1.0 - absorbed;
        clearest = max(clearest, r.transmittance[k]);
    }
    r.color.a = 1.0 - clearest;
    if (r.hitT < 0.0 && r.color.a >= 0.5) r.hitT = s.t;
}
#endif

// Internal: a coarse sample's opacity restated per fine voxel (opacity is per voxel of its own
// level), premultiplied; as it is with GV_LINEAR_LEVEL_BLEND.
vec4 gv_coarse_per_fine_(vec4 coarse) {
#ifdef GV_LINEAR_LEVEL_BLEND
    return coarse;  // channel 0's alpha is a value the hook reads, not an opacity (ShadingDesc::linearLevelBlend)
#endif
    float perFine = 1.0 - pow(max(1.0 - coarse.a, 0.0), 1.0 / float(GV_BRANCHING));
    return coarse.a > 1e-6 ? vec4(coarse.rgb * (perFine / coarse.a), perFine) : vec4(0.0);
}

// Internal: shades a premultiplied sample (`normal` not yet unit, 0 for none) and composites it
// over a segment of length dt.
void gv_lay_sample_(inout GvMarchResult r, GvRay ray, vec4 premul, vec3 normal, vec3 p, float t, uint level,
                    float voxelSize, uint slot, vec3 u, float dt) {
    GvSample s;
    s.color = vec4(premul.rgb / premul.a, premul.a);
    float len = length(normal);
    s.normal = len > 1e-6 ? normal / len : vec3(0.0);
    s.position = p;
    s.viewDir = -ray.dir;
    s.t = t;
    s.level = level;
    s.voxelSize = voxelSize;
    s.slot = slot;
    s.brickCoord = u;
#if defined(GV_SPECTRAL_BANDS)
    gv_composite_spectral_(r, s, gv_shade(s), dt);
#elif defined(GV_SHADOWS) && defined(GV_SHADOW_DEFER_)
    // gv_shade_default with the ray's deferred cone (above).
    vec3 lit, highlight;
    float diffuse;
    vec4 c = gv_shade_parts_(s, lit, highlight, diffuse);
    float weight = (1.0 - r.color.a) * (1.0 - pow(max(1.0 - c.a, 0.0), dt / voxelSize));
    gv_composite_(r, vec4(c.rgb + lit + highlight, c.a), dt, voxelSize, t);
    if (diffuse > 0.0) {
        r.shadowLit += weight * lit;
        r.shadowHighlight += weight * highlight;
        if (r.shadowAnchor.w == 0.0) {  // not anchored yet: the cone starts at this sample
            r.shadowOrigin = vec4(s.position + s.normal * (2.0 * s.voxelSize), s.voxelSize);
            r.shadowAnchor = vec4(s.position, r.color.a >= GV_SHADOW_ANCHOR_OPACITY ? 1.0 : 0.0);
        }
    }
#else
    gv_composite_(r, gv_shade(s), dt, voxelSize, t);
#endif
}

// Internal: marches a constant node of the wanted level (box d.boxMin, d.boxSize, value `value`,
// premultiplied) as a brick of that value blended with the parent's brick (d.slot, one level
// above: the descent's deepest brick) by `fineWeight` < 1, as a stored brick of the value would
// be. A constant has no normal: the blend's is the coarse level's, else the ray's last one.
void gv_march_constant_blend_(inout GvMarchResult r, GvRay ray, inout float t, float tExit, GvDescent d, vec4 value,
                              float fineWeight, inout vec3 lastNormal) {
    float voxelSize = d.boxSize / float(GV_BRICK_SIZE);
    GvBrickLine coarseLine = gv_brick_line(ray.origin, ray.dir, d.slot, d.slotMin, d.slotSize);
    while (t < tExit && !gv_stop(r)) {
        vec3 p = ray.origin + t * ray.dir;
        float diameter = gv_cone_diameter(ray, t) * gv_opacity_widening_(r);
        float dt = max(voxelSize, diameter) * gv_step_factor;
        vec3 uCoarse = gv_brick_line_coord(coarseLine, t);
        vec4 premul = mix(gv_coarse_per_fine_(gv_brick_line_sample(0u, coarseLine, uCoarse)), value, fineWeight);
        r.steps += 1u;
        vec3 normal = vec3(0.0);
        if (GV_NORMALS == GV_NORMALS_STORED) normal = gv_brick_line_sample(1u, coarseLine, uCoarse).xyz * 2.0 - 1.0;
        else if (GV_NORMALS == GV_NORMALS_GRADIENT) normal = gv_gradient_normal_line(coarseLine, uCoarse);
        if (dot(normal, normal) > 1e-12) lastNormal = normal;
        else normal = lastNormal;
        gv_lay_sample_(r, ray, premul, normal, p, t, d.level, voxelSize, 0u, vec3(0.0), min(dt, tExit - t));
        t += dt;
        if (diameter > voxelSize * float(GV_BRANCHING)) break;  // re-descend to a coarser level
    }
}

// What a brick type's marcher gets (gv_march_brick): the deepest loaded brick on the descent's
// path, the one above it for the level blend, and where the node the ray is in ends.
struct GvBrickSegment {
    uint slot;          // brick slot marched (never 0)
    uint level;         // its level; its node box is (boxMin, boxSize), tree space
    vec3 boxMin;
    float boxSize;
    uint parentSlot;    // the loaded brick one level above (0 = none), for the blend
    vec3 parentMin;
    float parentSize;
    float fineWeight;   // weight of `slot` against `parentSlot`: 1 = no blend
    uint node;          // the node the ray is in (at `nodeLevel` >= `level`: deeper when its own brick is missing)
    uint nodeLevel;
    float tExit;        // ray parameter where that node ends: march [t, tExit)
};

// Public: composites a sample of straight colour and opacity per `unitLength` (a voxel side)
// over a segment of length dt at parameter t, front to back, into r (sets r.hitT where opacity
// first reaches 0.5). For brick types of one's own.
void gv_composite(inout GvMarchResult r, vec4 straight, float dt, float unitLength, float t) {
#ifdef GV_SPECTRAL_BANDS
    // A brick type's sample knows its colour and opacity only: a sample of that much.
    GvSample s;
    s.color = straight;
    s.normal = vec3(0.0);
    s.position = vec3(0.0);
    s.viewDir = vec3(0.0);
    s.t = t;
    s.level = 0u;
    s.voxelSize = unitLength;
    s.slot = 0u;
    s.brickCoord = vec3(0.0);
    gv_composite_spectral_(r, s, straight, dt);
#else
    gv_composite_(r, straight, dt, unitLength, t);
#endif
}

#include "gv/bricks/voxels.glsl"

#ifdef GV_CUSTOM_BRICK_MARCH
// The user's brick type(s): marches segment b from t (leaving t where it stopped, at or beyond
// b.tExit once the segment is done); may call gv_march_voxel_brick for bricks that hold voxels.
void gv_march_brick(inout GvMarchResult r, GvRay ray, inout float t, GvBrickSegment b, inout vec3 lastNormal);
#else
void gv_march_brick(inout GvMarchResult r, GvRay ray, inout float t, GvBrickSegment b, inout vec3 lastNormal) {
    gv_march_voxel_brick(r, ray, t, b, lastNormal);
}
#endif

// Public: marches one cone through the tree.
GvMarchResult gv_cone_march(GvRay ray) {
    GvMarchResult r = gv_march_result_empty();
#ifdef GV_SHADOWS
    gv_ray_shadow_reach_ = -1.0;  // no shadow cone of this ray yet (gv_light_visibility_of_ray_)
#endif
    // A shader compiled with another volume's defines (or an older set), or drawn while another
    // volume's pools are bound, would read them with the wrong layout or shading: it draws
    // nothing and leaves its hash (never 0, which means "none") for the volume, whose next pass
    // names both (gv::Volume::glslDefines()). One uniform compare per march. A GV_NO_FEEDBACK
    // shader that declares its own pools (GV_USER_POOLS) may have no writable request block:
    // it only draws nothing.
    if (gv_defines_check.x != GV_DEFINES_HASH) {
#if !defined(GV_NO_FEEDBACK) || !defined(GV_USER_POOLS)
        gv_requests[GV_REQUEST_DEFINES_WORD] = max(GV_DEFINES_HASH, 1u);
#endif
        return r;
    }
    vec3 invDir = 1.0 / ray.dir;
    float t = ray.tMin;
    // Missing data might be opaque: once a ray meets a region whose data is not there at the
    // wanted level, it asks for that region and draws the rest from what is cached. It asks for
    // the next missing region only while what it drew so far, the missing regions' coarser
    // levels included, is nearly transparent (GV_ASK_AHEAD_OPACITY): data behind an opaque
    // region is produced only after the region proves transparent ("pay only for what you
    // see", also while the cache fills up), while a ray that the coarse levels show passing
    // through asks for all it will need at once. Asking for the first region only cost a round
    // per missing region along grazing rays: 18 rounds for the llvmpipe sphere, 12 now, with
    // the same bricks (docs/performance.md, "Asking ahead").
    bool ask = true;
    // Asking ahead needs the missing regions drawn from coarser data: past a region with nothing
    // loaded at all (drawn as empty), what lies behind is unknown, and the ray asks no more.
    // RenderOptions::askAhead = false turns it off for the frame.
    bool askAhead = (gv_flags & GV_FRAME_FLAG_NO_ASK_AHEAD) == 0u;
    // The normal of the last lit sample (not unit; 0 before any): what a constant region, which
    // has none of its own, is lit with (normalised where used).
    vec3 lastNormal = vec3(0.0);
    // Bounds the loop on degenerate input; a ray that hits it is reported (GV_REQUEST_TRUNCATED
    // in the request header), so a frame is never called converged while rays give up.
    const uint kMaxNodes = 4096u;
    uint visit = 0u;
#ifdef GV_PARENT_RESTART
    GvDescent resume = gv_descent_at_root();
    resume.level = 0xFFFFFFFFu;  // nothing to resume yet
#endif
#ifdef GV_ANCESTOR_STACK
    // The last descent's node: its level (none yet: 0xFFFFFFFF) and integer coordinates; the
    // nodes above it are in gv_stack_nodes_ (VolumeDesc::traversal = AncestorStack).
    uint stackLevel = 0xFFFFFFFFu;
    uvec3 stackCoord = uvec3(0u);
#endif
    for (; visit < kMaxNodes && t < ray.tMax && !gv_stop(r); ++visit) {
        ask = ask || (askAhead && r.color.a < GV_ASK_AHEAD_OPACITY);
        // DESCEND: find the node at the cone's level of detail containing the current point.
        vec3 p = ray.origin + t * ray.dir;
        float lod = gv_lod_for_diameter_(gv_cone_diameter(ray, t) * gv_opacity_widening_(r));
        uint target = uint(clamp(ceil(lod), 0.0, float(gv_max_depth)));
#if defined(GV_PARENT_RESTART)
        // Restart from the last node's parent where the point is still inside it (a depth-1
        // short stack: VolumeDesc::traversal), else from the root.
        GvDescent start = gv_descent_at_root();
        if (gv_can_resume(resume, p, target)) {
            start = resume;
            start.incomplete = false;
        }
        GvDescent d = gv_descend_from(start, p, target, t, ask, resume);
        uint startLevel = start.level;
#elif defined(GV_ANCESTOR_STACK)
        // Start at the deepest node of the last descent's path that still holds p (the levels
        // where p's integer coordinates equal the last node's), or one above the target level if
        // that is shallower: the target's parent gives the blend's brick and owes the request for
        // it. What a descent owes above its start was read, stamped and asked for by the descent
        // that left the stack. The stack holds node indices; their words are read again (hits).
        uint startLevel = 0u;
        uvec3 startCoord = uvec3(0u);
        if (stackLevel != 0xFFFFFFFFu && target > 0u) {
            float stackScale = gv_level_scale_(stackLevel);
            vec3 f = floor(p * stackScale);
            if (all(greaterThanEqual(f, vec3(0.0))) && all(lessThan(f, vec3(stackScale)))) {
                uvec3 a = uvec3(f);
                uvec3 b = stackCoord;
                uint k = stackLevel;
                while (k > 0u && any(notEqual(a, b))) {
                    a = gv_parent_coord_(a);
                    b = gv_parent_coord_(b);
                    k -= 1u;
                }
                uint level = k < target ? k : target - 1u;
                for (; k > level; --k) b = gv_parent_coord_(b);
                startLevel = level;
                startCoord = b;
            }
        }
        GvDescent d = gv_descend_int_(startLevel == 0u ? GV_ROOT_NODE : gv_stack_nodes_[startLevel], startLevel,
                                      startCoord, p, target, t, ask, true);
        // A start below the root knows no brick above it: where a node that is not constant
        // found no brick from the start down (data still missing), a brick above may be the
        // one to draw: descend again from the root. (A constant node's blend reads its parent's
        // brick, at or below the start; an inexact segment blends nothing.)
        if (startLevel > 0u && d.slot == 0u && (d.words.x & GV_NODE_CONSTANT_BIT) == 0u) {
            r.nodeVisits += d.level - startLevel + 1u;
            startLevel = 0u;
            d = gv_descend_int_(GV_ROOT_NODE, 0u, uvec3(0u), p, target, t, ask, true);
        }
        stackLevel = d.level;
        stackCoord = uvec3(d.boxMin * gv_level_scale_(d.level) + 0.5);
#else
        GvDescent d = gv_descend(p, target, t, ask);
        const uint startLevel = 0u;
#endif
        r.visits += 1u;
        r.nodeVisits += d.level - startLevel + 1u;
        if (d.incomplete) {
            r.incomplete = true;
            ask = false;
            // Past a region drawn from nothing, or from a brick three or more levels coarser than
            // its node (levels made ahead, gv::RenderOptions::levelsAhead: a blur whose opacity
            // says little about what hides what), it asks no more.
            askAhead = askAhead && ((d.slot != 0u && d.slotLevel + 2u >= d.level) || (d.words.x & GV_NODE_CONSTANT_BIT) != 0u);
        }
        // max(): a point that rounding put just outside its node's box (the child index is
        // clamped into the parent) would otherwise exit behind t and walk backwards for ever.
        float tExit = min(max(gv_box_exit(ray.origin, invDir, d.boxMin, d.boxSize), t), ray.tMax);
        // Step past the exit face: by a nudge that follows the magnitude of the coordinates.
        float nudge = gv_exit_nudge_(ray.origin + tExit * ray.dir, tExit, d.boxSize);

        // SKIP: constant regions cost one node; empty ones are jumped over.
        // What a constant answer means (docs/architecture.md, "Constant and empty nodes"): the
        // producer's brick at this node's level would hold the value everywhere, border
        // included, and so would every finer level. Nothing is claimed of the level above, which
        // the level blend mixes in: a constant node at the wanted level is therefore marched as
        // a brick of its value blended with the parent's brick, exactly as a stored brick of
        // that value would be. Laid down as one unblended sample instead, a ray that the
        // parent's wider ramp had left half transparent on entry met the interior as the
        // surface (the dark specks of 512^2 spheres). An empty node must be empty at the level
        // above too (the producer's rule, checked by VolumeDesc::validateProducers), so skipping
        // it loses nothing of the blend.
        if ((d.words.x & GV_NODE_CONSTANT_BIT) != 0u) {
            vec4 value = gv_constant_value(d.words.y);
#ifdef GV_NO_LEVEL_BLEND
            float fineWeight = 1.0;  // RenderOptions::levelBlend off: the level alone
#else
            float fineWeight = lod - float(target) + 1.0;
#endif
            if (value.a > 0.0 && d.words.y != 0u && d.level == target && d.slot != 0u && d.slotLevel + 1u == d.level &&
                fineWeight < 1.0) {
                gv_march_constant_blend_(r, ray, t, tExit, d, value, fineWeight, lastNormal);
                if (t >= tExit) t = tExit + nudge;
                continue;
            }
            if (value.a > 0.0) {
                // A constant region has no normal of its own: it is lit with the normal the ray
                // brought into it (the last lit sample's, continuous across the face), so light
                // left on entry shades like the surface in front, not with ambient only.
                float voxelSize = d.boxSize / float(GV_BRICK_SIZE);
                gv_lay_sample_(r, ray, value, lastNormal, p, t, d.level, voxelSize, 0u, vec3(0.0), tExit - t);
            }
            t = tExit + nudge;
            continue;
        }
        if (d.slot == 0u) {  // nothing loaded on the path yet: transparent this frame
            t = tExit + nudge;
            continue;
        }

        // MARCH BRICK: the brick type marches the deepest loaded brick until the node box ends,
        // the cone outgrows the brick's level, or the ray is opaque (gv_march_brick: voxel
        // bricks unless GV_CUSTOM_BRICK_MARCH).
        GvBrickSegment b;
        b.slot = d.slot;
        b.level = d.slotLevel;
        b.boxMin = d.slotMin;
        b.boxSize = d.slotSize;
        b.parentSlot = d.parentSlot;
        b.parentMin = d.parentMin;
        b.parentSize = d.parentSize;
        bool exact = d.slotLevel == target;  // blend only when the wanted level is present
#ifdef GV_NO_LEVEL_BLEND
        b.fineWeight = 1.0;  // RenderOptions::levelBlend off: no second fetch from the level above
#else
        b.fineWeight = exact && d.parentSlot != 0u ? clamp(lod - float(target) + 1.0, 0.0, 1.0) : 1.0;
#endif
        b.node = d.node;
        b.nodeLevel = d.level;
        // A point nearly on a face rounds (1 ulp of p: half a voxel at level 20) into the node
        // the ray is about to enter or has left; its exit then lies at or behind t. March it half
        // a voxel anyway (its border voxels are the neighbour's): a zero-length march, repeated
        // nudge by nudge, crossed the shell of grazing rays without a sample.
        b.tExit = max(tExit, min(t + 0.5 * d.slotSize / float(GV_BRICK_SIZE), ray.tMax));
#ifdef GV_CUSTOM_BRICK_MARCH
        gv_march_brick(r, ray, t, b, lastNormal);
#else
        {  // the voxel brick type, in place (gv/bricks/voxels_march.glsl)
#include "gv/bricks/voxels_march.glsl"
        }
#endif
        if (t >= b.tExit) t = b.tExit + nudge;
    }
#ifndef GV_NO_FEEDBACK
    if (visit >= kMaxNodes && t < ray.tMax && !gv_stop(r) &&
        (gv_flags & GV_FRAME_FLAG_NO_FEEDBACK) == 0u) {
        atomicAdd(gv_requests[GV_REQUEST_TRUNCATED_WORD], 1u);
        r.incomplete = true;
    }
#endif
#ifdef GV_SHADOW_DEFER_
#ifndef GV_SHADOW_RESOLVE_BY_CALLER
    if (r.shadowOrigin.w > 0.0) gv_resolve_shadow(r, gv_light_visibility_from_(r.shadowOrigin.xyz, r.shadowOrigin.w));
#endif
#endif
    GV_BOUNDS_FLUSH_  // the checks of this ray's descents and samples (gv/bounds.glsl)
    return r;
}

#endif // GV_CONE_MARCH_GLSL
