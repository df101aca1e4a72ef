// pnsimp lod: the level chain, its manifest and its files.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "test_util.h"

using namespace pnsimp;

namespace {

nlohmann::json run_lod(const test::TempDir& tmp, const std::string& args) {
    const auto r = test::run_cli("lod '" + tmp.file("in.ply") + "' -o '" + tmp.file("chain") + "' --error-samples 60000 --json " + args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
}

// Each level's reported error equals an independent measurement of its file against the input,
// as used (PN at N = 4, or flat).
void check_levels(const nlohmann::json& m, const TriangleMesh& in, bool pn) {
    ASSERT_TRUE(m.contains("levels"));
    std::size_t previous = in.num_faces() + 1, total = 0;
    MeasureOptions mo;
    mo.samples = 60000;
    for (const auto& level : m["levels"]) {
        const std::size_t faces = level["faces"];
        EXPECT_LT(faces, previous);
        previous = faces;
        total += faces;
        const TriangleMesh base = read_mesh(level["file"].get<std::string>()).mesh;
        EXPECT_EQ(base.num_faces(), faces);
        const DistanceReport d = measure_distance(in, pn ? tessellate(base, 4, 1) : base, mo);
        // The file stores float32 coordinates: the measurement of the file differs from the
        // in-memory one by rounding only.
        EXPECT_NEAR(d.max, level["error"]["max"].get<double>(), 1e-5 * d.diagonal) << level.dump();
        EXPECT_NEAR(d.rms, level["error"]["rms"].get<double>(), 1e-5 * d.diagonal) << level.dump();
    }
    EXPECT_EQ(read_mesh(m["glb"].get<std::string>()).mesh.num_faces(), total);  // every level, one mesh each
}

}  // namespace

TEST(Lod, LevelsByFractionDecreaseAndReportTheirMeasuredError) {
    test::TempDir tmp;
    const TriangleMesh in = shapes::dome_cylinder(32);
    write_mesh(tmp.file("in.ply"), in);
    const auto m = run_lod(tmp, "--levels 1%,20%,5%");
    ASSERT_EQ(m["levels"].size(), 3u);
    EXPECT_EQ(m["levels"][0]["target_fraction"], 0.2);  // finest first
    check_levels(m, read_mesh(tmp.file("in.ply")).mesh, true);
    EXPECT_TRUE(std::filesystem::exists(tmp.file("chain.json")));
}

TEST(Lod, LevelsByErrorStayWithinTheirBounds) {
    test::TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::dome_cylinder(32));
    const TriangleMesh in = read_mesh(tmp.file("in.ply")).mesh;
    const auto m = run_lod(tmp, "--metric qem --errors 0.02,0.005");
    ASSERT_EQ(m["levels"].size(), 2u);
    for (const auto& level : m["levels"])
        EXPECT_LE(level["error"]["max_rel"].get<double>(), level["max_error_rel"].get<double>());
    check_levels(m, in, false);
}

TEST(Lod, RefusesBadListsAndWritesNothing) {
    test::TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::dome_cylinder(16));
    for (const char* bad : {"--levels 5%,x", "--levels 150%", "--errors 1%", "--levels 5% --errors 0.01", ""}) {
        const auto r = test::run_cli("lod '" + tmp.file("in.ply") + "' -o '" + tmp.file("chain") + "' " + bad);
        EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(tmp.file("chain.json")));
    EXPECT_FALSE(std::filesystem::exists(tmp.file("chain.glb")));
}
