# ctest driver (tests/docs/CMakeLists.txt: docs/cpp-broken-block-fails): builds a target that must
# NOT compile, a documentation block broken on purpose, and checks that the compiler's message
# names the document line given in WHERE_FILE ("docs/...md:LINE").
#   -DBUILD_DIR=<build tree> -DTARGET=<target> -DWHERE_FILE=<file holding DOC:LINE>
file(READ ${WHERE_FILE} where)
string(STRIP "${where}" where)
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(result EQUAL 0)
  message(FATAL_ERROR "${TARGET} compiled, but its block (${where}) was broken on purpose:\n${out}${err}")
endif()
string(FIND "${out}${err}" "${where}:" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${TARGET} failed, but its messages do not name ${where}:\n${out}${err}")
endif()
string(REGEX MATCH "[^\n]*${where}:[^\n]*" line "${out}${err}")
message("as expected, the broken block fails to compile: ${line}")
