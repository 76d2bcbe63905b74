// Animation at rendering time (seed §9.1.4-5; examples/25-time-series --mode fan|flip-book): the
// bricks stay, only what the renderer makes of them changes with time, so nothing is produced
// while it plays.
//   RA_FAN        the seed's animated fan: a disc whose RGBA8 voxels hold an index in red (a
//                 triangle wave of the angle, defined outside the disc too, so that samples at its
//                 faces never blend it with a stranger's value) and the disc's coverage in alpha;
//   RA_FAN_HOOK   its renderer hook colours the index through the transfer function, which the
//                 application rotates every frame (colour-map cycling), at the coverage's opacity
//   RA_FLIP_BOOK  a ball at three moments, one per colour component of each RGBA8 voxel (its
//                 coverage at time k in component k), alpha their union (max): the renderer
//                 skips voxels whose alpha is 0 (ShadingDesc::linearLevelBlend's contract), and
//                 those are empty at every moment. The hook blends the two moments around the
//                 frame's time (u_ra_time in [0, 2]) into the opacity it shades
//   RA_HOOK       the flip-book's renderer hook (ShadingDesc::hookGlsl)
uniform vec3 u_ra_centre;
uniform float u_ra_radius;

#if defined(RA_FAN_HOOK)
vec4 gv_shade(GvSample s) {
    return vec4(gv_apply_transfer(s.color.r, s.voxelSize).rgb, s.color.a);
}

#elif defined(RA_HOOK)
uniform float u_ra_time;
uniform vec3 u_ra_colour;
float ra_blend(vec4 frames) {
    float f = clamp(u_ra_time, 0.0, 2.0);
    int k = min(int(f), 1);
    return mix(frames[k], frames[k + 1], f - float(k));
}
vec4 gv_shade(GvSample s) {
    GvSample lit = s;
    if (s.slot == 0u) {  // a constant region: the same moment everywhere
        lit.color = vec4(u_ra_colour, ra_blend(s.color));
        return gv_shade_default(lit);
    }
    lit.color = vec4(u_ra_colour, ra_blend(gv_sample_brick(0u, s.slot, s.brickCoord)));
    // The blended moment's own normal: central differences of its coverage (one voxel each way).
    const vec3 e = vec3(1.0, 0.0, 0.0);
#define RA_AT_(o) ra_blend(gv_sample_brick(0u, s.slot, s.brickCoord + (o)))
    vec3 g = vec3(RA_AT_(e.xyz) - RA_AT_(-e.xyz), RA_AT_(e.yxz) - RA_AT_(-e.yxz), RA_AT_(e.zyx) - RA_AT_(-e.zyx));
#undef RA_AT_
    lit.normal = dot(g, g) > 1e-12 ? -normalize(g) : s.normal;
    return gv_shade_default(lit);
}

#elif defined(RA_FAN)
uniform float u_ra_blades;
uniform float u_ra_thickness;
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    vec3 nearest = clamp(u_ra_centre, boxMin, boxMin + boxSize);
    vec3 d = nearest - u_ra_centre;
    float voxel = boxSize / float(GV_BRICK_SIZE);
    // The disc's slab and radius, grown by the brick border.
    if (abs(d.y) > 0.5 * u_ra_thickness + 2.0 * voxel || length(d.xz) > u_ra_radius + 2.0 * voxel) return GV_ANSWER_EMPTY;
    return GV_ANSWER_DATA;
}
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    vec3 d = p - u_ra_centre;
    // Coverage: one-voxel ramps at the faces and the rim, so thin coarse levels still hold the disc.
    float coverage = clamp(0.5 - (abs(d.y) - 0.5 * u_ra_thickness) / voxelSize, 0.0, 1.0) *
                     clamp(0.5 - (length(d.xz) - u_ra_radius) / voxelSize, 0.0, 1.0);
    float angle = atan(d.z, d.x) / 6.2831853 + 0.5;
    float index = abs(2.0 * fract(angle * u_ra_blades + 2.0 * length(d.xz)) - 1.0);
    channels[0] = vec4(index, 0.0, 0.0, coverage);
    channels[1] = vec4(0.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}

#else  // RA_FLIP_BOOK
uniform vec3 u_ra_step;      // the ball's displacement from one moment to the next
uniform int u_ra_only;       // >= 0: every component holds that moment (a still of it; tests)
float ra_coverage(vec3 p, int k, float voxel) {
    // A ramp two voxels wide: the hook's normals (central differences of 8-bit coverage) stay smooth.
    float sdf = length(p - (u_ra_centre + float(k) * u_ra_step)) - u_ra_radius;
    return clamp(0.5 - sdf / (2.0 * voxel), 0.0, 1.0);
}
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    float voxel = boxSize / float(GV_BRICK_SIZE);
    for (int k = 0; k < 3; ++k) {
        vec3 c = u_ra_centre + float(k) * u_ra_step;
        if (length(clamp(c, boxMin, boxMin + boxSize) - c) <= u_ra_radius + 3.0 * voxel) return GV_ANSWER_DATA;
    }
    return GV_ANSWER_EMPTY;
}
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    vec3 moments;
    for (int k = 0; k < 3; ++k) moments[k] = ra_coverage(p, u_ra_only >= 0 ? u_ra_only : k, voxelSize);
    channels[0] = vec4(moments, max(moments.x, max(moments.y, moments.z)));
    channels[1] = vec4(0.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}
#endif
