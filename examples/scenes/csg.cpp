#include "csg.hpp"

#include <gv/error.hpp>
#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/layout.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>

namespace gvexample {

namespace {

const char* kCsgGlsl =
#include "csg.glsl.inc"
    ;

[[noreturn]] void fail(const std::string& message) { throw gv::Error(gv::ErrorCode::BadArgument, message); }

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// v rotated by unit quaternion q (x, y, z, w): the formula csg_rotate uses.
glm::vec3 rotate(const glm::vec4& q, const glm::vec3& v) {
    const glm::vec3 u(q.x, q.y, q.z);
    return v + 2.0f * glm::cross(u, glm::cross(u, v) + q.w * v);
}

glm::vec4 quatWords(const glm::quat& q) {
    const glm::quat n = glm::normalize(q);
    return {n.x, n.y, n.z, n.w};
}

// The rotation taking +y to unit n (the shortest arc).
glm::quat rotationFromUp(const glm::vec3& normal) {
    const glm::vec3 up(0.0f, 1.0f, 0.0f), n = glm::normalize(normal);
    const float c = glm::dot(up, n);
    if (c > 0.999999f) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    if (c < -0.999999f) return glm::angleAxis(3.14159265f, glm::vec3(1.0f, 0.0f, 0.0f));
    return glm::angleAxis(std::acos(c), glm::normalize(glm::cross(up, n)));
}

float mixf(float x, float y, float a) { return x * (1.0f - a) + y * a; }
glm::vec3 mix3(const glm::vec3& x, const glm::vec3& y, float a) { return x * (1.0f - a) + y * a; }

// Distance (x) and gradient (yzw) in the local frame: twins of csg_sphere ... in csg.glsl.
glm::vec4 sdSphere(const glm::vec3& p, float r) {
    const float l = glm::length(p);
    const glm::vec3 g = l > 0.0f ? p / l : glm::vec3(0.0f, 1.0f, 0.0f);
    return {l - r, g};
}

glm::vec4 sdBox(const glm::vec3& p, const glm::vec3& h, float rounding) {
    const glm::vec3 s(p.x < 0.0f ? -1.0f : 1.0f, p.y < 0.0f ? -1.0f : 1.0f, p.z < 0.0f ? -1.0f : 1.0f);
    const glm::vec3 q = glm::abs(p) - (h - rounding);
    const float m = std::max(q.x, std::max(q.y, q.z));
    if (m > 0.0f) {
        const glm::vec3 qp = glm::max(q, glm::vec3(0.0f));
        const float l = glm::length(qp);
        return {l - rounding, s * (qp / l)};
    }
    const glm::vec3 axis = q.x >= q.y && q.x >= q.z ? glm::vec3(1, 0, 0) : (q.y >= q.z ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1));
    return {m - rounding, s * axis};
}

glm::vec4 sdTorus(const glm::vec3& p, float ring, float tube) {
    const float rho = glm::length(glm::vec2(p.x, p.z));
    const glm::vec2 q(rho - ring, p.y);
    const float l = glm::length(q);
    const glm::vec2 radial = rho > 0.0f ? glm::vec2(p.x, p.z) / rho : glm::vec2(1.0f, 0.0f);
    const glm::vec3 g = l > 0.0f ? glm::vec3(q.x * radial.x, q.y, q.x * radial.y) / l : glm::vec3(0.0f, 1.0f, 0.0f);
    return {l - tube, g};
}

glm::vec4 sdCylinder(const glm::vec3& p, float radius, float halfHeight, float rounding) {
    const float rho = glm::length(glm::vec2(p.x, p.z));
    const glm::vec2 q(rho - (radius - rounding), std::abs(p.y) - (halfHeight - rounding));
    const glm::vec2 radial = rho > 0.0f ? glm::vec2(p.x, p.z) / rho : glm::vec2(1.0f, 0.0f);
    const float sy = p.y < 0.0f ? -1.0f : 1.0f;
    const float m = std::max(q.x, q.y);
    float d;
    glm::vec2 g;
    if (m > 0.0f) {
        const glm::vec2 qp = glm::max(q, glm::vec2(0.0f));
        const float l = glm::length(qp);
        d = l;
        g = qp / l;
    } else {
        d = m;
        g = q.x >= q.y ? glm::vec2(1.0f, 0.0f) : glm::vec2(0.0f, 1.0f);
    }
    return {d - rounding, g.x * radial.x, g.y * sy, g.x * radial.y};
}

float maxBand(const CsgShadingParams& params) { return std::max(params.bandInside, params.bandOutside); }

// Per primitive, the blend reach of csgBlendReach (all primitives in one pass).
std::vector<float> blendReaches(const CsgScene& scene) {
    std::vector<float> prim(scene.primitives.size(), 0.0f), op(scene.operations.size(), 0.0f);
    for (size_t n = scene.operations.size(); n-- > 0;) {
        const CsgOperation& o = scene.operations[n];
        const float below = op[n] + (o.op == CsgOp::SmoothUnion ? 1.25f * o.k : 0.0f);
        for (const CsgRef& r : {o.a, o.b}) {
            float& slot = r.operation ? op[r.index] : prim[r.index];
            slot = std::max(slot, below);
        }
    }
    return prim;
}

CsgValue evalPrimitive(const CsgPrimitive& prim, float reach, const glm::vec3& p, float clampVoxel, float band) {
    const glm::vec4 q = quatWords(prim.orientation);
    const glm::vec3 local = rotate(glm::vec4(-q.x, -q.y, -q.z, q.w), p - prim.centre);
    glm::vec4 dg(0.0f);
    switch (prim.shape) {
    case CsgShape::Sphere: dg = sdSphere(local, prim.size.x); break;
    case CsgShape::Box: dg = sdBox(local, glm::vec3(prim.size), prim.size.w); break;
    case CsgShape::Torus: dg = sdTorus(local, prim.size.x, prim.size.y); break;
    case CsgShape::Cylinder: dg = sdCylinder(local, prim.size.x, prim.size.y, prim.size.w); break;
    case CsgShape::Plane: dg = glm::vec4(local.y, 0.0f, 1.0f, 0.0f); break;
    }
    CsgValue v;
    v.distance = dg.x;
    v.gradient = rotate(q, glm::vec3(dg.y, dg.z, dg.w));
    v.colour = prim.colour;
    if (clampVoxel > 0.0f) {
        const float limit = band * clampVoxel + reach;
        if (std::abs(v.distance) > limit) {
            v.distance = v.distance < 0.0f ? -limit : limit;
            v.gradient = glm::vec3(0.0f);
        }
    }
    return v;
}

CsgValue combine(CsgOp op, const CsgValue& a, const CsgValue& b, float k) {
    switch (op) {
    case CsgOp::Union: return a.distance <= b.distance ? a : b;
    case CsgOp::Intersection: return a.distance >= b.distance ? a : b;
    case CsgOp::Subtraction:
        if (a.distance >= -b.distance) return a;
        return CsgValue{-b.distance, -b.gradient, b.colour};
    case CsgOp::SmoothUnion: break;
    }
    const float h = std::clamp(0.5f + 0.5f * (b.distance - a.distance) / k, 0.0f, 1.0f);
    CsgValue r;
    r.distance = mixf(b.distance, a.distance, h) - k * h * (1.0f - h);
    r.gradient = mix3(b.gradient, a.gradient, h);
    r.colour = mix3(b.colour, a.colour, h);
    return r;
}

CsgValue evaluate(const CsgScene& scene, const std::vector<float>& reach, const glm::vec3& p, float clampVoxel,
                  float band) {
    if (scene.operations.empty()) return evalPrimitive(scene.primitives[0], reach[0], p, clampVoxel, band);
    CsgValue results[CsgScene::kMaxOperations];
    for (size_t n = 0; n < scene.operations.size(); ++n) {
        const CsgOperation& o = scene.operations[n];
        auto operand = [&](const CsgRef& r) {
            return r.operation ? results[r.index] : evalPrimitive(scene.primitives[r.index], reach[r.index], p, clampVoxel, band);
        };
        results[n] = combine(o.op, operand(o.a), operand(o.b), o.k);
    }
    return results[scene.operations.size() - 1];
}

bool meets(const gv::NodeBox& node, const CsgBox& box) {
    return !box.empty() && glm::all(glm::lessThanEqual(node.min, box.max)) &&
           glm::all(glm::greaterThanEqual(node.min + node.size, box.min));
}

glm::vec3 localExtent(const CsgPrimitive& p) {
    switch (p.shape) {
    case CsgShape::Sphere: return glm::vec3(p.size.x);
    case CsgShape::Box: return glm::vec3(p.size);
    case CsgShape::Torus: return glm::vec3(p.size.x + p.size.y, p.size.y, p.size.x + p.size.y);
    case CsgShape::Cylinder: return glm::vec3(p.size.x, p.size.y, p.size.x);
    case CsgShape::Plane: break;
    }
    return glm::vec3(0.0f);
}

} // namespace

