find_package(GTest REQUIRED)
add_executable(pnsimp_tests
  test_pn_triangle.cpp
  test_tessellate.cpp
  test_mesh_io.cpp
  test_mesh_info.cpp
  test_simplify.cpp
  test_measure.cpp
  test_render.cpp
  test_repair.cpp
  test_robustness.cpp
  test_dirty_set.cpp
  test_fit.cpp
  test_lod.cpp
  test_pn_export.cpp
  test_error_bound_real.cpp
  test_quadric.cpp
  test_huge_page_allocator.cpp
  test_indexed_heap.cpp
  test_sparse_cholesky.cpp
  test_collapse.cpp
  test_tiles.cpp
  test_thread_safety.cpp
  test_attributes.cpp
  test_attribute_io.cpp
  test_view.cpp
)
target_link_libraries(pnsimp_tests PRIVATE pnsimp pnsimp_render pnsimp_warnings GTest::gtest GTest::gtest_main)
target_precompile_headers(pnsimp_tests PRIVATE <gtest/gtest.h> <nlohmann/json.hpp>)
target_include_directories(pnsimp_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src ${CHOLMOD_INCLUDE_DIR})
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(pnsimp_tests PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(pnsimp_tests PRIVATE
  PNSIMP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  PNSIMP_CLI="$<TARGET_FILE:pnsimp_cli>")
add_dependencies(pnsimp_tests pnsimp_cli)
include(GoogleTest)
# Labels: "data" for the tests that read the real meshes of ../shared/data (suites named
# *RealMeshes, and the SharedData/ parameterised ones), "fast" for the rest (each a few seconds at
# most, built on generated shapes): the sanitizer builds run the fast ones.
set(pnsimp_data_tests "*RealMeshes.*:SharedData/*")
gtest_discover_tests(pnsimp_tests TEST_FILTER "${pnsimp_data_tests}" DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 900 LABELS data)
gtest_discover_tests(pnsimp_tests TEST_FILTER "-${pnsimp_data_tests}" DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 600 LABELS fast)

# The README's library example, built as a user would against the build tree and an install.
add_test(NAME ReadmeExample.BuildsAgainstTheBuildTreeAndAnInstall
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DBUILD_TREE=${PROJECT_BINARY_DIR}
          -DCLI=$<TARGET_FILE:pnsimp_cli> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/readme_example
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/readme_example.cmake)
set_tests_properties(ReadmeExample.BuildsAgainstTheBuildTreeAndAnInstall PROPERTIES TIMEOUT 600 LABELS consumer)

# The calls from several threads at once, on their own for the ThreadSanitizer build (which need
# not compile the rest).
add_executable(pnsimp_thread_tests test_thread_safety.cpp test_sparse_cholesky.cpp)
target_link_libraries(pnsimp_thread_tests PRIVATE pnsimp pnsimp_warnings GTest::gtest GTest::gtest_main Eigen3::Eigen)
target_include_directories(pnsimp_thread_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src ${CHOLMOD_INCLUDE_DIR})
target_compile_definitions(pnsimp_thread_tests PRIVATE PNSIMP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  PNSIMP_CLI="$<TARGET_FILE:pnsimp_cli>")

# The modules of src/ include only the modules below them.
add_test(NAME Layering.ModulesIncludeOnlyTheModulesBelowThem
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}/src -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
set_tests_properties(Layering.ModulesIncludeOnlyTheModulesBelowThem PROPERTIES LABELS fast)

# Every docs/method.md#anchor cited in the tree is a heading there.
add_test(NAME DocAnchors.EveryCitedAnchorOfTheMethodExists
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/doc_anchors.cmake)
set_tests_properties(DocAnchors.EveryCitedAnchorOfTheMethodExists PROPERTIES LABELS fast)

# The Python package's pytest suite (tests/python), against the module in the build tree and this
# build's CLI (for the report keys it must share).
if(TARGET pnsimp_python)
  add_test(NAME Python.Pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.Pytest PROPERTIES TIMEOUT 900 LABELS python
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;PNSIMP_CLI=$<TARGET_FILE:pnsimp_cli>;PNSIMP_BUILD_DIR=${PROJECT_BINARY_DIR};PNSIMP_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data")
endif()

# The web viewer in a real browser (tests/viewer): Debian's chromium through puppeteer-core, both
# installed by scripts/install-deps.sh. Skipped (return code 77, with a message) only where the
# browser is missing.
find_program(PNSIMP_NODE node)
if(PNSIMP_NODE)
  add_test(NAME Viewer.Browser
    COMMAND ${PNSIMP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view_test.mjs $<TARGET_FILE:pnsimp_cli> ${CMAKE_CURRENT_BINARY_DIR}/viewer-test)
  set_tests_properties(Viewer.Browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS viewer)
else()
  message(WARNING "node not found: the viewer's browser test (Viewer.Browser) is not registered; scripts/install-deps.sh installs it")
endif()
