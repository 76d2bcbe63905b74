// One libFuzzer target per parser: GV_FUZZ_PARSER names the gvfuzz::Parser (see CMakeLists.txt).
#include "fuzz_parsers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    gvfuzz::parse(gvfuzz::Parser::GV_FUZZ_PARSER, data, size);
    return 0;
}
