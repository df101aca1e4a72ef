// The simplifier (docs/method.md#the-pipeline): exact outcomes on hand-made shapes, an independent check of the
// PN cost, invariants on real meshes, determinism and scale invariance.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "pipeline/config.h"
#include "pipeline/memory_budget.h"
#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "test_util.h"

using namespace pnsimp;

namespace {

test::TestOptions options(Metric m, std::size_t faces) {
    test::TestOptions o;
    o.metric = m;
    o.target_faces = faces;
    o.threads = 1;
    return o;
}

}  // namespace

TEST(Simplify, QemCubeGridCollapsesToItsTwelveCornerTriangles) {
    const TriangleMesh cube = shapes::cube_grid(10, 2.0);
    const SimplifyResult r = simplify(cube, options(Metric::QEM, 12));
    ASSERT_EQ(r.mesh.num_faces(), 12u);
    ASSERT_EQ(r.mesh.num_vertices(), 8u);
    const double diag = bounding_box(cube.positions).diagonal();
    for (const Vec3& p : r.mesh.positions)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::abs(p[k]), 1.0, 1e-9 * diag) << p.x << " " << p.y << " " << p.z;
    const MeshInfo i = compute_info(r.mesh);
    EXPECT_TRUE(i.closed() && i.manifold());
    EXPECT_EQ(i.misoriented_edges, 0u);
}

// A thin plate (the cube grid squashed to 1/40 of its height): its rim vertices' input regions
// are mostly the big faces, at right angles to the thin walls' slivers. QEM must still reach the
// plate's eight corners exactly; a face-to-region cone tighter than 90° refuses the walls'
// collapses and stops short.
TEST(Simplify, QemSimplifiesAThinPlateToItsTwelveCornerTriangles) {
    TriangleMesh plate = shapes::cube_grid(8, 2.0);
    for (Vec3& p : plate.positions) p.z *= 0.025;
    const SimplifyResult r = simplify(plate, options(Metric::QEM, 12));
    EXPECT_EQ(r.report.stop, StopReason::Target);
    ASSERT_EQ(r.mesh.num_faces(), 12u);
    ASSERT_EQ(r.mesh.num_vertices(), 8u);
    const double diag = bounding_box(plate.positions).diagonal();
    for (const Vec3& p : r.mesh.positions) {
        EXPECT_NEAR(std::abs(p.x), 1.0, 1e-9 * diag);
        EXPECT_NEAR(std::abs(p.y), 1.0, 1e-9 * diag);
        EXPECT_NEAR(std::abs(p.z), 0.025, 1e-9 * diag);
    }
    const MeshInfo i = compute_info(r.mesh);
    EXPECT_TRUE(i.closed() && i.manifold());
    EXPECT_EQ(i.misoriented_edges, 0u);
}

TEST(Simplify, FlatGridStaysInItsPlaneAndKeepsItsBoundary) {
    for (Metric m : {Metric::QEM, Metric::PN}) {
        SCOPED_TRACE(m == Metric::QEM ? "qem" : "pn");
        const TriangleMesh grid = shapes::plane_grid(16, 1.0);
        const SimplifyResult r = simplify(grid, options(m, 40));
        EXPECT_LE(r.mesh.num_faces(), 40u);
        double area = 0;
        for (const Triangle& t : r.mesh.triangles) {
            const Vec3 c = cross(r.mesh.positions[t[1]] - r.mesh.positions[t[0]], r.mesh.positions[t[2]] - r.mesh.positions[t[0]]);
            EXPECT_GT(c.z, 0) << "no flipped face";
            area += 0.5 * c.z;
        }
        for (const Vec3& p : r.mesh.positions) {
            EXPECT_LT(std::abs(p.z), 1e-9);
            // Every vertex on the boundary lies on the square's outline, and the outline is whole.
            EXPECT_GE(p.x, -1e-9);
            EXPECT_LE(p.x, 1 + 1e-9);
            EXPECT_GE(p.y, -1e-9);
            EXPECT_LE(p.y, 1 + 1e-9);
        }
        EXPECT_NEAR(area, 1.0, 1e-9) << "the boundary polygon still encloses the unit square";
        EXPECT_EQ(compute_info(r.mesh).boundary_loops, 1u);
    }
}

TEST(Simplify, BoundaryWeightDefaultsToTheMetricsOwn) {
    // A spherical cap (the icosphere's faces above z = 0.3): one circular boundary loop.
    const TriangleMesh sphere = shapes::icosphere(4);
    TriangleMesh cap;
    cap.positions = sphere.positions;
    for (const Triangle& t : sphere.triangles)
        if (sphere.positions[t[0]].z + sphere.positions[t[1]].z + sphere.positions[t[2]].z > 0.9) cap.triangles.push_back(t);
    ASSERT_GT(compute_info(cap).boundary_edges, 20u);
    for (Metric m : {Metric::QEM, Metric::PN}) {
        SCOPED_TRACE(m == Metric::QEM ? "qem" : "pn");
        test::TestOptions o = options(m, 120);
        EXPECT_EQ(resolve_config(o, nullptr).boundary_weight_for(m), m == Metric::PN ? 30.0 : 10.0);
        const TriangleMesh by_default = simplify(cap, o).mesh;
        o.x().boundary_weight = m == Metric::PN ? 30.0 : 10.0;
        const TriangleMesh stated = simplify(cap, o).mesh;
        EXPECT_EQ(by_default.positions, stated.positions);
        EXPECT_EQ(by_default.triangles, stated.triangles);
        o.x().boundary_weight = 0.0;  // the weight matters on this shape: without the planes, another mesh
        EXPECT_NE(simplify(cap, o).mesh.positions, by_default.positions);
        o.x().boundary_weight = -1.0;
        EXPECT_THROW(simplify(cap, o), Error);
    }
}

TEST(Simplify, FeatureWeightsOnASphereAndATorus) {
    const double r = 2.5;
    const TriangleMesh s = shapes::icosphere(4, r);
    const std::vector<double> H = mean_curvature(s, angle_weighted_normals(s));
    for (double h : H) EXPECT_NEAR(h, 1.0 / r, 0.02 / r);
    const TriangleMesh t = shapes::torus(40, 24);
    const FeatureField f = compute_features(t, angle_weighted_normals(t));
    std::size_t unit = 0;
    for (std::size_t i = 0; i < f.weight.size(); ++i) {
        if (f.metric[i] > f.alpha) EXPECT_DOUBLE_EQ(f.weight[i], 7.0 * f.metric[i] / f.alpha);
        else {
            EXPECT_EQ(f.weight[i], 1.0);
            ++unit;
        }
    }
    const double share = double(unit) / double(f.weight.size());
    EXPECT_GE(share, 0.70);
    EXPECT_LE(share, 0.70 + 24.0 / f.weight.size() + 1e-9) << "ties on the torus rings may add one ring";
}

TEST(Simplify, RefusesImpossibleTargetsAndBadOptions) {
    const TriangleMesh s = shapes::icosphere(2);
    test::TestOptions o = options(Metric::PN, 0);
    EXPECT_THROW(simplify(s, o), Error);
    o.target_faces = s.num_faces() + 1;
    EXPECT_THROW(simplify(s, o), Error);
    o.target_faces = 100;
    o.x().lambda = {0.5, 0.5, 0.5};
    EXPECT_THROW(simplify(s, o), Error);
    o.x().lambda = {0.5, 0.25, 0.25};
    o.target_ratio = 1.5;
    o.target_faces = 0;
    EXPECT_THROW(simplify(s, o), Error);
}

