#include "mandelbulb.hpp"

#include <gv/error.hpp>
#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>

#include "harness.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace gvexample {

namespace {

const char* kMandelbulbGlsl =
#include "mandelbulb.glsl.inc"
    ;

float smoothstep(float e0, float e1, float x) {
    const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

} // namespace

float mandelbulbEstimate(const MandelbulbParams& m, const glm::vec3& p, float* trapOut) {
    const glm::vec3 c = (glm::vec3(p.x, p.z, p.y) - 0.5f) * m.fractalScale;
    glm::vec3 z = c;
    float dr = 1.0f;
    float r = glm::length(z);
    float trap = r;
    bool escaped = false;
    for (int i = 0; i < m.iterations; ++i) {
        if (r > m.bailout) {
            escaped = true;
            break;
        }
        float theta = r > 0.0f ? std::acos(std::clamp(z.z / r, -1.0f, 1.0f)) : 0.0f;
        float phi = std::atan2(z.y, z.x);
        const float rp1 = std::pow(r, m.power - 1.0f);
        dr = m.power * rp1 * dr + 1.0f;
        theta *= m.power;
        phi *= m.power;
        z = (rp1 * r) * glm::vec3(std::sin(theta) * std::cos(phi), std::sin(phi) * std::sin(theta), std::cos(theta)) + c;
        r = glm::length(z);
        trap = std::min(trap, r);
    }
    if (!escaped && r > m.bailout) escaped = true;
    if (trapOut) *trapOut = std::clamp(trap, 0.0f, 1.0f);
    if (!escaped) return 0.0f;
    return 0.5f * std::log(r) * r / dr / m.fractalScale;
}

glm::vec3 mandelbulbColour(const MandelbulbParams& m, float trap) {
    const glm::vec3 c = glm::mix(m.colourNear, m.colourFar, smoothstep(0.45f, 0.8f, trap));
    return glm::mix(c, m.colourRim, smoothstep(0.8f, 1.0f, trap));
}

glm::vec4 mandelbulbVoxel(const MandelbulbParams& m, const glm::vec3& p, float voxelSize) {
    float trap = 0.0f;
    const float de = mandelbulbEstimate(m, p, &trap);
    const float alpha = std::clamp(1.0f - de / voxelSize, 0.0f, 1.0f);
    return glm::vec4(mandelbulbColour(m, trap) * alpha, alpha);
}

bool mandelbulbNodeEmpty(const MandelbulbParams& m, const gv::NodeBox& box, uint32_t brickSize, uint32_t branching) {
    const float de = mandelbulbEstimate(m, box.min + 0.5f * box.size);
    const float voxel = box.size / float(brickSize);
    const float reach = 0.8660254f * (box.size + 2.0f * voxel) + float(branching) * voxel;
    return de > m.emptySafety * reach;
}

float mandelbulbTrace(const MandelbulbParams& m, const glm::vec3& origin, const glm::vec3& dir, float t0, float t1,
                      float epsilon, int maxSteps) {
    float t = t0;
    for (int i = 0; i < maxSteps && t <= t1; ++i) {
        const float de = mandelbulbEstimate(m, origin + t * dir);
        if (de < epsilon) return t;
        t += de;
    }
    return -1.0f;
}

std::string MandelbulbGpuProducer::glsl() const { return kMandelbulbGlsl; }

void MandelbulbGpuProducer::setUniforms(const gv::gl::Program& program) const {
    glUniform1f(program.uniform("u_mb_power"), p_.power);
    glUniform1i(program.uniform("u_mb_iterations"), p_.iterations);
    glUniform1f(program.uniform("u_mb_bailout"), p_.bailout);
    glUniform1f(program.uniform("u_mb_fractal_scale"), p_.fractalScale);
    glUniform1f(program.uniform("u_mb_empty_safety"), p_.emptySafety);
    glUniform3fv(program.uniform("u_mb_colour_near"), 1, &p_.colourNear.x);
    glUniform3fv(program.uniform("u_mb_colour_far"), 1, &p_.colourFar.x);
    glUniform3fv(program.uniform("u_mb_colour_rim"), 1, &p_.colourRim.x);
}

void configureMandelbulbTree(gv::VolumeDesc& desc) {
    desc.tree.channels = {{gv::ChannelFormat::RGBA8, "color"}};
    desc.shading.normals = gv::NormalSource::Gradient;
    desc.shading.gradientSign = -1.0f;  // opacity grows inwards
}

gv::Camera ZoomPath::camera(float s, float aspect) const {
    s = std::clamp(s, 0.0f, 1.0f);
    const float e = smoothstep(0.0f, 1.0f, s);
    const float d = startDistance * std::pow(endDistance / startDistance, e);
    const glm::vec3 away = glm::normalize(startEye - target);
    const glm::vec3 eye = target + away * d;
    const glm::vec3 centre = glm::vec3(model * glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
    const glm::vec3 look = glm::mix(centre, target, smoothstep(0.0f, 0.5f, s));
    gv::Camera c;
    c.model = model;
    c.view = glm::lookAt(eye, look, glm::vec3(0.0f, 1.0f, 0.0f));
    // The near plane follows the distance (the renderer's rays start on it).
    const float nearPlane = std::clamp(0.25f * d, 1e-6f, 0.05f);
    c.projection = glm::perspective(fovY, aspect, nearPlane, 50.0f);
    return c;
}

ZoomPath makeZoomPath(const MandelbulbParams& m, float azimuthDeg, float elevationDeg, float distance,
                      const glm::vec3& aimTree, int height, uint32_t endLevel, uint32_t brickSize) {
    const gv::Camera orbit = orbitCamera(azimuthDeg, elevationDeg, distance, 1.0f);
    ZoomPath z;
    z.model = orbit.model;
    const glm::mat4 treeFromWorld = glm::inverse(orbit.model);
    z.startEye = glm::vec3(glm::inverse(orbit.view) * glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    const glm::vec3 eyeTree = glm::vec3(treeFromWorld * glm::vec4(z.startEye, 1.0f));
    const glm::vec3 dir = glm::normalize(aimTree - eyeTree);
    // March from where the ray enters the unit cube: near 1, float t resolves the 1e-6 threshold
    // (from a distant eye, steps below the spacing of t would stall).
    const glm::vec3 inv = 1.0f / dir;
    const glm::vec3 a = -eyeTree * inv, b = (1.0f - eyeTree) * inv;
    const glm::vec3 lo = glm::min(a, b), hi = glm::max(a, b);
    const float tEnter = std::max(std::max(lo.x, lo.y), std::max(lo.z, 0.0f));
    const float tExit = std::min(std::min(hi.x, hi.y), hi.z);
    const glm::vec3 start = eyeTree + tEnter * dir;
    const float t = tExit > tEnter ? mandelbulbTrace(m, start, dir, 0.0f, tExit - tEnter, 1e-6f, 100000) : -1.0f;
    if (t < 0.0f)
        throw gv::Error(gv::ErrorCode::BadArgument, "mandelbulb zoom: the ray from the orbit eye towards the aim point "
                                                    "misses the bulb; try another orbit (--azimuth, --elevation, --distance)");
    z.target = glm::vec3(orbit.model * glm::vec4(start + t * dir, 1.0f));
    z.startDistance = glm::length(z.startEye - z.target);
    // ceil(lod) = endLevel with lod = endLevel - 0.5 = log2(1 / (B * cone)), cone = the pixel
    // footprint in tree units at the target.
    const float cone = std::exp2(-(float(endLevel) - 0.5f)) / float(brickSize);
    const float pixelAngle = 2.0f * std::tan(0.5f * z.fovY) / float(height);
    const float treeDistance = cone / pixelAngle;
    const float worldPerTree = glm::length(glm::vec3(orbit.model[0]));
    z.endDistance = std::min(z.startDistance, treeDistance * worldPerTree);
    return z;
}

glm::vec3 defaultZoomAim() { return glm::vec3(0.47f, 0.56f, 0.52f); }

uint32_t deepestBrickLevel(const gv::Volume& volume) {
    const gv::CacheManager& cache = volume.cache();
    uint32_t deepest = 0;
    for (uint32_t s = 1; s < cache.slotEnd(); ++s) {
        const gv::NodeId owner = cache.slotOwner(gv::SlotId{s});
        if (owner.index != gv::kNoNode.index) deepest = std::max(deepest, cache.nodeLevel(owner));
    }
    return deepest;
}

} // namespace gvexample
