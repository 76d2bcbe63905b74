# ctest driver (tests/docs/CMakeLists.txt: docs/program-*): a complete program of the documents,
# run as a user runs it. It must exit 0, say it converged and wrote the file, and the file must
# be a PNG. Without a GL context it is skipped ([gv-skip]) unless GV_REQUIRE_GL=1.
#   -DPROGRAM=<executable> -DNAME=<test name> -DWORK_DIR=<dir>
include(${CMAKE_CURRENT_LIST_DIR}/../tools/run_headless.cmake)
set(out ${WORK_DIR}/${NAME}.png)
file(REMOVE ${out})
gv_run_headless("${NAME}" stdout stderr ${PROGRAM} ${out})
gv_check_png_written("${NAME}" ${out} "${stdout}\n${stderr}" MUST_SAY "converged yes")
message("${NAME}: ${stdout}")
