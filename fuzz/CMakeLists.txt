# libFuzzer targets (clang only): configure with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DPNSIMP_FUZZ=ON
# and run with scripts/fuzz.sh. Everything in that build is compiled with ASan + UBSan and
# libFuzzer's coverage instrumentation.
foreach(fmt obj ply off stl gltf gz)
  add_executable(fuzz_${fmt} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${fmt} PRIVATE PNSIMP_FUZZ_FORMAT="${fmt}")
  target_link_libraries(fuzz_${fmt} PRIVATE pnsimp pnsimp_warnings)
  target_link_options(fuzz_${fmt} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_pipeline fuzz_pipeline.cpp)
target_link_libraries(fuzz_pipeline PRIVATE pnsimp pnsimp_warnings)
target_link_options(fuzz_pipeline PRIVATE -fsanitize=fuzzer)
# Tile files: internal, so this one target sees src/.
add_executable(fuzz_tile fuzz_tile.cpp)
target_include_directories(fuzz_tile PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fuzz_tile PRIVATE pnsimp pnsimp_warnings Eigen3::Eigen)
target_link_options(fuzz_tile PRIVATE -fsanitize=fuzzer)