// Progress: the collapses' fraction, then 1 from every later stage, so that a cancel stops any of
// them; watching changes nothing.
TEST(Simplify, ProgressReachesOneAndACancelStopsEveryLaterStage) {
    const TriangleMesh t = shapes::torus(32, 16);
    SimplifyOptions o;
    o.target_faces = 200;
    const SimplifyResult plain = simplify(t, o);
    std::vector<double> seen;
    o.progress = [&](double f) { seen.push_back(f); return true; };
    const SimplifyResult watched = simplify(t, o);
    EXPECT_EQ(watched.mesh.positions, plain.mesh.positions);
    EXPECT_EQ(watched.report.measured_rms, plain.report.measured_rms);
    ASSERT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_GE(std::count_if(seen.begin(), seen.end(), [](double f) { return f < 1; }), 50);  // about every 1 %
    const auto ones = std::size_t(std::count(seen.begin(), seen.end(), 1.0));
    ASSERT_GE(ones, 5u) << "placement, fit, flat patches, measurement";
    // Cancelled at the k-th call after the collapses: the first, one in the middle and the last
    // stage's each stop the run. The fit also reports every 50 ms while a factorization runs, so
    // the number of calls depends on the machine's speed: a run that ends with fewer than k calls
    // is run again with k set to its own count, which makes its last call the one that cancels.
    for (std::size_t k : {std::size_t(1), ones / 2, ones}) {
        bool cancelled = false;
        for (int attempt = 0; attempt < 5 && !cancelled; ++attempt) {
            std::size_t calls = 0;
            o.progress = [&](double f) { return f < 1 || ++calls < k; };
            try {
                simplify(t, o);
                ASSERT_LT(calls, k) << "a run that saw its k-th call finished";
                k = calls;
            } catch (const Error& e) {
                EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
                cancelled = true;
            }
        }
        EXPECT_TRUE(cancelled) << "not cancelled at call " << k;
    }
    // Cancelled at each of the set-up's points (repair, the engine's mesh, costs and queue, all
    // at 0): every one stops the run, and the next run gives the same mesh.
    const auto zeros = std::size_t(std::count(seen.begin(), seen.end(), 0.0));
    ASSERT_GE(zeros, 10u);
    for (std::size_t k = 1; k <= zeros; ++k) {
        std::size_t calls = 0;
        o.progress = [&](double f) { return f > 0 || ++calls < k; };
        try {
            simplify(t, o);
            ADD_FAILURE() << "not cancelled at set-up point " << k;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
        }
    }
    o.progress = nullptr;
    EXPECT_EQ(simplify(t, o).mesh.positions, plain.mesh.positions);
}

TEST(Simplify, StopsWhenNothingLegalIsLeft) {
    const TriangleMesh tet = [] {
        TriangleMesh m;
        m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
        return m;
    }();
    for (Metric m : {Metric::QEM, Metric::PN}) {
        const SimplifyResult r = simplify(tet, options(m, 2));
        EXPECT_EQ(r.report.stop, StopReason::NoLegalCollapse);
        EXPECT_EQ(r.mesh.num_faces(), 4u);
    }
}

// Quadrics, curvature, feature weights, initial costs and the fit run on all threads: the
// result must be the one-thread result bit for bit (chunked parallel work, serial sums).
TEST(Simplify, FeaturesAndFitBitIdenticalOnOneAndTwoThreads) {
    TriangleMesh base = shapes::torus(90, 40, 1.0, 0.4);  // 7200 faces: several parallel blocks
    std::mt19937 g(3);
    std::uniform_real_distribution<double> bump(-0.005, 0.005);
    for (Vec3& p : base.positions) p += Vec3{bump(g), bump(g), bump(g)};
    const auto normals = angle_weighted_normals(base);
    EXPECT_EQ(mean_curvature(base, normals, 1), mean_curvature(base, normals, 2));
    test::TestOptions o = options(Metric::PN, 500);
    o.x().features = true;
    const SimplifyResult one = simplify(base, o);
    o.threads = 2;
    const SimplifyResult two = simplify(base, o);
    EXPECT_EQ(one.report.base_normals, "fit");
    EXPECT_EQ(one.mesh.triangles, two.mesh.triangles);
    EXPECT_EQ(one.mesh.positions, two.mesh.positions);
    EXPECT_EQ(one.mesh.normals, two.mesh.normals);
}

TEST(Simplify, DeterministicAndScaleInvariant) {
    // A torus with random bumps: no exact cost ties, whose order rounding could change.
    TriangleMesh base = shapes::torus(30, 20, 1.0, 0.4);
    std::mt19937 g(9);
    std::uniform_real_distribution<double> bump(-0.01, 0.01);
    for (Vec3& p : base.positions) p += Vec3{bump(g), bump(g), bump(g)};
    for (Metric m : {Metric::QEM, Metric::PN}) {
        const SimplifyResult a = simplify(base, options(m, 200));
        const SimplifyResult b = simplify(base, options(m, 200));
        EXPECT_EQ(a.mesh.positions, b.mesh.positions);
        EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
        EXPECT_EQ(a.mesh.normals, b.mesh.normals);
        for (int threads : {1, 2, 0}) {  // bit-identical whatever the thread count
            test::TestOptions t = options(m, 200);
            t.threads = threads;
            const SimplifyResult r = simplify(base, t);
            EXPECT_EQ(r.mesh.triangles, a.mesh.triangles) << threads << " threads";
            EXPECT_EQ(r.mesh.positions, a.mesh.positions) << threads << " threads";
            EXPECT_EQ(r.mesh.normals, a.mesh.normals) << threads << " threads";
        }
        for (double scale : {1e-3, 1e3}) {
            TriangleMesh scaled = base;
            for (Vec3& p : scaled.positions) p *= scale;
            EXPECT_EQ(simplify(scaled, options(m, 200)).mesh.triangles, a.mesh.triangles) << "scale " << scale;
        }
    }
}

TEST(Simplify, AMemoryBudgetChoosesTheLeanerWaysForTheSameOutputOrRefusesBeforeWork) {
    const TriangleMesh torus = shapes::torus(200, 100);  // 40,000 faces: smooth, the candidates' gate stays shut
    for (Metric m : {Metric::PN, Metric::QEM}) {
        SimplifyOptions o;
        o.metric = m;
        o.target_faces = 1000;
        const SimplifyResult free_run = simplify(torus, o);
        EXPECT_EQ(free_run.report.memory_budget_mib, 0);
        const Config c = resolve_config(o, nullptr);
        const RunShape shape = run_shape(torus, c);
        EXPECT_FALSE(shape.whole);
        EXPECT_EQ(shape.candidates, m == Metric::PN);  // the adaptive default's
        RunShape without = shape;
        without.candidates = false;
        const double fast = memory_need_mib(torus.num_faces(), c, SurfaceIndex::Tree::Fast, shape),
                     small = memory_need_mib(torus.num_faces(), c, SurfaceIndex::Tree::Small, shape),
                     lean = memory_need_mib(torus.num_faces(), c, SurfaceIndex::Tree::Small, without);
        // Below 100k faces the trees' peaks were measured equal for flat QEM (82.8 MiB: the
        // process, not the index), and the PN default's 0.1 MiB apart.
        ASSERT_LE(small, fast);
        ASSERT_EQ(small < fast, m == Metric::PN);
        ASSERT_EQ(lean < small, m == Metric::PN);
        struct Case {
            double budget;
            bool small_tree, without_candidates;
        };
        std::vector<Case> cases = {{fast, false, false}};
        if (small < fast) cases.push_back({(fast + small) / 2, true, false});
        if (m == Metric::PN) cases.push_back({(small + lean) / 2, true, true});
        for (const Case& k : cases) {
            o.max_memory_mib = k.budget;
            const SimplifyResult r = simplify(torus, o);
            EXPECT_EQ(r.report.small_tree, k.small_tree) << k.budget;
            EXPECT_EQ(r.report.memory_without_candidates, k.without_candidates) << k.budget;
            EXPECT_LE(r.report.memory_estimate_mib, k.budget);
            EXPECT_EQ(r.report.memory_budget_mib, k.budget);
            // The trees answer alike, and here the candidates would not have run: the same output.
            EXPECT_EQ(r.mesh.triangles, free_run.mesh.triangles);
            EXPECT_EQ(r.mesh.positions, free_run.mesh.positions);
            EXPECT_EQ(r.mesh.normals, free_run.mesh.normals);
            EXPECT_EQ(r.report.measured_rms, free_run.report.measured_rms);
        }
        o.max_memory_mib = std::min(small, lean) - 1;
        int calls = 0;
        o.progress = [&](double) { return ++calls, true; };
        const std::string refused = pnsimp::test::error_of([&] { simplify(torus, o); }, ErrorKind::InvalidArgument);
        EXPECT_NE(refused.find("above the memory budget of"), std::string::npos) << refused;
        EXPECT_EQ(calls, 0) << "refused before any work";
    }
}

