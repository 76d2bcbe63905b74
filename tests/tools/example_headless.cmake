# ctest driver: one example executable run headless to a PNG, as a user runs it
# (tests/CMakeLists.txt: examples/<name>). It must exit 0, say it wrote the file, and the file
# must be a PNG. The pictures themselves are checked against goldens and references by the GL
# tests, which render the same scenes through the same harness code.
#   -DEXAMPLE=<executable> -DNAME=<test name> -DWORK_DIR=<dir> -DARGS=<extra flags, comma-separated, or ->
include(${CMAKE_CURRENT_LIST_DIR}/run_headless.cmake)
set(out ${WORK_DIR}/example-${NAME}.png)
if(ARGS STREQUAL "-")
  set(ARGS "")
endif()
string(REPLACE "," ";" ARGS "${ARGS}")
file(REMOVE ${out})
gv_run_headless("${NAME}" stdout stderr ${EXAMPLE} --headless --width 64 --height 64 ${ARGS} --out ${out})
gv_check_png_written("${NAME}" ${out} "${stdout}\n${stderr}")
string(REGEX MATCH "[^\n]*\n[^\n]*\n$" last "${stdout}")
message("${NAME}: ${last}")
