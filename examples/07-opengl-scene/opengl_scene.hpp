// The scene of 07-opengl-scene (docs/tutorials/07-opengl-scene.md), shared by its main.cpp and
// by tests/gl/test_interop.cpp (goldens): a lit GL floor, cube, torus and ball around a
// GigaVoxels volume, composited by depth in either order.
//
// The volume sits where the harness's orbit camera puts it: tree space [0,1]^3 -> world
// [-1,1]^3, so the simple sphere (radius 0.4 in tree space) is a ball of radius 0.8 at the
// origin. The cube cuts into it, the torus rings it (in front of it on one side, behind it on
// the other), the GL ball and the floor stand next to it.
#pragma once

#include "gl_scene.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <string>
#include <vector>

namespace gvexample {

enum class CompositeOrder {
    GlFirst,      // GL depth -> RenderOptions::inputDepth, voxel colour blended over (Composite::Over)
    VoxelsFirst,  // voxel colour + depth into the framebuffer (Composite::DepthTested), then GL
};

inline const char* compositeOrderName(CompositeOrder order) {
    return order == CompositeOrder::GlFirst ? "gl-first" : "voxels-first";
}

class OpenGlScene {
public:
    struct Object {
        const Mesh* mesh;
        glm::mat4 model;
        Material material;
    };

    // The example's default orbit camera distance and elevation (the harness's azimuth).
    static constexpr float kDistance = 4.0f, kElevation = 24.0f;

    OpenGlScene(int width, int height)
        : framebuffer(width, height), target(width, height), plane_(planeMesh()), cube_(cubeMesh()),
          torus_(torusMesh(0.04f)), ball_(uvSphereMesh()) {
        using glm::mat4;
        using glm::vec3;
        const mat4 I(1.0f);
        // Floor: touches the bottom of the voxel sphere.
        objects.push_back({&plane_, glm::translate(I, vec3(0.0f, -0.8f, 0.0f)) * glm::scale(I, vec3(8.0f)),
                           {vec3(0.78f, 0.77f, 0.74f), 2.0f, false}});
        // Cube: stands on the floor and cuts into the sphere (its inner corner is inside it).
        objects.push_back({&cube_,
                           glm::translate(I, vec3(0.85f, -0.45f, -0.05f)) * glm::rotate(I, glm::radians(35.0f), vec3(0, 1, 0)) *
                               glm::scale(I, vec3(0.7f)),
                           {vec3(0.25f, 0.45f, 0.85f), 0.0f, false}});
        // Torus: a tilted ring of radius 1.05 around the sphere, in front of it on one side.
        objects.push_back({&torus_,
                           glm::rotate(I, glm::radians(28.0f), vec3(1, 0, 0)) * glm::rotate(I, glm::radians(12.0f), vec3(0, 0, 1)) *
                               glm::scale(I, vec3(2.1f)),
                           {vec3(0.3f, 0.75f, 0.35f), 0.0f, false}});
        // A GL ball on the floor, left of the sphere.
        objects.push_back({&ball_, glm::translate(I, vec3(-1.0f, -0.55f, 0.55f)) * glm::scale(I, vec3(0.5f)),
                           {vec3(0.85f, 0.3f, 0.3f), 0.0f, false}});
    }

    // Draws every mesh into the bound framebuffer (depth-tested).
    void drawMeshes(const gv::Camera& camera) const {
        for (const Object& o : objects) renderer.drawLit(*o.mesh, o.model, o.material, clipFromWorld(camera), light);
    }

    // One frame in `order`; `framebuffer` holds the picture afterwards (opaque). The camera's
    // view and projection draw the meshes too, so GL depth and the volume's depth use one
    // projection: the condition for comparing them (gl_scene.hpp, "Conventions").
    gv::FrameStats render(gv::Volume& volume, const gv::Camera& camera, CompositeOrder order, gv::RenderOptions options) {
        options.lightDirection = treeLightDirection(camera.model, light.direction);
        options.ambient = light.ambient;
        gv::FrameStats stats;
        if (order == CompositeOrder::GlFirst) {
            framebuffer.bind();
            framebuffer.clear(background);
            drawMeshes(camera);
            // GL_DEPTH_COMPONENT32F window depth: the rays stop at the geometry, so voxels hidden
            // by it are never asked for, and what the volume draws is all in front of it.
            options.inputDepth = &framebuffer.depth();
            stats = volume.renderFrame(camera, target, options);
            framebuffer.bind();
            renderer.composite(target, Composite::Over);
        } else {
            // The volume knows nothing of the geometry: it produces what lies behind it too.
            stats = volume.renderFrame(camera, target, options);
            framebuffer.bind();
            framebuffer.clear(background);
            renderer.composite(target, Composite::DepthTested);
            drawMeshes(camera);
        }
        return stats;
    }

    SceneRenderer renderer;
    Framebuffer framebuffer;
    gv::RenderTarget target;
    std::vector<Object> objects;
    SceneLight light;
    glm::vec4 background{0.08f, 0.09f, 0.11f, 1.0f};

private:
    Mesh plane_, cube_, torus_, ball_;
};

} // namespace gvexample
