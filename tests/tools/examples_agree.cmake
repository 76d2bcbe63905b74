# ctest driver: run examples 01 (GPU producer) and 02 (CPU producer) headless on the same view
# and require their PNGs to agree within mean 1/255 of full scale (1.0 in 8-bit steps).
include(${CMAKE_CURRENT_LIST_DIR}/run_headless.cmake)
foreach(ex IN ITEMS 01 02)
  gv_run_headless("example ${ex}" out err ${EX${ex}} --headless --width 128 --height 128 --out ${WORK_DIR}/example${ex}.png)
  message("${out}")
endforeach()
execute_process(COMMAND ${DIFF} ${WORK_DIR}/example01.png ${WORK_DIR}/example02.png 4 1.0 RESULT_VARIABLE r)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "examples 01 and 02 disagree")
endif()
