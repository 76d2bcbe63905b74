// A user's fragment shader embedding the GLSL library: the pools and the frame block are
// declared by gv/pools.glsl and gv/frame.glsl and bound by gv::Volume::bindPools().
#include "gv/camera.glsl"

layout(location = 0) out vec4 o_colour;

void main() {
#ifdef GV_RAY_MAP
    GvRay ray = gv_lens_ray(gl_FragCoord.xy);  // the frame block's lens map (RenderOptions::lensMap)
#else
    GvRay ray = gv_pixel_ray(gl_FragCoord.xy);
#endif
    vec4 colour = vec4(0.0);
    if (ray.tMin < ray.tMax) colour = gv_cone_march(ray).color;
    o_colour = colour;
}
