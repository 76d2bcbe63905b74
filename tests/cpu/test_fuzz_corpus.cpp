// Replays the kept fuzz corpus (tests/fuzz/corpus/<parser>/: seeds and every input a fuzz run
// found interesting or failing) through the parsers' fuzz entry points: each must parse or be
// refused with gv::Error, never crash. The fuzz targets themselves run outside CI
// (docs/volume-file-format.md, "Fuzzing").
#include "fuzz/fuzz_parsers.hpp"

#include "common/volume_files.hpp"

#include <doctest/doctest.h>

#include <dirent.h>

#include <algorithm>

TEST_CASE("fuzz corpus: every kept input of every parser parses or is refused with gv::Error") {
    size_t total = 0;
    for (const gvfuzz::ParserInfo& p : gvfuzz::parsers()) {
        const std::string dir = std::string(GV_FUZZ_CORPUS_DIR) + "/" + p.name;
        DIR* d = ::opendir(dir.c_str());
        REQUIRE_MESSAGE(d, "no corpus folder " << dir);
        std::vector<std::string> files;
        while (const dirent* e = ::readdir(d))
            if (e->d_name[0] != '.') files.push_back(dir + "/" + e->d_name);
        ::closedir(d);
        std::sort(files.begin(), files.end());
        size_t parsed = 0;
        for (const std::string& f : files) {
            CAPTURE(f);
            const std::vector<uint8_t> bytes = gvtest::readFile(f);
            parsed += gvfuzz::parse(p.parser, bytes.data(), bytes.size());
        }
        MESSAGE(std::string(p.name) << ": " << files.size() << " inputs, " << parsed << " parsed, " << files.size() - parsed << " refused");
        CHECK(files.size() > 0);
        total += files.size();
    }
    CHECK(total > 0);
}
