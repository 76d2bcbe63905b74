// GPU producer of a CSG scene of signed-distance primitives; C++ twin: csgEvaluate / csgVoxel /
// csgClassify in csg.cpp (same arithmetic, same order). The scene is uniforms (CsgGpuProducer::
// setUniforms): editing it never recompiles.
#define CSG_MAX_PRIMITIVES 16
#define CSG_MAX_OPERATIONS 16
#define CSG_SPHERE 0
#define CSG_BOX 1
#define CSG_TORUS 2
#define CSG_CYLINDER 3
#define CSG_PLANE 4
#define CSG_UNION 0
#define CSG_INTERSECTION 1
#define CSG_SUBTRACTION 2
#define CSG_SMOOTH_UNION 3

// Per primitive i, four vec4: [4i] centre xyz, shape; [4i+1] size (see CsgPrimitive);
// [4i+2] orientation quaternion (x, y, z, w), local -> tree; [4i+3] colour rgb, blend reach.
uniform vec4 u_csg_primitives[CSG_MAX_PRIMITIVES * 4];
// Per operation: (op, a, b, 0); an operand >= 0 is a primitive, -1 - j is operation j.
uniform ivec4 u_csg_operations[CSG_MAX_OPERATIONS];
uniform float u_csg_k[CSG_MAX_OPERATIONS];  // smooth union radius
uniform int u_csg_primitive_count;
uniform int u_csg_operation_count;
uniform vec4 u_csg_params;  // ramp offset, band inside, band outside, max(bands)

struct CsgValue {
    float d;  // signed distance, tree units
    vec3 g;   // its gradient
    vec3 c;   // straight colour
};

vec3 csg_rotate(vec4 q, vec3 v) { return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v); }

// Local-frame distance (x) and gradient (yzw) of each shape; exact signed distances, so 1-Lipschitz.
vec4 csg_sphere(vec3 p, float r) {
    float l = length(p);
    return vec4(l - r, l > 0.0 ? p / l : vec3(0.0, 1.0, 0.0));
}

vec4 csg_box(vec3 p, vec3 h, float rounding) {
    vec3 s = vec3(p.x < 0.0 ? -1.0 : 1.0, p.y < 0.0 ? -1.0 : 1.0, p.z < 0.0 ? -1.0 : 1.0);
    vec3 q = abs(p) - (h - rounding);
    float m = max(q.x, max(q.y, q.z));
    if (m > 0.0) {  // outside the inner box: distance to its nearest point
        vec3 qp = max(q, vec3(0.0));
        float l = length(qp);
        return vec4(l - rounding, s * (qp / l));
    }
    vec3 axis = q.x >= q.y && q.x >= q.z ? vec3(1.0, 0.0, 0.0) : (q.y >= q.z ? vec3(0.0, 1.0, 0.0) : vec3(0.0, 0.0, 1.0));
    return vec4(m - rounding, s * axis);
}

vec4 csg_torus(vec3 p, float ring, float tube) {
    float rho = length(p.xz);
    vec2 q = vec2(rho - ring, p.y);
    float l = length(q);
    vec2 radial = rho > 0.0 ? p.xz / rho : vec2(1.0, 0.0);
    vec3 g = l > 0.0 ? vec3(q.x * radial.x, q.y, q.x * radial.y) / l : vec3(0.0, 1.0, 0.0);
    return vec4(l - tube, g);
}

vec4 csg_cylinder(vec3 p, float radius, float halfHeight, float rounding) {
    float rho = length(p.xz);
    vec2 q = vec2(rho - (radius - rounding), abs(p.y) - (halfHeight - rounding));
    vec2 radial = rho > 0.0 ? p.xz / rho : vec2(1.0, 0.0);
    float sy = p.y < 0.0 ? -1.0 : 1.0;
    float m = max(q.x, q.y);
    float d;
    vec2 g;
    if (m > 0.0) {
        vec2 qp = max(q, vec2(0.0));
        float l = length(qp);
        d = l;
        g = qp / l;
    } else {
        d = m;
        g = q.x >= q.y ? vec2(1.0, 0.0) : vec2(0.0, 1.0);
    }
    return vec4(d - rounding, g.x * radial.x, g.y * sy, g.x * radial.y);
}

