// Render hook of gv::MeshProducer's Coverage mode (gv::ShadingDesc::hookGlsl, hookShades,
// linearLevelBlend): a steep coverage ramp remade after interpolation, so the surface a ray hits
// is the mesh's within a march step and grazing rays do not gather a fattened silhouette.
//
// The producer stores coverage c = clamp((o - sd / v) / w, 0, 1) in channel 0's alpha (colour
// premultiplied by it), sd the signed distance (negative inside), v the level's voxel side and
// (o, w) = MeshProducerDesc::rampOffset, rampWidth, sharpened defaults (1, 2): linear over a voxel
// each side of the surface. Trilinear taps of a sample at the surface lie within sqrt(3) voxels of
// it, so the interpolated c is nearly the ramp of the interpolated distance, and the hook reads it
// back as one, sd / v = o - c w, then makes the visible coverage with the render ramp
// clamp((o' - sd / v) / w', 0, 1) (MeshProducer::SdfRender::rampOffset, rampWidth: from the
// surface, 0.1 voxel wide), as glsl/gv/mesh/sdf_shading.glsl does for a stored distance.
//
// The two levels of a sample blend c linearly (GV_LINEAR_LEVEL_BLEND, not as opacity per voxel
// length): both levels store c = o / w at the surface, so their blend does too, and the surface
// stays where it is through the level-of-detail transition.
//
// Uniforms (MeshProducer::shadingDesc sets them):
//   float u_cov_stored_offset, u_cov_stored_width   (o, w): the producer's ramp
//   float u_cov_offset, u_cov_width                 (o', w'): the render ramp
#ifndef GV_COVERAGE_SHADING_GLSL
#define GV_COVERAGE_SHADING_GLSL

uniform float u_cov_stored_offset;
uniform float u_cov_stored_width;
uniform float u_cov_offset;
uniform float u_cov_width;

vec4 gv_shade(GvSample s) {
    float stored = s.color.a;
    if (stored <= 0.0) return vec4(0.0);
    float sdVoxels = u_cov_stored_offset - stored * u_cov_stored_width;
    float coverage = clamp((u_cov_offset - sdVoxels) / u_cov_width, 0.0, 1.0);
    if (coverage <= 0.0) return vec4(0.0);
    GvSample shaded = s;
    shaded.color.a = coverage;  // s.color.rgb is straight already
    return gv_shade_default(shaded);
}

#endif
