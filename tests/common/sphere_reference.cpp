#include "common/sphere_reference.hpp"

#include <algorithm>
#include <cmath>

namespace gvtest {

gv::Image renderSphereReference(const gvexample::SphereParams& sphere, const gv::Camera& camera, int width,
                                int height, const gv::RenderOptions& options) {
    const glm::mat4 treeFromNdc = glm::inverse(camera.projection * camera.view * camera.model);
    auto unproject = [&](glm::vec2 ndc, float z) {
        const glm::vec4 h = treeFromNdc * glm::vec4(ndc, z, 1.0f);
        return glm::vec3(h) / h.w;
    };
    const glm::vec3 light = glm::normalize(options.lightDirection);
    const int ss = 4;
    gv::Image out(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            glm::vec4 sum(0.0f);
            for (int sy = 0; sy < ss; ++sy)
                for (int sx = 0; sx < ss; ++sx) {
                    const glm::vec2 pixel(float(x) + (float(sx) + 0.5f) / ss, float(y) + (float(sy) + 0.5f) / ss);
                    const glm::vec2 ndc = pixel / glm::vec2(float(width), float(height)) * 2.0f - 1.0f;
                    const glm::vec3 o = unproject(ndc, -1.0f);
                    const glm::vec3 d = glm::normalize(unproject(ndc, 1.0f) - o);
                    const glm::vec3 oc = o - sphere.centre;
                    const float b = glm::dot(oc, d);
                    const float c = glm::dot(oc, oc) - sphere.radius * sphere.radius;
                    const float disc = b * b - c;
                    if (disc < 0.0f) continue;
                    const float t = -b - std::sqrt(disc);
                    if (t < 0.0f) continue;
                    const glm::vec3 n = glm::normalize(o + t * d - sphere.centre);
                    const float diffuse = std::max(glm::dot(n, light), 0.0f);
                    const glm::vec3 rgb = sphere.colour * (options.ambient + (1.0f - options.ambient) * diffuse);
                    sum += glm::vec4(rgb, 1.0f);
                }
            sum /= float(ss * ss);
            // Image row 0 is the top; pixel y counts from the bottom in GL.
            uint8_t* p = out.pixel(x, height - 1 - y);
            for (int k = 0; k < 4; ++k) p[k] = uint8_t(std::lround(std::clamp(sum[k], 0.0f, 1.0f) * 255.0f));
        }
    return out;
}

} // namespace gvtest