// Without a budget the machine's memory is one: where the fastest way fits it nothing is
// reported; below it the leaner ways, said in the report; below the leanest a refusal that names
// the machine. (plan_within_budget is given the machine's size, so that any size is tested.)
TEST(Simplify, WithoutABudgetTheMachinesMemoryIsOne) {
    const TriangleMesh torus = shapes::torus(200, 100);
    SimplifyOptions o;
    o.target_faces = 1000;
    const Config c = resolve_config(o, nullptr);
    const RunShape shape = run_shape(torus, c);
    RunShape without = shape;
    without.candidates = false;
    const double fast = memory_need_mib(torus.num_faces(), c, SurfaceIndex::Tree::Fast, shape),
                 small = memory_need_mib(torus.num_faces(), c, SurfaceIndex::Tree::Small, shape),
                 lean = memory_need_mib(torus.num_faces(), c, SurfaceIndex::Tree::Small, without);
    ASSERT_TRUE(lean < small && small < fast);
    EXPECT_GT(machine_memory_mib(), fast) << "this machine runs it the fastest way";
    {
        SimplifyReport r;
        const MemoryPlan p = plan_within_budget(torus, c, r, fast);
        EXPECT_TRUE(p.tree == SurfaceIndex::Tree::Fast && p.candidates);
        EXPECT_EQ(r.memory_budget_mib, 0);
        EXPECT_EQ(r.memory_estimate_mib, 0);
    }
    {
        SimplifyReport r;
        const MemoryPlan p = plan_within_budget(torus, c, r, (small + lean) / 2);
        EXPECT_TRUE(p.tree == SurfaceIndex::Tree::Small && !p.candidates);
        EXPECT_EQ(r.memory_budget_mib, (small + lean) / 2);
        EXPECT_TRUE(r.small_tree && r.memory_without_candidates);
        EXPECT_EQ(r.memory_estimate_mib, lean);
    }
    SimplifyReport r;
    const std::string refused = pnsimp::test::error_of([&] { plan_within_budget(torus, c, r, lean - 1); }, ErrorKind::InvalidArgument);
    EXPECT_NE(refused.find("above this machine's memory of"), std::string::npos) << refused;
    o.max_memory_mib = fast;  // a budget given is the budget, whatever the machine
    SimplifyReport given;
    plan_within_budget(torus, resolve_config(o, nullptr), given, lean - 1);
    EXPECT_EQ(given.memory_budget_mib, fast);
}

TEST(Simplify, ABudgetWithoutTheCandidatesStillDrawsAFacetedPartAsFlatQemDoes) {
    const TriangleMesh cube = shapes::cube_grid(10, 2.0);  // flat QEM is exact at 12 faces
    SimplifyOptions o;
    o.target_faces = 12;
    const SimplifyResult free_run = simplify(cube, o);
    EXPECT_TRUE(free_run.report.candidates_tried);
    const Config c = resolve_config(o, nullptr);
    RunShape without = run_shape(cube, c);
    without.candidates = false;
    o.max_memory_mib = memory_need_mib(cube.num_faces(), c, SurfaceIndex::Tree::Small, without) + 0.01;
    const SimplifyResult r = simplify(cube, o);
    EXPECT_TRUE(r.report.memory_without_candidates);
    EXPECT_FALSE(r.report.candidates_tried);
    EXPECT_EQ(r.report.trial_kept, "flat");  // flat QEM's own output, drawn flat
    const double diag = bounding_box(cube.positions).diagonal();
    EXPECT_LE(r.report.measured_max, 1e-9 * diag);
    EXPECT_LE(free_run.report.measured_max, 1e-9 * diag);
}

TEST(Simplify, AMemoryBudgetCountsTheEnginesThatRunWhole) {
    SimplifyOptions o;
    o.target_faces = 1000;
    TriangleMesh torus = shapes::torus(200, 100);
    const Config c = resolve_config(o, nullptr);
    const double tiled = memory_need_mib(torus.num_faces(), c, SurfaceIndex::Tree::Fast, run_shape(torus, c));
    torus.uvs.assign(torus.num_vertices(), Vec2{0.5, 0.5});  // attributes: seams and their costs, no tiles
    EXPECT_TRUE(run_shape(torus, c).whole);
    EXPECT_GT(memory_need_mib(torus.num_faces(), c, SurfaceIndex::Tree::Fast, run_shape(torus, c)), tiled);
    o.quality = Quality::Best;  // creases: whole; its candidates are a request, never left out
    const Config best = resolve_config(o, nullptr);
    const RunShape shape = run_shape(shapes::torus(200, 100), best);
    EXPECT_TRUE(shape.whole && shape.candidates);
    o.max_memory_mib = memory_need_mib(torus.num_faces(), best, SurfaceIndex::Tree::Small, shape) - 1;
    EXPECT_THROW(simplify(shapes::torus(200, 100), o), Error);
}

// Faces whose corners lie on one line pass the repair (their indices differ) but leave no surface:
// a clear refusal naming the file, for every metric and with or without the measurement.
TEST(Simplify, AnInputOfZeroAreaFacesIsRefusedWithItsName) {
    TriangleMesh line;
    line.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
    line.triangles = {{0, 1, 2}, {1, 3, 2}};
    for (Metric m : {Metric::PN, Metric::QEM})
        for (bool measure : {true, false}) {
            SimplifyOptions o;
            o.metric = m;
            o.measure = measure;
            o.target_faces = 1;
            const std::string refused = pnsimp::test::error_of([&] { simplify(line, o); }, ErrorKind::InvalidMesh);
            EXPECT_NE(refused.find("every face has zero area"), std::string::npos) << refused;
        }
    pnsimp::test::TempDir tmp;
    write_mesh(tmp.file("line.obj"), line);
    const auto r = pnsimp::test::run_cli("simplify '" + tmp.file("line.obj") + "' -o '" + tmp.file("o.ply") + "' --faces 1");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("line.obj: simplify input: every face has zero area"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp.file("o.ply")));
}

