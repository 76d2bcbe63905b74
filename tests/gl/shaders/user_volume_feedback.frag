// A user's fragment shader that feeds the cache: no GV_NO_FEEDBACK, so rays stamp usage and ask
// for missing data between gv::Volume::beginFrame and endFrame, like the compute renderer.
#include "gv/gigavoxels.glsl"

layout(location = 0) out vec4 o_colour;

void main() {
    GvRay ray = gv_pixel_ray(gl_FragCoord.xy);
    vec4 colour = vec4(0.0);
    if (ray.tMin < ray.tMax) colour = gv_cone_trace(ray).color;
    o_colour = colour;
}
