# Command-line tools (installed with the library).
add_executable(gv-convert gv-convert/main.cpp)
target_link_libraries(gv-convert PRIVATE gigavoxels::data)
set_target_properties(gv-convert PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
gv_set_warnings(gv-convert)
install(TARGETS gv-convert RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
