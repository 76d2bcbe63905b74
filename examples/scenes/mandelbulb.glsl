// GPU producer of the Mandelbulb; C++ twin: mandelbulbEstimate / mandelbulbVoxel /
// mandelbulbNodeEmpty in mandelbulb.cpp (same arithmetic, same order).
//
// Tree point p maps to the fractal point c = swizzle(p - 0.5) * u_mb_fractal_scale (tree y is the
// bulb's pole axis, fractal z). The distance estimate iterates z -> z^P + c in spherical
// coordinates with the running derivative dr = P r^(P-1) dr + 1 and returns 0.5 log(r) r / dr
// (0 for points that have not escaped after u_mb_iterations: the inside), in tree units.
uniform float u_mb_power;          // P (8: the classic bulb)
uniform int u_mb_iterations;       // ~12
uniform float u_mb_bailout;        // 2
uniform float u_mb_fractal_scale;  // fractal units per tree unit
uniform float u_mb_empty_safety;   // oracle: EMPTY when DE(centre) > safety * (half-diagonal + voxel)
uniform vec3 u_mb_colour_near;     // orbit-trap palette: trap 0 ... 1
uniform vec3 u_mb_colour_far;
uniform vec3 u_mb_colour_rim;

vec3 mb_fractal_point(vec3 p) { return (p.xzy - 0.5) * u_mb_fractal_scale; }

// Distance estimate in tree units (>= 0) and the orbit trap: the smallest |z| met (0..1 after
// clamping), which colours the surface by how close the orbit came to the origin.
float mb_estimate(vec3 p, out float trap) {
    vec3 c = mb_fractal_point(p);
    vec3 z = c;
    float dr = 1.0;
    float r = length(z);
    trap = r;
    bool escaped = false;
    for (int i = 0; i < u_mb_iterations; ++i) {
        if (r > u_mb_bailout) { escaped = true; break; }
        float theta = r > 0.0 ? acos(clamp(z.z / r, -1.0, 1.0)) : 0.0;
        float phi = atan(z.y, z.x);
        float rp1 = pow(r, u_mb_power - 1.0);
        dr = u_mb_power * rp1 * dr + 1.0;
        theta *= u_mb_power;
        phi *= u_mb_power;
        z = (rp1 * r) * vec3(sin(theta) * cos(phi), sin(phi) * sin(theta), cos(theta)) + c;
        r = length(z);
        trap = min(trap, r);
    }
    if (!escaped && r > u_mb_bailout) escaped = true;
    trap = clamp(trap, 0.0, 1.0);
    if (!escaped) return 0.0;
    return 0.5 * log(r) * r / dr / u_mb_fractal_scale;
}

// Straight colour of the orbit trap.
vec3 mb_colour(float trap) {
    vec3 c = mix(u_mb_colour_near, u_mb_colour_far, smoothstep(0.45, 0.8, trap));
    return mix(c, u_mb_colour_rim, smoothstep(0.8, 1.0, trap));
}

// Node oracle: EMPTY when no voxel that samples in the node read can be non-empty, at the node's
// level or the level above it (the library's rule for empty nodes, docs/architecture.md: the
// renderer skips them without the level blend). Those voxels lie within half a parent voxel (one
// voxel) of the box, and the parent's ramp is one parent voxel (N voxels) wide: the estimate at
// the centre must exceed the half-diagonal of the box grown by a voxel on each side plus N
// voxels, with a safety factor for the estimate's error. Everything else is DATA; bricks that turn out uniform (no voxel within a
// voxel of the surface: all transparent) become constant nodes and the library frees their slot.
// (Bricks entirely inside would not be uniform, the trap colour varies, but rays stop at the
// surface and never ask for them: none is kept in the orbit view.)
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    float trap;
    float de = mb_estimate(boxMin + 0.5 * boxSize, trap);
    float voxel = boxSize / float(GV_BRICK_SIZE);
    float reach = 0.8660254 * (boxSize + 2.0 * voxel) + float(GV_BRANCHING) * voxel;
    return de > u_mb_empty_safety * reach ? GV_ANSWER_EMPTY : GV_ANSWER_DATA;
}

// Opacity from the estimate relative to the voxel: 1 on and inside the surface, falling to 0 one
// voxel outside (a surface about one voxel thick at every level). Premultiplied colour.
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    float trap;
    float de = mb_estimate(p, trap);
    float alpha = clamp(1.0 - de / voxelSize, 0.0, 1.0);
    channels[0] = vec4(mb_colour(trap) * alpha, alpha);
    channels[1] = vec4(0.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}