TEST(Simplify, CliWritesByteIdenticalFilesAndReports) {
    pnsimp::test::TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::torus(30, 20));
    for (const char* m : {"pn", "qem"}) {
        const std::string base = std::string("simplify '") + tmp.file("in.ply") + "' --faces 300 --metric " + m + " -o ";
        const auto r1 = pnsimp::test::run_cli(base + "'" + tmp.file("a.ply") + "' --json");
        const auto r2 = pnsimp::test::run_cli(base + "'" + tmp.file("b.ply") + "' --tessellate 3 --tessellated-output '" +
                                              tmp.file("t.obj") + "'");
        ASSERT_EQ(r1.exit_code, 0) << r1.err;
        ASSERT_EQ(r2.exit_code, 0) << r2.err;
        EXPECT_TRUE(pnsimp::test::read_text(tmp.file("a.ply")) == pnsimp::test::read_text(tmp.file("b.ply")));
        EXPECT_NE(r1.out.find("\"output_faces\": 300"), std::string::npos) << r1.out;
        EXPECT_NE(r2.err.find("target reached"), std::string::npos) << r2.err;
        EXPECT_EQ(read_mesh(tmp.file("t.obj")).mesh.num_faces(), 300u * 9u);
        EXPECT_TRUE(read_mesh(tmp.file("a.ply")).report.file_normals);
    }
    EXPECT_EQ(pnsimp::test::run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("c.ply") + "' --faces 99999999").exit_code, 2);
    EXPECT_FALSE(std::filesystem::exists(tmp.file("c.ply")));
}

// ---- real meshes -------------------------------------------------------------------------

namespace {

std::vector<std::string> closed_quality_meshes() {
    const auto manifest = nlohmann::json::parse(pnsimp::test::read_text(pnsimp::test::shared_data() + "/manifest.json"));
    std::vector<std::string> out;
    for (const auto& row : manifest)
        if (row["split"] == "quality" && row["bnd_edges"] == 0 && row["nm_edges"] == 0 && row["nm_verts"] == 0 &&
            row["orient_bad"] == 0 &&  // an inconsistently oriented input has no "outside" to compare with
            row["F"].get<std::size_t>() > 2000 && row["F"].get<std::size_t>() <= pnsimp::test::kSanitizerMaxFaces)
            out.push_back(pnsimp::test::shared_data() + "/" + row["path"].get<std::string>());
    return out;
}

}  // namespace

TEST(SimplifyRealMeshes, ClosedQualityMeshesReachTheTargetClosedManifoldAndUnflipped) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const auto paths = closed_quality_meshes();
    ASSERT_GE(paths.size(), 10u);  // 15 in release, 12 under sanitizers
    for (const std::string& path : paths) {
        const TriangleMesh in = read_mesh(path).mesh;
        const SurfaceIndex index(in);
        const std::vector<Vec3> in_normals = angle_weighted_normals(in);
        for (Metric m : {Metric::QEM, Metric::PN}) {
            SCOPED_TRACE(path + (m == Metric::QEM ? " qem" : " pn"));
            test::TestOptions o = options(m, 1000);
            o.threads = 0;
            const SimplifyResult r = simplify(in, o);
            EXPECT_GE(r.mesh.num_faces(), 999u);
            EXPECT_LE(r.mesh.num_faces(), 1000u);
            const MeshInfo i = compute_info(r.mesh);
            EXPECT_TRUE(i.closed_up_to_creases());
            EXPECT_TRUE(i.manifold());
            EXPECT_EQ(i.misoriented_edges, 0u);
            // A face points against the input where the input's smoothed normal at the closest
            // point of its centroid, and at those of its three vertices, all face the other way.
            std::size_t against = 0;
            for (const Triangle& t : r.mesh.triangles) {
                const Vec3 a = r.mesh.positions[t[0]], b = r.mesh.positions[t[1]], c = r.mesh.positions[t[2]];
                const Vec3 fn = cross(b - a, c - a);
                int agree = 0;
                for (const Vec3& q : {(a + b + c) / 3.0, a, b, c}) {
                    const Triangle& src = in.triangles[index.closest(q).face];
                    const Vec3 smooth = in_normals[src[0]] + in_normals[src[1]] + in_normals[src[2]];
                    const Vec3 own = cross(in.positions[src[1]] - in.positions[src[0]], in.positions[src[2]] - in.positions[src[0]]);
                    // Where the input itself is folded (max_planck has 31 such faces), the input
                    // has no outside to compare with: such a sample does not count against.
                    agree += dot(own, smooth) <= 0 || dot(fn, smooth) > 0;
                }
                if (agree == 0) ++against;
            }
            // man_cgal's hands hold hundreds of input vertices with normals in every direction
            // within 2 % of the diagonal; at 1000 faces a coarse face there cuts through fingers
            // and "the surface's normal" is not defined: 8 (QEM) and 13 (PN) such faces measured.
            const bool fine_detail = path.find("man_cgal") != std::string::npos;
            EXPECT_LE(against, fine_detail ? 20u : 0u) << "faces pointing against the original surface";
        }
    }
}

// Thin-walled CAD parts (featuretype: an open STL part with pockets; boeing: a low-poly
// aircraft): flat QEM reaches 1000 faces with a mean distance CGAL's Garland–Heckbert does not
// beat (0.021 % and 0.012 % of the diagonal at 929 and 1000 faces). Measured 0.009 % and 0.0025 %;
// with a 75° face-to-region cone the engine stopped at 1496 and 1236 faces, 0.43 % and 0.066 %.
TEST(SimplifyRealMeshes, QemReachesTheTargetOnThinWalledCadParts) {
    PNSIMP_REQUIRE_SHARED_DATA();
    for (const char* name : {"cad/featuretype_trimesh.stl", "dirty/boeing_cgal.off"}) {
        SCOPED_TRACE(name);
        const TriangleMesh in = read_mesh(pnsimp::test::shared_data() + "/" + name).mesh;
        test::TestOptions o = options(Metric::QEM, 1000);
        o.threads = 0;
        const SimplifyResult r = simplify(in, o);
        EXPECT_EQ(r.report.stop, StopReason::Target);
        EXPECT_GE(r.mesh.num_faces(), 999u);
        EXPECT_LE(r.mesh.num_faces(), 1000u);
        MeasureOptions mo;
        mo.samples = 200000;
        const double diag = bounding_box(in.positions).diagonal();
        EXPECT_LT(measure_distance(in, r.mesh, mo).mean, 2e-4 * diag);
    }
}

// Flat patches before the fit cost two more fits; they are tried only where the flattened base,
// before any fit, is within 2x of the fit-first result. kitten at 1000 faces (a smooth scan: 2.5x)
// skips them and keeps the fit-first base; fandisk at 5000 (CAD facets: 1.3x) tries them and
// keeps them (RMS 0.000185 against 0.000217 fit first, measured).
TEST(SimplifyRealMeshes, FlatPatchesBeforeTheFitAreTriedWhereTheyCanWin) {
    PNSIMP_REQUIRE_SHARED_DATA();
    test::TestOptions o;
    o.crease_angle_deg = 40;
    o.threads = 0;
    o.target_faces = 1000;
    o.x().adaptive = false;  // the stage alone, without the default's candidates
    const SimplifyResult smooth = simplify(read_mesh(pnsimp::test::shared_data() + "/scan/kitten_ddg.obj").mesh, o);
    EXPECT_EQ(smooth.report.output_faces, 1000u);
    EXPECT_GT(smooth.report.flat_rms_fit_first, 0.0);
    EXPECT_EQ(smooth.report.flat_rms_flat_first, 0.0);
    EXPECT_FALSE(smooth.report.flat_first);
    o.target_faces = 5000;
    const SimplifyResult cad = simplify(read_mesh(pnsimp::test::shared_data() + "/cad/fandisk_c3d.obj").mesh, o);
    EXPECT_TRUE(cad.report.flat_first);
    EXPECT_GT(cad.report.flat_rms_flat_first, 0.0);
    EXPECT_LT(cad.report.flat_rms_flat_first, cad.report.flat_rms_fit_first);
}

