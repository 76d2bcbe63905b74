// Brick type "spheres" (gv::sphereBrickType): up to GV_SPHERE_BRICK_MAX spheres. Word 0 holds
// the count, then GV_SPHERE_BRICK_STRIDE words per sphere: centre x, y, z and radius in the
// node's own frame (floats), RGBA8 colour, id. The marcher intersects every sphere of the brick
// and keeps the nearest hit inside the node (each sphere lies in one node, so none is missed).
#ifndef GV_SPHERE_BRICK_MAX
#error "gv/space/bricks/spheres.glsl needs GV_SPHERE_BRICK_MAX (gv::sphereBrickType defines it)"
#endif
const uint GV_SPHERE_BRICK_STRIDE = 6u;

bool gv_brick_march_spheres(GvBrickRay ray, uint base, inout GvSpaceHit hit) {
    uint count = min(gv_space_bricks[base], GV_SPHERE_BRICK_MAX);
    float a = dot(ray.dir, ray.dir);
    float sEnd = ray.tExit - ray.tEnter;
    float best = sEnd;
    uint bestIndex = 0xFFFFFFFFu;
    for (uint i = 0u; i < count; ++i) {
        uint at = base + 1u + i * GV_SPHERE_BRICK_STRIDE;
        vec3 c = vec3(gv_space_brick_float(at), gv_space_brick_float(at + 1u), gv_space_brick_float(at + 2u));
        float r = gv_space_brick_float(at + 3u);
        vec3 oc = ray.origin - c;
        float b = dot(ray.dir, oc);
        float disc = b * b - a * (dot(oc, oc) - r * r);
        if (disc < 0.0) continue;
        float s = (-b - sqrt(disc)) / a;
        if (s < 0.0) s = (-b + sqrt(disc)) / a;  // the eye inside the sphere: its far side
        if (s >= 0.0 && s <= best) {
            best = s;
            bestIndex = i;
        }
    }
    if (bestIndex == 0xFFFFFFFFu) return false;
    uint at = base + 1u + bestIndex * GV_SPHERE_BRICK_STRIDE;
    vec3 c = vec3(gv_space_brick_float(at), gv_space_brick_float(at + 1u), gv_space_brick_float(at + 2u));
    hit.t = ray.tEnter + best;
    hit.normal = normalize(ray.origin + best * ray.dir - c);
    hit.color = unpackUnorm4x8(gv_space_bricks[at + 4u]).rgb;
    hit.id = gv_space_bricks[at + 5u];
    return true;
}