// [SECTION] Scene description

CsgPrimitive CsgPrimitive::sphere(const glm::vec3& centre, float radius, const glm::vec3& colour) {
    CsgPrimitive p;
    p.shape = CsgShape::Sphere;
    p.centre = centre;
    p.size = glm::vec4(radius, 0.0f, 0.0f, 0.0f);
    p.colour = colour;
    return p;
}

CsgPrimitive CsgPrimitive::box(const glm::vec3& centre, const glm::vec3& halfExtents, float rounding,
                               const glm::vec3& colour, const glm::quat& orientation) {
    CsgPrimitive p;
    p.shape = CsgShape::Box;
    p.centre = centre;
    p.size = glm::vec4(halfExtents, rounding);
    p.orientation = orientation;
    p.colour = colour;
    return p;
}

CsgPrimitive CsgPrimitive::torus(const glm::vec3& centre, float ringRadius, float tubeRadius, const glm::vec3& colour,
                                 const glm::quat& orientation) {
    CsgPrimitive p;
    p.shape = CsgShape::Torus;
    p.centre = centre;
    p.size = glm::vec4(ringRadius, tubeRadius, 0.0f, 0.0f);
    p.orientation = orientation;
    p.colour = colour;
    return p;
}

CsgPrimitive CsgPrimitive::cylinder(const glm::vec3& centre, float radius, float halfHeight, float rounding,
                                    const glm::vec3& colour, const glm::quat& orientation) {
    CsgPrimitive p;
    p.shape = CsgShape::Cylinder;
    p.centre = centre;
    p.size = glm::vec4(radius, halfHeight, 0.0f, rounding);
    p.orientation = orientation;
    p.colour = colour;
    return p;
}