namespace {

// The options of the QEM trial tests: flat QEM (`trial` false) or the PN metric with creases at
// 40° and the QEM trial, at `faces`, the output measured.
test::TestOptions trial_test_options(std::size_t faces, bool trial) {
    test::TestOptions o = options(trial ? Metric::PN : Metric::QEM, faces);
    o.threads = 0;
    o.measure = true;
    if (trial) {
        o.crease_angle_deg = 40;
        o.x().qem_trial = true;
    }
    return o;
}

}  // namespace

// The QEM trial with creases also tries flat QEM's own base (no creases, its vertices where its
// quadrics put them) with flat patches first. On a CAD part that base, nearly all flat, is the
// closest of the three (fandisk 2000: PN4 mean 0.95× flat QEM's, where the two crease bases
// measured 1.15×), and the output must be closer to the input than flat QEM's own output, by the
// same measurement, with a watertight surface. On a smooth scan the order does not run (its
// flattened base is far from the others' RMS).
TEST(SimplifyRealMeshes, QemTrialTakesFlatQemsOwnBaseOnACadPart) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const TriangleMesh fandisk = read_mesh(pnsimp::test::shared_data() + "/cad/fandisk_c3d.obj").mesh;
    const SimplifyResult flat = simplify(fandisk, trial_test_options(2000, false));
    const SimplifyResult r = simplify(fandisk, trial_test_options(2000, true));
    EXPECT_EQ(r.report.output_faces, 2000u);
    EXPECT_EQ(r.report.trial_kept, "qem-flat");
    EXPECT_GT(test::candidate(r.report, "qem-flat").rms, 0.0);
    EXPECT_LT(test::candidate(r.report, "qem-flat").rms, std::min(test::candidate(r.report, "pn").rms, test::candidate(r.report, "qem").rms));
    EXPECT_EQ(r.report.flat_rms_after, test::candidate(r.report, "qem-flat").rms);
    EXPECT_TRUE(r.report.flat_first);
    EXPECT_GT(r.report.flat_faces, 1000u);
    ASSERT_TRUE(r.report.measured && flat.report.measured);
    EXPECT_LT(r.report.measured_mean, flat.report.measured_mean);
    EXPECT_EQ(pnsimp::test::welded_boundary_edges(tessellate(r.mesh, 4, 0, 0)), 0u);

    const SimplifyResult smooth =
        simplify(read_mesh(pnsimp::test::shared_data() + "/scan/kitten_ddg.obj").mesh, trial_test_options(1000, true));
    EXPECT_NE(smooth.report.trial_kept, "qem-flat");
    EXPECT_EQ(test::candidate(smooth.report, "qem-flat").rms, 0.0);
}

// A near tie in the QEM trial goes to the lower maximum: on man at 3000 faces flat QEM's base
// measures 0.5 % lower RMS than the PN metric's but a Hausdorff distance above flat QEM's own;
// the PN metric's base is kept, its check's maximum the lower, and the output's measured
// Hausdorff distance is below flat QEM's (0.61× measured here) while its mean still is (0.52×).
TEST(SimplifyRealMeshes, QemTrialNearTieGoesToTheLowerMaximum) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const TriangleMesh man = read_mesh(pnsimp::test::shared_data() + "/scan/man_cgal.off").mesh;
    const SimplifyResult flat = simplify(man, trial_test_options(3000, false));
    const SimplifyResult r = simplify(man, trial_test_options(3000, true));
    EXPECT_TRUE(r.report.trial_tie);
    EXPECT_LT(test::candidate(r.report, "qem").rms, test::candidate(r.report, "pn").rms);
    EXPECT_LE(test::candidate(r.report, "pn").rms, 1.05 * test::candidate(r.report, "qem").rms);
    EXPECT_EQ(r.report.trial_kept, "pn");
    EXPECT_LT(test::candidate(r.report, "pn").max, test::candidate(r.report, "qem").max);
    ASSERT_TRUE(r.report.measured && flat.report.measured);
    EXPECT_LT(r.report.measured_max, flat.report.measured_max);
    EXPECT_LT(r.report.measured_mean, flat.report.measured_mean);
}

TEST(SimplifyRealMeshes, OpenMeshesKeepTheirBoundaryLoops) {
    PNSIMP_REQUIRE_SHARED_DATA();
    for (const char* name : {"open/bunny_stanford_zipper.obj", "open/face_igl.obj", "open/beetle_alt_c3d.obj"}) {
        const TriangleMesh in = read_mesh(pnsimp::test::shared_data() + "/" + name).mesh;
        const MeshInfo before = compute_info(in);
        for (Metric m : {Metric::QEM, Metric::PN}) {
            SCOPED_TRACE(std::string(name) + (m == Metric::QEM ? " qem" : " pn"));
            test::TestOptions o = options(m, 2000);
            o.threads = 0;
            const SimplifyResult r = simplify(in, o);
            const MeshInfo after = compute_info(r.mesh);
            EXPECT_EQ(after.boundary_loops, before.boundary_loops);
            EXPECT_TRUE(after.manifold());
            EXPECT_LE(r.mesh.num_faces(), 2000u);
        }
    }
}

TEST(Simplify, CliMeasureFeaturesAndPerVertexOutputs) {
    pnsimp::test::TempDir tmp;
    write_mesh(tmp.file("a.ply"), shapes::torus(24, 16));
    TriangleMesh b = shapes::torus(24, 16);
    for (Vec3& p : b.positions) p *= 1.01;
    write_mesh(tmp.file("b.ply"), b);
    const auto m = pnsimp::test::run_cli("measure '" + tmp.file("a.ply") + "' '" + tmp.file("b.ply") +
                                         "' --samples 20000 --json --feature-region --per-vertex '" + tmp.file("d.ply") + "'");
    ASSERT_EQ(m.exit_code, 0) << m.err;
    const auto j = nlohmann::json::parse(m.out);
    EXPECT_GT(j["symmetric"]["mean"].get<double>(), 0.0);
    EXPECT_TRUE(j.contains("feature_region"));
    const ReadResult d = read_mesh(tmp.file("d.ply"));
    EXPECT_EQ(d.mesh.num_vertices(), b.num_vertices());
    const auto f = pnsimp::test::run_cli("features '" + tmp.file("a.ply") + "' -o '" + tmp.file("f.ply") + "'");
    ASSERT_EQ(f.exit_code, 0) << f.err;
    const std::string header = pnsimp::test::read_text(tmp.file("f.ply")).substr(0, 600);
    EXPECT_NE(header.find("property float F"), std::string::npos);
    EXPECT_NE(header.find("property float w"), std::string::npos);
    EXPECT_NE(header.find("property uchar red"), std::string::npos);
    EXPECT_EQ(pnsimp::test::run_cli("features '" + tmp.file("a.ply") + "' -o '" + tmp.file("f.obj") + "'").exit_code, 2);
}

