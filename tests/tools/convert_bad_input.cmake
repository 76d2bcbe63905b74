# ctest driver: gv-convert refuses bad options and inputs with a message naming the value and
# the fix, never a wrapped number, a 31-digit range or an empty output path.
#   -DCONVERT=<gv-convert> -DWORK_DIR=<dir>
function(expect_refusal status message_regex)
  execute_process(COMMAND ${CONVERT} ${ARGN} RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT r EQUAL ${status} OR NOT err MATCHES "${message_regex}")
    message(FATAL_ERROR "gv-convert ${ARGN}: expected status ${status} and '${message_regex}', got ${r}:\n${out}${err}")
  endif()
  message("gv-convert ${ARGN}: ${err}")
endfunction()
expect_refusal(2 "--generate shells:-5: use shells:SIDE with SIDE in \\[2, 65536\\]" --generate shells:-5 ${WORK_DIR}/unused.gvb)
expect_refusal(2 "--brick-size 1: give a finite number in \\[2, 64\\]" --brick-size 1 in.nii ${WORK_DIR}/unused.gvb)
expect_refusal(2 "--background nan: give a finite number" --background nan in.nii ${WORK_DIR}/unused.gvb)
# An empty argument cannot travel through a CMake list (ARGN drops it): spelled out.
execute_process(COMMAND ${CONVERT} --generate shells:8 "" RESULT_VARIABLE r ERROR_VARIABLE err)
if(NOT r EQUAL 2 OR NOT err MATCHES "the output path is empty")
  message(FATAL_ERROR "gv-convert with an empty output path: expected status 2 and a refusal, got ${r}:\n${err}")
endif()
file(WRITE ${WORK_DIR}/convert_unknown.xyz "not a volume")
expect_refusal(1 "convert_unknown.xyz: unknown volume format; name it .nii, .nii.gz, .hdr .*.gvb"
               ${WORK_DIR}/convert_unknown.xyz ${WORK_DIR}/unused.gvb)
