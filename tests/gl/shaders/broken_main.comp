// Includes a file with a deliberate error on its line 6.
#include "ok_helper.glsl"
#include "broken_helper.glsl"
layout(local_size_x = 1) in;
void main() { }
