// The collapse engine (docs/method.md#the-collapse-engine): the PN cost against an independent
// evaluation of the paper's formulas, the collapse log's replays, the kept midpoint sums.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>

#include "collapse/engine.h"
#include "collapse/pn_cost.h"
#include "mesh/creases.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"

using namespace pnsimp;

namespace {

double plane_distance2(const std::array<Vec3, 3>& t, const Vec3& p) {
    const Vec3 n = normalized(cross(t[1] - t[0], t[2] - t[0]));
    const double d = dot(n, p - t[0]);
    return d * d;
}

EngineConfig engine_config(std::size_t faces, bool log) {
    EngineConfig c;
    c.face_target = faces;
    c.threads = 1;
    c.record_log = log;
    return c;
}

}  // namespace

TEST(Collapse, PnCostEqualsAnIndependentEvaluation) {
    // A bumpy hexagonal patch around the edge (0, 1): vertex 0 at the origin, 1 beside it.
    TriangleMesh m;
    std::mt19937 g(42);
    std::uniform_real_distribution<double> bump(-0.05, 0.05);
    m.positions = {{0, 0, 0.02}, {0.5, 0.1, -0.03}};
    for (int k = 0; k < 8; ++k) {
        const double a = 2 * 3.14159265358979 * k / 8;
        m.positions.push_back({0.25 + std::cos(a), 0.05 + 0.8 * std::sin(a), bump(g)});
    }
    // Fan around 0 and 1: ring 2..9; vertex 0 joins ring 2..5 (+1), vertex 1 joins ring 5..9, 2 (+0).
    m.triangles = {{0, 1, 2}, {0, 2, 9}, {0, 9, 8}, {0, 8, 7}, {0, 7, 6}, {0, 6, 1},
                   {1, 6, 5}, {1, 5, 4}, {1, 4, 3}, {1, 3, 2}};
    const std::vector<Vec3> n = angle_weighted_normals(m);
    PnCostConfig raw;
    raw.lambda = {0.3, 0.5, 0.2};
    raw.normalized = false;  // the paper's raw mix first
    CollapseMesh mesh(m, n, {});
    const PnCost engine(mesh, {}, raw);

    // Independent evaluation from the definitions (docs/method.md#the-pn-metric).
    auto midpoint = [](const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj) {  // de Casteljau
        const Vec3 bi = (2.0 * pi + pj - dot(pj - pi, ni) * ni) / 3.0;
        const Vec3 bj = (2.0 * pj + pi - dot(pi - pj, nj) * nj) / 3.0;
        const Vec3 a1 = 0.5 * (pi + bi), a2 = 0.5 * (bi + bj), a3 = 0.5 * (bj + pj);
        return 0.5 * (0.5 * (a1 + a2) + 0.5 * (a2 + a3));
    };
    auto corner = [&](const Triangle& t, int k) {  // corner sub-triangle at corner k
        const auto i = t[std::size_t(k)], j = t[std::size_t((k + 1) % 3)], l = t[std::size_t((k + 2) % 3)];
        const auto& P = m.positions;
        return std::array<Vec3, 3>{P[i], midpoint(P[i], P[j], n[i], n[j]), midpoint(P[l], P[i], n[l], n[i])};
    };
    auto centre = [&](const Triangle& t) {
        const auto& P = m.positions;
        return std::array<Vec3, 3>{midpoint(P[t[0]], P[t[1]], n[t[0]], n[t[1]]), midpoint(P[t[1]], P[t[2]], n[t[1]], n[t[2]]),
                                   midpoint(P[t[2]], P[t[0]], n[t[2]], n[t[0]])};
    };
    const Vec3 nv = normalized(n[0] + n[1]);
    struct Terms {
        double qv, qw, qe;
    };
    auto terms = [&](const Vec3& v) {
        double qv = 0, qw = 0;
        for (const Triangle& t : m.triangles)
            for (int k = 0; k < 3; ++k)
                if (t[std::size_t(k)] == 0 || t[std::size_t(k)] == 1) qv += plane_distance2(corner(t, k), v);
        // Every edge (e, p) with e ∈ {0, 1}, p ≠ the other: distance of the new midpoint of (p, v)
        // to the sub-triangles touching the old midpoint of (e, p).
        for (std::uint32_t e : {0u, 1u})
            for (std::uint32_t p = 2; p < m.positions.size(); ++p) {
                const Vec3 u = midpoint(m.positions[p], v, n[p], nv);
                for (const Triangle& t : m.triangles)
                    for (int k = 0; k < 3; ++k) {
                        const auto i = t[std::size_t(k)], j = t[std::size_t((k + 1) % 3)];
                        if (!((i == e && j == p) || (i == p && j == e))) continue;
                        qw += plane_distance2(corner(t, k), u) + plane_distance2(corner(t, (k + 1) % 3), u) +
                              plane_distance2(centre(t), u);
                    }
            }
        const double qe = squared_norm(v - m.positions[0]) + squared_norm(v - m.positions[1]);
        return Terms{qv, qw, qe};
    };
    auto direct = [&](const Vec3& v) {
        const Terms t = terms(v);
        return raw.lambda[0] * t.qv + raw.lambda[1] * t.qw + raw.lambda[2] * t.qe;
    };
    for (const Vec3& v : {Vec3{0.2, 0.05, 0.0}, Vec3{0.3, -0.1, 0.1}, Vec3{-0.4, 0.3, -0.2}}) {
        const double expected = direct(v);
        EXPECT_NEAR(engine.cost_at(0, 1, v), expected, 1e-12 * std::max(1.0, expected));
    }

    // lambda_normalized: each term over the trace of its quadratic part, which for a quadratic f
    // is ½ Σ_i ∂²f/∂x_i², exact from central second differences (step 1).
    PnCostConfig normalized = raw;
    normalized.normalized = true;
    CollapseMesh mesh_n(m, n, {});
    const PnCost normalized_engine(mesh_n, {}, normalized);
    const Vec3 o0{0, 0, 0};
    Terms trace{0, 0, 0};
    for (const Vec3& e : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
        const Terms p = terms(o0 + e), z = terms(o0), q = terms(o0 - e);
        trace.qv += 0.5 * (p.qv - 2 * z.qv + q.qv);
        trace.qw += 0.5 * (p.qw - 2 * z.qw + q.qw);
        trace.qe += 0.5 * (p.qe - 2 * z.qe + q.qe);
    }
    EXPECT_NEAR(trace.qe, 6.0, 1e-12);
    EXPECT_GT(trace.qv, 1.0);  // several planes of weight 1
    for (const Vec3& v : {Vec3{0.2, 0.05, 0.0}, Vec3{0.3, -0.1, 0.1}, Vec3{-0.4, 0.3, -0.2}}) {
        const Terms t = terms(v);
        const double expected = raw.lambda[0] * t.qv / trace.qv + raw.lambda[1] * t.qw / trace.qw + raw.lambda[2] * t.qe / 6.0;
        EXPECT_NEAR(normalized_engine.cost_at(0, 1, v), expected, 1e-11 * std::max(1.0, expected));
        EXPECT_GT(std::abs(normalized_engine.cost_at(0, 1, v) - engine.cost_at(0, 1, v)), 1e-6);  // it does change the cost
    }
}

