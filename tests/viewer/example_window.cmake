# ctest driver of viewer/example-window-*: a numbered example (EXAMPLE, named NAME, e.g.
# 01-simple-sphere) in a window opens the viewer on its own scene; example.txt presses keys
# through it and must end with exit status 0 and no GL error (the viewer checks glGetError every
# frame) after the script's 5 frames.
include(${CMAKE_CURRENT_LIST_DIR}/xvfb.cmake)
run_in_xvfb(gv-${NAME} ${EXAMPLE} --width 128 --height 128 --script ${SCRIPT})
if(NOT r EQUAL 0)
  message(FATAL_ERROR "gv-${NAME} exited with ${r}")
endif()
if(NOT out MATCHES "gv-${NAME}: scene ${NAME}" OR NOT out MATCHES "gv-${NAME}: 5 frames")
  message(FATAL_ERROR "gv-${NAME} did not run its scene in the viewer for the script's 5 frames")
endif()
