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
)
target_link_libraries(pnsimp_tests PRIVATE pnsimp pnsimp_render pnsimp_warnings GTest::gtest GTest::gtest_main)
target_include_directories(pnsimp_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src ${CHOLMOD_INCLUDE_DIR})
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(pnsimp_tests PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(pnsimp_tests PRIVATE
  PNSIMP_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
  PNSIMP_CLI="$<TARGET_FILE:pnsimp_cli>")
add_dependencies(pnsimp_tests pnsimp_cli)
include(GoogleTest)
gtest_discover_tests(pnsimp_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
