find_package(benchmark REQUIRED)
add_executable(pnsimp_bench bench_io.cpp bench_tessellate.cpp)
target_link_libraries(pnsimp_bench PRIVATE pnsimp pnsimp_warnings benchmark::benchmark benchmark::benchmark_main)
