# The complete minimal program of docs/glsl-api.md ("A complete program"): your own GPU producer
# drawn by your own fragment shader, against the installed package. Installed with the docs
# (share/doc/gigavoxels/examples/embedding); build it from a copy:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build && build/embedding out.png
cmake_minimum_required(VERSION 3.25)
project(gigavoxels_embedding LANGUAGES CXX)
find_package(gigavoxels 0.1 REQUIRED COMPONENTS core)
add_executable(embedding main.cpp)
target_compile_features(embedding PRIVATE cxx_std_17)
target_link_libraries(embedding PRIVATE gigavoxels::core)
