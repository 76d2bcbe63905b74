// GPU producer of the simple sphere; C++ twin: SphereCpuProducer in sphere.cpp.
uniform vec3 u_sphere_centre;
uniform float u_sphere_radius;
uniform vec3 u_sphere_colour;
uniform float u_sphere_ramp_offset;

float sphere_coverage(float sdf, float voxelSize) {
    return clamp(u_sphere_ramp_offset - sdf / voxelSize, 0.0, 1.0);
}

// Distance range from the centre to a box grown by one voxel (the brick border).
vec2 sphere_distance_range(vec3 boxMin, float boxSize, float grow) {
    vec3 lo = boxMin - grow, hi = boxMin + boxSize + grow;
    vec3 nearest = clamp(u_sphere_centre, lo, hi);
    vec3 farthest = max(abs(lo - u_sphere_centre), abs(hi - u_sphere_centre));
    return vec2(length(nearest - u_sphere_centre), length(farthest));
}

uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    float voxel = boxSize / float(GV_BRICK_SIZE);
    vec2 range = sphere_distance_range(boxMin, boxSize, voxel);
    constantValue = 0u;
    if (range.x > u_sphere_radius + voxel) return GV_ANSWER_EMPTY;
    if (range.y < u_sphere_radius - voxel) {
        constantValue = packUnorm4x8(vec4(u_sphere_colour, 1.0));  // opaque interior
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    vec3 offset = p - u_sphere_centre;
    float distance = length(offset);
    float coverage = sphere_coverage(distance - u_sphere_radius, voxelSize);
    vec3 normal = distance > 0.0 ? offset / distance : vec3(0.0, 0.0, 1.0);
    channels[0] = vec4(u_sphere_colour * coverage, coverage);  // premultiplied
    channels[1] = vec4(normal * 0.5 + 0.5, 1.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}
