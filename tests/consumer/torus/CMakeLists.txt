cmake_minimum_required(VERSION 3.25)
project(gv_torus_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(gigavoxels 0.1 REQUIRED COMPONENTS core)

add_executable(gv-torus main.cpp)
target_link_libraries(gv-torus PRIVATE gigavoxels::core)