CsgPrimitive CsgPrimitive::plane(const glm::vec3& point, const glm::vec3& normal, const glm::vec3& colour) {
    CsgPrimitive p;
    p.shape = CsgShape::Plane;
    p.centre = point;
    p.size = glm::vec4(0.0f);
    p.orientation = rotationFromUp(normal);
    p.colour = colour;
    return p;
}

CsgRef CsgScene::add(const CsgPrimitive& p) {
    primitives.push_back(p);
    return CsgRef{uint32_t(primitives.size() - 1), false};
}

CsgRef CsgScene::combine(CsgOp op, CsgRef a, CsgRef b, float k) {
    operations.push_back(CsgOperation{op, a, b, k});
    return CsgRef{uint32_t(operations.size() - 1), true};
}

CsgRef CsgScene::root() const {
    return operations.empty() ? CsgRef{0, false} : CsgRef{uint32_t(operations.size() - 1), true};
}

void CsgScene::validate() const {
    if (primitives.empty()) fail("CsgScene: no primitive (add one with CsgScene::add)");
    if (primitives.size() > kMaxPrimitives)
        fail("CsgScene: " + std::to_string(primitives.size()) + " primitives, at most " + std::to_string(kMaxPrimitives) +
             " (the uniform arrays of csg.glsl)");
    if (operations.size() > kMaxOperations)
        fail("CsgScene: " + std::to_string(operations.size()) + " operations, at most " + std::to_string(kMaxOperations));
    for (size_t i = 0; i < primitives.size(); ++i) {
        const CsgPrimitive& p = primitives[i];
        const std::string name = "CsgScene: primitive " + std::to_string(i);
        if (!finite(p.centre) || !finite(glm::vec3(p.size)) || !std::isfinite(p.size.w) || !finite(p.colour))
            fail(name + ": centre, size and colour must be finite");
        const float q = glm::length(glm::vec4(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w));
        if (!(q > 1e-6f) || !std::isfinite(q)) fail(name + ": orientation must be a non-zero quaternion");
        switch (p.shape) {
        case CsgShape::Sphere:
            if (!(p.size.x > 0.0f)) fail(name + " (sphere): radius size.x must be > 0");
            break;
        case CsgShape::Box:
            if (!(p.size.x > 0.0f && p.size.y > 0.0f && p.size.z > 0.0f)) fail(name + " (box): half extents must be > 0");
            if (p.size.w < 0.0f || p.size.w > std::min(p.size.x, std::min(p.size.y, p.size.z)))
                fail(name + " (box): rounding size.w must lie in [0, smallest half extent]");
            break;
        case CsgShape::Torus:
            if (!(p.size.x > 0.0f && p.size.y > 0.0f)) fail(name + " (torus): ring and tube radii must be > 0");
            break;
        case CsgShape::Cylinder:
            if (!(p.size.x > 0.0f && p.size.y > 0.0f)) fail(name + " (cylinder): radius and half height must be > 0");
            if (p.size.w < 0.0f || p.size.w > std::min(p.size.x, p.size.y))
                fail(name + " (cylinder): rounding size.w must lie in [0, min(radius, half height)]");
            break;
        case CsgShape::Plane: break;
        default: fail(name + ": unknown shape " + std::to_string(uint32_t(p.shape)));
        }
    }
    for (size_t n = 0; n < operations.size(); ++n) {
        const CsgOperation& o = operations[n];
        const std::string name = "CsgScene: operation " + std::to_string(n);
        if (uint32_t(o.op) > uint32_t(CsgOp::SmoothUnion)) fail(name + ": unknown op " + std::to_string(uint32_t(o.op)));
        for (const CsgRef& r : {o.a, o.b}) {
            if (r.operation && r.index >= n)
                fail(name + ": operand refers to operation " + std::to_string(r.index) + ", not an earlier one");
            if (!r.operation && r.index >= primitives.size())
                fail(name + ": operand refers to primitive " + std::to_string(r.index) + " of " +
                     std::to_string(primitives.size()));
        }
        if (o.op == CsgOp::SmoothUnion && !(o.k > 0.0f && std::isfinite(o.k)))
            fail(name + " (smooth union): k must be a finite radius > 0");
    }
}