// The λ mix in the library: Auto is the normalized mix without feature weights and the paper's
// raw one with them, bit for bit the same output as asking for that mix; a λ of zeros is the
// mix's own.
TEST(Simplify, AutoLambdaMixFollowsFeatureWeights) {
    test::TestOptions o;
    o.target_faces = 1;
    const auto resolved = [&] { return resolve_config(o, &o.x()); };
    EXPECT_TRUE(resolved().lambda_normalized);
    EXPECT_EQ(resolved().lambda, (std::array<double, 3>{0.6, 0.39, 0.01}));
    o.x().features = true;
    EXPECT_FALSE(resolved().lambda_normalized);
    EXPECT_EQ(resolved().lambda, (std::array<double, 3>{0.5, 0.25, 0.25}));
    o.x().lambda = {0.4, 0.4, 0.2};
    EXPECT_EQ(resolved().lambda, o.x().lambda);  // a λ of one's own is kept
    o.x().lambda_mix = LambdaMix::Normalized;
    EXPECT_TRUE(resolved().lambda_normalized);

    const TriangleMesh m = shapes::torus(40, 24);
    auto run = [&](bool features, LambdaMix mix) {
        test::TestOptions s = options(Metric::PN, 300);
        s.x().base_normals = BaseNormals::Carried;  // the engine's output alone
        s.x().features = features;
        s.x().lambda_mix = mix;
        return simplify(m, s).mesh;
    };
    const TriangleMesh auto_features = run(true, LambdaMix::Auto);
    EXPECT_EQ(auto_features.positions, run(true, LambdaMix::Raw).positions);
    EXPECT_NE(auto_features.positions, run(true, LambdaMix::Normalized).positions);
    const TriangleMesh auto_plain = run(false, LambdaMix::Auto);
    EXPECT_EQ(auto_plain.positions, run(false, LambdaMix::Normalized).positions);
    EXPECT_NE(auto_plain.positions, run(false, LambdaMix::Raw).positions);
}

// The λ mix on the command line: normalized (0.6, 0.39, 0.01) by default, the paper's raw
// (0.5, 0.25, 0.25) with --lambda-mix raw, --features or --preset paper (which refuses a --lambda of
// its own).
TEST(Simplify, CliLambdaMixDefaultsAndPreset) {
    pnsimp::test::TempDir tmp;
    write_mesh(tmp.file("a.ply"), shapes::torus(24, 16));
    const std::string base = "simplify '" + tmp.file("a.ply") + "' -o '" + tmp.file("b.ply") + "' --faces 200 --no-measure --json";
    struct Case {
        std::string args;
        bool normalized;
        std::vector<double> lambda;
    };
    for (const Case& c : {Case{"", true, {0.6, 0.39, 0.01}}, Case{" --lambda-mix raw", false, {0.5, 0.25, 0.25}},
                          Case{" --lambda-mix raw --lambda 0.4,0.4,0.2", false, {0.4, 0.4, 0.2}},
                          Case{" --lambda 0.4,0.4,0.2", true, {0.4, 0.4, 0.2}}, Case{" --preset paper", false, {0.5, 0.25, 0.25}},
                          Case{" --features", false, {0.5, 0.25, 0.25}},
                          Case{" --features --lambda-mix normalized", true, {0.6, 0.39, 0.01}}}) {
        SCOPED_TRACE(c.args);
        const auto r = pnsimp::test::run_cli(base + c.args);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["lambda_normalized"].get<bool>(), c.normalized);
        EXPECT_EQ(j["lambda"].get<std::vector<double>>(), c.lambda);
    }
    const auto bad = pnsimp::test::run_cli(base + " --preset paper --lambda 0.4,0.4,0.2");
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("drop --lambda"), std::string::npos) << bad.err;
    EXPECT_EQ(pnsimp::test::run_cli(base + " --lambda-mix sometimes").exit_code, 2);
    const auto threads = pnsimp::test::run_cli(base + " --threads -1");  // not "all cores" in disguise
    EXPECT_EQ(threads.exit_code, 2);
    EXPECT_NE(threads.err.find("--threads"), std::string::npos) << threads.err;
}

TEST(Simplify, SurfaceNormalsFollowTheSphereAndBeatCarriedOnes) {
    const TriangleMesh sphere = shapes::icosphere(5, 1.0);  // 20,480 faces
    double carried_err = 0, surface_err = 0;
    for (BaseNormals mode : {BaseNormals::Carried, BaseNormals::Surface}) {
        test::TestOptions o = options(Metric::PN, 200);
        o.x().base_normals = mode;
        const SimplifyResult r = simplify(sphere, o);
        ASSERT_EQ(r.mesh.num_faces(), 200u);
        if (mode == BaseNormals::Surface) {
            for (std::size_t i = 0; i < r.mesh.num_vertices(); ++i) {
                const double c = dot(r.mesh.normals[i], normalized(r.mesh.positions[i]));
                EXPECT_GT(c, std::cos(1.0 * 3.14159265358979 / 180)) << "vertex " << i;
            }
        }
        // Max radial error of the PN tessellation (its vertices, N = 8).
        double worst = 0;
        for (const Vec3& p : tessellate(r.mesh, 8).positions) worst = std::max(worst, std::abs(norm(p) - 1.0));
        (mode == BaseNormals::Carried ? carried_err : surface_err) = worst;
    }
    EXPECT_LT(surface_err, carried_err);
}

// Welds bit-identical positions (the copies of split crease vertices) and reports on the result.
MeshInfo welded_info(TriangleMesh m) {
    RepairOptions ro;
    ro.orient = false;
    repair(m, ro);
    return compute_info(m);
}

TEST(Simplify, CreasesSurviveSimplificationAndTessellation) {
    const TriangleMesh cube = shapes::cube_grid(8, 2.0);  // 768 faces
    test::TestOptions o = options(Metric::PN, 60);
    o.crease_angle_deg = 40;
    const SimplifyResult r = simplify(cube, o);
    EXPECT_EQ(r.report.crease_edges, 12u * 8u);
    EXPECT_LE(r.mesh.num_faces(), 60u);
    auto off_cube = [](const TriangleMesh& m) {
        double worst = 0;
        for (const Vec3& p : m.positions) worst = std::max(worst, std::abs(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) - 1.0));
        return worst;
    };
    const double diag = 2.0 * std::sqrt(3.0);
    EXPECT_LT(off_cube(r.mesh), 1e-9 * diag) << "every base vertex still on the cube";
    // The creases are stored as split vertices: a copy per side, at the same position.
    std::map<std::array<double, 3>, std::vector<std::size_t>> at;
    for (std::size_t v = 0; v < r.mesh.num_vertices(); ++v) at[{r.mesh.positions[v].x, r.mesh.positions[v].y, r.mesh.positions[v].z}].push_back(v);
    int corners = 0;
    std::size_t copies = 0;
    for (const auto& [p, vs] : at) {
        const int on_faces = (std::abs(p[0]) == 1.0) + (std::abs(p[1]) == 1.0) + (std::abs(p[2]) == 1.0);
        corners += on_faces == 3;
        copies += vs.size() - 1;
        EXPECT_EQ(vs.size(), std::size_t(on_faces)) << "a vertex on k cube faces has k copies (one per side)";
        if (vs.size() < 2) continue;
        for (std::size_t v : vs) {  // each copy carries its side's (a cube face's) normal
            const Vec3 n = r.mesh.normals[v];
            EXPECT_NEAR(std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)}), 1.0, 1e-9) << "copy " << v;
        }
    }
    EXPECT_EQ(corners, 8) << "corners where three creases meet stay";
    EXPECT_EQ(r.report.crease_copies, copies);
    EXPECT_GT(r.report.base_crease_edges, 0u);
    EXPECT_EQ(compute_info(r.mesh).split_crease_edges, r.report.base_crease_edges) << "every crease edge is a split pair";
    // With no angle given, the split is read as creases: flat faces stay flat.
    const TriangleMesh tess = tessellate(r.mesh, 4, 1, 0.0);
    EXPECT_LT(off_cube(tess), 1e-6 * diag) << "flat faces stay flat through the PN surface";
    // Both sides of a split crease get the same points bit for bit: welded, closed.
    const MeshInfo b = welded_info(r.mesh), t = welded_info(tess);
    EXPECT_TRUE(b.closed() && b.manifold());
    EXPECT_TRUE(t.closed() && t.manifold()) << t.boundary_edges << " boundary edges in the welded tessellation";
}

