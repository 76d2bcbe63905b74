# ctest driver: gv-convert stopped by SIGTERM half way leaves no OUTPUT.partial.<pid> behind
# (gv::removePartialFilesOnSignals). A 1024^3 generated volume takes well over a second here; on
# a machine that finishes first the finished file is the only one allowed.
#   -DCONVERT=<gv-convert> -DWORK_DIR=<dir>
set(dir ${WORK_DIR}/convert-interrupted)
file(REMOVE_RECURSE ${dir})
file(MAKE_DIRECTORY ${dir})
find_program(TIMEOUT timeout REQUIRED)
execute_process(COMMAND ${TIMEOUT} -s TERM 1 ${CONVERT} --quiet --generate shells:1024 ${dir}/out.gvb
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(GLOB left ${dir}/*)
if(r EQUAL 124)  # stopped by the signal
  if(left)
    message(FATAL_ERROR "gv-convert stopped by SIGTERM left ${left}")
  endif()
  message("gv-convert stopped by SIGTERM after 1 s: nothing left in ${dir}")
elseif(r EQUAL 0)
  if(NOT left STREQUAL "${dir}/out.gvb")
    message(FATAL_ERROR "gv-convert finished within 1 s but left ${left}")
  endif()
  message("gv-convert finished within 1 s: only the output is there")
else()
  message(FATAL_ERROR "gv-convert ended with status ${r}:\n${out}${err}")
endif()
file(REMOVE_RECURSE ${dir})
