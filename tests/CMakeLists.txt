# Two tiers: gv_tests_base and gv_tests_cpu need no GL (gv_tests_base not even the GL library);
# gv_tests_gl runs once per headless backend.
# GL test cases print "[gv-skip] <reason>" when no context can be made (ctest then reports
# them as skipped); with GV_REQUIRE_GL=1 (set by .ci/run) the same situation fails instead.
find_package(doctest REQUIRED)
include(${doctest_DIR}/doctest.cmake)

# doctest_discover_tests splits test names at ';' (a CMake list separator): such a case would
# match nothing, run zero tests and still be reported as passed. Refuse them at configure time.
file(GLOB_RECURSE GV_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source IN LISTS GV_TEST_SOURCES)
  file(STRINGS ${source} bad REGEX "TEST_CASE\\(\"[^\"]*;")
  if(bad)
    message(FATAL_ERROR "${source}: a TEST_CASE name contains ';', which ctest cannot run; use ',' instead")
  endif()
endforeach()

set(GV_TEST_OUTPUT_DIR ${CMAKE_BINARY_DIR}/test-output)
file(MAKE_DIRECTORY ${GV_TEST_OUTPUT_DIR})

# The independent mesh renderer of the mesh tests (common/mesh_reference.cpp) traces with Embree.
find_package(embree 3 CONFIG)
if(NOT embree_FOUND)
  message(FATAL_ERROR "Embree 3 not found: the tests' mesh reference renderer needs it (Debian package libembree-dev); run ./gv.sh deps")
endif()
add_library(gv_test_common STATIC common/image_check.cpp common/gl_fixture.cpp common/sphere_reference.cpp
            common/volume_files.cpp common/field_reference.cpp common/sphere_scene.cpp common/mesh_reference.cpp
            common/mesh_reference_check.cpp common/resident_bricks.cpp)
