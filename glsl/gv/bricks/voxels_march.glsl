// The voxel brick type's march (gv/bricks/voxels.glsl), as statements over r, ray, t, b and
// lastNormal: the body of gv_march_voxel_brick, and what the renderer runs in place when no hook
// replaces the brick type. In place, not as a call: the call measured 3 to 7 % slower on NVIDIA
// (docs/performance.md, "Brick types"). No include guard: included twice on purpose.
    float voxelSize = b.boxSize / float(GV_BRICK_SIZE);
#ifdef GV_MARCH_OCCUPANCY_
    // Sub-blocks whose samples read only zeros are not fetched (TreeLayout::occupancy): the
    // same vec4(0), the same steps, the same image.
    uvec2 fineBits = gv_occupancy_bits_(b.slot);
    uvec2 coarseBits = b.fineWeight < 1.0 ? gv_occupancy_bits_(b.parentSlot) : uvec2(0u);
#endif
    // The ray's lines through the brick and its blend partner: a fetch is a multiply-add away.
    // Both made for every segment: built only for segments that blend, llvmpipe compiled a hook's
    // variant and the bounds-checking one differently, and images that must match to the bit
    // (tests/gl/test_shading.cpp, the bounds tests) moved by a step.
    GvBrickLine fineLine = gv_brick_line(ray.origin, ray.dir, b.slot, b.boxMin, b.boxSize);
    GvBrickLine coarseLine = gv_brick_line(ray.origin, ray.dir, b.parentSlot, b.parentMin, b.parentSize);
    while (t < b.tExit && !gv_stop(r)) {
        float diameter = gv_cone_diameter(ray, t) * gv_opacity_widening_(r);
        float dt = max(voxelSize, diameter) * gv_step_factor;
        vec3 u = gv_brick_line_coord(fineLine, t);
#ifdef GV_MARCH_OCCUPANCY_
        vec4 premul = gv_occupied_(fineBits, u) ? gv_brick_line_sample(0u, fineLine, u) : vec4(0.0);
#else
        vec4 premul = gv_brick_line_sample(0u, fineLine, u);
#endif
        vec3 uCoarse = vec3(0.0);
        if (b.fineWeight < 1.0) {
            uCoarse = gv_brick_line_coord(coarseLine, t);
#ifdef GV_MARCH_OCCUPANCY_
            vec4 coarse = gv_occupied_(coarseBits, uCoarse) ? gv_brick_line_sample(0u, coarseLine, uCoarse) : vec4(0.0);
#else
            vec4 coarse = gv_brick_line_sample(0u, coarseLine, uCoarse);
#endif
            premul = mix(gv_coarse_per_fine_(coarse), premul, b.fineWeight);
        }
        r.steps += 1u;
        if (premul.a > 1e-4) {
            vec3 p = ray.origin + t * ray.dir;
            // Only samples that contribute pay for the other channels.
            vec3 normal = vec3(0.0);
            if (GV_NORMALS == GV_NORMALS_STORED) {
                normal = gv_brick_line_sample(1u, fineLine, u).xyz * 2.0 - 1.0;
                if (b.fineWeight < 1.0)
                    normal = mix(gv_brick_line_sample(1u, coarseLine, uCoarse).xyz * 2.0 - 1.0, normal, b.fineWeight);
            } else if (GV_NORMALS == GV_NORMALS_GRADIENT) {
                // Not stored: the seed's trade-off of memory and production time for
                // render time (six more taps for samples that contribute only).
                normal = gv_gradient_normal_line(fineLine, u);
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
