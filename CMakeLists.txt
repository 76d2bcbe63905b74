cmake_minimum_required(VERSION 3.25)
project(gigavoxels VERSION 0.1.0 DESCRIPTION "Ray-guided lazy voxel rendering on OpenGL 4.5 compute" LANGUAGES C CXX)

option(GV_BUILD_EXAMPLES "Build the numbered examples" ON)
option(GV_BUILD_TESTS "Build the test suite (CPU tier)" ON)
option(GV_BUILD_GL_TESTS "Build the GL tier of the test suite (needs a GL 4.5 context at run time)" ON)
option(GV_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on in CI)" OFF)
include(cmake/Sanitizers.cmake)  # GV_SANITIZE=address,undefined (docs/testing.md)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- dependencies (Debian packages; see README "Requirements") -------------------------------
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_package(glm CONFIG QUIET)
if(NOT TARGET glm::glm)
  find_path(GV_GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
  add_library(glm::glm INTERFACE IMPORTED)
  target_include_directories(glm::glm INTERFACE ${GV_GLM_INCLUDE_DIR})
endif()
find_path(GV_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED
          DOC "stb headers (Debian package libstb-dev)")
# OSMesa and GLFW: the library opens them at run time (src/gv/gl/context.cpp), so only their
# headers are needed here and the installed package names neither. The examples link GLFW.
find_package(glfw3 3.3 CONFIG QUIET)
find_path(GV_OSMESA_INCLUDE_DIR GL/osmesa.h DOC "OSMesa header (Debian package libosmesa6-dev)")
find_path(GV_GLFW_INCLUDE_DIR GLFW/glfw3.h DOC "GLFW header (Debian package libglfw3-dev)")
set(GV_HAVE_OSMESA OFF)
if(GV_OSMESA_INCLUDE_DIR)
  set(GV_HAVE_OSMESA ON)
endif()
set(GV_HAVE_GLFW OFF)
if(GV_GLFW_INCLUDE_DIR)
  set(GV_HAVE_GLFW ON)
endif()
find_package(Threads REQUIRED)
message(STATUS "GigaVoxels GL backends: egl, egl-device, osmesa=${GV_HAVE_OSMESA}, glfw=${GV_HAVE_GLFW}")

function(gv_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
    if(GV_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

# ---- glad (generated offline, see third_party/glad/README.md) --------------------------------
add_library(gv_glad STATIC third_party/glad/src/gl.c)
target_include_directories(gv_glad PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/third_party/glad/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(gv_glad PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME glad)

# ---- embedded GLSL (so installed tools run without a glsl/ folder) ---------------------------
file(GLOB_RECURSE GV_GLSL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/glsl/*.glsl
     ${CMAKE_CURRENT_SOURCE_DIR}/glsl/*.comp ${CMAKE_CURRENT_SOURCE_DIR}/glsl/*.vert
     ${CMAKE_CURRENT_SOURCE_DIR}/glsl/*.frag)
set(GV_EMBEDDED_GLSL ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_glsl.cpp)
add_custom_command(
  OUTPUT ${GV_EMBEDDED_GLSL}
  COMMAND ${CMAKE_COMMAND} -DGLSL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/glsl -DOUTPUT=${GV_EMBEDDED_GLSL}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedGlsl.cmake
  DEPENDS ${GV_GLSL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedGlsl.cmake ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedCommon.cmake
  COMMENT "Embedding glsl/ into the library")

# ---- the library -------------------------------------------------------------------------------
# gigavoxels_base: what needs no GL - the cache manager, the tree description, the producer
# interface, the worker pool, text input and logging. CPU tests link it alone (no glad, no EGL);
# gigavoxels, the GL part, is built on it.
add_library(gigavoxels_base STATIC
  src/gv/log.cpp
  src/gv/text_file.cpp
  src/gv/cache_manager.cpp
  src/gv/tree.cpp
  src/gv/producer.cpp
  src/gv/shading.cpp
  src/gv/spectral.cpp
  src/gv/noise.cpp
  src/gv/mesh.cpp
  src/gv/mesh_bvh.cpp
  src/gv/worker_pool.cpp)
add_library(gigavoxels::base ALIAS gigavoxels_base)
# PIC: a BUILD_SHARED_LIBS=ON gigavoxels links it into a shared library.
set_target_properties(gigavoxels_base PROPERTIES EXPORT_NAME base POSITION_INDEPENDENT_CODE ON)
target_include_directories(gigavoxels_base PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/glsl>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_DATADIR}/gigavoxels/glsl>)
target_link_libraries(gigavoxels_base PUBLIC glm::glm PRIVATE Threads::Threads)
gv_set_warnings(gigavoxels_base)

add_library(gigavoxels
  src/gv/image.cpp
  src/gv/gpu_pools.cpp
  src/gv/volume.cpp
  src/gv/volume_query.cpp
  src/gv/plan_executor.cpp
  src/gv/space.cpp
  src/gv/space_triangles.cpp
  src/gv/mesh_producer.cpp
  src/gv/gl/context.cpp
  src/gv/gl/objects.cpp
  src/gv/gl/shader.cpp
  ${GV_EMBEDDED_GLSL})
add_library(gigavoxels::gigavoxels ALIAS gigavoxels)
# The anchor's chain boxes are computed on the CPU with the very operations the GPU's descent
# uses (a product, then a sum, `precise` there): no fused multiply-add here either.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/gv/space.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()
target_include_directories(gigavoxels PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/glsl>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_DATADIR}/gigavoxels/glsl>)
target_include_directories(gigavoxels PRIVATE ${GV_STB_INCLUDE_DIR})
target_link_libraries(gigavoxels PUBLIC gigavoxels_base gv_glad glm::glm PRIVATE OpenGL::EGL Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(gigavoxels PRIVATE
  GV_GLSL_BUILD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/glsl"
  GV_GLSL_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/gigavoxels/glsl"
  GV_HAVE_OSMESA=$<BOOL:${GV_HAVE_OSMESA}>
  GV_HAVE_GLFW=$<BOOL:${GV_HAVE_GLFW}>)
if(GV_HAVE_OSMESA)
  target_include_directories(gigavoxels SYSTEM PRIVATE ${GV_OSMESA_INCLUDE_DIR})
endif()
if(GV_HAVE_GLFW)
  target_include_directories(gigavoxels SYSTEM PRIVATE ${GV_GLFW_INCLUDE_DIR})
endif()
gv_set_warnings(gigavoxels)

# ---- real volume data (docs/volume-file-format.md) ----------------------------------------------
# Loaders (NIfTI-1, NRRD, raw), the brick-file converter and its streaming producer. A separate
# library so the core keeps no compression dependency: zlib (gzip sources, checksums), zstd
# (brick payloads) and nifti1.h (the NIfTI-1 header layout) are Debian packages of gv.sh.
find_package(ZLIB REQUIRED)
# zstd's own CMake package (Debian package libzstd-dev ships it); pkg-config where it is missing.
find_package(zstd CONFIG QUIET)
if(TARGET zstd::libzstd_shared)
  set(GV_ZSTD_TARGET zstd::libzstd_shared)
  set(GV_ZSTD_FROM_PKG_CONFIG OFF)
else()
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(GV_ZSTD REQUIRED IMPORTED_TARGET libzstd)
  set(GV_ZSTD_TARGET PkgConfig::GV_ZSTD)
  set(GV_ZSTD_FROM_PKG_CONFIG ON)
endif()
find_path(GV_NIFTI_INCLUDE_DIR nifti/nifti1.h REQUIRED DOC "nifti1.h (Debian package libnifti2-dev)")
# assimp (Debian package libassimp-dev 5.2) reads mesh files (docs/meshes.md). Found directly, not
# through its CMake package: that one needs draco's CMake package and names draco::draco and
# minizip in its link interface, and a shared libassimp needs none of them at link time.
find_path(GV_ASSIMP_INCLUDE_DIR assimp/Importer.hpp REQUIRED DOC "assimp's headers (Debian package libassimp-dev)")
find_library(GV_ASSIMP_LIBRARY NAMES assimp REQUIRED DOC "libassimp (Debian package libassimp-dev)")
add_library(gigavoxels_data STATIC src/gv/data/volume_source.cpp src/gv/data/brick_file.cpp src/gv/data/brick_file_producer.cpp
            src/gv/data/mesh_file.cpp src/gv/data/mesh_sdf_source.cpp)
add_library(gigavoxels::data ALIAS gigavoxels_data)
set_target_properties(gigavoxels_data PROPERTIES EXPORT_NAME data)
target_link_libraries(gigavoxels_data PUBLIC gigavoxels PRIVATE ZLIB::ZLIB ${GV_ZSTD_TARGET} ${GV_ASSIMP_LIBRARY})
target_include_directories(gigavoxels_data PRIVATE ${GV_NIFTI_INCLUDE_DIR})
target_include_directories(gigavoxels_data SYSTEM PRIVATE ${GV_ASSIMP_INCLUDE_DIR} ${GV_STB_INCLUDE_DIR})
# The meshes shipped with the project (gv::bundledMeshPath): the source tree's, else the installed copy.
target_compile_definitions(gigavoxels_data PRIVATE
  GV_MESH_BUILD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/examples/data/meshes"
  GV_MESH_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/gigavoxels/meshes")
install(FILES examples/data/meshes/bunny.ply examples/data/meshes/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/gigavoxels/meshes)
gv_set_warnings(gigavoxels_data)

# ---- install + package config -------------------------------------------------------------------
# Components (find_package(gigavoxels COMPONENTS core data)): each has its own export set, so a
# consumer of the core alone needs only the core's dependencies (GLM, EGL, threads).
#   core  gigavoxels::gigavoxels (alias gigavoxels::core), gigavoxels::base (its GL-free part)
#         and gigavoxels::glad
#   data  gigavoxels::data: file loaders and brick files (zlib, zstd)
add_library(gigavoxels::core ALIAS gigavoxels)
install(TARGETS gigavoxels gigavoxels_base gv_glad EXPORT gigavoxelsCoreTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS gigavoxels_data EXPORT gigavoxelsDataTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY src/gv DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp"
        PATTERN "brick_file_checksum.hpp" EXCLUDE   # internal: the writer, the reader and the fuzz mutator
        PATTERN "clock.hpp" EXCLUDE                 # internal: the library's wall clock
        PATTERN "node_words.hpp" EXCLUDE            # internal: the CPU side of gv/node_words.glsl
        PATTERN "plan_executor.hpp" EXCLUDE         # internal: Volume's production
        PATTERN "space_frame.hpp" EXCLUDE)          # internal: the C++ mirror of GvSpaceFrame
install(DIRECTORY third_party/glad/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY glsl/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gigavoxels/glsl)
# The documentation a user embedding the library reads (docs/glsl-api.md, the tutorials) and
# the complete minimal program it shows, as a project of its own (examples/embedding).
# Laid out as in the source tree (README.md next to docs/ and examples/), so that their relative
# links hold where they are installed.
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The examples' sources, which the tutorials walk through (their build files are the source
# tree's, not standalone projects, except the embedding example's); a library-only build
# installs them too.
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples PATTERN "CMakeLists.txt" EXCLUDE)
install(FILES examples/embedding/CMakeLists.txt DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/embedding)
install(EXPORT gigavoxelsCoreTargets NAMESPACE gigavoxels:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gigavoxels)
install(EXPORT gigavoxelsDataTargets NAMESPACE gigavoxels:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gigavoxels)
configure_package_config_file(cmake/gigavoxelsConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gigavoxelsConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gigavoxels)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gigavoxelsConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gigavoxelsConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/gigavoxelsConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gigavoxels)

add_subdirectory(tools)

# ---- examples and tests -------------------------------------------------------------------------
# examples/ also holds the harness and producers the tests use.
if(GV_BUILD_EXAMPLES OR GV_BUILD_TESTS)
  add_subdirectory(examples)
endif()
if(GV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
