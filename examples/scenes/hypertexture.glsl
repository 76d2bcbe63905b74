// GPU producer of the fuzzy hypertexture; C++ twin: hypertextureDensity in hypertexture.cpp.
uniform vec3 u_ht_centre;
uniform float u_ht_radius;
uniform float u_ht_shell;
uniform float u_ht_extinction;  // opacity per tree unit at full density: alpha = 1 - exp(-k d L)
uniform vec3 u_ht_colour;

// Integer hash of a lattice point to [0,1): identical in C++ (uint32 arithmetic).
float ht_hash(ivec3 c) {
    uint h = uint(c.x) * 73856093u ^ uint(c.y) * 19349663u ^ uint(c.z) * 83492791u;
    h ^= h >> 13u;
    h *= 0x5bd1e995u;
    h ^= h >> 15u;
    return float(h & 0xFFFFFFu) / 16777216.0;
}

float ht_value_noise(vec3 p) {
    ivec3 i = ivec3(floor(p));
    vec3 f = p - floor(p);
    vec3 u = f * f * (3.0 - 2.0 * f);
    float n000 = ht_hash(i), n100 = ht_hash(i + ivec3(1, 0, 0)), n010 = ht_hash(i + ivec3(0, 1, 0));
    float n110 = ht_hash(i + ivec3(1, 1, 0)), n001 = ht_hash(i + ivec3(0, 0, 1)), n101 = ht_hash(i + ivec3(1, 0, 1));
    float n011 = ht_hash(i + ivec3(0, 1, 1)), n111 = ht_hash(i + ivec3(1, 1, 1));
    return mix(mix(mix(n000, n100, u.x), mix(n010, n110, u.x), u.y), mix(mix(n001, n101, u.x), mix(n011, n111, u.x), u.y), u.z);
}

float ht_density(vec3 p) {
    float n = 0.0, amplitude = 0.5, frequency = 12.0;
    for (int octave = 0; octave < 4; ++octave) {
        n += amplitude * ht_value_noise(p * frequency);
        amplitude *= 0.5;
        frequency *= 2.0;
    }
    float distance = length(p - u_ht_centre);
    return clamp((u_ht_radius - distance) / u_ht_shell + (n - 0.47) * 2.0, 0.0, 1.0);
}

uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    vec3 lo = boxMin - boxSize / float(GV_BRICK_SIZE), hi = boxMin + boxSize * (1.0 + 1.0 / float(GV_BRICK_SIZE));
    vec3 nearest = clamp(u_ht_centre, lo, hi);
    vec3 farthest = max(abs(lo - u_ht_centre), abs(hi - u_ht_centre));
    constantValue = 0u;
    // The noise term (n - 0.47) * 2 lies in [-0.94, 1.06]: density is 0 beyond radius + 1.06
    // shell and 1 inside radius - 1.94 shell (bounds padded a little).
    if (length(nearest - u_ht_centre) > u_ht_radius + 1.1 * u_ht_shell) return GV_ANSWER_EMPTY;
    if (length(farthest) < u_ht_radius - 2.0 * u_ht_shell) {
        float alpha = 1.0 - exp(-u_ht_extinction * boxSize / float(GV_BRICK_SIZE));
        constantValue = packUnorm4x8(vec4(u_ht_colour * alpha, alpha));
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    // Opacity per voxel of this level: every level is equally opaque per unit length.
    float alpha = 1.0 - exp(-u_ht_extinction * ht_density(p) * voxelSize);
    vec3 normal = normalize(p - u_ht_centre + 1e-6);
    channels[0] = vec4(u_ht_colour * alpha, alpha);
    channels[1] = vec4(normal * 0.5 + 0.5, 1.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}
