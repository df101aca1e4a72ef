// Every mesh of ../shared/data (the dirty and robustness splits among them) through what the
// CLI does: info, repair + simplify with both metrics to 50 % and 10 % (10 % only above 60,000
// faces), tessellate, measure.
// Each run must end in a valid output or a pnsimp::Error naming the problem. One test per mesh,
// so ctest spreads them over the cores. Under the sanitizers, meshes over 60,000 faces run in
// the release suite only (the same code, 20× slower under ASan; all of the dirty and robustness
// splits but two speed-split scans are below that).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pnsimp/errors.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"
#include "test_util.h"

namespace pnsimp {
namespace {

constexpr std::size_t kMaxFaces = test::kSanitizerMaxFaces;

struct Entry {
    std::string path;
    std::size_t faces = 0;
    friend void PrintTo(const Entry& e, std::ostream* os) { *os << e.path << " (" << e.faces << " faces)"; }
};

std::vector<Entry> manifest() {
    std::ifstream in(std::string(PNSIMP_SHARED_DATA) + "/manifest.json");
    if (!in) return {};
    std::vector<Entry> out;
    for (const auto& e : nlohmann::json::parse(in)) out.push_back({e.at("path").get<std::string>(), e.at("T").get<std::size_t>()});
    return out;
}

// No NaN/Inf, indices in range, no face repeating a vertex, unit normals if any.
void expect_valid(const TriangleMesh& m, const std::string& what) {
    ASSERT_GT(m.num_faces(), 0u) << what;
    for (const Vec3& p : m.positions) ASSERT_TRUE(is_finite(p)) << what;
    for (const Triangle& t : m.triangles) {
        for (auto v : t) ASSERT_LT(v, m.num_vertices()) << what;
        ASSERT_FALSE(is_degenerate(t)) << what;
    }
    for (const Vec3& n : m.normals) ASSERT_NEAR(norm(n), 1.0, 1e-6) << what;
}

class DirtySet : public ::testing::TestWithParam<Entry> {};

TEST_P(DirtySet, EveryStepEndsInAValidOutputOrAClearError) {
    const Entry& e = GetParam();
    if (e.faces > kMaxFaces) GTEST_SKIP() << e.path << ": " << e.faces << " faces, run in the release suite";
    const std::string path = std::string(PNSIMP_SHARED_DATA) + "/" + e.path;
    ReadResult r;
    try {
        r = read_mesh(path);
    } catch (const Error& err) {
        // A refusal must name the file.
        EXPECT_NE(std::string(err.what()).find(e.path.substr(e.path.rfind('/') + 1)), std::string::npos) << err.what();
        return;
    }
    const MeshInfo before = compute_info(r.mesh);
    EXPECT_EQ(before.faces, e.faces);
    TriangleMesh input = r.mesh;
    const RepairReport rep = repair(input);
    const MeshInfo repaired = compute_info(input);
    EXPECT_EQ(repaired.degenerate_faces, 0u);
    EXPECT_EQ(repaired.non_manifold_vertices, 0u);
    // Both targets on the small meshes, where repair's corner cases live; the large scans take
    // the 10 % target only (a PN base of half a large scan is a fit of 50,000 faces, minutes
    // that test nothing the small ones do not).
    const std::vector<double> ratios = e.faces > 60000 ? std::vector<double>{0.1} : std::vector<double>{0.5, 0.1};
    for (Metric metric : {Metric::QEM, Metric::PN})
        for (double ratio : ratios) {
            const std::string what = e.path + (metric == Metric::PN ? " pn " : " qem ") + std::to_string(ratio);
            test::TestOptions o;
            o.metric = metric;
            o.target_ratio = ratio;
            // The default's candidates at 10 % of the inputs up to 30,000 faces; elsewhere the
            // stages alone (half the input, or a large one: minutes that test nothing more).
            if (ratio > 0.1 || e.faces > 30000) o.x().adaptive = false;
            SimplifyResult s;
            try {
                s = simplify(input, o);
            } catch (const Error& err) {
                ADD_FAILURE() << what << ": refused: " << err.what();
                continue;
            }
            expect_valid(s.mesh, what);
            ASSERT_TRUE(s.mesh.has_normals()) << what;
            EXPECT_LE(s.mesh.num_faces(), input.num_faces()) << what;
            if (s.report.stop == StopReason::Target) {
                EXPECT_LE(double(s.mesh.num_faces()), ratio * double(input.num_faces()) + 1) << what;
            }
            // Manifold wherever the input was: no non-manifold edge or vertex that the repaired
            // input did not have.
            const MeshInfo out = compute_info(s.mesh);
            EXPECT_LE(out.non_manifold_edges, repaired.non_manifold_edges) << what;
            if (repaired.manifold()) {
                EXPECT_TRUE(out.manifold()) << what;
                EXPECT_TRUE(!repaired.closed() || out.closed_up_to_creases()) << what;
            }
            if (metric == Metric::PN) {
                const TriangleMesh t = tessellate(s.mesh, 3, 0);
                expect_valid(t, what + " tessellated");
                EXPECT_EQ(t.num_faces(), 9 * s.mesh.num_faces()) << what;
            }
            MeasureOptions mo;
            mo.samples = 20000;
            const DistanceReport d = measure_distance(r.mesh, s.mesh, mo);
            EXPECT_TRUE(std::isfinite(d.max) && d.max >= d.rms && d.rms >= d.mean && d.mean >= 0) << what;
            EXPECT_LT(d.max, d.diagonal) << what;
        }
    RecordProperty("repair", rep.summary());
}

std::string name_of(const ::testing::TestParamInfo<Entry>& info) { return test::name_of_path(info.param.path); }

INSTANTIATE_TEST_SUITE_P(SharedData, DirtySet, ::testing::ValuesIn(manifest()), name_of);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(DirtySet);

}  // namespace
}  // namespace pnsimp
