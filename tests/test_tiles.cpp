// Tiled collapses (docs/method.md#tiles): the plan, frozen vertices, and tiled runs against the
// whole mesh's run. Tiles are made small here (a few thousand faces) so that the same code runs in
// the sanitizer builds in seconds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <unistd.h>

#include "collapse/engine.h"
#include "collapse/pn_cost.h"
#include "collapse/qem_cost.h"
#include "collapse/tiles.h"
#include "mesh/topology.h"
#include "pnsimp/errors.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/tile_runner.h"

using namespace pnsimp;

namespace {

EngineConfig tiled_config(std::size_t faces, std::size_t faces_per_tile, int threads = 1) {
    EngineConfig c;
    c.face_target = faces;
    c.threads = threads;
    c.faces_per_tile = faces_per_tile;
    return c;
}

TriangleMesh unit_torus(int nu, int nv) {
    TriangleMesh m = shapes::torus(nu, nv);
    for (Vec3& p : m.positions) p = p / 3.0;  // within the unit-diagonal frame, like simplify's
    m.normals = angle_weighted_normals(m);
    return m;
}

// Every edge of two faces, and V − E + F = 0: a closed manifold torus.
void expect_closed_torus(const TriangleMesh& m) {
    const MeshEdges e = mesh_edges(m.triangles);
    for (auto uses : e.edge_uses) ASSERT_EQ(uses, 2u);
    EXPECT_EQ(std::int64_t(m.num_vertices()) - std::int64_t(e.num_edges()) + std::int64_t(m.num_faces()), 0);
}

}  // namespace

TEST(Tiles, TileCountIsThePowerOfTwoAboveTheInputsTilesFromTwoTilesWorth) {
    EXPECT_EQ(tile_count(2 * kFacesPerTile - 1, kFacesPerTile), 1u);
    EXPECT_EQ(tile_count(2 * kFacesPerTile, kFacesPerTile), 2u);
    EXPECT_EQ(tile_count(2 * kFacesPerTile + 1, kFacesPerTile), 4u);
    EXPECT_EQ(tile_count(871414, kFacesPerTile), 8u);
    EXPECT_EQ(tile_count(4000000, kFacesPerTile), 32u);
    EXPECT_EQ(tile_count(4000000, 0), 1u);
}

// A grid three times as long in x as in y: each split is along x, so four tiles are four strips
// of equal face counts, in order of x.
TEST(Tiles, PlanSplitsTheFacesIntoEqualTilesAlongTheLongestSide) {
    TriangleMesh m = shapes::plane_grid(32, 1.0);  // 2048 faces
    for (Vec3& p : m.positions) p[0] *= 3;
    const TilePlan plan = plan_tiles(m, 4);
    ASSERT_EQ(plan.tiles(), 4u);
    std::vector<int> seen(m.num_faces(), 0);
    double previous_max = -1;
    for (std::size_t t = 0; t < 4; ++t) {
        EXPECT_EQ(plan.start[t + 1] - plan.start[t], 512u);
        EXPECT_TRUE(std::is_sorted(plan.faces.begin() + plan.start[t], plan.faces.begin() + plan.start[t + 1]));
        double lo = 1e9, hi = -1e9;
        for (auto i = plan.start[t]; i < plan.start[t + 1]; ++i) {
            const Triangle& f = m.triangles[plan.faces[i]];
            const double x = (m.positions[f[0]][0] + m.positions[f[1]][0] + m.positions[f[2]][0]) / 3;
            lo = std::min(lo, x);
            hi = std::max(hi, x);
            ++seen[plan.faces[i]];
        }
        EXPECT_GE(lo, previous_max) << "tile " << t;
        previous_max = hi;
    }
    for (int s : seen) ASSERT_EQ(s, 1);
}

// Large ranges split their halves on two cores: the plan is the one of one thread, and every
// face is in exactly one tile.
TEST(Tiles, APlanOnTwoThreadsIsTheOneOfOne) {
    const TriangleMesh m = shapes::torus(640, 320);  // 409,600 faces: the first two levels split in parallel
    const TilePlan one = plan_tiles(m, 16, 1), two = plan_tiles(m, 16, 2);
    ASSERT_EQ(one.tiles(), 16u);
    EXPECT_EQ(one.start, two.start);
    EXPECT_EQ(one.faces, two.faces);
    EXPECT_EQ(one.start.back(), m.num_faces());
    for (std::size_t t = 0; t < 16; ++t) EXPECT_EQ(one.start[t + 1] - one.start[t], m.num_faces() / 16);
    std::vector<std::uint32_t> sorted = one.faces;
    std::sort(sorted.begin(), sorted.end());
    for (std::uint32_t f = 0; f < m.num_faces(); ++f) ASSERT_EQ(sorted[f], f);
}

