# Shared by the ctest drivers that run an executable headless (cmake -P scripts, included):
#   gv_run_headless(<what> <stdout var> <stderr var> <command> [args...])
# runs the command and stores its output. Without a GL context it prints [gv-skip] and returns
# from the calling script, unless GV_REQUIRE_GL=1 (CI), where that is a failure like any other
# non-zero exit, reported naming <what>. A macro, so that return() leaves the caller.
macro(gv_run_headless what outVar errVar)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE gv_run_result OUTPUT_VARIABLE ${outVar} ERROR_VARIABLE ${errVar})
  if(NOT gv_run_result EQUAL 0)
    if(${errVar} MATCHES "NoContext" AND NOT "$ENV{GV_REQUIRE_GL}" STREQUAL "1")
      message("[gv-skip] no GL context for ${what}")
      return()
    endif()
    message(FATAL_ERROR "${what} exited with ${gv_run_result}:\n${${outVar}}\n${${errVar}}")
  endif()
endmacro()