// A crease line shorter than crease_min_base_edges edges of the base at its target is dropped.
// Cube of side s = 2, area 6 s², 12 crease lines of length s: the base edge at F faces is
// L = sqrt(4 · 6 s² / (√3 F)), so two base edges exceed s below F = 96 / √3 ≈ 55.4 faces, one
// below 13.9.
TEST(Simplify, CreaseLinesTooShortForTheBaseAreDropped) {
    const TriangleMesh cube = shapes::cube_grid(8, 2.0);  // 768 faces, 8 crease edges per cube edge
    auto creases = [&](std::size_t faces, double base_edges, std::size_t vertices = 0, double ratio = 0) {
        test::TestOptions o = options(Metric::PN, faces);
        o.target_vertices = vertices;
        o.target_ratio = ratio;
        o.crease_angle_deg = 40;
        o.x().crease_min_base_edges = base_edges;
        o.x().base_normals = BaseNormals::Carried;
        return simplify(cube, o).report.crease_edges;
    };
    EXPECT_EQ(ExpertOptions{}.crease_min_base_edges, 2.0);
    EXPECT_EQ(creases(60, 2), 96u) << "2L = 0.96 s: every cube edge is long enough";
    EXPECT_EQ(creases(50, 2), 0u) << "2L = 1.05 s: no cube edge is";
    EXPECT_EQ(creases(50, 1), 96u);
    EXPECT_EQ(creases(50, 0), 96u) << "0: by input edges only";
    EXPECT_EQ(creases(0, 2, 25), 0u) << "a vertex target counts as twice its faces";
    EXPECT_EQ(creases(0, 2, 30), 96u);
    EXPECT_EQ(creases(0, 2, 0, 50.0 / 768), 0u) << "a ratio counts as its share of the input's faces";
    EXPECT_EQ(creases(0, 2, 0, 60.0 / 768), 96u);
    EXPECT_THROW(creases(60, -1), Error);
    EXPECT_THROW(creases(60, std::nan("")), Error);
}

// --max-error: the measured symmetric Hausdorff of the output as used is within the bound, the
// reported figures are the measurement's, and the output the report names beyond it (the same
// engine run stopped a collapse further, or at most 2 % fewer faces) measures above the bound.
TEST(Simplify, MaxErrorBoundIsMeasuredAndTight) {
    const TriangleMesh shape = shapes::dome_cylinder(32);
    const double diag = bounding_box(shape.positions).diagonal();
    MeasureOptions mo;
    mo.samples = 50000;
    for (Metric m : {Metric::QEM, Metric::PN}) {
        for (double rel : {0.004, 0.01}) {
            SCOPED_TRACE(std::string(m == Metric::QEM ? "qem " : "pn ") + std::to_string(rel));
            test::TestOptions o;
            o.metric = m;
            o.max_error = rel * diag;
            o.error_samples = mo.samples;
            const SimplifyResult r = simplify(shape, o);
            ASSERT_TRUE(r.report.measured);
            EXPECT_TRUE(r.report.max_error_met);
            EXPECT_LE(r.report.measured_max, o.max_error);
            EXPECT_LT(r.mesh.num_faces(), shape.num_faces());
            EXPECT_EQ(r.report.stop, StopReason::ErrorBound);
            auto as_used = [&](const TriangleMesh& base) { return m == Metric::QEM ? base : tessellate(base, 4, 1); };
            const DistanceReport d = measure_distance(shape, as_used(r.mesh), mo);
            EXPECT_NEAR(d.max, r.report.measured_max, 1e-9 * diag);
            EXPECT_NEAR(d.rms, r.report.measured_rms, 1e-9 * diag);
            const std::size_t faces = r.mesh.num_faces();
            EXPECT_LT(r.report.over_faces, faces);
            EXPECT_GE(double(r.report.over_faces), std::min(faces - 2.0, 0.98 * double(faces)));
            EXPECT_GT(r.report.over_error, o.max_error);
            test::TestOptions beyond;
            beyond.metric = m;
            beyond.target_faces = r.report.over_faces;
            const SimplifyResult n = simplify(shape, beyond);
            const double next = measure_distance(shape, as_used(n.mesh), mo).max;
            EXPECT_GT(next, o.max_error);
        }
    }
    test::TestOptions none;
    none.max_error = -1;
    EXPECT_THROW(simplify(shape, none), Error);
}

TEST(Simplify, CliMaxErrorReportsTheMeasuredErrorAndRefusesAnImpossibleBound) {
    pnsimp::test::TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::dome_cylinder(24));
    const std::string in = "simplify '" + tmp.file("in.ply") + "' --error-samples 50000 ";
    const auto ok = pnsimp::test::run_cli(in + "--metric qem --max-error 0.01 --json -o '" + tmp.file("a.ply") + "'");
    ASSERT_EQ(ok.exit_code, 0) << ok.err;
    const auto j = nlohmann::json::parse(ok.out);
    EXPECT_EQ(j["stop_reason"], "error bound reached");
    EXPECT_LE(j["measured"]["max_rel"].get<double>(), 0.01);
    EXPECT_GT(j["measured"]["bound"]["over_error"].get<double>(), j["measured"]["bound"]["max_error"].get<double>());
    EXPECT_LT(j["measured"]["bound"]["over_faces"].get<std::size_t>(), j["output_faces"].get<std::size_t>());
    EXPECT_EQ(read_mesh(tmp.file("a.ply")).mesh.num_faces(), j["output_faces"].get<std::size_t>());
    // The input's own PN surface is further than 1e-9 of the diagonal from it: no output at all.
    const auto bad = pnsimp::test::run_cli(in + "--max-error 1e-9 -o '" + tmp.file("b.ply") + "'");
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("no simplification is within --max-error"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(tmp.file("b.ply")));
    EXPECT_EQ(pnsimp::test::run_cli(in + "--max-error 0.01 --no-measure -o '" + tmp.file("c.ply") + "'").exit_code, 2);
}