// With half the torus frozen and the engine run as far as it goes, every frozen vertex is where
// it was with its normal, and every face with two frozen corners (each of its edges has a frozen
// end) is still there with them. A face with one may go: its edge between two free vertices may
// collapse.
TEST(Tiles, FrozenVerticesAreNeitherRemovedNorMovedAndKeepTheirFaces) {
    const TriangleMesh m = unit_torus(40, 20);
    CollapseMesh cm(m, m.normals, CreaseRules{});
    cm.frozen.assign(m.num_vertices(), 0);
    for (std::size_t v = 0; v < m.num_vertices(); ++v) cm.frozen[v] = v / 20 < 20;  // rings 0 … 19 of 40
    PnCost cost(cm, {}, PnCostConfig{});
    EngineConfig ec;
    ec.threads = 1;
    CollapseEngine<PnCost> engine(cm, cost, ec);
    const EngineStats st = engine.run();
    EXPECT_GT(st.collapses, 300u);
    for (std::uint32_t v = 0; v < m.num_vertices(); ++v) {
        if (!cm.frozen[v]) continue;
        ASSERT_TRUE(cm.vertex_alive[v]);
        EXPECT_EQ(cm.pos[v], m.positions[v]);
        EXPECT_EQ(cm.normal[v], m.normals[v]);
    }
    std::size_t two_frozen = 0, one_frozen_gone = 0;
    for (std::size_t f = 0; f < m.num_faces(); ++f) {
        const Triangle& t = m.triangles[f];
        const int frozen = cm.frozen[t[0]] + cm.frozen[t[1]] + cm.frozen[t[2]];
        if (frozen == 1 && !cm.face_alive[f]) ++one_frozen_gone;
        if (frozen < 2) continue;
        ++two_frozen;
        ASSERT_TRUE(cm.face_alive[f]);
        for (auto v : t) {
            if (cm.frozen[v]) {
                EXPECT_TRUE(cm.tri[f][0] == v || cm.tri[f][1] == v || cm.tri[f][2] == v);
            }
        }
    }
    // The 19 strips of 40 faces between the frozen rings, and 20 faces of each strip beside them.
    EXPECT_EQ(two_frozen, 19u * 40u + 2u * 20u);
    EXPECT_GT(one_frozen_gone, 0u);
}

// A flat open square collapses to its two triangles at no cost, tiled as whole: every collapse
// lies in the plane and along the boundary lines. A boundary plane left at a cut between tiles, or
// one missing at a boundary edge between two frozen vertices, would cost or move a vertex off the
// square's outline.
TEST(Tiles, AFlatSquareInTilesCollapsesToItsTwoTrianglesAtNoCost) {
    const TriangleMesh m = shapes::plane_grid(64, 1.0);  // 8192 faces: 8 tiles of 1024
    const CollapseResult r = collapse_qem(m, {}, {}, tiled_config(2, 1024), QemCostConfig{});
    ASSERT_EQ(r.mesh.num_faces(), 2u);
    ASSERT_EQ(r.mesh.num_vertices(), 4u);
    EXPECT_LT(r.stats.max_cost, 1e-20);
    std::set<std::pair<double, double>> corners;
    for (const Vec3& p : r.mesh.positions) corners.insert({p[0], p[1]});
    EXPECT_EQ(corners, (std::set<std::pair<double, double>>{{0, 0}, {0, 1}, {1, 0}, {1, 1}}));
}

// The tiled run reaches its exact target with a closed torus, gives the same output on one thread
// and two, and measures within a few per cent of the whole mesh's greedy run.
template <class Run>
void expect_tiled_like_whole(Run run, double max_ratio) {
    const TriangleMesh m = unit_torus(256, 64);  // 32,768 faces: 8 tiles of 4096
    const CollapseResult whole = run(m, tiled_config(1000, 0));
    const CollapseResult tiled = run(m, tiled_config(1000, 4096));
    const CollapseResult tiled2 = run(m, tiled_config(1000, 4096, 2));
    ASSERT_EQ(whole.mesh.num_faces(), 1000u);
    ASSERT_EQ(tiled.mesh.num_faces(), 1000u);
    expect_closed_torus(tiled.mesh);
    EXPECT_EQ(tiled.mesh.positions, tiled2.mesh.positions);
    EXPECT_EQ(tiled.mesh.triangles, tiled2.mesh.triangles);
    EXPECT_EQ(tiled.stats.collapses, std::size_t(m.num_vertices()) - tiled.mesh.num_vertices());
    MeasureOptions mo;
    mo.samples = 200000;
    const double rw = measure_distance(m, whole.mesh, mo).rms, rt = measure_distance(m, tiled.mesh, mo).rms;
    EXPECT_LT(rt, max_ratio * rw) << "tiled " << rt << ", whole " << rw;
}

