# Shared by the viewer's window tests: run a program in a GLFW window under Xvfb.
# Without xvfb-run, or when Xvfb or the window cannot start, the test is skipped ("[gv-skip]"),
# except under GV_REQUIRE_GL=1 (CI), where that is a failure.
macro(unavailable why)
  if("$ENV{GV_REQUIRE_GL}" STREQUAL "1")
    message(FATAL_ERROR "${why} (GV_REQUIRE_GL=1: install xvfb and xauth, ./gv.sh deps)")
  endif()
  message("[gv-skip] ${why}")
  return()
endmacro()

# run_in_xvfb(NAME COMMAND...): runs the command under xvfb-run; sets r (exit status) and out
# (stdout + stderr). NAME is the program's message prefix ("gv-viewer"): its line
# "NAME: glfw, ..." proves it got a window rather than the headless fallback.
macro(run_in_xvfb name)
  find_program(XVFB_RUN xvfb-run)
  if(NOT XVFB_RUN)
    unavailable("xvfb-run not found")
  endif()
  execute_process(COMMAND ${XVFB_RUN} -a -s "-screen 0 320x320x24" ${ARGN}
                  RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(out "${out}${err}")
  message("${out}")
  if(out MATCHES "Xvfb failed to start" OR out MATCHES "xvfb-run: error")
    unavailable("Xvfb did not start")
  endif()
  if(NOT out MATCHES "${name}: glfw,")
    unavailable("no GLFW window under Xvfb (${name} fell back to headless)")
  endif()
endmacro()
