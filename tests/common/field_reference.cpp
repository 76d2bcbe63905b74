#include "common/field_reference.hpp"

#include "common/gl_fixture.hpp"
#include "common/image_check.hpp"

#include <doctest/doctest.h>

#include <gv/error.hpp>
#include <gv/image.hpp>
#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace gvtest {

namespace {

uint8_t unorm8(float v) { return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

void store(gv::Image& image, int x, int glY, const glm::vec4& v) {
    uint8_t* p = image.pixel(x, image.height - 1 - glY);  // image row 0 is the top
    for (int k = 0; k < 4; ++k) p[k] = unorm8(v[k]);
}

// Whether image pixel (x, row) differs from an 8-neighbour: alpha at all, a colour channel by
// more than `step`.
bool hasStep(const gv::Image& image, int x, int row, int step) {
    const uint8_t* p = image.pixel(x, row);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = row + dy;
            if (nx < 0 || ny < 0 || nx >= image.width || ny >= image.height) continue;
            const uint8_t* q = image.pixel(nx, ny);
            if (p[3] != q[3]) return true;
            for (int c = 0; c < 3; ++c)
                if (std::abs(int(p[c]) - int(q[c])) > step) return true;
        }
    return false;
}

int largestDifference(const uint8_t* a, const glm::vec4& b) {
    int d = 0;
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(a[c]) - int(unorm8(b[c]))));
    return d;
}

} // namespace

PixelRay pixelRay(const glm::mat4& treeFromNdc, const glm::vec2& pixel, const glm::vec2& viewport) {
    auto unproject = [&](const glm::vec2& ndc, float z) {
        const glm::vec4 h = treeFromNdc * glm::vec4(ndc, z, 1.0f);
        return glm::vec3(h) / h.w;
    };
    const glm::vec2 ndc = pixel / viewport * 2.0f - 1.0f;
    const glm::vec2 ndcNext = ndc + glm::vec2(2.0f / viewport.x, 0.0f);
    const glm::vec3 near0 = unproject(ndc, -1.0f), far0 = unproject(ndc, 1.0f);
    const glm::vec3 near1 = unproject(ndcNext, -1.0f), far1 = unproject(ndcNext, 1.0f);
    const float length0 = glm::length(far0 - near0);
    PixelRay r;
    r.origin = near0;
    r.dir = (far0 - near0) / length0;
    for (int k = 0; k < 3; ++k)
        if (std::abs(r.dir[k]) < 1e-8f) r.dir[k] = 1e-8f;  // keep 1/dir finite, as gv_ray does
    r.coneNear = glm::distance(near0, near1);
    r.coneSlope = (glm::distance(far0, far1) - r.coneNear) / length0;
    const glm::vec3 inv = 1.0f / r.dir;
    const glm::vec3 a = -r.origin * inv, b = (1.0f - r.origin) * inv;
    const glm::vec3 lo = glm::min(a, b), hi = glm::max(a, b);
    r.tMin = std::max(std::max(lo.x, lo.y), std::max(lo.z, 0.0f));
    r.tMax = std::min(std::min(hi.x, hi.y), std::min(hi.z, length0));
    return r;
}

PixelRay imagePixelRay(const gv::Camera& camera, int width, int height, int x, int row) {
    const glm::mat4 treeFromNdc = glm::inverse(camera.projection * camera.view * camera.model);
    return pixelRay(treeFromNdc, glm::vec2(float(x) + 0.5f, float(height - 1 - row) + 0.5f),
                    glm::vec2(float(width), float(height)));
}

glm::vec3 shadeDefault(const glm::vec3& colour, const glm::vec3& normal, const glm::vec3& toEye,
                       const gv::RenderOptions& options) {
    const glm::vec3 l = glm::normalize(options.lightDirection);
    const float diffuse = std::max(glm::dot(normal, l), 0.0f);
    glm::vec3 rgb = colour * (options.ambient + (1.0f - options.ambient) * diffuse);
    if (options.specular > 0.0f && diffuse > 0.0f) {
        const glm::vec3 h = glm::normalize(l + toEye);
        rgb += glm::vec3(options.specular * std::pow(std::max(glm::dot(normal, h), 0.0f), options.shininess));
    }
    return rgb;
}

