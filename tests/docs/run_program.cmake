# ctest driver (tests/docs/CMakeLists.txt: docs/program-*): a complete program of the documents,
# run as a user runs it. It must exit 0, say it converged and wrote the file, and the file must
# be a PNG. Without a GL context it is skipped ([gv-skip]) unless GV_REQUIRE_GL=1.
#   -DPROGRAM=<executable> -DNAME=<test name> -DWORK_DIR=<dir>
include(${CMAKE_CURRENT_LIST_DIR}/../tools/run_headless.cmake)
set(out ${WORK_DIR}/${NAME}.png)
file(REMOVE ${out})
gv_run_headless("${NAME}" stdout stderr ${PROGRAM} ${out})
string(FIND "${stdout}" "wrote ${out}" said)
string(FIND "${stdout}" "converged yes" converged)
if(NOT EXISTS ${out} OR said EQUAL -1 OR converged EQUAL -1)
  message(FATAL_ERROR "${NAME} did not converge and write ${out}:\n${stdout}\n${stderr}")
endif()
file(READ ${out} magic LIMIT 8 HEX)
if(NOT magic STREQUAL "89504e470d0a1a0a")
  message(FATAL_ERROR "${out} is not a PNG (starts with ${magic})")
endif()
message("${NAME}: ${stdout}")
