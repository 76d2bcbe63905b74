# GV_SANITIZE: compile and link every project target with GCC/Clang sanitizers (docs/testing.md,
# "Sanitizer tier"). A comma-separated list, e.g. -DGV_SANITIZE=address,undefined; empty: off.
# Included by the top-level CMakeLists.txt before any target, so add_compile_options() and
# add_link_options() reach the library, glad, the examples' harness, the tools and the tests.
#
# With undefined, -fno-sanitize-recover=all makes every UBSan report fatal: a test that hits
# undefined behaviour fails instead of printing a line and passing. The optimisation level comes
# from the build type; ./gv.sh test builds at -O1 -g1 (docs/testing.md gives the command).
set(GV_SANITIZE "" CACHE STRING "Sanitizers for every project target, comma-separated: address, undefined, leak, thread (empty: off)")

if(GV_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "GV_SANITIZE=${GV_SANITIZE} needs GCC or Clang (the compiler is ${CMAKE_CXX_COMPILER_ID})")
  endif()
  string(REPLACE ";" "," gv_sanitize_flag "${GV_SANITIZE}")
  string(REPLACE " " "" gv_sanitize_flag "${gv_sanitize_flag}")
  string(REPLACE "," ";" gv_sanitizers "${gv_sanitize_flag}")
  foreach(sanitizer IN LISTS gv_sanitizers)
    if(NOT sanitizer MATCHES "^(address|undefined|leak|thread)$")
      message(FATAL_ERROR "GV_SANITIZE: unknown sanitizer '${sanitizer}'; use a comma-separated list of address, undefined, leak, thread")
    endif()
  endforeach()
  if("thread" IN_LIST gv_sanitizers AND ("address" IN_LIST gv_sanitizers OR "leak" IN_LIST gv_sanitizers))
    message(FATAL_ERROR "GV_SANITIZE: thread cannot be combined with address or leak; configure a separate build for it")
  endif()

  set(gv_sanitize_options -fsanitize=${gv_sanitize_flag} -fno-omit-frame-pointer)
  if("undefined" IN_LIST gv_sanitizers)
    list(APPEND gv_sanitize_options -fno-sanitize-recover=all)
  endif()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's manual (-fsanitize=address): "sanitizers tend to increase the rate of false positive
    # warnings, most notably those around -Wmaybe-uninitialized". GCC 12 warns so inside
    # libstdc++'s <regex> (src/gv/gl/shader.cpp) at -O1. The normal build compiles the same
    # sources with every warning, so a sanitizer build loses no check by leaving this one out.
    list(APPEND gv_sanitize_options -Wno-maybe-uninitialized)
  endif()
  add_compile_options(${gv_sanitize_options})
  add_link_options(-fsanitize=${gv_sanitize_flag})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND "undefined" IN_LIST gv_sanitizers)
    # GCC instruments shifts (-fsanitize=shift) before -Wconversion looks at them, so it no longer
    # sees that `c ? 0 : d ? 0xFFFF : static_cast<__mmask16>(x << n)` fits (cache_manager.cpp:190,
    # a false positive; without UBSan, and in the normal build, the file compiles warning-free).
    # A source option comes after the target's -Wconversion, so it wins; drop this once that
    # line casts the whole conditional.
    set_source_files_properties(src/gv/cache_manager.cpp PROPERTIES COMPILE_OPTIONS -Wno-conversion)
  endif()

  if("address" IN_LIST gv_sanitizers OR "leak" IN_LIST gv_sanitizers)
    # Preloaded into the GL tests so LeakSanitizer still sees the globals of the GL driver that
    # Mesa unloads (tests/sanitizers/keep_loaded.c, docs/testing.md "Leaks and Mesa"). Not
    # instrumented (four lines with nothing to check), so any process can preload it.
    add_library(gv_keep_loaded SHARED ${PROJECT_SOURCE_DIR}/tests/sanitizers/keep_loaded.c)
    target_compile_options(gv_keep_loaded PRIVATE -fno-sanitize=all)
    target_link_options(gv_keep_loaded PRIVATE -fno-sanitize=all)
  endif()
  list(JOIN gv_sanitize_options " " gv_sanitize_message)
  message(STATUS "GigaVoxels sanitizers: ${gv_sanitize_flag} (${gv_sanitize_message})")
endif()
