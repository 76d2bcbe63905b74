// Brick type "voxels", the renderer's default (gv_march_brick without GV_CUSTOM_BRICK_MARCH):
// the tree's channels as S^3 voxels with a border (gv/brick.glsl), sampled trilinearly at the
// cone's step, blended with the level above by the segment's fineWeight, shaded by gv_shade and
// composited front to back (docs/architecture.md, "Brick types of a volume").
//
// A brick type of a volume is three things: its data chunk (the channels of one brick slot:
// VolumeDesc::tree, the same words or texels in every slot), its producer writer (the
// producer's gv_produce_voxel, or a CPU producer's words), and its marcher, a function of the
// signature of gv_march_voxel_brick. Included by gv/cone_march.glsl.
#ifndef GV_BRICKS_VOXELS_GLSL
#define GV_BRICKS_VOXELS_GLSL

#ifndef GV_CONE_MARCH_GLSL
#error "gv/bricks/voxels.glsl is part of gv/cone_march.glsl: include that (or gv/gigavoxels.glsl)"
#endif

// Public: marches voxel brick b from t until b.tExit, until the cone outgrows the brick's level
// (the renderer then descends again, to a coarser node) or until gv_stop(r). Leaves t where it
// stopped; lastNormal is the normal of the last lit sample (what constant regions are lit with).
void gv_march_voxel_brick(inout GvMarchResult r, GvRay ray, inout float t, GvBrickSegment b, inout vec3 lastNormal) {
    float voxelSize = b.boxSize / float(GV_BRICK_SIZE);
    while (t < b.tExit && !gv_stop(r)) {
        vec3 p = ray.origin + t * ray.dir;
        float diameter = gv_cone_diameter(ray, t);
        float dt = max(voxelSize, diameter) * gv_step_factor;
        vec3 u = gv_brick_coord(p, b.boxMin, b.boxSize);
        vec4 premul = gv_sample_brick(0u, b.slot, u);
        vec3 uCoarse = vec3(0.0);
        if (b.fineWeight < 1.0) {
            uCoarse = gv_brick_coord(p, b.parentMin, b.parentSize);
            premul = mix(gv_coarse_per_fine_(gv_sample_brick(0u, b.parentSlot, uCoarse)), premul, b.fineWeight);
        }
        r.steps += 1u;
        if (premul.a > 1e-4) {
            // Only samples that contribute pay for the other channels.
            vec3 normal = vec3(0.0);
            if (GV_NORMALS == GV_NORMALS_STORED) {
                normal = gv_sample_brick(1u, b.slot, u).xyz * 2.0 - 1.0;
                if (b.fineWeight < 1.0)
                    normal = mix(gv_sample_brick(1u, b.parentSlot, uCoarse).xyz * 2.0 - 1.0, normal, b.fineWeight);
            } else if (GV_NORMALS == GV_NORMALS_GRADIENT) {
                // Not stored: the seed's trade-off of memory and production time for
                // render time (six more taps for samples that contribute only).
                normal = gv_gradient_normal(b.slot, u);
            }
            if (dot(normal, normal) > 1e-12) lastNormal = normal;
            gv_lay_sample_(r, ray, premul, normal, p, t, b.level, voxelSize, b.slot, u, min(dt, b.tExit - t));
        } else {
            // Empty here: trilinear filtering spreads any non-empty voxel over two voxels
            // along the ray, so a one-voxel step cannot jump over it.
            dt = max(voxelSize, diameter);
        }
        t += dt;
        if (diameter > voxelSize * float(GV_BRANCHING)) break;  // re-descend to a coarser level
    }
}

#endif // GV_BRICKS_VOXELS_GLSL
