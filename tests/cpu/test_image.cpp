#include "common/image_check.hpp"
#include "gv/error.hpp"
#include "gv/image.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>

TEST_CASE("image: identical images compare as equal with infinite PSNR") {
    gv::Image a(4, 3);
    for (size_t i = 0; i < a.rgba.size(); ++i) a.rgba[i] = uint8_t(i * 5);
    const gv::ImageDiff d = gv::compareImages(a, a);
    CHECK(d.sameSize);
    CHECK(d.maxAbs == 0);
    CHECK(d.meanAbs == 0.0);
    CHECK(std::isinf(d.psnr));
    CHECK(d.differingPixels == 0);
}

TEST_CASE("image: known differences give known max, mean and PSNR") {
    gv::Image a(2, 2), b(2, 2);  // 16 channels
    b.pixel(1, 0)[0] = 10;       // one channel off by 10
    b.pixel(0, 1)[3] = 4;        // one channel off by 4
    const gv::ImageDiff d = gv::compareImages(a, b);
    CHECK(d.maxAbs == 10);
    CHECK(d.meanAbs == doctest::Approx(14.0 / 16.0));
    const double mse = (100.0 + 16.0) / 16.0;
    CHECK(d.psnr == doctest::Approx(10.0 * std::log10(255.0 * 255.0 / mse)));
    CHECK(d.differingPixels == 2);
}

TEST_CASE("image: a size mismatch is reported, never compared") {
    const gv::ImageDiff d = gv::compareImages(gv::Image(2, 2), gv::Image(2, 3));
    CHECK_FALSE(d.sameSize);
    CHECK(d.maxAbs == 255);
}

TEST_CASE("image: PNG write/read round trip is lossless") {
    gv::Image a(5, 7);
    for (size_t i = 0; i < a.rgba.size(); ++i) a.rgba[i] = uint8_t((i * 37) ^ (i >> 2));
    const std::string path = gvtest::outputPath("roundtrip.png");
    gv::writePng(path, a);
    const gv::Image b = gv::readPng(path);
    CHECK(b.width == 5);
    CHECK(b.height == 7);
    CHECK(b.rgba == a.rgba);
}

TEST_CASE("image: unreadable or missing PNG names the file") {
    const std::string path = gvtest::outputPath("not_a_png.png");
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
        std::fputs("this is not a PNG", f);
        std::fclose(f);
    }
    try {
        gv::readPng(path);
        FAIL("readPng accepted a text file");
    } catch (const gv::Error& e) {
        CHECK(e.code() == gv::ErrorCode::Io);
        CHECK(std::string(e.what()).find("not_a_png.png") != std::string::npos);
    }
    CHECK_THROWS_AS(gv::readPng(gvtest::outputPath("does_not_exist.png")), gv::Error);
}

TEST_CASE("image: diff image amplifies differences and is opaque") {
    gv::Image a(1, 1), b(1, 1);
    b.pixel(0, 0)[1] = 3;
    const gv::Image d = gv::diffImage(a, b, 8);
    CHECK(d.pixel(0, 0)[0] == 0);
    CHECK(d.pixel(0, 0)[1] == 24);
    CHECK(d.pixel(0, 0)[3] == 255);
}

namespace {

// An opaque image of one colour.
gv::Image uniformImage(int width, int height, uint8_t r, uint8_t g, uint8_t b, uint8_t a = 255) {
    gv::Image image(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            uint8_t* p = image.pixel(x, y);
            p[0] = r;
            p[1] = g;
            p[2] = b;
            p[3] = a;
        }
    return image;
}

void offsetChannel(gv::Image& image, int x, int y, int channel, int delta) {
    uint8_t* p = image.pixel(x, y);
    p[channel] = uint8_t(int(p[channel]) + delta);
}

} // namespace

TEST_CASE("image: outliers - specks over the threshold are counted, the first in row order is named") {
    const gv::Image expected = uniformImage(16, 16, 100, 100, 100);
    gv::Image actual = expected;
    offsetChannel(actual, 10, 12, 1, -25);  // a dark speck
    offsetChannel(actual, 3, 4, 0, 30);     // the first in row order, though written second
    offsetChannel(actual, 7, 7, 2, 24);     // exactly the threshold: allowed
    offsetChannel(actual, 12, 2, 3, -10);   // alpha is compared too, under the threshold here
    const gv::OutlierReport r = gv::countOutliers(actual, expected);
    CHECK(r.sameSize);
    CHECK(r.outliers == 2);
    CHECK(r.counted == 16 * 16);  // a uniform image has no edges
    CHECK(r.maxDeviation == 30);
    CHECK(r.firstX == 3);
    CHECK(r.firstY == 4);
    // The map: outliers red, the rest the expected image at a third of its brightness.
    CHECK(r.map.width == 16);
    CHECK(r.map.pixel(3, 4)[0] == 255);
    CHECK(r.map.pixel(10, 12)[1] == 0);
    CHECK(r.map.pixel(7, 7)[0] == 33);
    CHECK(r.map.pixel(7, 7)[3] == 255);

    gv::OutlierOptions strict;
    strict.threshold = 9;
    CHECK(gv::countOutliers(actual, expected, strict).outliers == 4);
    const gv::OutlierReport none = gv::countOutliers(expected, expected);
    CHECK(none.outliers == 0);
    CHECK(none.maxDeviation == 0);
    CHECK(none.firstX == -1);
    CHECK(none.firstY == -1);
}