CsgScene defaultCsgScene() {
    CsgScene s;
    const glm::vec3 up(0.0f, 1.0f, 0.0f);
    const float top = 0.30f;  // the plinth's top
    const CsgRef plane = s.add(CsgPrimitive::plane({0.5f, top, 0.5f}, up, {0.66f, 0.69f, 0.74f}));
    const CsgRef plinth = s.add(CsgPrimitive::cylinder({0.5f, top - 0.10f, 0.5f}, 0.46f, 0.12f, 0.02f, {0.38f, 0.41f, 0.50f}));
    const glm::quat boxTurn = glm::angleAxis(glm::radians(25.0f), up);
    const glm::vec3 boxCentre(0.41f, top + 0.15f, 0.45f);
    const CsgRef box = s.add(CsgPrimitive::box(boxCentre, glm::vec3(0.15f), 0.025f, {0.86f, 0.40f, 0.24f}, boxTurn));
    // The bite: a sphere centred near the box's upper corner facing the default camera.
    const glm::vec3 corner = boxCentre + boxTurn * glm::vec3(0.11f, 0.11f, 0.11f);
    const CsgRef bite = s.add(CsgPrimitive::sphere(corner, 0.13f, {0.98f, 0.80f, 0.30f}));
    // A standing ring through the box's right face, blended into it.
    const glm::quat stand = glm::angleAxis(glm::radians(-20.0f), up) * glm::angleAxis(glm::radians(75.0f), glm::vec3(1, 0, 0));
    const CsgRef torus = s.add(CsgPrimitive::torus({0.60f, top + 0.15f, 0.57f}, 0.12f, 0.04f, {0.16f, 0.60f, 0.66f}, stand));
    const CsgRef pillar = s.add(CsgPrimitive::cylinder({0.74f, top + 0.19f, 0.30f}, 0.06f, 0.19f, 0.015f, {0.92f, 0.89f, 0.80f}));
    const CsgRef floor = s.intersect(plinth, plane);
    const CsgRef carved = s.subtract(box, bite);
    const CsgRef blob = s.smoothUnite(carved, torus, 0.08f);
    const CsgRef standing = s.unite(blob, pillar);
    s.unite(floor, standing);
    s.validate();
    return s;
}

