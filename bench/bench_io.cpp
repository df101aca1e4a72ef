// Reading speed: a generated 1M-face mesh written as binary PLY (and OBJ), then read back.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "pnsimp/io.h"
#include "pnsimp/mesh.h"

namespace {

std::string fixture(const char* ext) {
    const auto path = std::filesystem::temp_directory_path() / (std::string("pnsimp-bench-torus-1M") + ext);
    if (!std::filesystem::exists(path)) pnsimp::write_mesh(path.string(), pnsimp::shapes::torus(1000, 500));
    return path.string();
}

void BM_ReadBinaryPly1M(benchmark::State& state) {
    const std::string path = fixture(".ply");
    std::size_t faces = 0;
    for (auto _ : state) {
        const auto r = pnsimp::read_mesh(path);
        faces = r.mesh.num_faces();
        benchmark::DoNotOptimize(r.mesh.positions.data());
    }
    state.counters["faces"] = double(faces);
    state.counters["faces_per_s"] = benchmark::Counter(double(faces), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ReadBinaryPly1M)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadObj1M(benchmark::State& state) {
    const std::string path = fixture(".obj");
    std::size_t faces = 0;
    for (auto _ : state) {
        const auto r = pnsimp::read_mesh(path);
        faces = r.mesh.num_faces();
        benchmark::DoNotOptimize(r.mesh.positions.data());
    }
    state.counters["faces_per_s"] = benchmark::Counter(double(faces), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ReadObj1M)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
