// The hot parts of simplification and measurement, one Google Benchmark each: quadric
// construction (plane and PN sub-triangle quadrics), PN cost evaluation, one collapse step
// (whole runs divided by their collapses), PN patch evaluation, closest-point queries and the
// least-squares fit of a 5000-face PN base to a 100k-face original (issue target: < 2 s).
#include <benchmark/benchmark.h>

#include <random>

#include "collapse/collapse_mesh.h"
#include "collapse/pn_cost.h"
#include "quadric/quadric.h"
#include "fit/fit_pn_surface.h"
#include "pnsimp/measure.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/mesh.h"
#include "pnsimp/expert.h"
#include "pnsimp/simplify.h"
#include "quadric/pn_quadrics.h"

namespace {

using namespace pnsimp;

const TriangleMesh& torus100k() {
    static const TriangleMesh m = [] {
        TriangleMesh t = shapes::torus(250, 200);  // 100,000 faces
        t.normals = angle_weighted_normals(t);
        return t;
    }();
    return m;
}

void BM_PlaneQuadricsPerFace(benchmark::State& state) {
    const TriangleMesh& m = torus100k();
    for (auto _ : state) {
        Quadric sum;
        for (const Triangle& t : m.triangles) sum += Quadric::triangle(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(m.num_faces()));
}
BENCHMARK(BM_PlaneQuadricsPerFace)->Unit(benchmark::kMillisecond);

void BM_PNSubtriangleQuadricsPerFace(benchmark::State& state) {
    const TriangleMesh& m = torus100k();
    for (auto _ : state) {
        Quadric sum;
        for (const Triangle& t : m.triangles) {
            const auto q = pn_subtriangle_quadrics(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.normals[t[0]],
                                                   m.normals[t[1]], m.normals[t[2]]);
            sum += q[3];
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(m.num_faces()));
}
BENCHMARK(BM_PNSubtriangleQuadricsPerFace)->Unit(benchmark::kMillisecond);

void BM_MinimizeQuadric(benchmark::State& state) {
    const TriangleMesh& m = torus100k();
    std::vector<Quadric> qs;
    for (std::size_t f = 0; f + 2 < 3000; f += 3) {
        Quadric q;
        for (std::size_t k = 0; k < 3; ++k) {
            const Triangle& t = m.triangles[f + k];
            q += Quadric::triangle(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
        }
        qs.push_back(q);
    }
    for (auto _ : state)
        for (const Quadric& q : qs) benchmark::DoNotOptimize(minimize_quadric(q, Vec3{0.1, 0.2, 0.3}));
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(qs.size()));
}
BENCHMARK(BM_MinimizeQuadric)->Unit(benchmark::kMicrosecond);

// One PN cost (docs/method.md#the-pn-metric): the quadric of an edge collapse evaluated at a position, through the
// engine on the 100k torus (normalised coordinates as simplify uses them).
void BM_PNCostEvaluation(benchmark::State& state) {
    TriangleMesh m = torus100k();
    const double s = 1.0 / bounding_box(m.positions).diagonal();
    for (Vec3& p : m.positions) p *= s;
    CollapseMesh mesh(m, m.normals, {});
    const PnCost engine(mesh, {}, PnCostConfig{});
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (std::size_t f = 0; f < 2000; ++f) edges.push_back({m.triangles[f][0], m.triangles[f][1]});
    for (auto _ : state)
        for (const auto& [a, b] : edges) benchmark::DoNotOptimize(engine.cost_at(a, b, 0.5 * (m.positions[a] + m.positions[b])));
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(edges.size()));
}
BENCHMARK(BM_PNCostEvaluation)->Unit(benchmark::kMicrosecond);

// A collapse step: a whole simplification of the 100k torus to 1 %, per collapse.
void BM_CollapseStep(benchmark::State& state) {
    const TriangleMesh& m = torus100k();
    SimplifyOptions o;
    o.metric = state.range(0) ? Metric::PN : Metric::QEM;
    o.target_faces = 1000;
    o.threads = 1;
    o.repair.reset();
    o.measure = false;
    std::size_t collapses = 0;
    for (auto _ : state) {
        const SimplifyResult r = simplify(m, o);
        collapses = r.report.collapses;
        benchmark::DoNotOptimize(r.mesh.positions.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(collapses));
    state.SetLabel(state.range(0) ? "pn" : "qem");
}
BENCHMARK(BM_CollapseStep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PNPatchEvaluation(benchmark::State& state) {
    const TriangleMesh& m = torus100k();
    std::vector<PNTriangle> patches;
    for (std::size_t f = 0; f < 1000; ++f) {
        const Triangle& t = m.triangles[f];
        patches.push_back(PNTriangle::build(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.normals[t[0]],
                                            m.normals[t[1]], m.normals[t[2]]));
    }
    for (auto _ : state)
        for (const PNTriangle& p : patches) benchmark::DoNotOptimize(p.position(0.25, 0.35));
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(patches.size()));
}
BENCHMARK(BM_PNPatchEvaluation)->Unit(benchmark::kMicrosecond);

void BM_ClosestPointQuery(benchmark::State& state) {
    const TriangleMesh& m = torus100k();
    const SurfaceIndex index(m);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.4, 1.4);
    std::vector<Vec3> q(10000);
    for (Vec3& p : q) p = {u(rng), u(rng), 0.4 * u(rng)};
    for (auto _ : state)
        for (const Vec3& p : q) benchmark::DoNotOptimize(index.closest(p).distance);
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(q.size()));
}
BENCHMARK(BM_ClosestPointQuery)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// Measurement throughput: the 100k torus against a 10k torus, 1 M area samples per direction
// (plus 10 % edge samples and the vertices), both AABB trees built inside; samples per second.
void BM_MeasureSamples(benchmark::State& state) {
    const TriangleMesh& a = torus100k();
    const TriangleMesh b = shapes::torus(100, 50);
    MeasureOptions o;
    o.samples = 1000000;
    o.threads = int(state.range(0));
    std::size_t samples = 0;
    for (auto _ : state) {
        const DistanceReport r = measure_distance(a, b, o);
        samples = r.a_to_b.area_samples + r.a_to_b.edge_samples + r.a_to_b.vertex_samples + r.b_to_a.area_samples +
                  r.b_to_a.edge_samples + r.b_to_a.vertex_samples;
        benchmark::DoNotOptimize(r.rms);
    }
    state.counters["samples_per_s"] = benchmark::Counter(double(samples), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["threads"] = double(state.range(0));
}
BENCHMARK(BM_MeasureSamples)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// The fit (docs/method.md#the-fit) of a 5000-face base (surface placement of the PN simplifier's output) to the
// 100k-face original, on all cores, with the original's index built (simplify has it already).
// Arg: 0 = normals only (--normals fit), 1 = normals and positions (the default).
void BM_Fit5000FaceBaseTo100kOriginal(benchmark::State& state) {
    const TriangleMesh& m = torus100k();
    static const TriangleMesh base = [&] {
        SimplifyOptions o;
        o.target_faces = 5000;
        o.measure = false;
        ExpertOptions x;
        x.base_normals = BaseNormals::Surface;
        return simplify(m, o, x).mesh;
    }();
    static const SurfaceIndex index(m);
    FitOptions fo;
    fo.positions = state.range(0) == 1;
    FitReport last;
    for (auto _ : state) {
        TriangleMesh b = base;
        last = fit_pn_surface(b, m, index, fo);
        benchmark::DoNotOptimize(b.normals.data());
    }
    state.counters["rms_gain"] = last.rms_before > 0 ? 1 - last.rms_after / last.rms_before : 0;
    state.counters["steps"] = last.steps_accepted;
}
BENCHMARK(BM_Fit5000FaceBaseTo100kOriginal)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
