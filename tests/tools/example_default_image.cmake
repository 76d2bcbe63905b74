# ctest driver: the default example exactly as `./gv.sh example` runs it (example 01, --headless
# --out FILE, nothing else: the 512^2 default view), its PNG compared with the analytic sphere by
# gv_sphere_check, no outlier allowed. The outlier map is written beside the image.
#   -DEXAMPLE=<gv-01-simple-sphere> -DCHECK=<gv_sphere_check> -DWORK_DIR=<dir>
include(${CMAKE_CURRENT_LIST_DIR}/run_headless.cmake)
set(out ${WORK_DIR}/example-01-default.png)
set(map ${WORK_DIR}/example-01-default.outliers.png)
file(REMOVE ${out} ${map})
gv_run_headless("example 01" stdout stderr ${EXAMPLE} --headless --out ${out})
message("${stdout}")
execute_process(COMMAND ${CHECK} ${out} --allowed 0 --map ${map}
                RESULT_VARIABLE r OUTPUT_VARIABLE checked ERROR_VARIABLE checkErrors)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "the default example's image has outliers against the analytic sphere (or could not be "
                      "checked, status ${r}):\n${checked}${checkErrors}")
endif()
message("${checked}")
