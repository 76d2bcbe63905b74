// Test runner of gv_tests_base: doctest's own main, with nothing of the GL tier (no backend
// option, no context to shut down).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
