// GigaVoxels-GL GLSL configuration block.
//
// Every macro the user may set before including the library, with its default. The host sets the
// tree's values: a user embedding the traversal in their own shader compiles it with
// gv::Volume::glslDefines() (layout and shading; docs/glsl-api.md), never by hand. The layout
// defaults exist only for shaders that never touch the pools (a producer's function compiled on
// its own, a dense baseline): gv/pools.glsl refuses to compile where one of them is in use, and
// where GV_DEFINES_HASH, which only Volume::glslDefines() gives, is missing. At run time every
// march compares that hash with the bound frame block's (gv/cone_march.glsl): a shader compiled
// for another volume draws nothing and the volume's next endFrame throws, naming both hashes.
//
//   GV_DEFINES_HASH         hash of the volume's defines (gv::Volume::glslDefines())  required
//                           by gv/pools.glsl
//
//   GV_BRANCHING            N per axis (2 = octree)                         default 2u
//   GV_BRICK_SIZE           B voxels per brick side, border excluded       default 8u
//   GV_BRICK_BORDER         b border voxels per side                        default 1u
//   GV_CHANNEL_COUNT        brick channels                                  default 1u
//   GV_CHANNELc_FORMAT      GV_FORMAT_RGBA8 / R32F / R16F of channel c     default RGBA8
//   GV_CHANNELc_OFFSET      word offset of channel c's pool region          default 0u
//   GV_CHANNELc_WORDS       words per brick of channel c                    from the format
//   GV_TILE_COUNT           node tiles (usage buffer: tiles, then slots)    required for usage
//   GV_BRICK_ATLAS          define it when bricks live in 3D textures (gv::BrickStorage::Atlas):
//                           channel c is `gv_atlas[c]` on texture unit GV_TEXTURE_ATLAS + c
//   GV_ATLAS_BRICKS_X/Y/Z   atlas size in bricks per axis (Atlas only)
//   GV_CHANNELc_IMAGE_FORMAT  rgba8 / r16f / r32f: image format producers write (Atlas only)
//   GV_USER_POOLS           define it when your shader declares the pool buffers itself
//                           (same names as glsl/gv/pools.glsl)
//   GV_NO_FEEDBACK          define it to disable requests and usage stamps (a read-only
//                           renderer, e.g. a fragment shader drawing a frozen cache)
//   GV_CUSTOM_SHADE         define it and provide `vec4 gv_shade(GvSample s)` before including
//                           gv/cone_march.glsl (sample shading / transfer function hook)
//   GV_CUSTOM_APERTURE      define it and provide `float gv_cone_diameter(GvRay ray, float t)`
//                           after including gv/cone_march.glsl, which declares GvRay (pixel
//                           footprint, depth of field); it must stay > 0
//   GV_NORMALS              GV_NORMALS_NONE / STORED / GRADIENT: where shading normals come from
//                           default STORED when channel 1 is RGBA8, else NONE (gv::NormalSource)
//   GV_GRADIENT_SIGN        normal = GV_GRADIENT_SIGN * gradient of channel 0's scalar:
//                           -1.0 for densities (they grow inwards, the default), +1.0 for
//                           signed distances
//   GV_TRANSFER_FUNCTION    define it to colour samples in the renderer from the LUT
//                           `gv_transfer_lut` (texture unit GV_TEXTURE_TRANSFER) indexed by
//                           channel 0's scalar (R16F/R32F: the value; RGBA8: alpha); editing
//                           the LUT never re-produces a brick (gv::TransferFunction)
//   GV_CHECK_BOUNDS         define it (with GV_BRICK_COUNT, the brick slots) to check every pool
//                           index and brick address before use (gv/bounds.glsl): what
//                           gv::Volume::glslDefines() gives for VolumeDesc::checkBounds
//   GV_ASK_AHEAD_OPACITY    a ray asks for every missing region it meets while what it drew so
//                           far (the cached coarser levels included) is less opaque than this;
//                           beyond, for none but the first (gv/cone_march.glsl). Default 0.25;
//                           0.0 = only ever the first region a ray meets
//   GV_RENDER_HOOK          the library's renderer includes "gv_render_hook.glsl" (the text of
//                           gv::ShadingDesc::hookGlsl), which defines gv_shade (GV_CUSTOM_SHADE)
//
// Embedding in your own shaders (docs/glsl-api.md): include gv/gigavoxels.glsl and draw between
// Volume::beginFrame and Volume::endFrame, which bind the pools and the frame block and turn the
// requests your rays write into production. To draw only what is cached (no beginFrame), define
// GV_NO_FEEDBACK and bind the pools with Volume::bindPools(). Where the hooks go: GV_CUSTOM_SHADE
// and GV_CUSTOM_APERTURE above.
// A float-format channel 0 (R16F/R32F) is read as (value, 0, 0, 1): the default shading treats
// it as opaque, so such trees need a GV_CUSTOM_SHADE transfer function.
#ifndef GV_CONFIG_GLSL
#define GV_CONFIG_GLSL

#include "gv/layout.glsl"