// [SECTION] Field

CsgValue csgEvaluate(const CsgScene& scene, const glm::vec3& p, float clampVoxel, const CsgShadingParams& params) {
    return evaluate(scene, blendReaches(scene), p, clampVoxel, maxBand(params));
}

// Why the normal band is enough. The renderer reads normals only for samples whose interpolated
// coverage exceeds 1e-4, from the 8 voxels around the sample. Such a sample has a voxel with
// coverage > 0 (distance < -0.25 voxel) within sqrt(3) voxels, so its 8 voxels lie below
// -0.25 + 1.73 < 2 voxels (bandOutside). Inside, a ray stops at the first sample whose 8 voxels
// are all fully covered (opacity 1 per voxel); that sample lies within a step (<= 1 voxel) of one
// that still saw a voxel above -1.25 voxels, so its nearest voxel lies above
// -1.25 - 1 - 1.73 - 0.87 > -5 voxels (bandInside): every shaded sample keeps a stored normal.
void csgVoxel(const CsgScene& scene, const glm::vec3& p, float voxelSize, glm::vec4& colour, glm::vec4& normal,
              const CsgShadingParams& params) {
    const CsgValue v = csgEvaluate(scene, p, voxelSize, params);
    const float coverage = std::clamp(params.rampOffset - v.distance / voxelSize, 0.0f, 1.0f);
    const float u = v.distance / voxelSize;
    const float len = glm::length(v.gradient);
    const glm::vec3 n = u > -params.bandInside && u < params.bandOutside && len > 1e-6f ? v.gradient / len : glm::vec3(0.0f);
    colour = glm::vec4(v.colour * coverage, coverage);
    normal = glm::vec4(n * 0.5f + 0.5f, 1.0f);
}

gv::NodeAnswer csgClassify(const CsgScene& scene, const gv::NodeBox& box, const CsgShadingParams& params) {
    const float voxel = box.voxelSize;
    const float r = 0.8660254f * (box.size + 2.0f * voxel);
    const glm::vec3 centre = box.min + 0.5f * box.size;
    const CsgValue v = csgEvaluate(scene, centre, 0.0f, params);
    if (v.distance > r) return gv::NodeAnswer::empty();
    if (v.distance < -(r + params.bandInside * voxel))
        return gv::NodeAnswer::constant(gv::packUnorm4x8(glm::vec4(csgEvaluate(scene, centre, voxel, params).colour, 1.0f)));
    return gv::NodeAnswer::data();
}

float csgTrace(const CsgScene& scene, const glm::vec3& origin, const glm::vec3& dir, float t0, float t1, float epsilon,
               int maxSteps) {
    const std::vector<float> reach = blendReaches(scene);
    float t = t0;
    for (int i = 0; i < maxSteps && t <= t1; ++i) {
        const float d = evaluate(scene, reach, origin + t * dir, 0.0f, 0.0f).distance;
        if (d < epsilon) return t;
        t += d;
    }
    return -1.0f;
}

// [SECTION] Bounds

