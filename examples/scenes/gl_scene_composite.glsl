// Full-screen composite of gvexample::SceneRenderer (gl_scene.hpp): a premultiplied colour +
// window-depth image (a gv::RenderTarget) drawn into the bound framebuffer. The blend and depth
// state (gvexample::Composite) is set by the C++ side; this only fetches one texel per pixel.
#ifdef GLS_VERTEX_STAGE
void main() {  // one triangle covering the viewport, from gl_VertexID
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
#else
layout(binding = 12) uniform sampler2D u_colour;  // premultiplied RGBA
layout(binding = 13) uniform sampler2D u_depth;   // window depth (R32F or DEPTH_COMPONENT), 1 = empty
uniform int u_has_depth;
uniform int u_discard_empty;  // drop fully transparent pixels
uniform int u_discard_far;    // drop pixels whose depth is 1 (nothing reached opacity 0.5)
layout(location = 0) out vec4 o_colour;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 colour = texelFetch(u_colour, pixel, 0);
    float depth = u_has_depth != 0 ? texelFetch(u_depth, pixel, 0).r : 1.0;
    if (u_discard_empty != 0 && colour.a <= 0.0) discard;
    if (u_discard_far != 0 && depth >= 1.0) discard;
    o_colour = colour;
    gl_FragDepth = depth;
}
#endif