// The input's creases mapped through the collapse log are the engine's creases at the end.
TEST(Collapse, CollapseLogReplaysToTheEnginesCreases) {
    TriangleMesh base = shapes::cube_grid(6, 2.0);
    for (Vec3& p : base.positions) p = p / std::sqrt(12.0);  // unit diagonal, like simplify's frame
    CreaseRules cr;
    cr.angle_deg = 40;
    cr.min_length = 2 * equilateral_edge_length(base.positions, base.triangles, 80);
    const CollapseResult run = collapse_pn(base, angle_weighted_normals(base), {}, cr, engine_config(80, true), PnCostConfig{});
    EXPECT_EQ(run.input_creases.size(), 12u * 6u);
    TriangleMesh start = base;
    start.normals = angle_weighted_normals(base);
    std::vector<EdgePair> replayed;
    replay(start, run.log, run.log.size(), &run.input_creases, &replayed);
    auto sorted = [](std::vector<EdgePair> e) {
        for (auto& x : e) x = {std::min(x[0], x[1]), std::max(x[0], x[1])};
        std::sort(e.begin(), e.end());
        return e;
    };
    const auto engines = sorted(run.creases);
    EXPECT_EQ(sorted(replayed), engines);
    EXPECT_GE(engines.size(), 12u) << "every cube edge keeps at least one crease edge";
    EXPECT_LT(engines.size(), 12u * 6u) << "crease vertices slid along their creases";
}