CsgBox CsgBox::united(const CsgBox& o) const {
    if (empty()) return o;
    if (o.empty()) return *this;
    return CsgBox{glm::min(min, o.min), glm::max(max, o.max)};
}

CsgBox CsgBox::intersected(const CsgBox& o) const {
    if (empty() || o.empty()) return CsgBox{};
    return CsgBox{glm::max(min, o.min), glm::min(max, o.max)};
}

CsgBox csgPrimitiveBounds(const CsgPrimitive& p) {
    const glm::mat3 r = glm::mat3_cast(glm::normalize(p.orientation));
    if (p.shape != CsgShape::Plane) {
        const glm::vec3 e = localExtent(p);
        // Extent of the rotated local box along each tree axis: |R| e.
        glm::vec3 half(0.0f);
        for (int col = 0; col < 3; ++col) half += glm::abs(r[col]) * e[col];
        return CsgBox{p.centre - half, p.centre + half};
    }
    // A half-space: the corners of the unit cube below the plane and the points where the cube's
    // edges cross it.
    const glm::vec3 n = r[1];
    auto f = [&](const glm::vec3& q) { return glm::dot(q - p.centre, n); };
    CsgBox out;
    auto include = [&](const glm::vec3& q) { out = out.united(CsgBox{q, q}); };
    for (int c = 0; c < 8; ++c) {
        const glm::vec3 a(float(c & 1), float((c >> 1) & 1), float((c >> 2) & 1));
        if (f(a) <= 0.0f) include(a);
        for (int axis = 0; axis < 3; ++axis) {
            if (a[axis] != 0.0f) continue;
            glm::vec3 b = a;
            b[axis] = 1.0f;
            const float fa = f(a), fb = f(b);
            if ((fa < 0.0f) != (fb < 0.0f)) include(a + (b - a) * (fa / (fa - fb)));
        }
    }
    return out;
}

CsgBox csgSceneBounds(const CsgScene& scene) {
    const CsgBox cube{glm::vec3(0.0f), glm::vec3(1.0f)};
    if (scene.operations.empty()) return csgPrimitiveBounds(scene.primitives[0]).intersected(cube);
    std::vector<CsgBox> results(scene.operations.size());
    for (size_t n = 0; n < scene.operations.size(); ++n) {
        const CsgOperation& o = scene.operations[n];
        auto bounds = [&](const CsgRef& r) { return r.operation ? results[r.index] : csgPrimitiveBounds(scene.primitives[r.index]); };
        const CsgBox a = bounds(o.a), b = bounds(o.b);
        switch (o.op) {
        case CsgOp::Union: results[n] = a.united(b); break;
        case CsgOp::Intersection: results[n] = a.intersected(b); break;
        case CsgOp::Subtraction: results[n] = a; break;
        case CsgOp::SmoothUnion: results[n] = a.grown(0.25f * o.k).united(b.grown(0.25f * o.k)); break;
        }
    }
    return results.back().intersected(cube);
}

float csgBlendReach(const CsgScene& scene, uint32_t primitive) {
    if (primitive >= scene.primitives.size()) fail("csgBlendReach: primitive " + std::to_string(primitive) + " out of range");
    return blendReaches(scene)[primitive];
}

// [SECTION] Edits

namespace {

struct EditRegion {
    CsgBox changed;   // the primitive's bounds before and after
    float reach = 0;  // blend reach (the larger of before and after)
    float band = 0;   // voxels: what a voxel's value depends on, plus the border's half voxel
};

EditRegion editRegion(const CsgScene& before, const CsgScene& after, uint32_t primitive, const CsgShadingParams& params) {
    if (primitive >= before.primitives.size() || primitive >= after.primitives.size())
        fail("invalidateCsgEdit: primitive " + std::to_string(primitive) + " out of range");
    EditRegion e;
    e.changed = csgPrimitiveBounds(before.primitives[primitive]).united(csgPrimitiveBounds(after.primitives[primitive]));
    e.reach = std::max(csgBlendReach(before, primitive), csgBlendReach(after, primitive));
    e.band = maxBand(params) + 0.5f;
    return e;
}

float voxelAt(const gv::TreeLayout& layout, uint32_t level) {
    return 1.0f / (float(layout.desc.brickSize) * std::pow(float(layout.desc.branching), float(level)));
}

} // namespace

