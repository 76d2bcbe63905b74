#include "common/image_check.hpp"

#include "gv/error.hpp"
#include "gv/gl/gl.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gvtest {

std::string outputPath(const std::string& fileName) {
    std::string flat = fileName;
    std::replace(flat.begin(), flat.end(), '/', '_');
    return std::string(GV_TEST_OUTPUT_DIR) + "/" + flat;
}

ImageCheck checkImage(const gv::Image& actual, const gv::Image& expected, const std::string& name,
                      const Tolerance& tolerance) {
    ImageCheck d;
    static_cast<gv::ImageDiff&>(d) = gv::compareImages(actual, expected);
    bool ok = d.sameSize && d.maxAbs <= tolerance.maxAbs && d.meanAbs <= tolerance.meanAbs &&
              (tolerance.minPsnr <= 0.0 || d.psnr >= tolerance.minPsnr);
    std::ostringstream outliers;
    if (tolerance.outlierThreshold >= 0) {
        gv::OutlierOptions options;
        options.threshold = tolerance.outlierThreshold;
        options.edgeMargin = tolerance.edgeMargin;
        options.edgeSource = tolerance.edgeSource;
        d.outliers = gv::countOutliers(actual, expected, options);
        d.outliersCounted = true;
        ok = ok && d.outliers.sameSize && d.outliers.outliers <= tolerance.maxOutliers;
        outliers << ", outliers " << d.outliers.outliers << " (allowed " << tolerance.maxOutliers << ": over "
                 << tolerance.outlierThreshold << " among the " << d.outliers.counted << " pixels "
                 << tolerance.edgeMargin << " px away from edges), max deviation there " << d.outliers.maxDeviation;
        if (d.outliers.outliers) outliers << ", first at (" << d.outliers.firstX << ", " << d.outliers.firstY << ")";
        if (d.sameSize && !d.outliers.sameSize) outliers << ", EDGE SOURCE SIZE MISMATCH";
    }
    const std::string outlierText = outliers.str();
    INFO(name << ": max " << d.maxAbs << " (allowed " << tolerance.maxAbs << "), mean " << d.meanAbs
              << " (allowed " << tolerance.meanAbs << "), PSNR " << d.psnr << " dB (required "
              << tolerance.minPsnr << "), differing pixels " << d.differingPixels << outlierText
              << std::string(d.sameSize ? "" : ", SIZE MISMATCH"));
    CHECK(ok);
    if (!ok) {
        gv::writePng(outputPath(name + ".actual.png"), actual);
        if (!expected.empty()) gv::writePng(outputPath(name + ".expected.png"), expected);
        if (d.sameSize) gv::writePng(outputPath(name + ".diff.png"), gv::diffImage(actual, expected));
        // Red: outliers; blue: the edge band left out.
        if (d.outliersCounted && d.outliers.sameSize) gv::writePng(outputPath(name + ".outliers.png"), d.outliers.map);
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
