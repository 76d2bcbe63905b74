// Brick type "triangles" (gv::triangleBrickType): up to GV_TRIANGLE_BRICK_MAX triangles of a
// BVH leaf. Word 0 holds the count, then GV_TRIANGLE_BRICK_STRIDE words per triangle: vertices
// a, b, c (x, y, z floats each, space coordinates), RGBA8 colour, id.
//
// Watertight: the ray-triangle test of Woop, Benthin and Wald (2013, "Watertight ray/triangle
// intersection"). The ray is sheared to +z and the three edge functions are evaluated in that
// frame, in doubles where one is exactly zero, so a ray through a shared edge or vertex hits at
// least one of the triangles around it. Vertices are in space coordinates, not the leaf's own
// frame: two leaves holding the two triangles of one edge see the very same floats.
#ifndef GV_TRIANGLE_BRICK_MAX
#error "gv/space/bricks/triangles.glsl needs GV_TRIANGLE_BRICK_MAX (gv::triangleBrickType defines it)"
#endif
const uint GV_TRIANGLE_BRICK_STRIDE = 11u;

vec3 gv_triangle_brick_vertex_(uint at) {
    return vec3(gv_space_brick_float(at), gv_space_brick_float(at + 1u), gv_space_brick_float(at + 2u));
}

bool gv_brick_march_triangles(GvBrickRay ray, uint base, inout GvSpaceHit hit) {
    uint count = min(gv_space_bricks[base], GV_TRIANGLE_BRICK_MAX);
    vec3 d = ray.spaceDir, o = ray.spaceOrigin;
    // The shear: kz is the direction's largest axis; kx, ky swapped when it points down kz, so
    // the triangles' winding is kept.
    vec3 ad = abs(d);
    int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
    int kx = kz == 2 ? 0 : kz + 1;
    int ky = kx == 2 ? 0 : kx + 1;
    if (d[kz] < 0.0) {
        int swap = kx;
        kx = ky;
        ky = swap;
    }
    float sx = d[kx] / d[kz], sy = d[ky] / d[kz], sz = 1.0 / d[kz];
    float best = ray.tExit;
    uint bestIndex = 0xFFFFFFFFu;
    for (uint i = 0u; i < count; ++i) {
        uint at = base + 1u + i * GV_TRIANGLE_BRICK_STRIDE;
        vec3 a = gv_triangle_brick_vertex_(at) - o, b = gv_triangle_brick_vertex_(at + 3u) - o,
             c = gv_triangle_brick_vertex_(at + 6u) - o;
        precise float ax = a[kx] - sx * a[kz], ay = a[ky] - sy * a[kz];
        precise float bx = b[kx] - sx * b[kz], by = b[ky] - sy * b[kz];
        precise float cx = c[kx] - sx * c[kz], cy = c[ky] - sy * c[kz];
        precise float u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
        if (u == 0.0 || v == 0.0 || w == 0.0) {
            u = float(double(cx) * double(by) - double(cy) * double(bx));
            v = float(double(ax) * double(cy) - double(ay) * double(cx));
            w = float(double(bx) * double(ay) - double(by) * double(ax));
        }
        if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) continue;
        float det = u + v + w;
        if (det == 0.0) continue;
        float t = (u * (sz * a[kz]) + v * (sz * b[kz]) + w * (sz * c[kz])) / det;
        if (t < ray.tEnter || t > best) continue;
        best = t;
        bestIndex = i;
    }
    if (bestIndex == 0xFFFFFFFFu) return false;
    uint at = base + 1u + bestIndex * GV_TRIANGLE_BRICK_STRIDE;
    vec3 a = gv_triangle_brick_vertex_(at);
    vec3 n = normalize(cross(gv_triangle_brick_vertex_(at + 3u) - a, gv_triangle_brick_vertex_(at + 6u) - a));
    hit.t = best;
    hit.normal = dot(n, d) > 0.0 ? -n : n;  // two-sided: facing the eye
    hit.color = unpackUnorm4x8(gv_space_bricks[at + 9u]).rgb;
    hit.id = gv_space_bricks[at + 10u];
    return true;
}
