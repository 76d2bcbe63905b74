// Adaptive resolution's upsampling (gv::RenderOptions::adaptiveResolution): the frame rendered
// at a reduced size, into the target. Each target pixel takes the four reduced pixels around it
// with bilinear weights, each times a depth weight: how near its eye-space depth is to that of
// the reduced pixel nearest to the target's (the one of largest bilinear weight), within 5 % of
// that depth. Across a silhouette the far side's pixels then drop out, so an object's edge does
// not bleed into what lies behind it, nor the background into the object; on a surface the
// neighbours agree and the filter is bilinear. Depth is the nearest pixel's, never averaged
// across an edge (GL window depth, 1 = nothing hit, treated as the far plane).
#include "gv/layout.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = GV_TEXTURE_UPSAMPLE_COLOR) uniform sampler2D gv_reduced_color;
layout(binding = GV_TEXTURE_UPSAMPLE_DEPTH) uniform sampler2D gv_reduced_depth;
layout(rgba8, binding = GV_IMAGE_COLOR) uniform writeonly image2D gv_out_color;
layout(r32f, binding = GV_IMAGE_DEPTH) uniform writeonly image2D gv_out_depth;
uniform mat4 u_view_from_ndc;  // inverse of the camera's projection

// Eye-space distance along the view axis of a window depth at a window position's NDC.
float gv_view_depth_(vec2 ndc, float windowDepth) {
    vec4 v = u_view_from_ndc * vec4(ndc, windowDepth * 2.0 - 1.0, 1.0);
    return abs(v.z / v.w);
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(gv_out_color), reduced = textureSize(gv_reduced_color, 0);
    if (any(greaterThanEqual(pixel, size))) return;
    // The target pixel's centre in the reduced image's texel space (both cover the same NDC).
    vec2 at = (vec2(pixel) + 0.5) * vec2(reduced) / vec2(size) - 0.5;
    ivec2 base = ivec2(floor(at));
    vec2 f = at - vec2(base);
    vec2 ndc = (vec2(pixel) + 0.5) / vec2(size) * 2.0 - 1.0;
    vec4 colors[4];
    float depths[4], views[4], bilinear[4];
    int nearest = 0;
    for (int i = 0; i < 4; ++i) {
        ivec2 o = ivec2(i & 1, i >> 1);
        ivec2 texel = clamp(base + o, ivec2(0), reduced - 1);
        colors[i] = texelFetch(gv_reduced_color, texel, 0);
        depths[i] = texelFetch(gv_reduced_depth, texel, 0).r;
        views[i] = gv_view_depth_(ndc, depths[i]);
        bilinear[i] = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        if (bilinear[i] > bilinear[nearest]) nearest = i;
    }
    float reference = views[nearest];
    vec4 sum = vec4(0.0);
    float weights = 0.0;
    for (int i = 0; i < 4; ++i) {
        float off = (views[i] - reference) / (0.05 * max(reference, 1e-6));
        float w = bilinear[i] * exp(-off * off);
        sum += w * colors[i];
        weights += w;
    }
    imageStore(gv_out_color, pixel, weights > 0.0 ? sum / weights : colors[nearest]);
    imageStore(gv_out_depth, pixel, vec4(depths[nearest]));
}