TEST(Tiles, ATiledQemRunIsClosedExactAndWithinTheWholeRunsError) {
    expect_tiled_like_whole(
        [](const TriangleMesh& m, const EngineConfig& c) { return collapse_qem(m, {}, {}, c, QemCostConfig{}); }, 1.05);
}

TEST(Tiles, ATiledPnRunIsClosedExactAndWithinTheWholeRunsError) {
    expect_tiled_like_whole(
        [](const TriangleMesh& m, const EngineConfig& c) { return collapse_pn(m, m.normals, {}, {}, c, PnCostConfig{}); },
        1.05);
}

// A tiled run calls progress on the calling thread only, rising to 1; a cancel while the tiles
// run or in the stitched run throws Cancelled.
TEST(Tiles, ProgressRisesOnTheCallingThreadAndACancelStopsATiledRun) {
    const TriangleMesh m = unit_torus(256, 64);
    const std::thread::id caller = std::this_thread::get_id();
    std::vector<double> seen;
    bool other_thread = false;
    EngineConfig c = tiled_config(1000, 4096, 2);
    c.progress = [&](double f) {
        other_thread = other_thread || std::this_thread::get_id() != caller;
        seen.push_back(f);
        return true;
    };
    const CollapseResult r = collapse_pn(m, m.normals, {}, {}, c, PnCostConfig{});
    EXPECT_EQ(r.mesh.num_faces(), 1000u);
    EXPECT_FALSE(other_thread);
    ASSERT_GE(seen.size(), 2u);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_LE(seen.back(), 1.0);
    EXPECT_GE(seen.back(), 0.9);
    // How many calls come while the tiles run depends on the machine's speed (one every 50 ms), so
    // the cancels are placed by what a call reports: at the first call, at the stitched run's
    // first (0.9) and halfway through it.
    for (const double stop_from : {0.0, 0.9, 0.95}) {
        c.progress = [stop_from](double f) { return f < stop_from; };
        try {
            collapse_pn(m, m.normals, {}, {}, c, PnCostConfig{});
            ADD_FAILURE() << "not cancelled from " << stop_from;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
        }
    }
}

