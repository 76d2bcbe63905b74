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
