# ctest driver: install the built tree into a scratch prefix, configure + build the consumer
# against it (nothing from the source tree on its paths), run it.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE r OUTPUT_QUIET)
if(r)
  message(FATAL_ERROR "install failed: ${r}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE r)
if(r)
  message(FATAL_ERROR "consumer configure failed: ${r}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE r)
if(r)
  message(FATAL_ERROR "consumer build failed: ${r}")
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
