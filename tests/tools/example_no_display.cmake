# ctest driver: example 01 started without --headless where no window can open (DISPLAY and
# WAYLAND_DISPLAY unset) falls back to a headless run: it says so, converges in quality mode and
# writes its PNG, the image --headless gives (not one progressive frame of the window's): within
# 4 steps and mean 0.1 of it, as two llvmpipe runs of one example agree (a few pixels differ by 1).
include(${CMAKE_CURRENT_LIST_DIR}/run_headless.cmake)
gv_run_headless("example 01 --headless" out err ${EXAMPLE} --headless --width 128 --height 128 --out ${WORK_DIR}/no_display_headless.png)
gv_check_png_written("example 01 --headless" ${WORK_DIR}/no_display_headless.png "${out}")
gv_run_headless("example 01 without a display" out err ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY
                ${EXAMPLE} --width 128 --height 128 --out ${WORK_DIR}/no_display_fallback.png)
string(FIND "${err}" "running --headless" said)
if(said EQUAL -1)
  message(FATAL_ERROR "example 01 without a display did not say it falls back to --headless:\n${out}\n${err}")
endif()
gv_check_png_written("example 01 without a display" ${WORK_DIR}/no_display_fallback.png "${out}" MUST_SAY "(quality)")
execute_process(COMMAND ${DIFF} ${WORK_DIR}/no_display_headless.png ${WORK_DIR}/no_display_fallback.png 4 0.1 RESULT_VARIABLE r)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "example 01 without a display drew another image than --headless")
endif()
