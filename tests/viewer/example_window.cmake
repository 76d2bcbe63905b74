# ctest driver of viewer/example-window: a numbered example (01) in a window opens the viewer on
# its own scene; example.txt presses keys through it and must end with exit status 0 and no GL
# error (the viewer checks glGetError every frame).
include(${CMAKE_CURRENT_LIST_DIR}/xvfb.cmake)
run_in_xvfb(gv-01-simple-sphere ${EXAMPLE} --width 128 --height 128 --script ${SCRIPT})
if(NOT r EQUAL 0)
  message(FATAL_ERROR "gv-01-simple-sphere exited with ${r}")
endif()
if(NOT out MATCHES "gv-01-simple-sphere: scene 01-simple-sphere" OR NOT out MATCHES "gv-01-simple-sphere: 5 frames")
  message(FATAL_ERROR "gv-01-simple-sphere did not run its scene in the viewer for the script's 5 frames")
endif()