// The collapse log replays to exactly the engine's mesh (the error-bounded search relies on it).
TEST(Collapse, CollapseLogReplaysToTheEnginesMesh) {
    TriangleMesh base = shapes::torus(40, 20);
    for (Vec3& p : base.positions) p = p / 3.0;  // within the unit-diagonal frame, like simplify's
    const CollapseResult run = collapse_pn(base, angle_weighted_normals(base), {}, {}, engine_config(300, true), PnCostConfig{});
    TriangleMesh start = base;
    start.normals = angle_weighted_normals(base);
    const TriangleMesh replayed = replay(start, run.log, run.log.size());
    EXPECT_EQ(run.log.size(), run.stats.collapses);
    EXPECT_EQ(replayed.triangles, run.mesh.triangles);
    EXPECT_EQ(replayed.positions, run.mesh.positions);
    EXPECT_EQ(replayed.normals, run.mesh.normals);
    EXPECT_EQ(replay(start, run.log, 0).triangles, base.triangles);
}

// PN's midpoint cache (#7): after many collapses every cached Q_w equals its sum computed again,
// and the engine with the cache ends where the one without it does, to rounding.
TEST(Collapse, PnMidpointCacheMatchesSumsComputedAgain) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> jitter(-0.004, 0.004);
    TriangleMesh torus = shapes::torus(60, 30), plate = shapes::plane_grid(40, 1.0), cube = shapes::cube_grid(10, 0.6);
    for (Vec3& p : torus.positions) p = p / 3.0 + Vec3{jitter(rng), jitter(rng), jitter(rng)};
    for (Vec3& p : plate.positions) p = p - Vec3{0.5, 0.5, 0} + Vec3{0, 0, 0.05 * std::sin(9 * p.x) * std::cos(7 * p.y)};
    // Jittered: a symmetric shape's equal costs would order its collapses by rounding.
    for (Vec3& p : cube.positions) p = p + 0.25 * Vec3{jitter(rng), jitter(rng), jitter(rng)};
    struct Case {
        const char* name;
        TriangleMesh mesh;
        double crease;
    };
    for (const Case& k : {Case{"jittered torus", torus, 0}, Case{"bumpy plate (boundary)", plate, 0},
                          Case{"cube (creases)", cube, 40}}) {
        const std::size_t target = k.mesh.num_faces() / 10;
        CreaseRules cr;
        cr.angle_deg = k.crease;
        cr.min_length = 2 * equilateral_edge_length(k.mesh.positions, k.mesh.triangles, double(target));
        EngineConfig ec = engine_config(target, false);
        ec.threads = 2;  // the initial costs fill the cache in parallel
        auto run = [&](bool cached, PnCost::CacheCheck* check) {
            CollapseMesh mesh(k.mesh, angle_weighted_normals(k.mesh), cr);
            PnCostConfig pc;
            pc.cache_midpoints = cached;
            pc.threads = 2;
            PnCost cost(mesh, {}, pc);
            CollapseEngine<PnCost> engine(mesh, cost, ec);
            const EngineStats st = engine.run();
            if (check) *check = cost.check_midpoint_cache();
            EXPECT_EQ(st.stop, EngineStop::Target) << k.name;
            return mesh.extract();
        };
        PnCost::CacheCheck on, off;
        const TriangleMesh with = run(true, &on), without = run(false, &off);
        std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
        for (const Triangle& t : with.triangles)
            for (int i = 0; i < 3; ++i) edges.insert(std::minmax(t[std::size_t(i)], t[std::size_t((i + 1) % 3)]));
        EXPECT_GE(on.cached, 9 * edges.size() / 10) << k.name << ": nearly every edge has its sum cached";
        EXPECT_LT(on.max_relative_error, 1e-10) << k.name;
        EXPECT_EQ(off.cached, 0u) << k.name;
        EXPECT_EQ(with.num_faces(), without.num_faces()) << k.name;
        MeasureOptions mo;
        mo.samples = 40000;
        mo.threads = 1;
        const double rms_with = measure_distance(k.mesh, with, mo).rms, rms_without = measure_distance(k.mesh, without, mo).rms;
        EXPECT_NEAR(rms_with, rms_without, 0.05 * rms_without) << k.name;
    }
}


