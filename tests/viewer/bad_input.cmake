# ctest driver of viewer/bad-input: bad scripts and flags end with status 2 and a message naming
# the file, the line or the flag, and the fix; never a crash. Needs no GL (checked before the
# context is made).
function(expect_failure message_regex)
  execute_process(COMMAND ${VIEWER} ${ARGN} RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT r EQUAL 2)
    message(FATAL_ERROR "gv-viewer ${ARGN}: exit status ${r}, expected 2\n${out}${err}")
  endif()
  if(NOT err MATCHES "${message_regex}")
    message(FATAL_ERROR "gv-viewer ${ARGN}: message does not match '${message_regex}':\n${err}")
  endif()
  message("gv-viewer ${ARGN}: ${err}")
endfunction()

file(WRITE ${WORK_DIR}/viewer-bad-key.txt "frames 1\n# a comment\nkey cc\n")
expect_failure("viewer-bad-key.txt:3: unknown key 'cc'; use one of: plus" --script ${WORK_DIR}/viewer-bad-key.txt)
file(WRITE ${WORK_DIR}/viewer-bad-count.txt "frames many\n")
expect_failure("viewer-bad-count.txt:1: 'frames': the count must be a number, got 'many'"
               --script ${WORK_DIR}/viewer-bad-count.txt)
expect_failure("missing.txt: cannot read the script file" --script ${WORK_DIR}/missing.txt)
expect_failure("--scene nope: unknown scene; use one of 01-simple-sphere" --scene nope)
expect_failure("unknown option --frobnicate" --frobnicate)
