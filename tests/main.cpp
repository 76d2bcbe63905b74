// Test runner for both tiers. `--gv-backend=NAME` selects the GL backend of the GL tier
// (ctest registers every GL case once per backend); doctest ignores the option itself.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include "common/gl_fixture.hpp"

#include <cstring>

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i)
        if (std::strncmp(argv[i], "--gv-backend=", 13) == 0) gvtest::setBackend(argv[i] + 13);
    doctest::Context context(argc, argv);
    const int result = context.run();
    gvtest::shutdown();
    return result;
}