CsgBox csgEditBox(const CsgScene& before, const CsgScene& after, uint32_t primitive, float voxel,
                  const CsgShadingParams& params) {
    const EditRegion e = editRegion(before, after, primitive, params);
    return e.changed.grown(e.band * voxel + e.reach + 1e-5f);
}

// Which nodes an edit makes stale. Voxels store csgEvaluate with every primitive distance clamped
// to +-(band voxels + reach), which equals the unclamped field wherever the result can matter
// (within the band, the clamp never binds on the operand that decides a min/max; a smooth union
// needs its operands exact 1.25 k further out). Outside the primitive's old and new bounds grown
// by that clamp, its clamped distance is the clamp value both before and after, so nothing a
// voxel stores changes there. A node's brick holds voxels half a voxel beyond its box; a node of
// level L is stale when its box meets the bounds grown by (band + 0.5) voxels of L + reach.
// An empty or constant node stores no voxel: it becomes wrong only where the solid itself
// appears or disappears, within the bounds grown by half a voxel of L + reach.
//
// Volume::invalidate takes one box for every level. The first call uses the margin of the deepest
// level holding a brick (most bricks sit there); it also reaches every node that meets its box.
// AllLevels then gives each coarser node that only its own, wider margin reaches a call of its
// own, at a point strictly inside it: such a point meets only the node, its ancestors (stale too:
// they contain it) and the chain of descendants around the point, which is steered through
// non-constant children so that it drops no tile unless a whole tile on the way is constant (a
// constant node meeting the box makes Volume::invalidate drop its parent's whole subtree for the
// oracle to classify it again).
uint32_t invalidateCsgEdit(gv::Volume& volume, const CsgScene& before, const CsgScene& after, uint32_t primitive,
                           CsgInvalidation mode, const CsgShadingParams& params) {
    const EditRegion e = editRegion(before, after, primitive, params);
    if (e.changed.empty()) return 0;
    const gv::TreeLayout& layout = volume.layout();
    const gv::CacheManager& cache = volume.cache();
    uint32_t deepest = 0;
    for (uint32_t slot = 1; slot < cache.slotEnd(); ++slot) {
        const gv::NodeId owner = cache.slotOwner(gv::SlotId{slot});
        if (owner != gv::kNoNode) deepest = std::max(deepest, cache.nodeLevel(owner));
    }
    auto dataBox = [&](uint32_t level) { return e.changed.grown(e.band * voxelAt(layout, level) + e.reach + 1e-5f); };
    auto constantBox = [&](uint32_t level) { return e.changed.grown(0.5f * voxelAt(layout, level) + e.reach + 1e-5f); };
    const CsgBox finest = dataBox(deepest);
    volume.invalidate(finest.min, finest.max);
    if (mode == CsgInvalidation::Finest) return 1;

    // Coarser nodes that the first call did not reach.
    const std::vector<uint32_t> words = volume.readNodes();
    const uint32_t npt = layout.nodesPerTile;
    std::vector<glm::vec3> points;
    std::vector<uint32_t> stack{gv::kRootNode.index};
    while (!stack.empty()) {
        const gv::NodeId node{stack.back()};
        stack.pop_back();
        const gv::NodeBox box = volume.nodeBox(node);
        if (!meets(box, dataBox(box.level))) continue;  // nor can any descendant (smaller margins, inside)
        const bool constant = (words[size_t(node.index) * gv::layout::GV_NODE_WORDS] & gv::layout::GV_NODE_CONSTANT_BIT) != 0u;
        const gv::TileId tile = cache.childTile(node);
        const bool holds = constant || cache.brickSlot(node) != gv::kNoSlot;
        const bool stale = constant ? meets(box, constantBox(box.level)) : true;
        if (holds && stale && !meets(box, finest)) {
            // A constant node must be classified again: any point inside it drops its parent's
            // tile. A data node only loses its brick: follow non-constant children (nearest the
            // edit first) down to a node without children; a point strictly inside that one
            // meets no constant node.
            gv::NodeId at = node;
            gv::NodeBox atBox = box;
            for (gv::TileId t = constant ? gv::kNoTile : tile; t != gv::kNoTile;) {
                gv::NodeId best = gv::kNoNode;
                float bestGap = std::numeric_limits<float>::max();
                for (uint32_t c = 0; c < npt; ++c) {
                    const gv::NodeId child{t.index * npt + c};
                    if ((words[size_t(child.index) * gv::layout::GV_NODE_WORDS] & gv::layout::GV_NODE_CONSTANT_BIT) != 0u)
                        continue;
                    const gv::NodeBox cb = volume.nodeBox(child);
                    const glm::vec3 q = glm::clamp(glm::clamp(cb.centre(), e.changed.min, e.changed.max), cb.min,
                                                   cb.min + cb.size);
                    const float gap = glm::length(q - glm::clamp(q, e.changed.min, e.changed.max));
                    if (gap < bestGap) {
                        bestGap = gap;
                        best = child;
                    }
                }
                if (best == gv::kNoNode) break;  // every child constant: the point drops this tile
                at = best;
                atBox = volume.nodeBox(best);
                t = cache.childTile(best);
            }
            const float inset = 1e-3f * atBox.size;
            const glm::vec3 nearest = glm::clamp(atBox.centre(), e.changed.min, e.changed.max);
            points.push_back(glm::clamp(nearest, atBox.min + inset, atBox.min + atBox.size - inset));
        }
        if (tile != gv::kNoTile)
            for (uint32_t c = 0; c < npt; ++c) stack.push_back(tile.index * npt + c);
    }
    for (const glm::vec3& p : points) volume.invalidate(p, p);
    return 1 + uint32_t(points.size());
}

