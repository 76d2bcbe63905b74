// A fragment shader's main() after the block (docs/glsl-api.md, "Hooks": "with your main() as above").
@SNIPPET@
layout(location = 0) out vec4 o_colour;
void main() {
    GvRay ray = gv_pixel_ray(gl_FragCoord.xy);
    o_colour = ray.tMin < ray.tMax ? gv_cone_trace(ray).color : vec4(0.0);
}
