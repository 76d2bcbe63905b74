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

# Fails unless <file> exists, <stdout> says "wrote <file>" (and, with MUST_SAY, that text too),
# and the file starts with the PNG signature.
function(gv_check_png_written what file stdout)
  cmake_parse_arguments(PARSE_ARGV 3 arg "" "MUST_SAY" "")
  string(FIND "${stdout}" "wrote ${file}" said)
  set(saidAlso 0)
  if(arg_MUST_SAY)
    string(FIND "${stdout}" "${arg_MUST_SAY}" saidAlso)
  endif()
  if(NOT EXISTS ${file} OR said EQUAL -1 OR saidAlso EQUAL -1)
    message(FATAL_ERROR "${what} did not say '${arg_MUST_SAY}' and write ${file}:\n${stdout}")
  endif()
  file(READ ${file} magic LIMIT 8 HEX)
  if(NOT magic STREQUAL "89504e470d0a1a0a")
    message(FATAL_ERROR "${file} is not a PNG (starts with ${magic})")
  endif()
endfunction()
