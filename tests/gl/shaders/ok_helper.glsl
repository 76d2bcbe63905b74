float ok_helper(float x) {
    return x * 2.0;
}