// The default's sharp features, decided per mesh (docs/method.md#the-adaptive-default).
namespace {

// A unit sphere of 20,480 faces whose vertices are moved radially by noise of 0.8 % of the
// radius (RMS; uniform, from a fixed seed): about 3,500 of its edges turn by more than 40°.
TriangleMesh noisy_sphere() {
    TriangleMesh m = shapes::icosphere(5);
    std::mt19937 rng(7);
    for (Vec3& p : m.positions) p = p * (1 + 0.008 * std::sqrt(3.0) * (2 * (double(rng()) / 4294967296.0) - 1));
    m.normals.clear();
    return m;
}

// The default's output and flat QEM's at `faces`, both measured.
std::pair<SimplifyResult, SimplifyResult> default_and_flat_qem(const TriangleMesh& in, std::size_t faces) {
    test::TestOptions o;
    o.target_faces = faces;
    o.measure = true;
    SimplifyResult r = simplify(in, o);
    o.metric = Metric::QEM;
    return {std::move(r), simplify(in, o)};
}

// Below two tiles' worth of faces, flat QEM's own output is collapsed beside the first collapses
// on a thread of its own; on one thread it comes after them. The run is the same either way: the
// same mesh, the same stages in the same order, the same choice. A cancel during the first
// collapses stops the run with both.
TEST(Simplify, TheFlatCollapsesBesideTheFirstOnesChangeNothingButTheTime) {
    const auto [after, beside] = test::cube_on_one_and_two_threads(true);
    ASSERT_TRUE(after.report.candidates_tried);
    EXPECT_EQ(beside.mesh.positions, after.mesh.positions);
    EXPECT_EQ(beside.mesh.triangles, after.mesh.triangles);
    EXPECT_EQ(beside.mesh.normals, after.mesh.normals);
    EXPECT_EQ(beside.report.trial_kept, after.report.trial_kept);
    EXPECT_EQ(beside.report.measured_rms, after.report.measured_rms);
    ASSERT_EQ(beside.report.stages.size(), after.report.stages.size());
    for (std::size_t i = 0; i < after.report.stages.size(); ++i) {
        EXPECT_EQ(beside.report.stages[i].name, after.report.stages[i].name) << i;
        EXPECT_EQ(beside.report.stages[i].candidate, after.report.stages[i].candidate) << i;
        EXPECT_EQ(beside.report.stages[i].kept, after.report.stages[i].kept) << i;
    }
    const TriangleMesh torus = shapes::torus(200, 100);
    SimplifyOptions o;
    o.target_faces = 400;
    o.threads = 2;
    int cancels = 0;
    o.progress = [&](double f) {
        const bool in_collapses = f > 0 && f < 1;
        cancels += in_collapses;
        return !in_collapses;
    };
    try {
        simplify(torus, o);
        FAIL() << "not cancelled";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Cancelled) << e.what();
    }
    EXPECT_EQ(cancels, 1);
}

}  // namespace

// A CAD part: a cube of 16 × 16 squares per side. Flat QEM is exact on it, the PN metric's base
// alone is not; the default finds the 12 × 16 crease edges, keeps them in a base of its
// candidates and measures no worse than flat QEM (both are exact to rounding).
TEST(Simplify, DefaultFindsTheCreasesOfACadPartAndIsNoWorseThanFlatQem) {
    const TriangleMesh cube = shapes::cube_grid(16, 2.0);
    const auto [r, flat] = default_and_flat_qem(cube, 100);
    EXPECT_EQ(r.report.quality, "default");
    EXPECT_TRUE(r.report.candidates_tried);
    EXPECT_EQ(r.report.crease_edges, 12u * 16u);
    EXPECT_EQ(r.report.crease_angle_deg, 40.0);
    EXPECT_NE(r.report.trial_kept, "pn") << "the PN metric's base without creases is not exact";
    ASSERT_TRUE(r.report.measured && flat.report.measured);
    const double diag = bounding_box(cube.positions).diagonal();
    EXPECT_LE(r.report.measured_rms, std::max(flat.report.measured_rms, 1e-9 * diag));
    EXPECT_LE(r.report.measured_max, std::max(flat.report.measured_max, 1e-9 * diag));
    EXPECT_EQ(test::welded_boundary_edges(tessellate(r.mesh, 4, 0, 0)), 0u);
}

// A noisy scan: its 40° edges make crease lines of 5 edges and more (as a fixed 40° finds), but
// they zigzag, so the default's own rule (lines turning 30° or less on average) drops nearly all
// of them (392 -> 24: the sphere's regular triangulation leaves a few straight by chance), and the
// default's output has none: its PN surface needs no candidate.
TEST(Simplify, DefaultKeepsNoCreaseFromTheNoiseOfAScan) {
    const TriangleMesh scan = noisy_sphere();
    test::TestOptions o;
    o.target_faces = 5000;
    o.measure = false;
    const SimplifyResult r = simplify(scan, o);
    EXPECT_EQ(r.report.crease_edges, 0u);
    EXPECT_EQ(r.report.base_crease_edges, 0u);
    EXPECT_EQ(r.report.crease_copies, 0u);
    test::TestOptions fixed = o;
    fixed.crease_angle_deg = 40;
    fixed.x().base_normals = BaseNormals::Carried;  // the creases are the engine's: no fit needed
    const std::size_t fixed_edges = simplify(scan, fixed).report.crease_edges;
    EXPECT_GT(fixed_edges, 100u) << "the noise makes 40° lines";
    fixed.x().crease_max_turn_deg = 30;
    const std::size_t straight_edges = simplify(scan, fixed).report.crease_edges;
    EXPECT_LE(10 * straight_edges, fixed_edges) << "the default's rule drops 90 % of them";
}

// A held CAD part (fandisk, 12,946 faces) at 1000: the default finds its creases and keeps a
// base that follows them, with a measured RMS and Hausdorff distance below flat QEM's.
TEST(SimplifyRealMeshes, DefaultOnACadPartKeepsItsCreasesAndBeatsFlatQem) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const TriangleMesh fandisk = read_mesh(pnsimp::test::shared_data() + "/cad/fandisk_c3d.obj").mesh;
    const auto [r, flat] = default_and_flat_qem(fandisk, 1000);
    EXPECT_TRUE(r.report.candidates_tried);
    EXPECT_GT(r.report.crease_edges, 500u);
    ASSERT_TRUE(r.report.measured && flat.report.measured);
    EXPECT_LT(r.report.measured_rms, flat.report.measured_rms);
    EXPECT_LT(r.report.measured_max, flat.report.measured_max);
}

// Where no candidate beats flat QEM's own output, the default outputs that mesh drawn flat: a
// printable part of 186 faces (thingi10k 40921) at 100, whose candidates measure 0.0351 (flat
// QEM's collapses with creases) and 0.0127 (its own base made flat first) against flat QEM's
// 0.0125. Its PN surface lies on flat QEM's output (the same collapses in the same frame) to
// rounding.
TEST(SimplifyRealMeshes, DefaultFallsBackToFlatQemDrawnFlat) {
    PNSIMP_REQUIRE_SHARED_DATA();
    TriangleMesh part = read_mesh(pnsimp::test::shared_data() + "/thingi10k/thingi10k_40921.stl").mesh;
    repair(part);
    const auto [r, flat] = default_and_flat_qem(part, 100);
    ASSERT_EQ(r.report.trial_kept, "flat");
    for (const auto& c : r.report.candidates) {
        if (c.name != "flat") {
            EXPECT_GT(c.rms, r.report.flat_reference_rms) << c.name;
        }
    }
    EXPECT_GT(r.report.flat_faces, 0u);
    EXPECT_EQ(r.report.output_faces, flat.report.output_faces);
    MeasureOptions mo;
    mo.samples = 20000;
    const DistanceReport d = measure_distance(flat.mesh, tessellate(r.mesh, 4, 0, 0), mo);
    // Faces whose patch is within 1e-7 of the diagonal (RMS) are left as they are (flat_patches.h).
    EXPECT_LT(d.max, 1e-6 * d.diagonal) << "on flat QEM's mesh";
}