// Crease lines by their turning (docs/method.md#creases): on a flat 8×8 grid of unit squares, a
// straight line of 6 edges turns 0° where its edges meet, a staircase of 6 edges 90° at each of
// its 5 turns, and a closed square ring of 16 edges 90° at its 4 corners and 0° at its 12 other
// vertices (a mean of 22.5°). With the rule's mean turn at 30° the staircase goes and the ring
// stays; at 20° the ring goes too; with no turn rule (0), or one above 90°, all three stay.
TEST(Creases, LinesAreKeptByTheirMeanTurn) {
    const TriangleMesh grid = shapes::plane_grid(8, 8.0);
    const MeshEdges E = mesh_edges(grid.triangles);
    const auto vertex = [&](int x, int y) {
        for (std::uint32_t v = 0; v < grid.num_vertices(); ++v)
            if (grid.positions[v].x == x && grid.positions[v].y == y) return v;
        ADD_FAILURE() << "no vertex at " << x << "," << y;
        return 0u;
    };
    const auto edge = [&](std::array<int, 2> a, std::array<int, 2> b) {
        const std::uint32_t p = vertex(a[0], a[1]), q = vertex(b[0], b[1]);
        const std::uint64_t key = std::uint64_t(std::min(p, q)) << 32 | std::max(p, q);
        const auto it = std::lower_bound(E.edges.begin(), E.edges.end(), key);
        EXPECT_TRUE(it != E.edges.end() && *it == key);
        return std::size_t(it - E.edges.begin());
    };
    std::vector<std::size_t> straight, stairs, ring;
    for (int x = 1; x < 7; ++x) straight.push_back(edge({x, 1}, {x + 1, 1}));
    for (int k = 0; k < 3; ++k) {  // (0,4) → (1,4) → (1,5) → (2,5) → ... → (3,7)
        stairs.push_back(edge({k, 4 + k}, {k + 1, 4 + k}));
        stairs.push_back(edge({k + 1, 4 + k}, {k + 1, 5 + k}));
    }
    for (int k = 0; k < 4; ++k) {  // the square [4,8] × [3,7]
        ring.push_back(edge({4 + k, 3}, {5 + k, 3}));
        ring.push_back(edge({8, 3 + k}, {8, 4 + k}));
        ring.push_back(edge({4 + k, 7}, {5 + k, 7}));
        ring.push_back(edge({4, 3 + k}, {4, 4 + k}));
    }
    const auto kept = [&](double max_turn) {
        std::vector<char> crease(E.num_edges(), 0);
        for (const auto* line : {&straight, &stairs, &ring})
            for (std::size_t e : *line) crease[e] = 1;
        prune_crease_lines(grid.positions, E, crease, {5, 0, max_turn});
        std::array<std::size_t, 3> n{};
        for (std::size_t e : straight) n[0] += crease[e] ? 1 : 0;
        for (std::size_t e : stairs) n[1] += crease[e] ? 1 : 0;
        for (std::size_t e : ring) n[2] += crease[e] ? 1 : 0;
        return n;
    };
    EXPECT_EQ(kept(0), (std::array<std::size_t, 3>{6, 6, 16}));
    EXPECT_EQ(kept(30), (std::array<std::size_t, 3>{6, 0, 16}));
    EXPECT_EQ(kept(20), (std::array<std::size_t, 3>{6, 0, 0}));
    EXPECT_EQ(kept(91), (std::array<std::size_t, 3>{6, 6, 16}));
}
