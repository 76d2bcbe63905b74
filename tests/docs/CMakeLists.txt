# Every code block of docs/glsl-api.md and docs/tutorials/*.md, checked as printed
# (tests/docs/README.md: the markers, the kinds, the contexts).
#   build    gv_doc_extract writes each C++ block (in its context) to a translation unit, with
#            #line directives naming the document; gv_doc_snippets compiles them (in ALL, so a
#            broken C++ block breaks the build at its document line); each cpp-program block is
#            an executable linked against gigavoxels::core alone
#   ctest    cpu/docs-cpu: ...        markers, the parser's refusals, excerpts, generated units current
#            gl-egl/docs-gl: ...      every GLSL block compiled by the library's ShaderAssembler
#            docs/cpp-blocks-compile  the build of gv_doc_snippets
#            docs/cpp-broken-block-fails  a block broken on purpose fails at its document line
#            docs/<doc>-program-<k>   each complete program, run: exit 0, converged, a PNG written
set(GV_DOCS_CHECKED ${PROJECT_SOURCE_DIR}/docs/glsl-api.md)
file(GLOB GV_DOCS_TUTORIALS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/tutorials/*.md)
list(SORT GV_DOCS_TUTORIALS)
list(APPEND GV_DOCS_CHECKED ${GV_DOCS_TUTORIALS})
file(GLOB GV_DOCS_CONTEXTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/contexts/*)
# The number of C++ blocks of each document decides the generated files: re-configure when a
# document changes (the extractor refuses a list that does not match what it finds).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GV_DOCS_CHECKED})

set(GV_DOC_SNIPPETS_DIR ${CMAKE_CURRENT_BINARY_DIR}/snippets)
set(GV_DOC_UNITS)
set(GV_DOC_PROGRAMS)
foreach(doc IN LISTS GV_DOCS_CHECKED)
  get_filename_component(stem ${doc} NAME_WE)
  file(READ ${doc} text)
  string(REGEX MATCHALL "<!--[ \t]*snippet:[ \t]*cpp([ \t]+in[ \t]+[^ \t>]+)?[ \t]*-->" units "${text}")
  string(REGEX MATCHALL "<!--[ \t]*snippet:[ \t]*cpp-program[ \t]*-->" programs "${text}")
  list(LENGTH units unitCount)
  list(LENGTH programs programCount)
  if(unitCount GREATER 0)
    foreach(k RANGE 1 ${unitCount})
      list(APPEND GV_DOC_UNITS ${stem}_${k}.cpp)
    endforeach()
  endif()
  if(programCount GREATER 0)
    foreach(k RANGE 1 ${programCount})
      list(APPEND GV_DOC_PROGRAMS ${stem}_program_${k}.cpp)
    endforeach()
  endif()
endforeach()

add_library(gv_doc_snippet_parser STATIC doc_snippets.cpp)
target_include_directories(gv_doc_snippet_parser PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
gv_set_warnings(gv_doc_snippet_parser)
add_executable(gv_doc_extract extract_main.cpp)
target_link_libraries(gv_doc_extract PRIVATE gv_doc_snippet_parser)
gv_set_warnings(gv_doc_extract)

set(GV_DOC_GENERATED)
foreach(name IN LISTS GV_DOC_UNITS GV_DOC_PROGRAMS ITEMS negative_control.cpp negative_control.txt)
  list(APPEND GV_DOC_GENERATED ${GV_DOC_SNIPPETS_DIR}/${name})
endforeach()
add_custom_command(
  OUTPUT ${GV_DOC_GENERATED}
  COMMAND gv_doc_extract ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/contexts ${GV_DOC_SNIPPETS_DIR}
          ${GV_DOC_UNITS} ${GV_DOC_PROGRAMS}
  DEPENDS gv_doc_extract ${GV_DOCS_CHECKED} ${GV_DOCS_CONTEXTS}
  COMMENT "Extracting the code blocks of docs/glsl-api.md and docs/tutorials/*.md")

# The blocks' own includes are the installed names (<gv/...>); contexts of the examples' tutorials
# include the examples' headers (examples/scenes, harness, viewer, examples/NN-*/).
set(GV_DOC_UNIT_PATHS)
foreach(name IN LISTS GV_DOC_UNITS)
  list(APPEND GV_DOC_UNIT_PATHS ${GV_DOC_SNIPPETS_DIR}/${name})
endforeach()
# Object libraries of the C++ blocks, with the examples' headers. A block that is part of a
# function leaves its results to the reader: "gv::FrameStats s = ..." is no warning there.
function(gv_doc_snippet_target target)
  add_library(${target} OBJECT ${ARGN})
  target_link_libraries(${target} PRIVATE gv_examples_common)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  gv_set_warnings(${target})
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wno-unused-variable -Wno-unused-but-set-variable)
  endif()
endfunction()
gv_doc_snippet_target(gv_doc_snippets ${GV_DOC_UNIT_PATHS})
gv_doc_snippet_target(gv_doc_snippet_negative_control EXCLUDE_FROM_ALL ${GV_DOC_SNIPPETS_DIR}/negative_control.cpp)

add_test(NAME docs/cpp-blocks-compile COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target gv_doc_snippets)
add_test(NAME docs/cpp-broken-block-fails
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DTARGET=gv_doc_snippet_negative_control
          -DWHERE_FILE=${GV_DOC_SNIPPETS_DIR}/negative_control.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_build_failure.cmake)
# Both run the build tool in this build tree: never two at once (ctest -j).
set_tests_properties(docs/cpp-blocks-compile docs/cpp-broken-block-fails PROPERTIES RESOURCE_LOCK gv-build-tree)

foreach(name IN LISTS GV_DOC_PROGRAMS)
  get_filename_component(program ${name} NAME_WE)
  string(REPLACE "_" "-" testName ${program})
  add_executable(gv_doc_${program} ${GV_DOC_SNIPPETS_DIR}/${name})
  target_link_libraries(gv_doc_${program} PRIVATE gigavoxels::core)  # what the page tells users to link
  gv_set_warnings(gv_doc_${program})
  if(GV_BUILD_GL_TESTS)
    add_test(NAME docs/${testName}
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:gv_doc_${program}> -DNAME=${testName}
              -DWORK_DIR=${GV_TEST_OUTPUT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_program.cmake)
    set_tests_properties(docs/${testName} PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS gl)
  endif()
endforeach()

add_executable(gv_tests_docs $<TARGET_OBJECTS:gv_test_main> test_docs_cpu.cpp)
target_link_libraries(gv_tests_docs PRIVATE gv_test_common gv_doc_snippet_parser)
target_compile_definitions(gv_tests_docs PRIVATE GV_DOCS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GV_DOCS_CONTEXTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/contexts" GV_DOC_SNIPPETS_DIR="${GV_DOC_SNIPPETS_DIR}")
gv_set_warnings(gv_tests_docs)
add_dependencies(gv_tests_docs gv_doc_snippets)  # its last CPU case reads the generated units
doctest_discover_tests(gv_tests_docs TEST_SPEC "docs-cpu*" TEST_PREFIX "cpu/")
if(GV_BUILD_GL_TESTS)
  # The GL cases: shader compiles do not depend on the backend, so egl only (like gv_tests_gl_once).
  target_sources(gv_tests_docs PRIVATE test_docs_gl.cpp)
  doctest_discover_tests(gv_tests_docs TEST_SPEC "docs-gl*" TEST_PREFIX "gl-egl/" EXTRA_ARGS --gv-backend=egl
    PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS gl)
endif()
