// 10-soft-shadows: the simple sphere over an OpenGL floor, lit by a spherical light: the floor
// receives the voxels' soft shadow, the sphere shadows itself (seed §6.3.4, soft shadows by cone
// tracing; docs/tutorials/10-soft-shadows.md).
//
// The visibility of a sphere light from a point is one cone from the point that holds the light
// (gv_shadow_cone): its far part is wide and reads coarse, pre-filtered levels, so a soft shadow
// costs about what a hard one does. By default the floor's own fragment shader marches that cone
// per fragment, inside the frame's feedback rounds (what the cones miss is produced like what
// the camera's rays miss); --shadow-map runs it once per texel of a visibility texture over the
// floor in a compute pass, and the floor samples it. The scene is examples/scenes/soft_shadows.hpp.
#include "harness.hpp"
#include "soft_shadows.hpp"

#include <cstdio>
#include <memory>

int main(int argc, char** argv) {
    auto params = std::make_shared<gvexample::SoftShadowParams>();
    const std::vector<gvexample::ExtraOption> extras = {
        {"--light-radius", "R", "radius of the spherical light, world units (default 0.3; 0 = hard shadows; the sphere's is 0.8)",
         gvexample::numberInto(params->light.radius, 0.0, 100.0)},
        {"--light-pos", "X,Y,Z", "centre of the light, world units (default 1.4,2.2,1.0; the floor is at y = -0.96)",
         [&](const std::string& v) { return gvexample::parseVec3(v, params->light.centre); }},
        {"--shadow-map", "", "the floor samples a 512^2 visibility texture written by a compute pass, one cone per texel, "
                             "instead of a cone per fragment",
         [&](const std::string&) {
             params->shadows = gvexample::FloorShadows::ShadowMap;
             return std::string();
         }},
    };
    gvexample::ExampleOptions defaults;
    defaults.distance = 4.6f;
    defaults.elevation = 28.0f;
    defaults.azimuth = -20.0f;
    const gvexample::ExampleOptions options = gvexample::parseOptions(
        argc, argv, "10-soft-shadows", "the simple sphere casting a cone-traced soft shadow on an OpenGL floor", extras, defaults);
    if (const std::string problem = gvexample::checkSoftShadowLight(params->light, params->floor, "--light-pos", "--light-radius");
        !problem.empty())
        gvexample::usageError(options.name, problem);

    return gvexample::runExample(options, [&] {
        gvexample::Scene scene = gvexample::softShadowScene(params, options.width, options.height);
        const auto start = scene.start;
        scene.start = [&, start](gv::Volume& volume) {
            start(volume);
            std::printf("gv-10-soft-shadows: light at (%.2f, %.2f, %.2f), radius %.3f; floor shadows %s\n",
                        double(params->light.centre.x), double(params->light.centre.y), double(params->light.centre.z),
                        double(params->light.radius), gvexample::floorShadowsName(params->shadows));
        };
        return scene;
    });
}
