# ctest driver: install the built tree into a scratch prefix, configure + build the consumer
# against it (nothing from the source tree on its paths), run it.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE r OUTPUT_QUIET)
if(r)
  message(FATAL_ERROR "install failed: ${r}")
endif()
# The core component alone: with zlib, zstd, pkg-config and GLFW hidden from find_package, the
# package must still be found (the core needs none of them; OSMesa and GLFW open at run time).
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                        -DCMAKE_DISABLE_FIND_PACKAGE_ZLIB=ON -DCMAKE_DISABLE_FIND_PACKAGE_zstd=ON
                        -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON -DCMAKE_DISABLE_FIND_PACKAGE_glfw3=ON
                RESULT_VARIABLE r)
if(r)
  message(FATAL_ERROR "consumer configure (core component) failed: ${r}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE r)
if(r)
  message(FATAL_ERROR "consumer build failed: ${r}")
endif()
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
  execute_process(COMMAND ${WORK_DIR}/build/consumer ${WORK_DIR}/consumer.png ${GOLDEN} RESULT_VARIABLE r)
endif()
if(r EQUAL 77)
  if("$ENV{GV_REQUIRE_GL}" STREQUAL "1")
    message(FATAL_ERROR "consumer: no GL context but GV_REQUIRE_GL=1")
  endif()
  message("[gv-skip] consumer: no GL context")
elseif(r)
  message(FATAL_ERROR "consumer run failed: ${r}")
endif()
