# A downstream project: finds the installed package exactly as a user would.
cmake_minimum_required(VERSION 3.25)
project(gigavoxels_consumer LANGUAGES CXX)
find_package(gigavoxels 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE gigavoxels::gigavoxels gigavoxels::volume)
