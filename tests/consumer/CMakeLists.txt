# A downstream project: finds the installed package exactly as a user would. The proxy-box
# program needs the core component alone; CONSUMER_DATA=ON adds the data component's program.
cmake_minimum_required(VERSION 3.25)
project(gigavoxels_consumer LANGUAGES CXX)
option(CONSUMER_DATA "Also build the program of the data component" OFF)
find_package(gigavoxels 0.1 REQUIRED COMPONENTS core)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE gigavoxels::core)
if(CONSUMER_DATA)
  find_package(gigavoxels 0.1 REQUIRED COMPONENTS data)
  add_executable(consumer_data data_check.cpp)
  target_link_libraries(consumer_data PRIVATE gigavoxels::data)
endif()
