// Image assertions for tests: a max and a mean threshold (0..255 per channel), a PSNR floor and
// an outlier count, and on failure <name>.actual.png / .expected.png / .diff.png (and
// .outliers.png when outliers are counted) written under build/test-output/.
#pragma once

#include "gv/image.hpp"

#include <string>

namespace gvtest {

// Differences are in 8-bit steps (0..255): "mean 1/255 of full scale" is meanAbs = 1.0.
struct Tolerance {
    int maxAbs = 0;         // largest allowed channel difference, in 8-bit steps
    double meanAbs = 0.0;   // allowed mean channel difference, in 8-bit steps
    double minPsnr = 0.0;   // 0 = not checked
    // Outliers (gv::countOutliers): pixels off by more than outlierThreshold in some channel,
    // away from the edges of edgeSource. A PSNR hides a few hundred dark specks in a 512^2
    // image; this does not.
    int outlierThreshold = -1;            // -1 = not checked
    size_t maxOutliers = 0;
    int edgeMargin = 2;                   // pixels around edges left out
    const gv::Image* edgeSource = nullptr;  // whose edges are left out; default: the expected image
};

// The comparison, and the outlier count when the tolerance asks for one.
struct ImageCheck : gv::ImageDiff {
    bool outliersCounted = false;
    gv::OutlierReport outliers;
};

// A mean bound and an outlier count (pixels more than `outlierThreshold` off, edges excluded),
// no bound on the largest difference: two renders of one view that may differ at a few edges.
inline Tolerance meanAndOutliers(double meanAbs, size_t maxOutliers, int outlierThreshold = 24) {
    Tolerance t;
    t.maxAbs = 255;
    t.meanAbs = meanAbs;
    t.outlierThreshold = outlierThreshold;
    t.maxOutliers = maxOutliers;
    return t;
}

// Returns the comparison; CHECKs the tolerance. `name` may contain '/' (becomes '_').
ImageCheck checkImage(const gv::Image& actual, const gv::Image& expected, const std::string& name,
                      const Tolerance& tolerance);

// Compares against tests/golden/<suite>/<case>.png. With GV_UPDATE_GOLDEN=1 the golden is
// (re)written instead, and tests/golden/MESA_VERSION records the renderer that made it.
gv::ImageDiff checkGolden(const gv::Image& actual, const std::string& suiteAndCase,
                          const Tolerance& tolerance);

std::string outputPath(const std::string& fileName);

} // namespace gvtest
