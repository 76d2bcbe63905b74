// gv_sphere_check IMAGE.png [--azimuth A] [--elevation E] [--distance R] [--allowed N]
//                 [--threshold T] [--margin M] [--map OUT.png]
// Compares a PNG of the simple-sphere examples (01, 02: the default sphere composited over the
// harness background) with the analytic ray-sphere render of the same orbit camera and counts
// outliers away from the silhouette (gv::countOutliers). Exits 0 when there are at most N
// (default 0). Used by ctest on the image `./gv.sh example` writes, and by hand at other sizes.
#include "common/sphere_reference.hpp"
#include "harness.hpp"

#include "gv/error.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

[[noreturn]] void usage(const char* why) {
    std::fprintf(stderr,
                 "gv_sphere_check: %s\nusage: gv_sphere_check IMAGE.png [--azimuth A] [--elevation E] [--distance R] "
                 "[--allowed N] [--threshold T] [--margin M] [--map OUT.png]\n",
                 why);
    std::exit(2);
}

double number(const char* flag, const char* text) {
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end == text || *end != '\0' || !(v == v) || v > 1e9 || v < -1e9)
        usage((std::string(flag) + " " + text + ": give a finite number").c_str());
    return v;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) usage("no image given");
    std::string image = argv[1], map;
    float azimuth = 30.0f, elevation = 20.0f, distance = 3.2f;
    gv::OutlierOptions options;
    long allowed = 0;
    for (int i = 2; i < argc; ++i) {
        const std::string flag = argv[i];
        if (i + 1 >= argc) usage((flag + " needs a value").c_str());
        const char* value = argv[++i];
        if (flag == "--azimuth") azimuth = float(number(argv[i - 1], value));
        else if (flag == "--elevation") elevation = float(number(argv[i - 1], value));
        else if (flag == "--distance") distance = float(number(argv[i - 1], value));
        else if (flag == "--allowed") allowed = long(number(argv[i - 1], value));
        else if (flag == "--threshold") options.threshold = int(number(argv[i - 1], value));
        else if (flag == "--margin") options.edgeMargin = int(number(argv[i - 1], value));
        else if (flag == "--map") map = value;
        else usage((flag + ": unknown option").c_str());
    }
    try {
        const gv::Image actual = gv::readPng(image);
        const gv::Camera camera =
            gvexample::orbitCamera(azimuth, elevation, distance, float(actual.width) / float(actual.height));
        // Premultiplied for the edges (partial alpha marks the silhouette), composited for the colours.
        const gv::Image reference = gvtest::renderSphereReference({}, camera, actual.width, actual.height);
        const gv::Image expected = gvexample::onBackground(reference);
        options.edgeSource = &reference;
        const gv::OutlierReport r = gv::countOutliers(actual, expected, options);
        if (!r.sameSize) usage("the image is empty");
        std::printf("%s (%dx%d, azimuth %g, elevation %g): %zu outliers over %d/255 in %zu pixels %d px away from the "
                    "silhouette (allowed %ld), max deviation %d",
                    image.c_str(), actual.width, actual.height, double(azimuth), double(elevation), r.outliers,
                    options.threshold, r.counted, options.edgeMargin, allowed, r.maxDeviation);
        if (r.outliers) std::printf(", first at (%d, %d)", r.firstX, r.firstY);
        std::printf("\n");
        if (!map.empty()) {
            gv::writePng(map, r.map);
            std::printf("outlier map (red: outliers, blue: silhouette band left out): %s\n", map.c_str());
        }
        return long(r.outliers) <= allowed ? 0 : 1;
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "gv_sphere_check: %s\n", e.what());
        return 1;
    }
}
