#include "common/image_check.hpp"

#include "gv/error.hpp"
#include "gv/gl/gl.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace gvtest {

std::string outputPath(const std::string& fileName) {
    std::string flat = fileName;
    std::replace(flat.begin(), flat.end(), '/', '_');
    return std::string(GV_TEST_OUTPUT_DIR) + "/" + flat;
}

gv::ImageDiff checkImage(const gv::Image& actual, const gv::Image& expected, const std::string& name,
                         const Tolerance& tolerance) {
    const gv::ImageDiff d = gv::compareImages(actual, expected);
    const bool ok = d.sameSize && d.maxAbs <= tolerance.maxAbs && d.meanAbs <= tolerance.meanAbs &&
                    (tolerance.minPsnr <= 0.0 || d.psnr >= tolerance.minPsnr);
    INFO(name << ": max " << d.maxAbs << " (allowed " << tolerance.maxAbs << "), mean " << d.meanAbs
              << " (allowed " << tolerance.meanAbs << "), PSNR " << d.psnr << " dB (required "
              << tolerance.minPsnr << "), differing pixels " << d.differingPixels
              << std::string(d.sameSize ? "" : ", SIZE MISMATCH"));
    CHECK(ok);
    if (!ok) {
        gv::writePng(outputPath(name + ".actual.png"), actual);
        if (!expected.empty()) gv::writePng(outputPath(name + ".expected.png"), expected);
        if (d.sameSize) gv::writePng(outputPath(name + ".diff.png"), gv::diffImage(actual, expected));
        MESSAGE("images written to " << outputPath(name + ".*.png"));
    }
    return d;
}

gv::ImageDiff checkGolden(const gv::Image& actual, const std::string& suiteAndCase,
                          const Tolerance& tolerance) {
    namespace fs = std::filesystem;
    const fs::path golden = fs::path(GV_TEST_GOLDEN_DIR) / (suiteAndCase + ".png");
    const char* update = std::getenv("GV_UPDATE_GOLDEN");
    if (update && std::strcmp(update, "1") == 0) {
        fs::create_directories(golden.parent_path());
        gv::writePng(golden.string(), actual);
        std::ofstream version(fs::path(GV_TEST_GOLDEN_DIR) / "MESA_VERSION");
        version << reinterpret_cast<const char*>(glGetString(GL_RENDERER)) << " | "
                << reinterpret_cast<const char*>(glGetString(GL_VERSION)) << "\n";
        MESSAGE("golden updated: " << golden.string());
        return gv::compareImages(actual, actual);
    }
    gv::Image expected;
    try {
        expected = gv::readPng(golden.string());
    } catch (const gv::Error& e) {
        FAIL_CHECK("missing golden " << golden.string() << " (" << std::string(e.what())
                                     << "); regenerate goldens with ./gv.sh goldens");
        return gv::compareImages(actual, expected);
    }
    return checkImage(actual, expected, "golden_" + suiteAndCase, tolerance);
}

} // namespace gvtest
