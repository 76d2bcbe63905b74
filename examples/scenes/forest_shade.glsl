// Per-instance shading of examples/09-instancing (a ProxyProgramDesc::shadeHookGlsl): one
// produced tree, many looks. gvx_instance_params (gvexample::ForestLook):
//   x  season: 0 summer, 1 autumn; turns the green of the samples (the crowns) to reds/yellows
//   y  brightness
//   z  hue shift of the autumn colour (0..1: yellow to red)
// Lighting is done in world space, so every instance, however it is turned, is lit by one sun:
// the sample's normal and view direction are rotated by the instance's model (rotation and
// uniform scale) and RenderOptions::lightDirection is a world direction.
vec4 gv_shade(GvSample s) {
    vec3 c = s.color.rgb;
    float leaf = clamp((c.g - max(c.r, c.b)) * 6.0, 0.0, 1.0);
    vec3 autumn = mix(vec3(0.95, 0.70, 0.10), vec3(0.80, 0.18, 0.06), gvx_instance_params.z) * (0.45 + 1.2 * c.g);
    s.color.rgb = mix(c, autumn, gvx_instance_params.x * leaf) * gvx_instance_params.y;
    mat3 worldFromTree = mat3(gvx_world_from_tree);
    if (dot(s.normal, s.normal) > 0.0) s.normal = normalize(worldFromTree * s.normal);
    s.viewDir = normalize(worldFromTree * s.viewDir);
    return gv_shade_lit(s, mat3(1.0), mat3(1.0));  // already in the world, where the light is
}
