// docs/tutorials/03-mandelbulb.md: the block replaces the example's gv_produce_voxel
// (examples/scenes/mandelbulb.glsl), whose uniforms, mb_estimate and mb_colour it uses.
#define gv_produce_voxel mandelbulb_example_produce_voxel
#include "mandelbulb.glsl"
#undef gv_produce_voxel
@SNIPPET@