#ifndef GV_BRANCHING
#define GV_BRANCHING 2u
#define GV_LAYOUT_DEFAULTED_ 1
#endif
#ifndef GV_BRICK_SIZE
#define GV_BRICK_SIZE 8u
#define GV_LAYOUT_DEFAULTED_ 1
#endif
#ifndef GV_BRICK_BORDER
#define GV_BRICK_BORDER 1u
#define GV_LAYOUT_DEFAULTED_ 1
#endif
#ifndef GV_CHANNEL_COUNT
#define GV_CHANNEL_COUNT 1u
#define GV_LAYOUT_DEFAULTED_ 1
#endif
#ifndef GV_TILE_COUNT
#ifdef GV_CHECK_BOUNDS
#error "GV_CHECK_BOUNDS needs GV_TILE_COUNT (and GV_BRICK_COUNT): compile with gv::Volume::glslDefines()"
#endif
#define GV_TILE_COUNT 1u
#define GV_LAYOUT_DEFAULTED_ 1
#endif
#ifndef GV_NORMALS
#define GV_NORMALS (GV_CHANNEL_COUNT >= 2u && GV_CHANNEL1_FORMAT == GV_FORMAT_RGBA8 ? GV_NORMALS_STORED : GV_NORMALS_NONE)
#endif
#ifndef GV_GRADIENT_SIGN
#define GV_GRADIENT_SIGN (-1.0)
#endif
#ifndef GV_ASK_AHEAD_OPACITY
#define GV_ASK_AHEAD_OPACITY 0.25
#endif

#if defined(GV_BRICK_ATLAS) && !(defined(GV_ATLAS_BRICKS_X) && defined(GV_ATLAS_BRICKS_Y) && defined(GV_ATLAS_BRICKS_Z))
#define GV_LAYOUT_DEFAULTED_ 1
#endif
#ifndef GV_ATLAS_BRICKS_X
#define GV_ATLAS_BRICKS_X 1u
#endif
#ifndef GV_ATLAS_BRICKS_Y
#define GV_ATLAS_BRICKS_Y 1u
#endif
#ifndef GV_ATLAS_BRICKS_Z
#define GV_ATLAS_BRICKS_Z 1u
#endif

#define GV_NODES_PER_TILE (GV_BRANCHING * GV_BRANCHING * GV_BRANCHING)
#define GV_BRICK_SIDE (GV_BRICK_SIZE + 2u * GV_BRICK_BORDER)
#define GV_BRICK_VOXELS (GV_BRICK_SIDE * GV_BRICK_SIDE * GV_BRICK_SIDE)

#ifndef GV_CHANNEL0_FORMAT
#define GV_CHANNEL0_FORMAT GV_FORMAT_RGBA8
#define GV_LAYOUT_DEFAULTED_ 1
#endif
#ifndef GV_CHANNEL0_IMAGE_FORMAT
#define GV_CHANNEL0_IMAGE_FORMAT rgba8
#endif
#ifndef GV_CHANNEL0_OFFSET
#define GV_CHANNEL0_OFFSET 0u
#define GV_LAYOUT_DEFAULTED_ 1
#endif
#ifndef GV_CHANNEL0_WORDS
#define GV_CHANNEL0_WORDS (GV_CHANNEL0_FORMAT == GV_FORMAT_R16F ? (GV_BRICK_VOXELS + 1u) / 2u : GV_BRICK_VOXELS)
#endif
#ifndef GV_CHANNEL1_FORMAT
#define GV_CHANNEL1_FORMAT GV_FORMAT_RGBA8
#endif
#ifndef GV_CHANNEL1_IMAGE_FORMAT
#define GV_CHANNEL1_IMAGE_FORMAT rgba8
#endif
#ifndef GV_CHANNEL1_OFFSET
#define GV_CHANNEL1_OFFSET 0u
#endif
#ifndef GV_CHANNEL1_WORDS
#define GV_CHANNEL1_WORDS (GV_CHANNEL1_FORMAT == GV_FORMAT_R16F ? (GV_BRICK_VOXELS + 1u) / 2u : GV_BRICK_VOXELS)
#endif
#ifndef GV_CHANNEL2_FORMAT
#define GV_CHANNEL2_FORMAT GV_FORMAT_RGBA8
#endif
#ifndef GV_CHANNEL2_IMAGE_FORMAT
#define GV_CHANNEL2_IMAGE_FORMAT rgba8
#endif
#ifndef GV_CHANNEL2_OFFSET
#define GV_CHANNEL2_OFFSET 0u
#endif
#ifndef GV_CHANNEL2_WORDS
#define GV_CHANNEL2_WORDS (GV_CHANNEL2_FORMAT == GV_FORMAT_R16F ? (GV_BRICK_VOXELS + 1u) / 2u : GV_BRICK_VOXELS)
#endif
#ifndef GV_CHANNEL3_FORMAT
#define GV_CHANNEL3_FORMAT GV_FORMAT_RGBA8
#endif
#ifndef GV_CHANNEL3_IMAGE_FORMAT
#define GV_CHANNEL3_IMAGE_FORMAT rgba8
#endif
#ifndef GV_CHANNEL3_OFFSET
#define GV_CHANNEL3_OFFSET 0u
#endif
#ifndef GV_CHANNEL3_WORDS
#define GV_CHANNEL3_WORDS (GV_CHANNEL3_FORMAT == GV_FORMAT_R16F ? (GV_BRICK_VOXELS + 1u) / 2u : GV_BRICK_VOXELS)
#endif

#endif // GV_CONFIG_GLSL
