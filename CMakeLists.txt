cmake_minimum_required(VERSION 3.22)
project(pnsimp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PNSIMP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PNSIMP_BUILD_BENCH "Build the Google Benchmark kernels and bench tools" ON)
option(PNSIMP_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PNSIMP_FUZZ "Build the libFuzzer targets (clang; implies ASan + UBSan)" OFF)
option(PNSIMP_TSAN "Build everything with ThreadSanitizer" OFF)
option(PNSIMP_BUILD_PYTHON "Build the Python package (pybind11, numpy; python/)" ON)
# Debian's interpreter, which sees Debian's python3-* packages (numpy, pytest); a python3 earlier
# on PATH (pyenv, conda) may not.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()

find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)  # the tests' and benchmarks' references (the library itself does not use it)
find_package(embree 3 REQUIRED)
find_package(PkgConfig REQUIRED)
# CHOLMOD (SuiteSparse 5.12 in Debian 12 ships neither a CMake package nor a .pc file).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

set(PNSIMP_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
# For the tests, benchmarks and tools; the exported libraries take the flags privately instead,
# so that their package does not name this build-only target.
add_library(pnsimp_warnings INTERFACE)
target_compile_options(pnsimp_warnings INTERFACE ${PNSIMP_WARNINGS})

if(PNSIMP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PNSIMP_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PNSIMP_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(PNSIMP_SANITIZE OR PNSIMP_TSAN OR PNSIMP_FUZZ)
  # Line tables only: enough for the sanitizers' stack traces, at a fraction of full debug
  # information's compile time.
  add_compile_options(-g1)
endif()
if(PNSIMP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(pnsimp
  src/mesh/triangle_mesh.cpp
  src/mesh/mesh_info.cpp
  src/mesh/repair.cpp
  src/mesh/topology.cpp
  src/mesh/tile_plan.cpp
  src/mesh/creases.cpp
  src/mesh/shapes.cpp
  src/util/whole_file.cpp
  src/io/mesh_io.cpp
  src/io/output_paths.cpp
  src/io/gzip.cpp
  src/io/obj.cpp
  src/io/mtl.cpp
  src/io/material_looks.cpp
  src/io/off.cpp
  src/io/ply.cpp
  src/io/stl.cpp
  src/io/gltf.cpp
  src/io/pn_export.cpp
  src/pn/pn_triangle.cpp
  src/tessellation/tessellate.cpp
  src/tessellation/pn_layout.cpp
  src/quadric/quadric.cpp
  src/quadric/pn_quadrics.cpp
  src/curvature/mean_curvature.cpp
  src/curvature/feature_weights.cpp
  src/collapse/collapse_mesh.cpp
  src/collapse/qem_cost.cpp
  src/collapse/pn_cost.cpp
  src/collapse/vetoes.cpp
  src/collapse/attribute_quadrics.cpp
  src/collapse/engine.cpp
  src/collapse/tiles.cpp
  src/collapse/tile_files.cpp
  src/collapse/collapse_log.cpp
  src/measure/surface_index.cpp
  src/measure/measure_distance.cpp
  src/measure/attribute_deviation.cpp
  src/measure/measure_json.cpp
  src/fit/move_to_surface.cpp
  src/fit/fit_pn_surface.cpp
  src/fit/flat_patches.cpp
  src/fit/sparse_cholesky.cpp
  src/attributes/attribute_transfer.cpp
  src/pipeline/config.cpp
  src/pipeline/stages.cpp
  src/pipeline/candidates.cpp
  src/pipeline/error_bound.cpp
  src/pipeline/memory_budget.cpp
  src/pipeline/scene.cpp
  src/pipeline/simplify.cpp
  src/pipeline/lod.cpp
  src/pipeline/report_json.cpp
)
add_library(pnsimp::pnsimp ALIAS pnsimp)
# The public headers need C++20 (Vec3's defaulted operator==): consumers get it from the target.
target_compile_features(pnsimp PUBLIC cxx_std_20)
target_include_directories(pnsimp
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CHOLMOD_INCLUDE_DIR})
target_compile_options(pnsimp PRIVATE ${PNSIMP_WARNINGS})
target_link_libraries(pnsimp PRIVATE TBB::tbb ZLIB::ZLIB TinyGLTF::TinyGLTF
  nlohmann_json::nlohmann_json Eigen3::Eigen embree ${CHOLMOD_LIBRARY})
set_target_properties(pnsimp PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Pictures (OpenGL through OSMesa): a library of its own so the core does not depend on GL.
add_library(pnsimp_render src/render/render.cpp src/render/osmesa_library.cpp src/render/png.cpp)
add_library(pnsimp::render ALIAS pnsimp_render)
target_compile_options(pnsimp_render PRIVATE ${PNSIMP_WARNINGS})
# OSMesa's headers only: the library is opened when a picture is drawn (src/render/osmesa_library.h).
target_link_libraries(pnsimp_render PUBLIC pnsimp PRIVATE ${CMAKE_DL_LIBS})
target_include_directories(pnsimp_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${OSMESA_INCLUDE_DIRS})
set_target_properties(pnsimp_render PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME render)
if(PNSIMP_SANITIZE OR PNSIMP_FUZZ)
  target_compile_definitions(pnsimp_render PRIVATE PNSIMP_SANITIZE_BUILD)
endif()

add_executable(pnsimp_cli apps/pnsimp/main.cpp apps/pnsimp/cli_util.cpp apps/pnsimp/report.cpp apps/pnsimp/interrupt.cpp
  apps/pnsimp/info_command.cpp apps/pnsimp/simplify_command.cpp apps/pnsimp/lod_command.cpp
  apps/pnsimp/tessellate_command.cpp apps/pnsimp/measure_command.cpp apps/pnsimp/features_command.cpp
  apps/pnsimp/render_util.cpp apps/pnsimp/render_command.cpp apps/pnsimp/figure_command.cpp apps/pnsimp/demo_command.cpp
  apps/pnsimp/view_command.cpp ${CMAKE_BINARY_DIR}/generated/viewer_page.h)
# `pnsimp view` writes one HTML file: the page and its script, embedded into the CLI.
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/generated/viewer_page.h
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_BINARY_DIR}/generated/viewer_page.h -DNAMES=kViewerHtml,kViewerJs
          -DFILES=${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.html,${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS viewer/viewer.html viewer/viewer.js cmake/embed_text.cmake
  COMMENT "Embedding the viewer page" VERBATIM)
set_target_properties(pnsimp_cli PROPERTIES OUTPUT_NAME pnsimp RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(pnsimp_cli PRIVATE pnsimp pnsimp_render pnsimp_warnings CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
# CLI11, JSON and fmt are parsed once for the command files, not once each.
target_precompile_headers(pnsimp_cli PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/core.h>)
# The CLI's plumbing (atomic files, the fit's constants its help quotes) is internal.
target_include_directories(pnsimp_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS pnsimp pnsimp_render EXPORT pnsimpTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS pnsimp_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/pnsimp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT pnsimpTargets NAMESPACE pnsimp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pnsimp)
# find_package(pnsimp) from the build tree too (-Dpnsimp_DIR=<build>): the same config file beside
# an export of the targets as built.
export(EXPORT pnsimpTargets NAMESPACE pnsimp:: FILE ${CMAKE_CURRENT_BINARY_DIR}/pnsimpTargets.cmake)
configure_package_config_file(cmake/pnsimpConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/pnsimpConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pnsimp)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pnsimpConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pnsimpConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/pnsimpConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pnsimp)

# Not in the sanitizer builds: an instrumented module would need the sanitizer's runtime preloaded
# into the interpreter.
if(PNSIMP_BUILD_PYTHON AND NOT (PNSIMP_SANITIZE OR PNSIMP_TSAN OR PNSIMP_FUZZ))
  add_subdirectory(python)
endif()
if(PNSIMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PNSIMP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PNSIMP_FUZZ)
  add_subdirectory(fuzz)
endif()
