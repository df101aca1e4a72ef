// The library called from several threads at once: the outputs must be the serial ones, bit
// for bit. The suite runs this under ThreadSanitizer too (scripts/run-tests.sh).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <thread>
#include <vector>

#include "collapse/engine.h"
#include "collapse/pn_cost.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/simplify.h"
#include "test_util.h"

namespace pnsimp {
namespace {

// The tiles of one run on two threads, watched by a progress callback on the calling thread
// (docs/method.md#tiles): the output of one thread, bit for bit. Two tiles to 100 faces leave a
// stitched mesh of under 2048 edges, whose run is serial: TBB's work splitting (inlined into the
// build, its library not instrumented) is reported by ThreadSanitizer as racing with itself, and
// the tiles' own hand-over is what this checks.
TEST(ThreadSafety, TilesOnTwoThreadsEqualOneThreadsRun) {
    TriangleMesh m = shapes::torus(128, 64);  // 16,384 faces: 2 tiles of 8192
    m.normals = angle_weighted_normals(m);
    auto run = [&](int threads) {
        EngineConfig c;
        c.face_target = 100;
        c.threads = threads;
        c.faces_per_tile = 8192;
        c.progress = [](double) { return true; };
        return collapse_pn(m, m.normals, {}, {}, c, PnCostConfig{}).mesh;
    };
    const TriangleMesh one = run(1), two = run(2);
    EXPECT_EQ(one.num_faces(), 100u);
    EXPECT_EQ(one.positions, two.positions);
    EXPECT_EQ(one.triangles, two.triangles);
    EXPECT_EQ(one.normals, two.normals);
}

TEST(ThreadSafety, FlatCollapsesBesideTheFirstOnesEqualThemAfter) {
    // The default on a small faceted part: flat QEM's own output is collapsed on a second thread
    // beside the PN collapses (two threads), or after them (one); the candidates then use it.
    // TBB's own workers stay out (ThreadSanitizer cannot see their hand-overs inside libtbb):
    // the run's loops run on the thread that calls them, and the second thread is pnsimp's own.
    const tbb::global_control one_worker(tbb::global_control::max_allowed_parallelism, 1);
    const auto [after, beside] = test::cube_on_one_and_two_threads(false);
    EXPECT_TRUE(beside.report.candidates_tried);
    EXPECT_EQ(beside.mesh.positions, after.mesh.positions);
    EXPECT_EQ(beside.mesh.triangles, after.mesh.triangles);
}

TEST(ThreadSafety, ConcurrentCallsOnDifferentMeshesEqualSerialOnes) {
    // Four jobs, both metrics, each single-threaded inside, run serially and then all at once.
    std::vector<TriangleMesh> inputs = {shapes::torus(60, 30), shapes::icosphere(4), shapes::cube_grid(12),
                                        shapes::dome_cylinder(48)};
    struct Out {
        TriangleMesh base, tess;
        double rms = 0;
    };
    auto job = [&](std::size_t i) {
        test::TestOptions o;
        o.metric = i % 2 ? Metric::QEM : Metric::PN;
        o.target_faces = inputs[i].num_faces() / 8;
        o.crease_angle_deg = i == 2 ? 40 : 0;
        o.threads = 1;
        Out out;
        out.base = simplify(inputs[i], o).mesh;
        out.tess = tessellate(out.base, 3, 1);  // the base carries its creases
        MeasureOptions mo;
        mo.samples = 20000;
        mo.threads = 1;
        out.rms = measure_distance(inputs[i], out.tess, mo).rms;
        return out;
    };
    std::vector<Out> serial, parallel(inputs.size());
    for (std::size_t i = 0; i < inputs.size(); ++i) serial.push_back(job(i));
    for (int round = 0; round < 2; ++round) {
        std::vector<std::thread> threads;
        for (std::size_t i = 0; i < inputs.size(); ++i) threads.emplace_back([&, i] { parallel[i] = job(i); });
        for (auto& t : threads) t.join();
        for (std::size_t i = 0; i < inputs.size(); ++i) {
            EXPECT_EQ(parallel[i].base.positions, serial[i].base.positions) << i;
            EXPECT_EQ(parallel[i].base.normals, serial[i].base.normals) << i;
            EXPECT_EQ(parallel[i].base.triangles, serial[i].base.triangles) << i;
            EXPECT_EQ(parallel[i].tess.positions, serial[i].tess.positions) << i;
            EXPECT_EQ(parallel[i].rms, serial[i].rms) << i;
        }
    }
}

}  // namespace
}  // namespace pnsimp
