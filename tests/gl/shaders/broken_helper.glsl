// A helper with an error the test looks for.
// The undeclared identifier is on line 6.

float broken_helper(float x) {
    float y = x;
    return y + undeclared_identifier_gv;
}
