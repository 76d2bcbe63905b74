# ctest driver: example 06 renders the MRI template headless (the default volume); both it and
# gv-convert refuse a missing or broken volume with a message naming the file, exit status 1; then
# gv-convert and example 06 on a generated volume, bounded and unbounded (below).
# gv-convert as a user runs it (no GL needed, so before the viewer's context check): a generated
# 256^3 volume (16 MiB of u8, 64 MiB as the converter's floats) under --max-memory 4 gives the same
# file as an unbounded run, holding at most 4 MiB; a bound below what the slabs need is refused
# naming the flag. Example 06 renders the file at the end, with its own transfer function, a clip
# plane and a second function for the removed side.
include(${CMAKE_CURRENT_LIST_DIR}/run_headless.cmake)
foreach(bound IN ITEMS unbounded 4)
  set(args --generate shells:256 ${WORK_DIR}/volume_viewer_shells_${bound}.gvb)
  if(NOT bound STREQUAL "unbounded")
    list(APPEND args --max-memory ${bound})
  endif()
  execute_process(COMMAND ${CONVERT} ${args} RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT r EQUAL 0 OR NOT out MATCHES "peak ([0-9.]+) MiB held")
    message(FATAL_ERROR "gv-convert ${args} failed (${r}):\n${out}\n${err}")
  endif()
  set(peak_${bound} ${CMAKE_MATCH_1})
endforeach()
if(peak_4 GREATER 4)
  message(FATAL_ERROR "gv-convert --max-memory 4 held ${peak_4} MiB")
endif()
file(SHA256 ${WORK_DIR}/volume_viewer_shells_unbounded.gvb unbounded)
file(SHA256 ${WORK_DIR}/volume_viewer_shells_4.gvb bounded)
if(NOT unbounded STREQUAL bounded)
  message(FATAL_ERROR "gv-convert under --max-memory 4 wrote a different file than without a bound")
endif()
message("gv-convert: the same file with a peak of ${peak_4} MiB (unbounded: ${peak_unbounded} MiB)")
execute_process(COMMAND ${CONVERT} --generate shells:256 ${WORK_DIR}/unused.gvb --max-memory 2
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(r EQUAL 0 OR NOT err MATCHES "raise --max-memory")
  message(FATAL_ERROR "gv-convert --max-memory 2: expected a refusal naming the flag, got ${r}:\n${out}\n${err}")
endif()
gv_run_headless(gv-06-volume-viewer out err ${VIEWER} --headless --width 64 --height 64 --cache-dir ${WORK_DIR}
                --out ${WORK_DIR}/volume_viewer_smoke.png)
if(NOT EXISTS ${WORK_DIR}/volume_viewer_smoke.png OR NOT out MATCHES "converged")
  message(FATAL_ERROR "gv-06-volume-viewer wrote no converged image:\n${out}")
endif()
file(WRITE ${WORK_DIR}/volume_viewer_broken.nii "not a NIfTI file, far too short for its header")
foreach(tool IN ITEMS VIEWER CONVERT)
  foreach(input IN ITEMS ${WORK_DIR}/volume_viewer_missing.nii ${WORK_DIR}/volume_viewer_broken.nii)
    if(tool STREQUAL "VIEWER")
      set(command ${VIEWER} --headless --volume ${input} --cache-dir ${WORK_DIR} --out ${WORK_DIR}/unused.png)
    else()
      set(command ${CONVERT} ${input} ${WORK_DIR}/unused.gvb)
    endif()
    execute_process(COMMAND ${command} RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
    get_filename_component(name ${input} NAME)
    if(NOT r EQUAL 1 OR NOT err MATCHES "${name}")
      message(FATAL_ERROR "${tool} on ${name}: expected exit status 1 and a message naming the file, got ${r}:\n${out}\n${err}")
    endif()
    message("${tool} on ${name}: ${err}")
  endforeach()
endforeach()

execute_process(COMMAND ${VIEWER} --headless --width 64 --height 64 --volume ${WORK_DIR}/volume_viewer_shells_4.gvb
                        --tf fire --clip 1,0,0,0 --clip-tf grey --out ${WORK_DIR}/volume_viewer_shells.png
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT r EQUAL 0 OR NOT out MATCHES "converged" OR NOT EXISTS ${WORK_DIR}/volume_viewer_shells.png)
  message(FATAL_ERROR "gv-06-volume-viewer on the converted file failed (${r}):\n${out}\n${err}")
endif()