// [SECTION] Producer

CsgGpuProducer::CsgGpuProducer(CsgScene scene, CsgShadingParams params) : params_(params) { setScene(std::move(scene)); }

void CsgGpuProducer::setScene(CsgScene scene) {
    scene.validate();
    scene_ = std::move(scene);
}

std::string CsgGpuProducer::glsl() const { return kCsgGlsl; }

void CsgGpuProducer::setUniforms(const gv::gl::Program& program) const {
    const std::vector<float> reach = blendReaches(scene_);
    glm::vec4 prims[CsgScene::kMaxPrimitives * 4];
    for (size_t i = 0; i < scene_.primitives.size(); ++i) {
        const CsgPrimitive& p = scene_.primitives[i];
        prims[4 * i] = glm::vec4(p.centre, float(uint32_t(p.shape)));
        prims[4 * i + 1] = p.size;
        prims[4 * i + 2] = quatWords(p.orientation);
        prims[4 * i + 3] = glm::vec4(p.colour, reach[i]);
    }
    glm::ivec4 ops[CsgScene::kMaxOperations];
    float k[CsgScene::kMaxOperations] = {};
    auto ref = [](const CsgRef& r) { return r.operation ? -1 - int(r.index) : int(r.index); };
    for (size_t n = 0; n < scene_.operations.size(); ++n) {
        const CsgOperation& o = scene_.operations[n];
        ops[n] = glm::ivec4(int(o.op), ref(o.a), ref(o.b), 0);
        k[n] = o.k;
    }
    const GLsizei primCount = GLsizei(scene_.primitives.size()), opCount = GLsizei(scene_.operations.size());
    glUniform4fv(program.uniform("u_csg_primitives"), primCount * 4, &prims[0].x);
    if (opCount > 0) {
        glUniform4iv(program.uniform("u_csg_operations"), opCount, &ops[0].x);
        glUniform1fv(program.uniform("u_csg_k"), opCount, k);
    }
    glUniform1i(program.uniform("u_csg_primitive_count"), primCount);
    glUniform1i(program.uniform("u_csg_operation_count"), opCount);
    glUniform4f(program.uniform("u_csg_params"), params_.rampOffset, params_.bandInside, params_.bandOutside,
                maxBand(params_));
}

} // namespace gvexample
