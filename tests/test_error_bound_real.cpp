// --max-error on every mesh of the quality split of ../shared/data: at three bounds (PN: two),
// the output as it will be used (flat for qem, the PN surface at N = 4 for pn) measures within
// the bound, the reported error is the measurement's, and the output is not needlessly large —
// one collapse further breaks the bound, or the report says why the search stopped elsewhere.
// One test per mesh, so ctest spreads them over the cores.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"
#include "test_util.h"

namespace pnsimp {
namespace {

// The PN metric's search fits the base at every probe (about 17 per run): above this size the
// three runs take minutes each, so larger meshes are checked with qem only (the same search).
constexpr std::size_t kPNMaxFaces = 7000;

struct Entry {
    std::string path;
    std::size_t faces = 0;
    friend void PrintTo(const Entry& e, std::ostream* os) { *os << e.path << " (" << e.faces << " faces)"; }
};

std::vector<Entry> quality_split() {
    std::ifstream in(std::string(PNSIMP_SHARED_DATA) + "/manifest.json");
    if (!in) return {};
    std::vector<Entry> out;
    for (const auto& e : nlohmann::json::parse(in))
        if (e.at("split") == "quality") out.push_back({e.at("path").get<std::string>(), e.at("F").get<std::size_t>()});
    return out;
}

class QualitySplit : public ::testing::TestWithParam<Entry> {};

TEST_P(QualitySplit, MaxErrorHoldsIsMeasuredAndIsTight) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    GTEST_SKIP() << "release suite only (tens of measured probes per mesh); the sanitizers run Simplify.MaxErrorBound*";
#endif
    const Entry& e = GetParam();
    TriangleMesh in = read_mesh(std::string(PNSIMP_SHARED_DATA) + "/" + e.path).mesh;
    repair(in);  // as the CLI does
    const double diag = bounding_box(in.positions).diagonal();
    const SurfaceIndex index(in);
    for (Metric m : {Metric::QEM, Metric::PN}) {
        if (m == Metric::PN && e.faces > kPNMaxFaces) continue;
        // Three bounds for flat QEM; the PN metric's search fits the base at every probe, so it
        // takes the two looser ones (the tightest repeats what the others check, at most cost).
        const std::vector<double> bounds = m == Metric::QEM ? std::vector<double>{1e-3, 3e-3, 1e-2} : std::vector<double>{3e-3, 1e-2};
        for (double rel : bounds) {
            SCOPED_TRACE(e.path + (m == Metric::QEM ? " qem " : " pn ") + std::to_string(rel));
            test::TestOptions o;
            o.metric = m;
            o.max_error = rel * diag;
            o.error_samples = 20000;
            const SimplifyResult r = simplify(in, o);
            ASSERT_TRUE(r.report.measured);
            if (!r.report.max_error_met) {
                // Only possible when the input itself, used as a PN surface, is off by more.
                EXPECT_EQ(m, Metric::PN);
                EXPECT_EQ(r.report.collapses, 0u);
                EXPECT_GT(r.report.measured_max, o.max_error);
                continue;
            }
            EXPECT_LE(r.report.measured_max, o.max_error);
            // The reported error is what pnsimp measure reports for the output as used.
            MeasureOptions mo;
            mo.samples = o.error_samples;
            const TriangleMesh used = m == Metric::QEM ? r.mesh : tessellate(r.mesh, o.error_factor, 0);
            const DistanceReport d = measure_distance(in, index, used, mo);
            EXPECT_NEAR(d.max, r.report.measured_max, 1e-9 * diag);
            EXPECT_NEAR(d.rms, r.report.measured_rms, 1e-9 * diag);
            // Tight: an output one collapse further, or with at most 2 % fewer faces, measured above
            // the bound, or the report says why not.
            if (r.report.stop == StopReason::ErrorBound) {
                const std::size_t faces = r.mesh.num_faces();
                if (r.report.error_bound_stop != "one more collapse breaks the bound") {
                    EXPECT_EQ(r.report.error_bound_stop, "an output at most 2 % smaller breaks the bound");
                    EXPECT_GE(double(r.report.over_faces), 0.98 * double(faces));
                }
                EXPECT_LT(r.report.over_faces, faces);
                EXPECT_GT(r.report.over_error, o.max_error);
            } else {
                EXPECT_EQ(r.report.error_bound_stop, "the face target or the last legal collapse came first");
            }
        }
    }
}

std::string name_of(const ::testing::TestParamInfo<Entry>& info) { return test::name_of_path(info.param.path); }

INSTANTIATE_TEST_SUITE_P(SharedData, QualitySplit, ::testing::ValuesIn(quality_split()), name_of);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(QualitySplit);

}  // namespace
}  // namespace pnsimp
