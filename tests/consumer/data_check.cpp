// A downstream program of the data component (find_package(gigavoxels COMPONENTS data)): a
// generated volume through the converter (zstd, zlib) to a brick file and back. No GL.
#include <gv/data/brick_file.hpp>
#include <gv/error.hpp>

#include <cstdio>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    const std::string path = argc > 1 ? argv[1] : "consumer.gvb";
    try {
        gv::VolumeInfo info;
        info.path = "consumer volume";
        info.dims = glm::uvec3(12, 9, 7);
        auto source = gv::makeGeneratedVolume(info, [](uint32_t z, float* slice) {
            for (int i = 0; i < 12 * 9; ++i) slice[i] = float((i + int(z)) % 5);
        });
        gv::convertVolume(*source, path);
        const gv::BrickFile file(path);
        std::vector<float> brick;
        file.readBrick(0, glm::uvec3(1, 1, 0), brick);
        if (file.pyramid().levels != 2 || brick.size() != 1000) {
            std::fprintf(stderr, "consumer-data: the brick file read back wrong\n");
            return 1;
        }
        std::printf("consumer-data: %s: %u levels, brick (1, 1, 0) read back\n", path.c_str(), file.pyramid().levels);
        return 0;
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "consumer-data: %s\n", e.what());
        return 1;
    }
}