// [SECTION] References

gv::Image renderSurfaceReference(const gv::Camera& camera, int width, int height, const SurfaceShader& shade,
                                 int edgeSamples, int edgeStep, size_t* raysTraced) {
    const glm::mat4 treeFromNdc = glm::inverse(camera.projection * camera.view * camera.model);
    const glm::vec2 viewport{float(width), float(height)};
    size_t rays = 0;
    // Premultiplied colour of n^2 rays spread evenly over pixel (x, y), GL y (from the bottom).
    auto samplePixel = [&](int x, int y, int n) {
        // The footprint of the whole pixel, not of the sub-sample: the renderer's cone.
        const PixelRay centre = pixelRay(treeFromNdc, glm::vec2(float(x) + 0.5f, float(y) + 0.5f), viewport);
        glm::vec4 sum(0.0f);
        for (int sy = 0; sy < n; ++sy)
            for (int sx = 0; sx < n; ++sx) {
                const glm::vec2 at(float(x) + (float(sx) + 0.5f) / float(n), float(y) + (float(sy) + 0.5f) / float(n));
                PixelRay ray = pixelRay(treeFromNdc, at, viewport);
                ray.coneNear = centre.coneNear;
                ray.coneSlope = centre.coneSlope;
                ++rays;
                glm::vec3 rgb(0.0f);
                if (ray.tMin < ray.tMax && shade(ray, rgb)) sum += glm::vec4(rgb, 1.0f);
            }
        return sum / float(n * n);
    };
    gv::Image first(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) store(first, x, y, samplePixel(x, y, 1));
    gv::Image out = first;
    if (edgeSamples > 1)
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                if (hasStep(first, x, height - 1 - y, edgeStep)) store(out, x, y, samplePixel(x, y, edgeSamples));
    if (raysTraced) *raysTraced = rays;
    return out;
}

gv::Image renderCsgReference(const gvexample::CsgScene& scene, const gv::Camera& camera, int width, int height,
                             const gv::RenderOptions& options, size_t* raysTraced) {
    auto shade = [&](const PixelRay& ray, glm::vec3& rgb) {
        const float t = gvexample::csgTrace(scene, ray.origin, ray.dir, ray.tMin, ray.tMax, 1e-5f);
        if (t < 0.0f) return false;
        const gvexample::CsgValue v = gvexample::csgEvaluate(scene, ray.origin + t * ray.dir);
        const float len = glm::length(v.gradient);
        const glm::vec3 n = len > 1e-6f ? v.gradient / len : glm::vec3(0.0f);
        rgb = shadeDefault(v.colour, n, -ray.dir, options);
        return true;
    };
    return renderSurfaceReference(camera, width, height, shade, 4, 8, raysTraced);
}

