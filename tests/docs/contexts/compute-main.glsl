// Functions and uniforms on their own: a compute shader with an empty main() after them.
@SNIPPET@
layout(local_size_x = 1) in;
void main() {}
