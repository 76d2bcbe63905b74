# Numbered examples, one folder and one main.cpp each, on three libraries:
#   gv_example_harness  harness/: options, cameras, the Scene description, volume helpers
#   gv_example_scenes   scenes/: the producers and GL scene helpers examples and tests share
#                       (their GLSL embedded at build time); no Dear ImGui, no GLFW
#   gv_example_viewer   viewer/: the viewer (Dear ImGui, GLFW) and runExample, the run loop
#                       that opens it; what the example programs link
# gv_examples_common links all three, for programs that need everything.
set(GV_EXAMPLES_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(GV_SCENE_GLSL sphere hypertexture mandelbulb hypertexture_variants csg gl_scene_mesh gl_scene_composite gl_scene_proxy
    density_ball forest forest_shade sphere_field soft_shadows amplified_mesh noise_torus particles solid_texture point_cloud effects_booster render_animation)
set(GV_SCENE_GLSL_INC)
foreach(name IN LISTS GV_SCENE_GLSL)
  add_custom_command(
    OUTPUT ${GV_EXAMPLES_GENERATED}/${name}.glsl.inc
    COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/scenes/${name}.glsl
            -DOUTPUT=${GV_EXAMPLES_GENERATED}/${name}.glsl.inc -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS scenes/${name}.glsl ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake ${PROJECT_SOURCE_DIR}/cmake/EmbedCommon.cmake)
  list(APPEND GV_SCENE_GLSL_INC ${GV_EXAMPLES_GENERATED}/${name}.glsl.inc)
endforeach()

add_library(gv_example_harness STATIC harness/harness.cpp)
target_include_directories(gv_example_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/harness)
target_link_libraries(gv_example_harness PUBLIC gigavoxels::gigavoxels)
gv_set_warnings(gv_example_harness)

add_library(gv_example_scenes STATIC scenes/sphere.cpp scenes/hypertexture.cpp scenes/hypertexture_variants.cpp
            scenes/mandelbulb.cpp scenes/csg.cpp scenes/gl_scene.cpp scenes/density_ball.cpp scenes/forest.cpp
            scenes/volume_scene.cpp scenes/scene_list.cpp scenes/menger.cpp scenes/sphere_field.cpp scenes/triangle_meshes.cpp scenes/lens_effects.cpp scenes/spectral_scene.cpp scenes/soft_shadows.cpp scenes/amplified_mesh.cpp scenes/mesh_scene.cpp scenes/scene_graph.cpp scenes/noise_torus.cpp scenes/particles.cpp scenes/solid_texture.cpp scenes/point_cloud.cpp scenes/effects_booster.cpp scenes/render_animation.cpp
            ${GV_SCENE_GLSL_INC})
target_include_directories(gv_example_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/scenes PRIVATE ${GV_EXAMPLES_GENERATED})
# The volume viewer's scenes (06) read real data (gigavoxels::data).
target_link_libraries(gv_example_scenes PUBLIC gv_example_harness gigavoxels::data)
gv_set_warnings(gv_example_scenes)

# The viewer (viewer/viewer*.cpp: gv-viewer and the window of every example) draws its panels
# with Dear ImGui, from Debian's libimgui-dev (a static library with the GLFW and OpenGL 3
# backends).
find_path(GV_IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui)
find_library(GV_IMGUI_LIBRARY NAMES libimgui.a imgui)
find_library(GV_STB_LIBRARY stb)  # libstb-dev: stb_truetype and stb_rect_pack for ImGui's fonts
if(NOT GV_IMGUI_INCLUDE_DIR OR NOT GV_IMGUI_LIBRARY OR NOT GV_STB_LIBRARY OR NOT GV_HAVE_GLFW)
  message(FATAL_ERROR "The viewer needs Dear ImGui and GLFW: install libimgui-dev and libglfw3-dev (./gv.sh deps)")
endif()
add_library(gv_example_viewer STATIC viewer/viewer.cpp viewer/viewer_input.cpp viewer/viewer_window.cpp
            viewer/run_example.cpp)
target_include_directories(gv_example_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
target_include_directories(gv_example_viewer SYSTEM PRIVATE ${GV_IMGUI_INCLUDE_DIR})
target_link_libraries(gv_example_viewer PUBLIC gv_example_scenes glfw PRIVATE ${GV_IMGUI_LIBRARY} ${GV_STB_LIBRARY} ${CMAKE_DL_LIBS})
target_compile_definitions(gv_example_viewer PRIVATE GV_HAVE_GLFW=$<BOOL:${GV_HAVE_GLFW}>)
gv_set_warnings(gv_example_viewer)

add_library(gv_examples_common INTERFACE)
target_link_libraries(gv_examples_common INTERFACE gv_example_viewer)

function(gv_add_example folder)
  string(REGEX REPLACE "^([0-9]+)-.*" "\\1" number ${folder})
  string(REGEX REPLACE "^[0-9]+-" "" name ${folder})
  set(target gv-${number}-${name})
  add_executable(${target} ${folder}/main.cpp)
  target_link_libraries(${target} PRIVATE gv_examples_common)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${folder})
  gv_set_warnings(${target})
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

if(GV_BUILD_EXAMPLES)
  gv_add_example(01-simple-sphere)
  gv_add_example(02-simple-sphere-cpu)
  gv_add_example(03-mandelbulb)
  gv_add_example(04-hypertexture)
  gv_add_example(05-csg-scene)
  gv_add_example(06-volume-viewer)
  gv_add_example(07-opengl-scene)
  gv_add_example(08-proxy-geometry)
  gv_add_example(09-instancing)
  gv_add_example(10-soft-shadows)
  gv_add_example(11-depth-of-field)
  gv_add_example(12-lens-effects)
  gv_add_example(13-spectral)
  gv_add_example(14-simple-bunny)
  gv_add_example(15-amplified-bunny)
  gv_add_example(16-scene-graph)
  gv_add_example(17-menger-sponge)
  gv_add_example(18-simple-triangles)
  gv_add_example(19-sphere-ray-tracing)
  gv_add_example(20-collision)
  gv_add_example(21-vbo-culling)
  gv_add_example(22-solid-texture)
  gv_add_example(23-effects-booster)
  gv_add_example(25-time-series)
endif()

# The complete minimal program of docs/glsl-api.md (installed with the docs by the top-level
# CMakeLists.txt and built from there by the consumer test); built here too, so that a change
# that breaks it fails every build.
if(GV_BUILD_EXAMPLES)
  add_executable(gv-embedding embedding/main.cpp)
  target_link_libraries(gv-embedding PRIVATE gigavoxels::core)
  set_target_properties(gv-embedding PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/embedding)
  gv_set_warnings(gv-embedding)
endif()

# gv-viewer: the interactive viewer (docs/viewer.md).
if(GV_BUILD_EXAMPLES)
  add_executable(gv-viewer viewer/main.cpp)
  target_link_libraries(gv-viewer PRIVATE gv_examples_common)
  set_target_properties(gv-viewer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/viewer)
  gv_set_warnings(gv-viewer)
  install(TARGETS gv-viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The volume viewer (06) and its test stream brick files (gigavoxels::data). Its default volume
# is the ch2 MRI template of the Debian package mricron-data, found where the package put it.
set(GV_DEFAULT_VOLUME "" CACHE FILEPATH "Default volume of 06-volume-viewer and its tests (empty: ch2 of mricron-data)")
set(default_volume "${GV_DEFAULT_VOLUME}")
if(NOT default_volume)
  execute_process(COMMAND dpkg -L mricron-data OUTPUT_VARIABLE GV_MRICRON_FILES ERROR_QUIET)
  string(REGEX MATCH "[^\n]*/ch2\\.nii\\.gz" default_volume "${GV_MRICRON_FILES}")
endif()
if(default_volume)
  target_compile_definitions(gv_example_scenes PUBLIC GV_DEFAULT_VOLUME="${default_volume}")
  message(STATUS "06-volume-viewer: default volume ${default_volume}")
else()
  message(STATUS "06-volume-viewer: mricron-data not installed (no default volume; ./gv.sh deps installs it)")
endif()

# gv_mesh_render: a converged voxelized mesh's image and depth (tests/tools/mesh_check.cpp without
# its Embree reference, docs/testing.md), built with the examples so that a GPU machine with a GL
# driver and none of the tests' dependencies renders what gv_mesh_check compares.
if(GV_BUILD_EXAMPLES)
  add_executable(gv_mesh_render ${PROJECT_SOURCE_DIR}/tests/tools/mesh_check.cpp)
  target_link_libraries(gv_mesh_render PRIVATE gv_example_scenes)
  target_compile_definitions(gv_mesh_render PRIVATE GV_MESH_CHECK_REFERENCE=0)
  set_target_properties(gv_mesh_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gv_set_warnings(gv_mesh_render)
endif()

# gv-bench: the benchmark program (docs/performance.md).
if(GV_BUILD_EXAMPLES)
  # The commit gv-bench reports; GV_BENCH_COMMIT overrides it for trees copied without their
  # git history (a benchmark machine gets the working tree only).
  find_package(Git QUIET)
  set(GV_GIT_COMMIT unknown)
  if(GV_BENCH_COMMIT)
    set(GV_GIT_COMMIT ${GV_BENCH_COMMIT})
  elseif(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    OUTPUT_VARIABLE GV_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  endif()
  add_executable(gv-bench bench/main.cpp bench/cache_workload.cpp bench/mesh_raster.cpp)
  target_link_libraries(gv-bench PRIVATE gv_examples_common)
  target_compile_definitions(gv-bench PRIVATE GV_BENCH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bench"
                                              GV_GIT_COMMIT="${GV_GIT_COMMIT}")
  set_target_properties(gv-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)
  # Optional PNanoVDB baseline (Debian package libnanovdb-dev; header-only use).
  find_path(GV_NANOVDB_INCLUDE_DIR nanovdb/PNanoVDB.h)
  if(GV_NANOVDB_INCLUDE_DIR AND EXISTS ${GV_NANOVDB_INCLUDE_DIR}/nanovdb/util/GridBuilder.h)
    target_include_directories(gv-bench SYSTEM PRIVATE ${GV_NANOVDB_INCLUDE_DIR})
    target_compile_definitions(gv-bench PRIVATE GV_HAVE_NANOVDB=1 GV_NANOVDB_INCLUDE_DIR="${GV_NANOVDB_INCLUDE_DIR}")
    target_link_libraries(gv-bench PRIVATE Threads::Threads)
    message(STATUS "gv-bench: PNanoVDB baseline enabled (${GV_NANOVDB_INCLUDE_DIR})")
  else()
    target_compile_definitions(gv-bench PRIVATE GV_HAVE_NANOVDB=0)
    message(STATUS "gv-bench: PNanoVDB baseline off (install libnanovdb-dev)")
  endif()
  gv_set_warnings(gv-bench)
  add_executable(gv-bench-space bench/space_main.cpp)
  target_link_libraries(gv-bench-space PRIVATE gv_example_scenes)
  set_target_properties(gv-bench-space PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)
  gv_set_warnings(gv-bench-space)

  # gv-bench-cache: the cache manager's section alone, without GL (the manager has no GL), so it
  # runs on a machine without GL libraries and can be linked statically and copied there.
  add_executable(gv-bench-cache bench/cache_main.cpp bench/cache_workload.cpp ${PROJECT_SOURCE_DIR}/src/gv/cache_manager.cpp)
  target_include_directories(gv-bench-cache PRIVATE ${PROJECT_SOURCE_DIR}/src)
  set_target_properties(gv-bench-cache PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)
  gv_set_warnings(gv-bench-cache)
endif()
