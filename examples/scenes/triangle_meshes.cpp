#include "triangle_meshes.hpp"

#include <glm/gtc/constants.hpp>

#include <cmath>

namespace gvexample {

namespace {

uint32_t packColor(const glm::vec3& c) {
    const glm::uvec3 b = glm::uvec3(glm::clamp(c, 0.0f, 1.0f) * 255.0f + 0.5f);
    return b.r | (b.g << 8) | (b.b << 16) | 0xFF000000u;
}

// A grid of (u, v) vertices, `wrapU` / `wrapV` closing it into a tube or ring, two triangles a
// cell with the colour `color(u)` of the cell's first column.
template <typename Position, typename Color>
void appendGrid(gv::TriangleMesh& mesh, uint32_t nu, uint32_t nv, bool wrapU, bool wrapV, Position position, Color color) {
    const uint32_t base = uint32_t(mesh.positions.size());
    const uint32_t vu = wrapU ? nu : nu + 1, vv = wrapV ? nv : nv + 1;
    for (uint32_t j = 0; j < vv; ++j)
        for (uint32_t i = 0; i < vu; ++i) mesh.positions.push_back(position(float(i) / float(nu), float(j) / float(nv)));
    auto at = [&](uint32_t i, uint32_t j) { return base + (i % vu) + vu * (j % vv); };
    for (uint32_t j = 0; j < nv; ++j)
        for (uint32_t i = 0; i < nu; ++i) {
            const uint32_t c = packColor(color((float(i) + 0.5f) / float(nu), (float(j) + 0.5f) / float(nv)));
            mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
            mesh.colors.push_back(c);
            mesh.colors.push_back(c);
        }
}

float terrainHeight(float x, float z) {
    return 0.12f * std::sin(3.1f * x + 0.4f) * std::cos(2.3f * z) + 0.05f * std::sin(9.0f * x + 5.0f * z) - 0.55f;
}

} // namespace

gv::TriangleMesh triangleSceneMesh(const TriangleScene& scene) {
    gv::TriangleMesh mesh;
    const float twoPi = glm::two_pi<float>();
    // The (2, 3) torus knot: centre line k(s), a tube of radius r around it.
    auto knot = [](float s) {
        const float a = 2.0f * s, b = 3.0f * s;
        return glm::vec3((2.0f + std::cos(b)) * std::cos(a), -std::sin(b), (2.0f + std::cos(b)) * std::sin(a)) * 0.33f;
    };
    appendGrid(
        mesh, scene.knotSegments, scene.knotSides, true, true,
        [&](float u, float v) {
            const float s = u * twoPi, e = 1e-3f;
            const glm::vec3 c = knot(s);
            const glm::vec3 tangent = glm::normalize(knot(s + e) - knot(s - e));
            const glm::vec3 side = glm::normalize(glm::cross(tangent, glm::vec3(0.0f, 1.0f, 0.0f)));
            const glm::vec3 normal = glm::cross(side, tangent);
            const float a = v * twoPi;
            return c + 0.12f * (std::cos(a) * side + std::sin(a) * normal);
        },
        [&](float u, float) {
            const float h = u * 6.0f;
            return glm::clamp(glm::abs(glm::mod(glm::vec3(h, h + 4.0f, h + 2.0f), 6.0f) - 3.0f) - 1.0f, 0.0f, 1.0f) * 0.8f +
                   0.15f;
        });
    appendGrid(
        mesh, scene.terrainCells, scene.terrainCells, false, false,
        [&](float u, float v) {
            const float x = (u - 0.5f) * 3.2f, z = (v - 0.5f) * 3.2f;
            return glm::vec3(x, terrainHeight(x, z), z);
        },
        [&](float u, float v) {
            const float h = terrainHeight((u - 0.5f) * 3.2f, (v - 0.5f) * 3.2f) + 0.55f;
            return glm::mix(glm::vec3(0.25f, 0.45f, 0.2f), glm::vec3(0.75f, 0.7f, 0.55f), h * 4.0f + 0.5f);
        });
    gv::fitToUnitCube(mesh, 0.02f);
    return mesh;
}

gv::SpaceCamera triangleSceneCamera(double distance) {
    gv::SpaceCamera c;
    c.target = {0.5, 0.42, 0.45};
    c.eye = c.target + (glm::dvec3(0.5, 0.95, 1.45) - c.target) * distance;
    c.fovYDegrees = 45.0;
    return c;
}

} // namespace gvexample
