find_package(benchmark REQUIRED)
find_package(meshoptimizer REQUIRED)
add_executable(pnsimp_bench bench_io.cpp bench_tessellate.cpp bench_render.cpp bench_kernels.cpp)
target_include_directories(pnsimp_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(pnsimp_bench PRIVATE Eigen3::Eigen)
target_link_libraries(pnsimp_bench PRIVATE pnsimp pnsimp_render pnsimp_warnings benchmark::benchmark benchmark::benchmark_main)
# The reference simplifier links only here.
add_library(pnsimp_meshopt_reference STATIC meshopt_reference.cpp)
target_link_libraries(pnsimp_meshopt_reference PUBLIC pnsimp PRIVATE pnsimp_warnings meshoptimizer::meshoptimizer)
add_executable(pnsimp_compare compare_simplifiers.cpp)
target_link_libraries(pnsimp_compare PRIVATE pnsimp pnsimp_meshopt_reference pnsimp_warnings nlohmann_json::nlohmann_json)
# The paper's experiment: pnsimp variants against meshoptimizer and CGAL's simplifiers.
find_package(CGAL REQUIRED)
add_executable(pnsimp_experiment experiment.cpp)
target_link_libraries(pnsimp_experiment PRIVATE pnsimp pnsimp_meshopt_reference pnsimp_warnings CGAL::CGAL Eigen3::Eigen
  nlohmann_json::nlohmann_json)
# Error-bounded simplification: pnsimp --max-error against meshoptimizer's target_error.
add_executable(pnsimp_error_bound error_bound.cpp)
target_link_libraries(pnsimp_error_bound PRIVATE pnsimp pnsimp_meshopt_reference pnsimp_warnings nlohmann_json::nlohmann_json)