namespace {

// One invocation per pixel: the ray of gv_pixel_ray_with through its centre.
const char* kMandelbulbReferenceGlsl = R"GLSL(
#include "gv/config.glsl"
#include "gv_producer.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
// Row 0 = bottom: premultiplied colour; (t where opacity first reached 0.5 or -1, footprint there).
layout(std430, binding = 6) writeonly buffer OutColour { vec4 out_colour[]; };
layout(std430, binding = 7) writeonly buffer OutHit { vec2 out_hit[]; };
uniform mat4 u_tree_from_ndc;
uniform ivec2 u_size;
uniform vec4 u_lod;        // lod bias, max depth, brick size, aperture scale
uniform vec2 u_march;      // step factor, opacity threshold
uniform vec4 u_light;      // xyz towards the light, w ambient
uniform vec2 u_specular;   // strength, exponent

vec3 ref_unproject(vec2 ndc, float z) {
    vec4 h = u_tree_from_ndc * vec4(ndc, z, 1.0);
    return h.xyz / h.w;
}

float ref_opacity(vec3 p, float voxel) {
    float trap;
    return clamp(1.0 - mb_estimate(p, trap) / voxel, 0.0, 1.0);
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, u_size))) return;
    vec2 ndc = (vec2(pixel) + 0.5) / vec2(u_size) * 2.0 - 1.0;
    vec2 ndcNext = ndc + vec2(2.0 / float(u_size.x), 0.0);
    vec3 near0 = ref_unproject(ndc, -1.0), far0 = ref_unproject(ndc, 1.0);
    vec3 near1 = ref_unproject(ndcNext, -1.0), far1 = ref_unproject(ndcNext, 1.0);
    float len = length(far0 - near0);
    vec3 dir = (far0 - near0) / len;
    dir = mix(dir, vec3(1e-8), lessThan(abs(dir), vec3(1e-8)));
    float coneNear = distance(near0, near1);
    float coneSlope = (distance(far0, far1) - coneNear) / len;
    vec3 inv = 1.0 / dir;
    vec3 a = -near0 * inv, b = (1.0 - near0) * inv;
    vec3 lo = min(a, b), hi = max(a, b);
    float t = max(max(lo.x, lo.y), max(lo.z, 0.0));
    float t1 = min(min(hi.x, hi.y), min(hi.z, len));
    vec3 l = normalize(u_light.xyz);
    vec4 sum = vec4(0.0);
    vec2 hit = vec2(-1.0, 0.0);
    for (int i = 0; i < 8000 && t < t1 && sum.a < u_march.y; ++i) {
        vec3 p = near0 + t * dir;
        float cone = (coneNear + coneSlope * t) * u_lod.w;
        float lod = log2(1.0 / (u_lod.z * cone)) + u_lod.x;
        float voxel = 1.0 / (u_lod.z * exp2(clamp(ceil(lod), 0.0, u_lod.y)));
        float dt = max(voxel, cone) * u_march.x;
        float fineWeight = ceil(lod) <= u_lod.y ? clamp(lod - ceil(lod) + 1.0, 0.0, 1.0) : 1.0;
        float reach = fineWeight < 1.0 ? 2.0 * voxel : voxel;  // where the blended ramp begins
        float trap;
        float de = mb_estimate(p, trap);
        if (de > reach + dt) {  // no opacity within a step: skip to where the ramp may begin
            t += de - reach;
            continue;
        }
        float alpha = clamp(1.0 - de / voxel, 0.0, 1.0);
        if (fineWeight < 1.0) {
            float coarse = clamp(1.0 - de / (2.0 * voxel), 0.0, 1.0);
            alpha = mix(1.0 - sqrt(1.0 - coarse), alpha, fineWeight);
        }
        if (alpha > 1e-4) {
            // The renderer differentiates the trilinear reconstruction one voxel each way, whose
            // taps reach voxel centres two voxels away: the continuous stand-in differentiates
            // 1.25 voxels each way (measured at 256^2 against 1, 1.375 and 1.5: max deviation
            // away from edges 12 against 24, 10, 11; PSNR 34.67 dB against 33.89, 34.54, 34.11).
            float h = 1.25 * voxel;
            vec3 g = vec3(ref_opacity(p + vec3(h, 0, 0), voxel) - ref_opacity(p - vec3(h, 0, 0), voxel),
                          ref_opacity(p + vec3(0, h, 0), voxel) - ref_opacity(p - vec3(0, h, 0), voxel),
                          ref_opacity(p + vec3(0, 0, h), voxel) - ref_opacity(p - vec3(0, 0, h), voxel));
            float gl = length(g);
            vec3 n = gl > 1e-6 ? -g / gl : vec3(0.0);  // opacity grows inwards
            float diffuse = max(dot(n, l), 0.0);
            vec3 rgb = mb_colour(trap) * (u_light.w + (1.0 - u_light.w) * diffuse);
            if (u_specular.x > 0.0 && diffuse > 0.0)
                rgb += vec3(u_specular.x * pow(max(dot(n, normalize(l - dir)), 0.0), u_specular.y));
            float opacity = 1.0 - pow(max(1.0 - alpha, 0.0), min(dt, t1 - t) / voxel);
            sum.rgb += (1.0 - sum.a) * opacity * rgb;
            sum.a += (1.0 - sum.a) * opacity;
            if (hit.x < 0.0 && sum.a >= 0.5) hit = vec2(t, coneNear + coneSlope * t);
        }
        t += dt;
    }
    out_colour[pixel.y * u_size.x + pixel.x] = sum;
    out_hit[pixel.y * u_size.x + pixel.x] = hit;
}
)GLSL";

} // namespace

