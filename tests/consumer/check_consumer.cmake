# ctest driver: install the built tree into a scratch prefix, configure + build the consumers
# against it (nothing from the source tree on their paths), run them.

# Runs a consumer program; 77 (no GL context) is a skip unless GV_REQUIRE_GL=1.
function(run_consumer label)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE r)
  if(r EQUAL 77)
    if("$ENV{GV_REQUIRE_GL}" STREQUAL "1")
      message(FATAL_ERROR "${label}: no GL context but GV_REQUIRE_GL=1")
    endif()
    message("[gv-skip] ${label}: no GL context")
  elseif(r)
    message(FATAL_ERROR "${label} failed: ${r}")
  endif()
endfunction()

# Configures and builds a project against the prefix with the core component's dependencies
# only: zlib, zstd, pkg-config and GLFW are hidden from find_package, and the package must
# still be found (the core needs none of them; OSMesa and GLFW open at run time).
function(build_core_project label source build)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${source} -B ${build} -G ${GENERATOR}
                          -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                          -DCMAKE_DISABLE_FIND_PACKAGE_ZLIB=ON -DCMAKE_DISABLE_FIND_PACKAGE_zstd=ON
                          -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON -DCMAKE_DISABLE_FIND_PACKAGE_glfw3=ON
                  RESULT_VARIABLE r)
  if(NOT r)
    execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} RESULT_VARIABLE r)
  endif()
  if(r)
    message(FATAL_ERROR "${label}: configure or build against the installed package failed: ${r}")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE r OUTPUT_QUIET)
if(r)
  message(FATAL_ERROR "install failed: ${r}")
endif()
build_core_project("consumer (core component)" ${SOURCE_DIR} ${WORK_DIR}/build)
# No absolute library path in what the core exports (it once named libOSMesa.so).
file(GLOB exported ${WORK_DIR}/prefix/lib*/cmake/gigavoxels/gigavoxelsCoreTargets.cmake)
file(READ ${exported} core_targets)
if(core_targets MATCHES "INTERFACE_LINK_LIBRARIES[^\n]*\"[^\n]*/[^\n]*\.so")
  message(FATAL_ERROR "the core component links an absolute path:\n${core_targets}")
endif()
# The data component, and an unknown component refused with the names that exist.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build-data -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release -DCONSUMER_DATA=ON
                RESULT_VARIABLE r)
if(NOT r)
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build-data --target consumer_data RESULT_VARIABLE r)
endif()
if(NOT r)
  execute_process(COMMAND ${WORK_DIR}/build-data/consumer_data ${WORK_DIR}/consumer.gvb RESULT_VARIABLE r)
endif()
if(r)
  message(FATAL_ERROR "consumer of the data component failed: ${r}")
endif()
file(WRITE ${WORK_DIR}/unknown/CMakeLists.txt
     "cmake_minimum_required(VERSION 3.25)\nproject(unknown NONE)\nfind_package(gigavoxels REQUIRED COMPONENTS viewer)\n")
execute_process(COMMAND ${CMAKE_COMMAND} -S ${WORK_DIR}/unknown -B ${WORK_DIR}/unknown/build
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT r OR NOT err MATCHES "gigavoxels has no component 'viewer'; use core and/or data")
  message(FATAL_ERROR "an unknown component was not refused by name (${r}):\n${err}")
endif()
# docs/glsl-api.md's complete program, built from the copy installed with the docs, as a user
# copying it would.
set(embedding_source ${WORK_DIR}/prefix/share/doc/gigavoxels/examples/embedding)
if(NOT EXISTS ${embedding_source}/main.cpp)
  message(FATAL_ERROR "the embedding example is not installed with the docs (share/doc/gigavoxels/examples/embedding)")
endif()
build_core_project("embedding example" ${embedding_source} ${WORK_DIR}/build-embedding)
run_consumer("embedding example" ${WORK_DIR}/build-embedding/embedding ${WORK_DIR}/embedding.png 512)

# A project written from the installed docs and headers alone: its own producer (a torus) drawn
# by its own fragment shader through beginFrame/endFrame, against the compute renderer.
build_core_project("torus consumer" ${SOURCE_DIR}/torus ${WORK_DIR}/build-torus)
run_consumer("torus consumer" ${WORK_DIR}/build-torus/gv-torus ${WORK_DIR}/torus-)

# The proxy-box image is compared with a golden by the consumer itself; GV_UPDATE_GOLDEN=1
# (./gv.sh goldens) rewrites the golden from this run instead.
set(GOLDEN ${SOURCE_DIR}/../golden/consumer/proxy_box.png)
if("$ENV{GV_UPDATE_GOLDEN}" STREQUAL "1")
  execute_process(COMMAND ${WORK_DIR}/build/consumer ${WORK_DIR}/consumer.png RESULT_VARIABLE r)
  if(r EQUAL 0)
    file(COPY_FILE ${WORK_DIR}/consumer.png ${GOLDEN})
    message("golden updated: ${GOLDEN}")
  endif()
else()
  run_consumer("consumer" ${WORK_DIR}/build/consumer ${WORK_DIR}/consumer.png ${GOLDEN})
endif()