TEST_CASE("image: outliers - a colour discontinuity and the margin around it are left out") {
    // Left half 50, right half 200: columns 7 and 8 are edges (a neighbour differs by 150).
    gv::Image expected = uniformImage(16, 16, 50, 50, 50);
    for (int y = 0; y < 16; ++y)
        for (int x = 8; x < 16; ++x) expected.pixel(x, y)[0] = expected.pixel(x, y)[1] = expected.pixel(x, y)[2] = 200;
    gv::Image actual = expected;
    for (int x : {4, 5, 6, 9, 10, 11}) offsetChannel(actual, x, 3, 1, x < 8 ? 60 : -60);
    // Default margin 2: columns 5..10 are left out, 4 and 11 counted.
    const gv::OutlierReport r = gv::countOutliers(actual, expected);
    CHECK(r.outliers == 2);
    CHECK(r.counted == 16 * (16 - 6));
    CHECK(r.firstX == 4);
    CHECK(r.firstY == 3);
    CHECK(r.map.pixel(5, 3)[2] > r.map.pixel(4, 0)[2]);  // the band is tinted blue, not marked red
    CHECK(r.map.pixel(5, 3)[0] != 255);
    // Margin 0: only the edge columns themselves are left out.
    gv::OutlierOptions tight;
    tight.edgeMargin = 0;
    const gv::OutlierReport t = gv::countOutliers(actual, expected, tight);
    CHECK(t.outliers == 6);
    CHECK(t.counted == 16 * (16 - 2));
    // Margin 3: columns 4..11.
    gv::OutlierOptions wide;
    wide.edgeMargin = 3;
    CHECK(gv::countOutliers(actual, expected, wide).outliers == 0);
    // A step of exactly the threshold is no edge: nothing is left out.
    gv::Image gentle = uniformImage(16, 16, 50, 50, 50);
    for (int y = 0; y < 16; ++y) gentle.pixel(12, y)[0] = 74;
    CHECK(gv::countOutliers(gentle, gentle).counted == 16 * 16);
}

TEST_CASE("image: outliers - partial alpha of the edge source marks a silhouette") {
    // Premultiplied: transparent background, one pixel of partial coverage at (8, 8).
    gv::Image expected = uniformImage(16, 16, 0, 0, 0, 0);
    expected.pixel(8, 8)[3] = 10;  // a coverage step under the threshold: only its alpha makes it an edge
    gv::Image actual = expected;
    offsetChannel(actual, 10, 10, 0, 40);  // Chebyshev distance 2: left out
    offsetChannel(actual, 11, 8, 0, 40);   // distance 3: counted
    const gv::OutlierReport r = gv::countOutliers(actual, expected);
    CHECK(r.counted == 16 * 16 - 5 * 5);
    CHECK(r.outliers == 1);
    CHECK(r.firstX == 11);
    CHECK(r.firstY == 8);

    // Another edge source: its silhouette, not the expected image's, is left out. Composited
    // images are opaque everywhere, so tests pass the premultiplied render for the edges.
    gv::Image composited = uniformImage(16, 16, 20, 20, 20);
    gv::Image actualComposited = composited;
    offsetChannel(actualComposited, 10, 10, 0, 40);
    offsetChannel(actualComposited, 11, 8, 0, 40);
    CHECK(gv::countOutliers(actualComposited, composited).outliers == 2);
    gv::OutlierOptions options;
    options.edgeSource = &expected;
    const gv::OutlierReport e = gv::countOutliers(actualComposited, composited, options);
    CHECK(e.outliers == 1);
    CHECK(e.counted == r.counted);
    CHECK(e.map.pixel(0, 0)[0] == 20 / 3);  // the map shows the expected image, not the edge source
}

TEST_CASE("image: outliers - a size mismatch is reported, never counted") {
    const gv::OutlierReport r = gv::countOutliers(gv::Image(4, 4), gv::Image(4, 5));
    CHECK_FALSE(r.sameSize);
    CHECK(r.outliers == 0);
    CHECK(r.counted == 0);
    CHECK(r.map.empty());
    CHECK_FALSE(gv::countOutliers(gv::Image(), gv::Image()).sameSize);
    const gv::Image small(4, 4);
    gv::OutlierOptions options;
    options.edgeSource = &small;
    CHECK_FALSE(gv::countOutliers(gv::Image(5, 5), gv::Image(5, 5), options).sameSize);
}

TEST_CASE("image: checkImage counts outliers only when asked, and reports them") {
    const gv::Image expected = uniformImage(8, 8, 100, 100, 100);
    gv::Image actual = expected;
    offsetChannel(actual, 2, 5, 0, 50);
    const gvtest::ImageCheck off = gvtest::checkImage(actual, expected, "check_no_outliers", {255, 255.0, 0.0});
    CHECK_FALSE(off.outliersCounted);
    gvtest::Tolerance tolerance{255, 255.0, 0.0};
    tolerance.outlierThreshold = 24;
    tolerance.maxOutliers = 1;
    const gvtest::ImageCheck on = gvtest::checkImage(actual, expected, "check_one_outlier", tolerance);
    CHECK(on.outliersCounted);
    CHECK(on.maxAbs == 50);
    CHECK(on.outliers.outliers == 1);
    CHECK(on.outliers.firstX == 2);
    CHECK(on.outliers.firstY == 5);
}
