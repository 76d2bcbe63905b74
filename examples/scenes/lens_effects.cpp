#include "lens_effects.hpp"

#include "csg.hpp"
#include "sphere.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

namespace gvexample {

Scene depthOfFieldScene(std::shared_ptr<DepthOfFieldSettings> settings) {
    Scene scene;
    scene.producer = std::make_shared<SphereGpuProducer>();
    scene.start = [settings](gv::Volume&) {
        std::printf("gv-11-depth-of-field: lens radius %.3f, focus %.3f (world units)\n", double(settings->aperture),
                    double(settings->focus));
    };
    scene.beforeFrame = [settings](gv::Volume&, int, int, gv::Camera&, gv::RenderOptions& ro) {
        ro.lensRadius = settings->aperture;
        ro.focusDistance = settings->focus;
    };
    scene.parameters = depthOfFieldParameters(settings);
    return scene;
}

std::vector<SceneParameter> depthOfFieldParameters(std::shared_ptr<DepthOfFieldSettings> s) {
    using I = SceneParameter::Invalidation;
    return {{"aperture (lens radius)", 0.0f, 0.5f, 0.01f, [s] { return s->aperture; }, [s](float v) { s->aperture = v; }, I::None},
            {"focus distance", 0.2f, 8.0f, 0.1f, [s] { return s->focus; }, [s](float v) { s->focus = v; }, I::None}};
}

const char* lensEffectName(LensEffect lens) {
    switch (lens) {
    case LensEffect::Fisheye: return "fisheye";
    case LensEffect::Panorama: return "panorama";
    case LensEffect::Magnifier: return "magnifier";
    case LensEffect::RayMap: return "ray-map";
    }
    return "?";
}

std::string parseLensEffect(const std::string& text, LensEffect& lens) {
    for (LensEffect l : {LensEffect::Fisheye, LensEffect::Panorama, LensEffect::Magnifier, LensEffect::RayMap})
        if (text == lensEffectName(l)) {
            lens = l;
            return "";
        }
    return text + ": use fisheye, panorama, magnifier or ray-map";
}

gv::gl::Texture barrelRayMap(int width, int height, const glm::mat4& projection, float barrel) {
    const glm::mat4 eyeFromNdc = glm::inverse(projection);
    const float halfDiagonal = std::sqrt(float(width) * float(width) + float(height) * float(height)) * 0.5f;
    std::vector<float> texels(size_t(width) * size_t(height) * 4, 0.0f);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const glm::vec2 pixel(float(x) + 0.5f, float(y) + 0.5f);
            const glm::vec2 ndc = pixel / glm::vec2(float(width), float(height)) * 2.0f - 1.0f;
            const glm::vec4 far = eyeFromNdc * glm::vec4(ndc, 1.0f, 1.0f);
            glm::vec3 d = glm::vec3(far) / far.w;
            const float r = glm::length(pixel - 0.5f * glm::vec2(float(width), float(height))) / halfDiagonal;
            d.x *= 1.0f + barrel * r * r;
            d.y *= 1.0f + barrel * r * r;
            d = glm::normalize(d);
            float* t = &texels[(size_t(y) * size_t(width) + size_t(x)) * 4];
            t[0] = d.x, t[1] = d.y, t[2] = d.z, t[3] = 0.0f;
        }
    // GL_LINEAR: the coarse rounds of quality mode read it between texels.
    gv::gl::Texture map({GL_TEXTURE_2D, GL_RGBA32F, width, height, 1, 1, GL_LINEAR, "gv-example-barrel-ray-map"});
    glTextureSubImage2D(map.id(), 0, 0, 0, width, height, GL_RGBA, GL_FLOAT, texels.data());
    return map;
}

Scene lensEffectScene(std::shared_ptr<LensEffectSettings> settings, const ExampleOptions& options) {
    // The map follows the barrel setting: remade when the panel changes it.
    struct RayMap {
        gv::gl::Texture texture;
        float barrel = -1.0f;
    };
    auto rayMap = std::make_shared<RayMap>();
    const int width = options.width, height = options.height;
    Scene scene;
    scene.producer = std::make_shared<CsgGpuProducer>();
    scene.start = [settings](gv::Volume&) {
        std::printf("gv-12-lens-effects: %s lens\n", lensEffectName(settings->lens));
    };
    scene.beforeFrame = [settings, rayMap, width, height](gv::Volume&, int, int, gv::Camera& camera, gv::RenderOptions& ro) {
        ro.specular = 0.25f;
        ro.shininess = 40.0f;
        gv::LensMap& m = ro.lensMap;
        switch (settings->lens) {
        case LensEffect::Fisheye:
            m.kind = gv::LensMap::Kind::Fisheye;
            m.fieldOfView = glm::radians(settings->fieldOfViewDeg);
            break;
        case LensEffect::Panorama: m.kind = gv::LensMap::Kind::Panorama; break;
        case LensEffect::Magnifier:
            m.kind = gv::LensMap::Kind::Magnifier;
            m.zoom = settings->zoom;
            m.magnifierRadius = settings->magnifierRadius;
            break;
        case LensEffect::RayMap:
            if (rayMap->barrel != settings->barrel) {
                rayMap->texture = barrelRayMap(width, height, camera.projection, settings->barrel);
                rayMap->barrel = settings->barrel;
            }
            m.kind = gv::LensMap::Kind::Texture;
            m.directions = &rayMap->texture;
            break;
        }
    };
    scene.parameters = lensEffectParameters(settings);
    return scene;
}

std::vector<SceneParameter> lensEffectParameters(std::shared_ptr<LensEffectSettings> s) {
    using I = SceneParameter::Invalidation;
    return {{"lens (0 fisheye, 1 panorama, 2 magnifier, 3 ray map)", 0.0f, 3.0f, 1.0f, [s] { return float(int(s->lens)); },
             [s](float v) { s->lens = LensEffect(std::lround(glm::clamp(v, 0.0f, 3.0f))); }, I::None},
            {"fisheye field of view (degrees)", 30.0f, 360.0f, 10.0f, [s] { return s->fieldOfViewDeg; },
             [s](float v) { s->fieldOfViewDeg = v; }, I::None},
            {"magnifier zoom", 0.25f, 8.0f, 0.25f, [s] { return s->zoom; }, [s](float v) { s->zoom = v; }, I::None},
            {"magnifier radius", 0.05f, 1.0f, 0.05f, [s] { return s->magnifierRadius; },
             [s](float v) { s->magnifierRadius = v; }, I::None},
            {"ray map barrel", 0.0f, 2.0f, 0.1f, [s] { return s->barrel; }, [s](float v) { s->barrel = v; }, I::None}};
}

} // namespace gvexample