namespace {

namespace fs = std::filesystem;

// A fresh, empty folder for one test's tile folders, removed afterwards.
struct ScratchFolder {
    fs::path path;
    explicit ScratchFolder(const std::string& name) : path(fs::temp_directory_path() / ("pnsimp-test-" + name + "-" + std::to_string(::getpid()))) {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~ScratchFolder() { fs::remove_all(path); }
    bool empty() const { return fs::is_empty(path); }
};

CollapseResult pn_run(const TriangleMesh& m, const EngineConfig& c) { return collapse_pn(m, m.normals, {}, {}, c, PnCostConfig{}); }

}  // namespace

// Tiles run from their files (as another process would run them) give the same output, byte for
// byte, as tiles run on threads, for both metrics; each tile's folder is gone afterwards, a tile
// run twice (a lost worker's task run again) changes nothing, and the runner's progress reaches
// the run's as the tiles' share (0.9) of it.
TEST(Tiles, TilesRunFromFilesGiveTheThreadsOutputAndLeaveNoFile) {
    const TriangleMesh m = unit_torus(256, 64);  // 8 tiles of 4096
    const ScratchFolder scratch("runner");
    std::size_t calls = 0, tiles = 0;
    TileRunner runner;
    runner.folder = scratch.path.string();
    runner.run = [&](const std::vector<std::string>& in, const std::vector<std::string>& out, const auto& progress) {
        ++calls;
        tiles += in.size();
        ASSERT_EQ(in.size(), out.size());
        for (std::size_t k = in.size(); k-- > 0;) run_tile_file(in[k], out[k]);  // any order
        EXPECT_TRUE(progress(0.5));
        run_tile_file(in[0], out[0]);  // twice
    };
    EngineConfig c = tiled_config(1000, 4096, 2);
    const CollapseResult on_threads_pn = pn_run(m, c);
    const CollapseResult on_threads_qem = collapse_qem(m, {}, {}, c, QemCostConfig{});
    c.tile_runner = &runner;
    std::vector<double> seen;
    c.progress = [&](double f) {
        seen.push_back(f);
        return true;
    };
    const CollapseResult from_files_pn = pn_run(m, c);
    const CollapseResult from_files_qem = collapse_qem(m, {}, {}, c, QemCostConfig{});
    EXPECT_EQ(calls, 2u);
    EXPECT_EQ(tiles, 16u);
    EXPECT_TRUE(scratch.empty());
    EXPECT_EQ(from_files_pn.mesh.positions, on_threads_pn.mesh.positions);
    EXPECT_EQ(from_files_pn.mesh.normals, on_threads_pn.mesh.normals);
    EXPECT_EQ(from_files_pn.mesh.triangles, on_threads_pn.mesh.triangles);
    EXPECT_EQ(from_files_qem.mesh.positions, on_threads_qem.mesh.positions);
    EXPECT_EQ(from_files_qem.mesh.triangles, on_threads_qem.mesh.triangles);
    EXPECT_EQ(from_files_pn.stats.collapses, on_threads_pn.stats.collapses);
    EXPECT_NE(std::find(seen.begin(), seen.end(), 0.45), seen.end());
}

// What a runner gets wrong is an error naming the file, and the tile folder is removed all the
// same: a missing result, a result of another tile, a truncated file, a folder that is not there,
// and the runner's own exception.
TEST(Tiles, ARunnersMistakeIsAClearErrorAndLeavesNoFile) {
    const TriangleMesh m = unit_torus(128, 64);  // 16,384 faces: 4 tiles of 4096
    const ScratchFolder scratch("runner-errors");
    EngineConfig c = tiled_config(500, 4096);
    TileRunner runner;
    runner.folder = scratch.path.string();
    c.tile_runner = &runner;
    const auto expect_error = [&](ErrorKind kind, const std::string& words) {
        try {
            pn_run(m, c);
            ADD_FAILURE() << "no error; expected " << words;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), kind) << e.what();
            EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        }
        EXPECT_TRUE(scratch.empty());
    };
    const auto run_all = [](const std::vector<std::string>& in, const std::vector<std::string>& out) {
        for (std::size_t k = 0; k < in.size(); ++k) run_tile_file(in[k], out[k]);
    };
    runner.run = [&](const std::vector<std::string>& in, const std::vector<std::string>& out, const auto&) {
        for (std::size_t k = 1; k < in.size(); ++k) run_tile_file(in[k], out[k]);
    };
    expect_error(ErrorKind::Io, "tile-00000.result: cannot open");
    runner.run = [&](const std::vector<std::string>& in, const std::vector<std::string>& out, const auto&) {
        run_all(in, out);
        fs::copy_file(out[1], out[0], fs::copy_options::overwrite_existing);
    };
    expect_error(ErrorKind::Parse, "the result of another tile");
    runner.run = [&](const std::vector<std::string>& in, const std::vector<std::string>& out, const auto&) {
        run_all(in, out);
        fs::resize_file(out[2], fs::file_size(out[2]) / 2);
    };
    expect_error(ErrorKind::Parse, "tile-00002.result: truncated");
    runner.run = [&](const std::vector<std::string>& in, const std::vector<std::string>& out, const auto&) {
        fs::resize_file(in[3], fs::file_size(in[3]) - 1);
        run_all(in, out);
    };
    expect_error(ErrorKind::Parse, "tile-00003.tile: truncated");
    runner.run = [&](const std::vector<std::string>& in, const std::vector<std::string>& out, const auto&) {
        { std::ofstream(in[0], std::ios::binary | std::ios::trunc) << "not a tile"; }
        run_all(in, out);
    };
    expect_error(ErrorKind::Parse, "tile-00000.tile: not a pnsimp tile file");
    runner.run = [&](const std::vector<std::string>&, const std::vector<std::string>&, const auto&) {
        throw Error(ErrorKind::Cancelled, "the cluster went away");
    };
    expect_error(ErrorKind::Cancelled, "the cluster went away");
    runner.folder = (scratch.path / "not-there").string();
    expect_error(ErrorKind::Io, "does not exist");
}
