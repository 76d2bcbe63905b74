# ctest driver of viewer/window-tour: gv-viewer in a real GLFW window under Xvfb replays
# tour.txt (keys, camera moves, every panel open) and must exit 0 (it checks glGetError every
# frame); its last view is compared with tests/golden/viewer/tour.png, its window (panels
# included) must have been written. GV_UPDATE_GOLDEN=1 rewrites the golden (./gv.sh goldens).
# Without Xvfb, or when Xvfb or the window cannot start, the test is skipped, except under
# GV_REQUIRE_GL=1 (CI), where that is a failure.
#
# Tolerance: max 24, mean 0.5 steps of 255 (the other llvmpipe goldens' bound; the image is
# deterministic on one Mesa version, the margin covers rasteriser changes between versions).
include(${CMAKE_CURRENT_LIST_DIR}/xvfb.cmake)

set(actual ${WORK_DIR}/viewer-tour.png)
set(window ${WORK_DIR}/viewer-tour-window.png)
file(REMOVE ${actual} ${window})
run_in_xvfb(gv-viewer ${VIEWER} --width 256 --height 256 --mode quality --max-depth 7 --cache-mb 128 --script ${SCRIPT}
            --out ${actual} --window-out ${window})
if(NOT r EQUAL 0)
  message(FATAL_ERROR "gv-viewer exited with ${r}")
endif()
if(NOT EXISTS ${window})
  message(FATAL_ERROR "gv-viewer did not write the window image ${window}")
endif()
set(golden ${GOLDEN_DIR}/viewer/tour.png)
if("$ENV{GV_UPDATE_GOLDEN}" STREQUAL "1")
  file(MAKE_DIRECTORY ${GOLDEN_DIR}/viewer)
  file(COPY_FILE ${actual} ${golden})
  message("rewrote ${golden}")
  return()
endif()
execute_process(COMMAND ${DIFF} ${actual} ${golden} 24 0.5 RESULT_VARIABLE r)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "the tour's last view differs from ${golden} (actual: ${actual})")
endif()
# The panels the tour opened (h, f, i, u, e) are drawn over the window: its image must differ
# from the view by far more than the golden tolerance (mean 73 steps at 256^2, against 0 without).
execute_process(COMMAND ${DIFF} ${window} ${actual} 255 10 RESULT_VARIABLE r OUTPUT_QUIET)
if(r EQUAL 0)
  message(FATAL_ERROR "the window image ${window} is the view without its panels (mean difference below 10 steps)")
endif()