gv::Image renderMandelbulbReference(const gvexample::MandelbulbGpuProducer& producer, const gv::Camera& camera,
                                    int width, int height, const gv::RenderOptions& options, uint32_t maxDepth,
                                    std::vector<glm::vec2>* hits, uint32_t brickSize) {
    gv::gl::ShaderAssembler assembler = gvtest::assembler();
    assembler.addVirtualFile("gv_producer.glsl", producer.glsl());
    gv::gl::ProgramCache programs(assembler);
    const gv::gl::Program& program = programs.computeFromText("mandelbulb_reference.comp", kMandelbulbReferenceGlsl);
    program.use();
    producer.setUniforms(program);
    const glm::mat4 treeFromNdc = glm::inverse(camera.projection * camera.view * camera.model);
    glUniformMatrix4fv(program.uniform("u_tree_from_ndc"), 1, GL_FALSE, &treeFromNdc[0][0]);
    glUniform2i(program.uniform("u_size"), width, height);
    glUniform4f(program.uniform("u_lod"), options.lodBias, float(options.maxDepth ? options.maxDepth : maxDepth),
                float(brickSize), options.apertureScale);
    glUniform2f(program.uniform("u_march"), options.stepFactor, options.opacityThreshold);
    glUniform4f(program.uniform("u_light"), options.lightDirection.x, options.lightDirection.y,
                options.lightDirection.z, options.ambient);
    glUniform2f(program.uniform("u_specular"), options.specular, options.shininess);
    const size_t pixels = size_t(width) * size_t(height);
    gv::gl::Buffer colour({pixels * sizeof(glm::vec4), gv::gl::BufferMapping::Coherent, true, nullptr, true,
                           "mandelbulb-reference-colour"});
    gv::gl::Buffer hit({pixels * sizeof(glm::vec2), gv::gl::BufferMapping::Coherent, true, nullptr, true,
                        "mandelbulb-reference-hit"});
    colour.bindBase(GL_SHADER_STORAGE_BUFFER, 6);
    hit.bindBase(GL_SHADER_STORAGE_BUFFER, 7);
    glDispatchCompute(GLuint((width + 7) / 8), GLuint((height + 7) / 8), 1);
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    gv::gl::Fence fence;
    fence.insert();
    if (!fence.wait(60'000'000'000ull))
        throw gv::Error(gv::ErrorCode::GlError, "mandelbulb reference: the trace did not finish in 60 s");
    gv::gl::checkGlError("mandelbulb reference");
    const glm::vec4* c = colour.mappedAs<const glm::vec4>();
    gv::Image image(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) store(image, x, y, c[size_t(y) * size_t(width) + size_t(x)]);
    if (hits) hits->assign(hit.mappedAs<const glm::vec2>(), hit.mappedAs<const glm::vec2>() + pixels);
    return image;
}

// [SECTION] Voxel models

glm::vec4 traceVoxelModel(const VoxelModel& model, const PixelRay& ray, const gv::RenderOptions& options) {
    const float depth = float(options.maxDepth ? options.maxDepth : model.maxDepth), bricks = float(model.brickSize);
    const float border = float(model.brickBorder) - 0.5f;  // brick coordinate 0: the border voxel's centre
    // Trilinear premultiplied colour (and stored normal) of the grid of voxel side v at q.
    auto grid = [&](const glm::vec3& q, float v, glm::vec3* normal) {
        const glm::vec3 g = q / v - 0.5f, cell = glm::floor(g), f = g - cell;
        glm::vec4 sum(0.0f);
        glm::vec3 n(0.0f);
        for (int c = 0; c < 8; ++c) {
            const glm::vec3 corner(float(c & 1), float((c >> 1) & 1), float(c >> 2));
            const glm::vec3 w = glm::mix(1.0f - f, f, corner);
            glm::vec4 colour;
            glm::vec3 stored;
            model.voxel((cell + corner + 0.5f) * v, v, colour, stored);
            sum += w.x * w.y * w.z * colour;
            n += w.x * w.y * w.z * stored;
        }
        if (normal) *normal = n;
        return sum;
    };
    const glm::vec3 invDir = 1.0f / ray.dir;
    glm::vec4 sum(0.0f);
    float t = ray.tMin;
    for (int visit = 0; visit < 4096 && t < ray.tMax && sum.a < options.opacityThreshold; ++visit) {
        // The node of the level the cone asks for at the point (a converged tree holds it, or an
        // empty ancestor, which has no opacity to lose).
        glm::vec3 p = ray.origin + t * ray.dir;
        const float lod = std::log2(1.0f / (bricks * ray.cone(t) * options.apertureScale)) + options.lodBias;
        const float level = std::clamp(std::ceil(lod), 0.0f, depth);
        const float size = std::exp2(-level), v = size / bricks;
        const glm::vec3 boxMin = glm::clamp(glm::floor(p / size) * size, glm::vec3(0.0f), glm::vec3(1.0f - size));
        const glm::vec3 t1 = (boxMin - ray.origin) * invDir, t2 = (boxMin + size - ray.origin) * invDir;
        const glm::vec3 far = glm::max(t1, t2);
        const float tExit = std::min(std::max(std::min(far.x, std::min(far.y, far.z)), t), ray.tMax);
        const glm::vec3 at = glm::abs(ray.origin);
        const float scale = std::max(std::max(1.0f, std::abs(t)), std::max(at.x, std::max(at.y, at.z)));
        const float nudge = std::max(size * 1e-4f, 4.0f * 1.1920929e-7f * scale);
        // No voxel of the node (nor of its parent's trilinear taps) has opacity: skip it.
        if (model.skip(boxMin + 0.5f * size, v) > 0.8660254f * size) {
            t = tExit + nudge;
            continue;
        }
        const bool blend = level > 0.0f && std::ceil(lod) <= depth;  // the parent's brick, one level up
        const float fineWeight = blend ? std::clamp(lod - level + 1.0f, 0.0f, 1.0f) : 1.0f;
        while (t < tExit && sum.a < options.opacityThreshold) {
            p = ray.origin + t * ray.dir;
            const float diameter = ray.cone(t) * options.apertureScale;
            float dt = std::max(v, diameter) * options.stepFactor;
            glm::vec3 normal(0.0f);
            const glm::vec4 fine = grid(p, v, model.storedNormals ? &normal : nullptr);
            glm::vec4 premul = fine;
            if (fineWeight < 1.0f) {
                glm::vec3 coarseNormal(0.0f);
                glm::vec4 coarse = grid(p, 2.0f * v, model.storedNormals ? &coarseNormal : nullptr);
                const float perFine = 1.0f - std::sqrt(std::max(1.0f - coarse.a, 0.0f));
                coarse = coarse.a > 1e-6f ? glm::vec4(glm::vec3(coarse) * (perFine / coarse.a), perFine)
                                          : glm::vec4(0.0f);
                premul = glm::mix(coarse, fine, fineWeight);
                normal = glm::mix(coarseNormal, normal, fineWeight);
            }
            if (premul.a > 1e-4f) {
                if (!model.storedNormals) {
                    // Central differences one voxel each way, the taps clamped to the brick as
                    // gv_sample_brick clamps them.
                    auto opacity = [&](const glm::vec3& o) {
                        const glm::vec3 q = glm::clamp(p + o, boxMin - border * v, boxMin + (bricks + border) * v);
                        return grid(q, v, nullptr).a;
                    };
                    normal = -glm::vec3(opacity({v, 0, 0}) - opacity({-v, 0, 0}),
                                        opacity({0, v, 0}) - opacity({0, -v, 0}),
                                        opacity({0, 0, v}) - opacity({0, 0, -v}));
                }
                const float len = glm::length(normal);
                const glm::vec3 n = len > 1e-6f ? normal / len : glm::vec3(0.0f);
                const glm::vec3 rgb = shadeDefault(glm::vec3(premul) / premul.a, n, -ray.dir, options);
                const float a = 1.0f - std::pow(std::max(1.0f - premul.a, 0.0f), std::min(dt, tExit - t) / v);
                sum += glm::vec4((1.0f - sum.a) * a * rgb, (1.0f - sum.a) * a);
            } else {
                dt = std::max(v, diameter);  // empty here: a trilinear voxel spans two
            }
            t += dt;
            if (diameter > 2.0f * v) break;  // re-descend to a coarser level
        }
        if (t >= tExit) t = tExit + nudge;
    }
    return sum;
}

VoxelModel csgVoxelModel(const gvexample::CsgScene& scene, uint32_t maxDepth) {
    VoxelModel m;
    m.voxel = [scene](const glm::vec3& p, float v, glm::vec4& colour, glm::vec3& normal) {
        glm::vec4 n;
        gvexample::csgVoxel(scene, p, v, colour, n);
        normal = glm::vec3(n) * 2.0f - 1.0f;
    };
    // Coverage needs distance < -0.25 voxel; the taps of the coarser level reach 2 sqrt(3) fine
    // voxels from p.
    m.skip = [scene](const glm::vec3& p, float v) { return gvexample::csgEvaluate(scene, p).distance - 4.0f * v; };
    m.storedNormals = true;
    m.maxDepth = maxDepth;
    return m;
}

VoxelModel mandelbulbVoxelModel(const gvexample::MandelbulbParams& params, uint32_t maxDepth) {
    VoxelModel m;
    m.voxel = [params](const glm::vec3& p, float v, glm::vec4& colour, glm::vec3& normal) {
        colour = gvexample::mandelbulbVoxel(params, p, v);
        normal = glm::vec3(0.0f);
    };
    // Opacity needs DE < 1 voxel (2 at the coarser level); the gradient's taps reach one voxel
    // beyond the trilinear ones (2 sqrt(3) fine voxels at the coarser level). The estimate is not
    // a strict bound: the margin is 6 voxels.
    m.skip = [params](const glm::vec3& p, float v) { return gvexample::mandelbulbEstimate(params, p) - 6.0f * v; };
    m.storedNormals = false;
    m.maxDepth = maxDepth;
    return m;
}

// [SECTION] Comparisons

WindowReport countWindowOutliers(const gv::Image& actual, const gv::Image& expected, int threshold, int radius) {
    WindowReport r;
    if (actual.width != expected.width || actual.height != expected.height) return r;
    const int w = expected.width, h = expected.height;
    r.map = gv::Image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int deviation = 0;
            for (int c = 0; c < 4; ++c) {
                int lo = 255, hi = 0;
                for (int dy = -radius; dy <= radius; ++dy)
                    for (int dx = -radius; dx <= radius; ++dx) {
                        const int v = expected.pixel(std::clamp(x + dx, 0, w - 1), std::clamp(y + dy, 0, h - 1))[c];
                        lo = std::min(lo, v);
                        hi = std::max(hi, v);
                    }
                const int v = actual.pixel(x, y)[c];
                deviation = std::max(deviation, std::max(lo - v, v - hi));
            }
            r.maxDeviation = std::max(r.maxDeviation, deviation);
            uint8_t* m = r.map.pixel(x, y);
            const uint8_t* e = expected.pixel(x, y);
            for (int c = 0; c < 3; ++c) m[c] = uint8_t(e[c] / 3);
            m[3] = 255;
            if (deviation > threshold) {
                ++r.outliers;
                r.where.push_back({x, y});
                m[0] = m[1] = 255;
                m[2] = 0;
            }
        }
    return r;
}

Explanation explainPixels(const gv::Image& actual, const std::vector<glm::ivec2>& pixels, const VoxelModel& model,
                          const gv::Camera& camera, const gv::RenderOptions& options, int threshold) {
    Explanation e;
    for (const glm::ivec2& q : pixels) {
        const PixelRay ray = imagePixelRay(camera, actual.width, actual.height, q.x, q.y);
        const glm::vec4 m = traceVoxelModel(model, ray, options);
        const int d = largestDifference(actual.pixel(q.x, q.y), m);
        ++e.checked;
        e.worst = std::max(e.worst, d);
        if (d > threshold) {
            ++e.unexplained;
            e.where.push_back(q);
            e.model.push_back(m);
        }
    }
    return e;
}

gv::Image opaqueEdges(const gv::Image& reference, int minAlpha) {
    gv::Image out = reference;
    for (size_t i = 3; i < out.rgba.size(); i += 4)
        if (out.rgba[i] >= minAlpha) out.rgba[i] = 255;
    return out;
}

CountedShare countedShare(const gv::OutlierReport& report, const gv::Image& reference) {
    // The map (src/gv/image.cpp): the expected image at a third, blue + 96 in the edge band,
    // outliers pure red. A counted pixel is an outlier or keeps blue at a third.
    CountedShare s;
    if (report.map.width != reference.width || report.map.height != reference.height) return s;
    for (int y = 0; y < reference.height; ++y)
        for (int x = 0; x < reference.width; ++x) {
            const uint8_t* m = report.map.pixel(x, y);
            const uint8_t* e = reference.pixel(x, y);
            const bool outlier = m[0] == 255 && m[1] == 0 && m[2] == 0;
            const bool counted = outlier || m[2] == e[2] / 3;
            const bool opaque = e[3] >= 250;
            s.opaque += opaque;
            s.counted += counted;
            s.countedOpaque += counted && opaque;
        }
    if (s.counted != report.counted) s = CountedShare{};  // the map's format changed: report nothing
    return s;
}

std::string describeReferenceCheck(const ImageCheck& check, const CountedShare& share, double psnrFloor,
                                   const WindowReport& window, const Explanation& why) {
    std::ostringstream s;
    s << check.outliers.outliers << " outliers among " << check.outliers.counted << " counted pixels ("
      << share.countedOpaque << " of the reference's " << share.opaque << " opaque ones), max deviation there "
      << check.outliers.maxDeviation << "; PSNR " << check.psnr << " dB (floor " << psnrFloor << "); " << window.outliers
      << " outside the reference's 3x3 range (max " << window.maxDeviation << "), " << why.unexplained
      << " of them not explained by the voxel model (worst " << why.worst << " steps against it)";
    return s.str();
}

void reportUnexplained(const gv::Image& actual, const gv::Image& reference, const WindowReport& window,
                       const Explanation& why, const std::string& name) {
    for (size_t i = 0; i < why.where.size() && i < 8; ++i) {
        const uint8_t* p = actual.pixel(why.where[i].x, why.where[i].y);
        const uint8_t* q = reference.pixel(why.where[i].x, why.where[i].y);
        const glm::vec4 m = why.model[i] * 255.0f;
        MESSAGE("unexplained (" << why.where[i].x << ", " << why.where[i].y << "): GigaVoxels " << int(p[0]) << " "
                                << int(p[1]) << " " << int(p[2]) << " " << int(p[3]) << ", reference " << int(q[0]) << " "
                                << int(q[1]) << " " << int(q[2]) << " " << int(q[3]) << ", voxel model " << m.r << " "
                                << m.g << " " << m.b << " " << m.a);
    }
    if (!why.unexplained) return;
    gv::writePng(outputPath(name + "_window.png"), window.map);
    gv::writePng(outputPath(name + ".actual.png"), actual);
    gv::writePng(outputPath(name + ".expected.png"), reference);
}

} // namespace gvtest