# The examples' scenes (producers, GL scene helpers), not their viewer: programs that test the
# viewer link gv_example_viewer themselves.
target_link_libraries(gv_test_common PUBLIC gigavoxels::gigavoxels gv_example_scenes doctest::doctest ZLIB::ZLIB)
target_link_libraries(gv_test_common PRIVATE embree)
target_include_directories(gv_test_common SYSTEM PUBLIC ${GV_NIFTI_INCLUDE_DIR})
target_include_directories(gv_test_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gv_test_common PUBLIC
  GV_TEST_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  GV_TEST_OUTPUT_DIR="${GV_TEST_OUTPUT_DIR}"
  GV_TEST_SHADER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/gl/shaders")
gv_set_warnings(gv_test_common)

# doctest's runner (main.cpp implements doctest), compiled once for every test program.
add_library(gv_test_main OBJECT main.cpp)
target_link_libraries(gv_test_main PUBLIC gv_test_common)
gv_set_warnings(gv_test_main)

# gv_tests_base: the cases of the GL-free part (gigavoxels::base), linked against it alone. That
# it links at all is the check that the cache manager, the tree description and the producer
# interface need no GL.
add_executable(gv_tests_base
  base_main.cpp
  cpu/test_cache_manager.cpp
  cpu/test_noise.cpp
  cpu/test_node_words.cpp
  cpu/test_tree.cpp
  cpu/test_mesh_bvh.cpp
  ${PROJECT_SOURCE_DIR}/examples/bench/cache_workload.cpp)
target_link_libraries(gv_tests_base PRIVATE gigavoxels::base doctest::doctest)
target_include_directories(gv_tests_base PRIVATE ${PROJECT_SOURCE_DIR}/examples/bench)
gv_set_warnings(gv_tests_base)
doctest_discover_tests(gv_tests_base TEST_PREFIX "cpu/")

add_executable(gv_tests_cpu $<TARGET_OBJECTS:gv_test_main>
  cpu/test_image.cpp
  cpu/test_shader_assembler.cpp
  cpu/test_viewer_input.cpp
  cpu/test_volume_loaders.cpp
  cpu/test_brick_file.cpp
  cpu/test_mesh_file.cpp
  cpu/test_mesh_sdf.cpp
  cpu/test_fuzz_corpus.cpp
  fuzz/fuzz_parsers.cpp)
target_link_libraries(gv_tests_cpu PRIVATE gv_test_common gv_example_viewer)
target_compile_definitions(gv_tests_cpu PRIVATE GV_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
gv_set_warnings(gv_tests_cpu)
doctest_discover_tests(gv_tests_cpu TEST_PREFIX "cpu/")

# The documents' code blocks, compiled as printed (tests/docs/README.md): cpu/docs-cpu: ...,
# gl-egl/docs-gl: ..., docs/...
add_subdirectory(docs)

# gv-bench-cache (no GL, so not behind the GL tests): a short run prints its figures and plan
# hash; a malformed option is refused with a message naming it and the fix.
if(GV_BUILD_EXAMPLES)
  add_test(NAME bench/cache-short-run COMMAND gv-bench-cache --runs 1 --frames 6 --requests 500)
  set_tests_properties(bench/cache-short-run PROPERTIES
    PASS_REGULAR_EXPRESSION "500 requests: [0-9.]+ ms/frame .*plan hash [0-9a-f]+\\).*phases, ms/frame: usage scan [0-9.]+")
  add_test(NAME tools/convert-bad-input
    COMMAND ${CMAKE_COMMAND} -DCONVERT=$<TARGET_FILE:gv-convert> -DWORK_DIR=${GV_TEST_OUTPUT_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/convert_bad_input.cmake)
  # gv-convert killed half way leaves no partial file (tests/tools/convert_interrupted.cmake).
  add_test(NAME tools/convert-interrupted
    COMMAND ${CMAKE_COMMAND} -DCONVERT=$<TARGET_FILE:gv-convert> -DWORK_DIR=${GV_TEST_OUTPUT_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/convert_interrupted.cmake)
  add_test(NAME bench/cache-bad-option COMMAND gv-bench-cache --frames two)
  set_tests_properties(bench/cache-bad-option PROPERTIES
    PASS_REGULAR_EXPRESSION "gv-bench-cache: --frames two: give a whole number in \\[3, 100000\\]")
endif()

if(GV_BUILD_GL_TESTS)
  add_executable(gv_tests_gl $<TARGET_OBJECTS:gv_test_main>
    gl/test_context.cpp
    gl/test_shader_gl.cpp
    gl/test_buffers.cpp
    gl/test_layout.cpp
    gl/test_sphere.cpp
    gl/test_channels.cpp
    gl/test_requests.cpp
    gl/test_fragment.cpp
    gl/test_brick_types.cpp
    gl/test_beam.cpp
    gl/test_overlap.cpp
    gl/test_lens.cpp
    gl/test_lens_maps.cpp
    gl/test_spectral.cpp
    gl/test_adaptive.cpp
    gl/test_shadows.cpp
    gl/test_shadow_floor.cpp
    gl/test_opacity_lod.cpp
    gl/test_shading.cpp
    gl/test_mandelbulb.cpp
    gl/test_csg.cpp
    gl/test_noise.cpp
    gl/test_hypertexture.cpp
    gl/test_mesh_producer.cpp
    gl/test_viewer.cpp
    gl/test_amplified_mesh.cpp
    gl/test_volume_viewer.cpp
    gl/test_query.cpp)
  target_link_libraries(gv_tests_gl PRIVATE gv_test_common gv_example_viewer)
  # test_fragment.cpp compiles the minimal fragment shader of docs/glsl-api.md as printed there.
  target_compile_definitions(gv_tests_gl PRIVATE GV_GLSL_API_DOC="${PROJECT_SOURCE_DIR}/docs/glsl-api.md")
  # test_interop.cpp renders the examples' own scenes (examples/07-opengl-scene/opengl_scene.hpp, ...).
  target_sources(gv_tests_gl PRIVATE gl/test_interop.cpp gl/test_instancing.cpp)
  target_include_directories(gv_tests_gl PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  gv_set_warnings(gv_tests_gl)
  # The sanitizer tier's GL cases (gv.sh, docs/testing.md) come from these files alone: a
  # target of their own keeps the instrumented build short. Not in `all`.
  add_executable(gv_tests_gl_sanitize EXCLUDE_FROM_ALL $<TARGET_OBJECTS:gv_test_main> gl/test_context.cpp gl/test_buffers.cpp
    gl/test_shader_gl.cpp gl/test_layout.cpp gl/test_requests.cpp gl/test_sphere.cpp gl/test_fragment.cpp
    gl/test_volume_viewer.cpp)
  target_link_libraries(gv_tests_gl_sanitize PRIVATE gv_test_common gv_example_viewer)
  target_compile_definitions(gv_tests_gl_sanitize PRIVATE GV_GLSL_API_DOC="${PROJECT_SOURCE_DIR}/docs/glsl-api.md")
  target_include_directories(gv_tests_gl_sanitize PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  gv_set_warnings(gv_tests_gl_sanitize)
  set(GV_GL_TEST_BACKENDS egl)
  if(GV_HAVE_OSMESA)
    list(APPEND GV_GL_TEST_BACKENDS osmesa)
  endif()
  foreach(backend IN LISTS GV_GL_TEST_BACKENDS)
    doctest_discover_tests(gv_tests_gl TEST_PREFIX "gl-${backend}/" EXTRA_ARGS --gv-backend=${backend}
      PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS gl)
  endforeach()
  # Cases run on one backend only: images at the size users see (512^2, 10-25 s of a 2-core
  # llvmpipe a view), deep zooms (float precision) and the producer checking mode, whose findings
  # do not depend on the GL backend. Both backends run the same llvmpipe shaders: a second run would only cost time.
  # The mesh cases converge meshes voxelized on the GPU, 15-50 s each: their counts and images
  # do not depend on the backend either.
  add_executable(gv_tests_gl_once $<TARGET_OBJECTS:gv_test_main> gl/test_user_size.cpp gl/test_validation.cpp gl/test_deep_zoom.cpp gl/test_bounds.cpp
              gl/test_space.cpp gl/test_mesh_reference.cpp gl/test_mesh_acceptance.cpp gl/test_scene_graph.cpp gl/test_mesh_lazy.cpp
              gl/test_collision.cpp gl/test_solid_texture.cpp gl/test_vbo_culling.cpp gl/test_effects_booster.cpp gl/test_render_animation.cpp)
  target_link_libraries(gv_tests_gl_once PRIVATE gv_test_common gv_example_viewer)
  target_include_directories(gv_tests_gl_once PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  gv_set_warnings(gv_tests_gl_once)
  doctest_discover_tests(gv_tests_gl_once TEST_PREFIX "gl-egl/" EXTRA_ARGS --gv-backend=egl
    PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS gl)

  # The example executables themselves: 01 (GPU producer) and 02 (CPU producer) must agree.
  add_executable(gv_image_diff tools/image_diff.cpp)
  target_link_libraries(gv_image_diff PRIVATE gigavoxels::gigavoxels)
  gv_set_warnings(gv_image_diff)
  # The sphere examples' PNGs against the analytic sphere, counting outliers (tools/sphere_check.cpp).
  add_executable(gv_sphere_check tools/sphere_check.cpp)
  target_link_libraries(gv_sphere_check PRIVATE gv_test_common)
  gv_set_warnings(gv_sphere_check)
  # A voxelized mesh against Embree's render of it (tools/mesh_check.cpp, docs/testing.md): one
  # source, two programs. gv_mesh_render links no Embree (it runs where only a GL driver is, so
  # it is built with the examples: examples/CMakeLists.txt); gv_mesh_check compares what it
  # wrote, or renders and compares in one run.
  add_executable(gv_mesh_check tools/mesh_check.cpp)
  target_link_libraries(gv_mesh_check PRIVATE gv_test_common)
  target_compile_definitions(gv_mesh_check PRIVATE GV_MESH_CHECK_REFERENCE=1)
  gv_set_warnings(gv_mesh_check)
  # The soak (tests/tools/soak.cpp): a scripted orbit and zoom with small caches, no GL error,
  # resident memory flat after warm-up, the start view's image unchanged on return. 1 000 frames
  # in the default run; 10 000 under the label soak-long, which `./gv.sh test` leaves out.
  add_executable(gv_soak tools/soak.cpp)
  target_link_libraries(gv_soak PRIVATE gv_test_common)
  gv_set_warnings(gv_soak)
  add_test(NAME soak/short COMMAND gv_soak --frames 600)
  add_test(NAME soak/long COMMAND gv_soak --frames 10000)
  set_tests_properties(soak/short PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS "gl;soak")
  set_tests_properties(soak/long PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS "gl;soak-long" TIMEOUT 3600)
  if(GV_BUILD_EXAMPLES)
    add_test(NAME examples/01-equals-02
      COMMAND ${CMAKE_COMMAND} -DEX01=$<TARGET_FILE:gv-01-simple-sphere> -DEX02=$<TARGET_FILE:gv-02-simple-sphere-cpu>
              -DDIFF=$<TARGET_FILE:gv_image_diff> -DWORK_DIR=${GV_TEST_OUTPUT_DIR}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/examples_agree.cmake)
    set_tests_properties(examples/01-equals-02 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]")
    add_test(NAME examples/01-no-display-falls-back-to-headless
      COMMAND ${CMAKE_COMMAND} -DEXAMPLE=$<TARGET_FILE:gv-01-simple-sphere> -DDIFF=$<TARGET_FILE:gv_image_diff>
              -DWORK_DIR=${GV_TEST_OUTPUT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/example_no_display.cmake)
    set_tests_properties(examples/01-no-display-falls-back-to-headless PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]")
    # `./gv.sh example`: example 01 at its defaults (512^2), the PNG against the analytic sphere,
    # no outlier allowed (01-equals-02 renders at 128^2).
    add_test(NAME examples/01-default-image-outliers
      COMMAND ${CMAKE_COMMAND} -DEXAMPLE=$<TARGET_FILE:gv-01-simple-sphere> -DCHECK=$<TARGET_FILE:gv_sphere_check>
              -DWORK_DIR=${GV_TEST_OUTPUT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/example_default_image.cmake)
    set_tests_properties(examples/01-default-image-outliers PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS gl)
    add_test(NAME examples/06-volume-viewer
      COMMAND ${CMAKE_COMMAND} -DVIEWER=$<TARGET_FILE:gv-06-volume-viewer> -DCONVERT=$<TARGET_FILE:gv-convert>
              -DWORK_DIR=${GV_TEST_OUTPUT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/volume_viewer_smoke.cmake)
    set_tests_properties(examples/06-volume-viewer PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]")
    # Every other example, headless to a PNG as its usage says (the hypertexture in each variant).
    # Each run: test name, example, its flags joined by commas ("-": none).
    set(headless_runs 03-mandelbulb:03-mandelbulb:- 05-csg-scene:05-csg-scene:--edit
        08-proxy-geometry:08-proxy-geometry:- 08-proxy-geometry-torus:08-proxy-geometry:--proxy,torus
        09-instancing:09-instancing:- 10-soft-shadows:10-soft-shadows:- 10-soft-shadows-map:10-soft-shadows:--shadow-map
        11-depth-of-field:11-depth-of-field:- 11-depth-of-field-far:11-depth-of-field:--focus,4.5,--aperture,0.3
        12-lens-effects:12-lens-effects:--width,256,--height,256
        12-lens-effects-panorama:12-lens-effects:--lens,panorama,--width,384,--height,192
        12-lens-effects-magnifier:12-lens-effects:--lens,magnifier,--width,256,--height,256
        12-lens-effects-ray-map:12-lens-effects:--lens,ray-map,--width,256,--height,256
        13-spectral:13-spectral:--width,256,--height,256 13-spectral-rgb-bands:13-spectral:--bands,3,--width,256,--height,256
        13-spectral-log-depth:13-spectral:--display,log-depth,--bands,8,--width,128,--height,128
        14-simple-bunny:14-simple-bunny:--max-depth,5 14-simple-bunny-sdf:14-simple-bunny:--mode,sdf,--max-depth,5
        15-amplified-bunny:15-amplified-bunny:- 15-amplified-bunny-volume:15-amplified-bunny:--amplify,volume
        16-scene-graph:16-scene-graph:--max-depth,6 16-scene-graph-animate:16-scene-graph:--animate,--frames,3,--max-depth,6
        17-menger-sponge:17-menger-sponge:--zoom,12
        18-simple-triangles:18-simple-triangles:--segments,128,--terrain,32 19-sphere-ray-tracing:19-sphere-ray-tracing:--grid,64
        20-collision:20-collision:--width,256,--height,256,--warmup-steps,120
        21-vbo-culling:21-vbo-culling:--compare,--points,1000000,--width,256,--height,256
        22-solid-texture:22-solid-texture:--compare,--width,256,--height,256
        23-effects-booster:23-effects-booster:--width,256,--height,256 23-effects-booster-glossy:23-effects-booster:--roughness,0.3,--width,256,--height,256
        23-effects-booster-meshes:23-effects-booster:--meshes,--animate,--frames,2,--max-depth,5,--width,128,--height,128
        25-time-series-fan:25-time-series:--mode,fan,--frames,3,--width,128,--height,128 25-time-series-flip-book:25-time-series:--mode,flip-book,--frames,3,--period,2,--width,128,--height,128)
    foreach(variant IN ITEMS density skin lazy inherit dynamic)
      list(APPEND headless_runs 04-hypertexture-${variant}:04-hypertexture:--variant,${variant})
    endforeach()
    foreach(run IN LISTS headless_runs)
      string(REPLACE ":" ";" fields "${run}")
      list(GET fields 0 name)
      list(GET fields 1 example)
      list(GET fields 2 args)
      add_test(NAME examples/${name}
        COMMAND ${CMAKE_COMMAND} -DEXAMPLE=$<TARGET_FILE:gv-${example}> -DNAME=${name} -DARGS=${args}
                -DWORK_DIR=${GV_TEST_OUTPUT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/example_headless.cmake)
      set_tests_properties(examples/${name} PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS gl)
    endforeach()
  endif()

  # The viewer in a GLFW window under Xvfb (tests/viewer/*.cmake): gv-viewer's tour against a
  # golden, an example's own window; and the bad-input messages.
  if(GV_BUILD_EXAMPLES)
    add_test(NAME viewer/window-tour
      COMMAND ${CMAKE_COMMAND} -DVIEWER=$<TARGET_FILE:gv-viewer> -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/viewer/tour.txt
              -DDIFF=$<TARGET_FILE:gv_image_diff> -DGOLDEN_DIR=${CMAKE_CURRENT_SOURCE_DIR}/golden
              -DWORK_DIR=${GV_TEST_OUTPUT_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/viewer/run_viewer.cmake)
    set_tests_properties(viewer/window-tour PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS gl)
    # 01 renders through Volume::renderFrame, 07 through its own GL passes (Scene::draw).
    foreach(example IN ITEMS 01-simple-sphere 07-opengl-scene)
      add_test(NAME viewer/example-window-${example}
        COMMAND ${CMAKE_COMMAND} -DEXAMPLE=$<TARGET_FILE:gv-${example}> -DNAME=${example}
                -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/viewer/example.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/viewer/example_window.cmake)
      set_tests_properties(viewer/example-window-${example} PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" LABELS gl)
    endforeach()
    add_test(NAME viewer/bad-input
      COMMAND ${CMAKE_COMMAND} -DVIEWER=$<TARGET_FILE:gv-viewer> -DWORK_DIR=${GV_TEST_OUTPUT_DIR}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/viewer/bad_input.cmake)
  endif()

  # The installed package, used as a downstream project would use it.
  add_test(NAME package/consumer
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
            -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer-check -DGENERATOR=${CMAKE_GENERATOR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_consumer.cmake)
  set_tests_properties(package/consumer PROPERTIES SKIP_REGULAR_EXPRESSION "\\[gv-skip\\]" TIMEOUT 600)
endif()

# libFuzzer targets of the parsers (not in CI; docs/volume-file-format.md, "Fuzzing"). Configure a
# separate build with clang: -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DGV_BUILD_FUZZERS=ON.
option(GV_BUILD_FUZZERS "Build the libFuzzer targets of the file parsers (clang only)" OFF)
if(GV_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GV_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # The parsers (the volume library, and the core's transfer-function reader) are instrumented
  # for coverage and checked by ASan and UBSan; a UBSan report ends the run (a crash input).
  target_compile_options(gigavoxels_data PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  target_compile_options(gigavoxels PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  foreach(parser IN ITEMS Nifti NiftiGz Nrrd BrickFile TransferFunction Mesh)
    string(REGEX REPLACE "([a-z])([A-Z])" "\\1_\\2" name ${parser})
    string(TOLOWER ${name} name)
    add_executable(gv_fuzz_${name} fuzz/fuzz_target.cpp fuzz/fuzz_parsers.cpp)
    target_compile_definitions(gv_fuzz_${name} PRIVATE GV_FUZZ_PARSER=${parser})
    target_compile_options(gv_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
    # --as-needed: the parsers use no GL, so the binaries need only zlib and zstd besides the C and
    # C++ runtimes (the kit in docs/volume-file-format.md, "Fuzzing", runs them on machines without GL).
    target_link_options(gv_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined -Wl,--as-needed)
    target_link_libraries(gv_fuzz_${name} PRIVATE gigavoxels::data)
    target_include_directories(gv_fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
  # The brick file's custom mutator recomputes its checksums after each mutation, so mutated
  # inputs get past them (GV_FUZZ_NO_CHECKSUM_FIX=1 turns it off at run time).
  target_sources(gv_fuzz_brick_file PRIVATE fuzz/brick_file_mutator.cpp)
endif()
