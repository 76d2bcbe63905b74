// A brick fill on its own: the node oracle the text leaves to the reader, answering data everywhere.
@SNIPPET@
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    return GV_ANSWER_DATA;
}
