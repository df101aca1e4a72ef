// Rendering speed: a 1,000,000-triangle mesh to a 1024×768 picture (render, then PNG encoding
// and writing, as `pnsimp render` does after reading).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "pnsimp/render.h"
#include "pnsimp/mesh.h"

namespace {

const pnsimp::TriangleMesh& million() {
    static const pnsimp::TriangleMesh m = [] {
        pnsimp::TriangleMesh t = pnsimp::shapes::torus(1000, 500);  // 1,000,000 faces
        t.normals = pnsimp::angle_weighted_normals(t);
        return t;
    }();
    return m;
}

void BM_Render1MTriangles(benchmark::State& state) {
    pnsimp::RenderOptions o;
    o.width = 1024;
    o.height = 768;
    million();  // built outside the timing
    for (auto _ : state) {
        const pnsimp::RenderResult r = pnsimp::render(million(), o);
        benchmark::DoNotOptimize(r.image.rgb.data());
    }
    state.counters["triangles_per_s"] = benchmark::Counter(double(million().num_faces()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Render1MTriangles)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_Render1MTrianglesAndWritePng(benchmark::State& state) {
    pnsimp::RenderOptions o;  // 1024 × 768
    million();
    const std::string path = (std::filesystem::temp_directory_path() / "pnsimp-bench-render.png").string();
    for (auto _ : state) pnsimp::write_png(path, pnsimp::render(million(), o).image);
    std::filesystem::remove(path);
}
BENCHMARK(BM_Render1MTrianglesAndWritePng)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
