// docs/tutorials/05-csg-scene.md: the block replaces the example's gv_produce_node
// (examples/scenes/csg.glsl), whose uniforms, CsgValue and csg_eval it uses.
#define gv_produce_node csg_example_produce_node
#include "csg.glsl"
#undef gv_produce_node
@SNIPPET@