// Primitive i at tree point p. clampVoxel > 0: distance clamped to +-(band * voxel + reach).
CsgValue csg_primitive(int i, vec3 p, float clampVoxel) {
    vec4 head = u_csg_primitives[4 * i];
    vec4 size = u_csg_primitives[4 * i + 1];
    vec4 q = u_csg_primitives[4 * i + 2];
    vec4 tail = u_csg_primitives[4 * i + 3];
    vec3 local = csg_rotate(vec4(-q.xyz, q.w), p - head.xyz);
    int shape = int(head.w + 0.5);
    vec4 dg;
    if (shape == CSG_SPHERE) dg = csg_sphere(local, size.x);
    else if (shape == CSG_BOX) dg = csg_box(local, size.xyz, size.w);
    else if (shape == CSG_TORUS) dg = csg_torus(local, size.x, size.y);
    else if (shape == CSG_CYLINDER) dg = csg_cylinder(local, size.x, size.y, size.w);
    else dg = vec4(local.y, 0.0, 1.0, 0.0);
    CsgValue v;
    v.d = dg.x;
    v.g = csg_rotate(q, dg.yzw);
    v.c = tail.rgb;
    if (clampVoxel > 0.0) {
        float limit = u_csg_params.w * clampVoxel + tail.w;
        if (abs(v.d) > limit) {
            v.d = v.d < 0.0 ? -limit : limit;
            v.g = vec3(0.0);
        }
    }
    return v;
}

CsgValue csg_combine(int op, CsgValue a, CsgValue b, float k) {
    if (op == CSG_UNION) return a.d <= b.d ? a : b;
    if (op == CSG_INTERSECTION) return a.d >= b.d ? a : b;
    if (op == CSG_SUBTRACTION) {
        if (a.d >= -b.d) return a;
        CsgValue r;
        r.d = -b.d;
        r.g = -b.g;
        r.c = b.c;  // the cut face takes the cutter's colour
        return r;
    }
    // Polynomial smooth minimum: d = mix(b, a, h) - k h (1 - h), within k/4 below min(a, b) and
    // equal to it where |a - b| >= k. Its derivative in a is h exactly, so the gradient (and the
    // colour) blend with the same weight.
    float h = clamp(0.5 + 0.5 * (b.d - a.d) / k, 0.0, 1.0);
    CsgValue r;
    r.d = mix(b.d, a.d, h) - k * h * (1.0 - h);
    r.g = mix(b.g, a.g, h);
    r.c = mix(b.c, a.c, h);
    return r;
}

CsgValue csg_eval(vec3 p, float clampVoxel) {
    if (u_csg_operation_count == 0) return csg_primitive(0, p, clampVoxel);
    CsgValue results[CSG_MAX_OPERATIONS];
    for (int n = 0; n < u_csg_operation_count; ++n) {
        ivec4 o = u_csg_operations[n];
        CsgValue a = o.y >= 0 ? csg_primitive(o.y, p, clampVoxel) : results[-1 - o.y];
        CsgValue b = o.z >= 0 ? csg_primitive(o.z, p, clampVoxel) : results[-1 - o.z];
        results[n] = csg_combine(o.x, a, b, u_csg_k[n]);
    }
    return results[u_csg_operation_count - 1];
}

// Node oracle. The field is 1-Lipschitz (exact primitive distances; min, max, negation and the
// polynomial smooth minimum, whose gradient is a convex combination of its operands', keep the
// bound), so over the node grown by one voxel (its brick border) it stays within r of its value
// at the centre, r the grown node's half-diagonal: d(centre) > r -> no coverage anywhere below:
// EMPTY. d(centre) < -(r + bandInside voxels) -> fully covered and no normal stored: CONSTANT
// (colour at the centre). No k/4 correction is needed here, since the smooth minimum is itself
// evaluated; k/4 enters the scene's bounds (csgSceneBounds).
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    float voxel = boxSize / float(GV_BRICK_SIZE);
    float r = 0.8660254 * (boxSize + 2.0 * voxel);
    vec3 centre = boxMin + 0.5 * boxSize;
    CsgValue v = csg_eval(centre, 0.0);
    if (v.d > r) return GV_ANSWER_EMPTY;
    if (v.d < -(r + u_csg_params.y * voxel)) {
        constantValue = packUnorm4x8(vec4(csg_eval(centre, voxel).c, 1.0));
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    CsgValue v = csg_eval(p, voxelSize);
    float coverage = clamp(u_csg_params.x - v.d / voxelSize, 0.0, 1.0);
    float u = v.d / voxelSize;
    float len = length(v.g);
    vec3 n = u > -u_csg_params.y && u < u_csg_params.z && len > 1e-6 ? v.g / len : vec3(0.0);
    channels[0] = vec4(v.c * coverage, coverage);  // premultiplied
    channels[1] = vec4(n * 0.5 + 0.5, 1.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}
