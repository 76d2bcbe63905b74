// 8-bit RGBA images: PNG I/O (stb), GL readback and comparison.
// Row 0 is the TOP row (PNG order); GL readback flips rows accordingly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gv {

namespace gl { class Texture; }

struct Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba;  // width * height * 4

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgba(size_t(w) * size_t(h) * 4, 0) {}
    uint8_t* pixel(int x, int y) { return &rgba[(size_t(y) * size_t(width) + size_t(x)) * 4]; }
    const uint8_t* pixel(int x, int y) const { return &rgba[(size_t(y) * size_t(width) + size_t(x)) * 4]; }
    bool empty() const { return rgba.empty(); }
};

// Throws gv::Error(Io) naming the file on failure.
void writePng(const std::string& path, const Image& image);
Image readPng(const std::string& path);  // converted to RGBA

// Reads level 0 of an RGBA8 (or RGBA32F, clamped) 2D texture.
Image readTexture(const gl::Texture& texture);

struct ImageDiff {
    bool sameSize = false;
    int maxAbs = 0;            // largest channel difference, 0..255
    double meanAbs = 0.0;      // mean channel difference over all channels, 0..255
    double psnr = 0.0;         // dB over RGB+A; +inf when identical
    size_t differingPixels = 0;
};

ImageDiff compareImages(const Image& actual, const Image& expected);
// |a-b| per channel, scaled so small differences are visible, alpha forced to 255.
Image diffImage(const Image& actual, const Image& expected, int scale = 8);

} // namespace gv
