// Tessellation throughput: a 100k-face base mesh at N = 8 (6.4M output triangles).
#include <benchmark/benchmark.h>

#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"

namespace {

void BM_Tessellate100kN8(benchmark::State& state) {
    const pnsimp::TriangleMesh base = pnsimp::shapes::torus(250, 200);  // 100,000 faces
    const int threads = int(state.range(0));
    std::size_t tris = 0;
    for (auto _ : state) {
        const pnsimp::TriangleMesh t = pnsimp::tessellate(base, 8, threads);
        tris = t.num_faces();
        benchmark::DoNotOptimize(t.positions.data());
    }
    state.counters["out_triangles_per_s"] =
        benchmark::Counter(double(tris), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["threads"] = threads;
}
BENCHMARK(BM_Tessellate100kN8)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Re-tessellating into the same output mesh: no allocation, no page faults; the evaluation cost.
void BM_Tessellate100kN8Reused(benchmark::State& state) {
    const pnsimp::TriangleMesh base = pnsimp::shapes::torus(250, 200);
    const int threads = int(state.range(0));
    pnsimp::TriangleMesh out;
    pnsimp::tessellate_into(base, 8, out, threads);
    for (auto _ : state) {
        pnsimp::tessellate_into(base, 8, out, threads);
        benchmark::DoNotOptimize(out.positions.data());
    }
    state.counters["out_triangles_per_s"] =
        benchmark::Counter(double(out.num_faces()), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["threads"] = threads;
}
BENCHMARK(BM_Tessellate100kN8Reused)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
