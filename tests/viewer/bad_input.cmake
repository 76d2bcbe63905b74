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

# Numbers: NaN and infinities are refused by name like any value out of range (strtod reads
# "nan" and "inf"; a range check by < and > lets NaN through), fractions where a count is due.
expect_failure("--azimuth nan: expected a finite number in \\[-3600, 3600\\]" --azimuth nan)
expect_failure("--distance inf: expected a finite number in \\[0.01, 1000\\]" --distance inf)
expect_failure("--width nan: expected a finite number in \\[8, 16384\\]" --width nan)
expect_failure("--frames 2.5: expected a whole number in \\[1, 1e\\+06\\]" --frames 2.5)
expect_failure("--max-depth -nan: expected a finite number" --max-depth -nan)
expect_failure("--cache-mb nan: expected a finite number" --cache-mb nan)
expect_failure("--budget-ms inf: expected a finite number" --budget-ms inf)
# Text inputs are bounded: a device or a huge file named by mistake is refused, not read for ever.
if(EXISTS /dev/zero)
  expect_failure("/dev/zero: more than 16 MiB; a script file \\(--script\\) is a small text file" --script /dev/zero)
endif()
expect_failure("--cut 1,0,0,nan: the offset D must be a finite number" --cut 1,0,0,nan)
# An empty argument cannot travel through a CMake list (ARGN drops it): spelled out.
execute_process(COMMAND ${VIEWER} --out "" RESULT_VARIABLE r ERROR_VARIABLE err)
if(NOT r EQUAL 2 OR NOT err MATCHES "--out: the path is empty")
  message(FATAL_ERROR "gv-viewer --out '': expected status 2 and a refusal, got ${r}:\n${err}")
endif()
