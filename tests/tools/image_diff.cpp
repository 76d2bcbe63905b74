// gv_image_diff A.png B.png MAX MEAN: exits 0 when the images match within MAX (largest channel
// difference) and MEAN (mean channel difference), both in 8-bit steps; prints the comparison.
// Used by ctest to compare the PNGs of example executables.
#include "gv/error.hpp"
#include "gv/image.hpp"

#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: gv_image_diff A.png B.png MAX MEAN\n");
        return 2;
    }
    try {
        const gv::Image a = gv::readPng(argv[1]), b = gv::readPng(argv[2]);
        const gv::ImageDiff d = gv::compareImages(a, b);
        const int maxAllowed = std::atoi(argv[3]);
        const double meanAllowed = std::atof(argv[4]);
        std::printf("%s vs %s: %s max %d (allowed %d), mean %.4f (allowed %.4f), PSNR %.1f dB, %zu pixels differ\n",
                    argv[1], argv[2], d.sameSize ? "" : "SIZE MISMATCH,", d.maxAbs, maxAllowed, d.meanAbs,
                    meanAllowed, d.psnr, d.differingPixels);
        return d.sameSize && d.maxAbs <= maxAllowed && d.meanAbs <= meanAllowed ? 0 : 1;
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "gv_image_diff: %s\n", e.what());
        return 1;
    }
}
