// Robustness of the tool as a whole: interruption, the repair front end on the command line,
// resource bounds.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <thread>

#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "pnsimp/pn_surface.h"
#include "test_util.h"

extern char** environ;

namespace pnsimp {
namespace {

using test::run_cli;
using test::TempDir;
namespace fs = std::filesystem;

// Starts the CLI with these arguments, stdout and stderr to files; returns its pid.
pid_t spawn_cli(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    std::string bin = PNSIMP_CLI;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    EXPECT_EQ(posix_spawn(&pid, PNSIMP_CLI, &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    return pid;
}

// Waits up to `seconds` for the child; returns its wait status, or -1 on timeout (then kills it).
int wait_for(pid_t pid, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
        if (waitpid(pid, &status, WNOHANG) == pid) return status;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return -1;
}

std::vector<std::string> leftovers(const fs::path& dir, const std::string& name) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().rfind("." + name + ".tmp", 0) == 0) found.push_back(e.path().string());
    return found;
}

TEST(Interrupt, SignalDuringSimplifyExitsPromptlyAndLeavesNoPartialOutput) {
    TempDir tmp;
    write_mesh(tmp.file("big.ply"), shapes::torus(600, 400));  // 480,000 faces: a run of several seconds
    test::write_text(tmp.file("kept.ply"), "old");
    struct Case {
        int sig;
        std::string output;
        bool existed;
    };
    for (const Case& c : {Case{SIGINT, "out.ply", false}, Case{SIGTERM, "kept.ply", true}}) {
        const pid_t pid = spawn_cli({"simplify", tmp.file("big.ply"), "-o", tmp.file(c.output), "--ratio", "0.01", "--metric", "pn",
                                     "--tessellate", "4", "--tessellated-output", tmp.file("tess_" + c.output)},
                                    tmp.file("o.txt"), tmp.file("e.txt"));
        std::this_thread::sleep_for(std::chrono::milliseconds(1200));
        ASSERT_EQ(waitpid(pid, nullptr, WNOHANG), 0) << "the run ended before the signal: make the input larger";
        const auto sent = std::chrono::steady_clock::now();
        kill(pid, c.sig);
        const int status = wait_for(pid, 5.0);
        const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
        ASSERT_NE(status, -1) << "no exit within 5 s of the signal";
        ASSERT_TRUE(WIFEXITED(status));
        EXPECT_EQ(WEXITSTATUS(status), 128 + c.sig);
        EXPECT_LT(took, 1.0);
        EXPECT_NE(test::read_text(tmp.file("e.txt")).find("interrupted"), std::string::npos);
        if (c.existed) EXPECT_TRUE(test::read_text(tmp.file(c.output)) == "old");
        else EXPECT_FALSE(fs::exists(tmp.file(c.output)));
        EXPECT_FALSE(fs::exists(tmp.file("tess_" + c.output)));
        EXPECT_TRUE(leftovers(tmp.path(), c.output).empty());
        EXPECT_TRUE(leftovers(tmp.path(), "tess_" + c.output).empty());
    }
}

// An output that names an input, or another output, is refused before any work, and the file
// stays byte for byte: a typo in -o must not cost the user their mesh.
TEST(OutputsCli, AnOutputThatWouldReplaceAnInputOrAnotherOutputIsRefusedBeforeAnyWork) {
    TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::torus(24, 12));
    const std::string in = tmp.file("in.ply"), before = test::read_text(in);
    fs::create_symlink(in, tmp.file("link.ply"));
    fs::create_hard_link(in, tmp.file("hard.ply"));
    fs::create_directory(tmp.file("sub"));
    const std::string q = "'" + in + "'";
    struct Case {
        std::string args, names;
        int code;
    };
    const std::vector<Case> cases = {
        {"simplify " + q + " -o " + q + " --faces 100", "is the input", 2},
        {"simplify " + q + " -o '" + tmp.file("link.ply") + "' --faces 100", "is the input", 2},
        {"simplify " + q + " -o '" + tmp.file("hard.ply") + "' --faces 100", "is the input", 2},
        {"simplify " + q + " -o '" + tmp.file("sub/../in.ply") + "' --faces 100", "is the input", 2},
        {"simplify " + q + " -o '" + tmp.file("a.ply") + "' --tessellate 2 --tessellated-output '" + tmp.file("a.ply") +
             "' --faces 100",
         "named for two outputs", 2},
        {"simplify " + q + " -o '" + tmp.file("a.xyz") + "' --faces 100", "unknown mesh format '.xyz'", 1},
        {"simplify " + q + " -o '" + tmp.path().string() + "' --faces 100", "is a folder", 1},
        {"tessellate " + q + " -o " + q + " --factor 2", "is the input", 2},
        {"features " + q + " -o " + q, "is the input", 2},
        {"measure " + q + " " + q + " --per-vertex " + q, "is the input", 2},
    };
    for (const Case& c : cases) {
        const auto r = run_cli(c.args);
        EXPECT_EQ(r.exit_code, c.code) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.names), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_EQ(test::read_text(in), before) << c.args;
    }
    EXPECT_FALSE(fs::exists(tmp.file("a.ply")));
    EXPECT_FALSE(fs::exists(tmp.file("a.xyz")));
    // lod's level files: an input named as the first of them is refused too.
    fs::copy_file(in, tmp.file("x_lod0.ply"));
    const auto lod = run_cli("lod '" + tmp.file("x_lod0.ply") + "' -o '" + tmp.file("x") + "' --levels 50%,10%");
    EXPECT_EQ(lod.exit_code, 2) << lod.err;
    EXPECT_NE(lod.err.find("is the input"), std::string::npos) << lod.err;
    EXPECT_EQ(test::read_text(tmp.file("x_lod0.ply")), before);
    EXPECT_FALSE(fs::exists(tmp.file("x.json")));
    // Another name in the same folder is written.
    const auto ok = run_cli("simplify " + q + " -o '" + tmp.file("b.ply") + "' --faces 100 -q");
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
    EXPECT_EQ(read_mesh(tmp.file("b.ply")).mesh.num_faces(), 100u);
}

TEST(RepairCli, RepairsByDefaultAndRefusesWithNoRepair) {
    TempDir tmp;
    // A cube as a soup of 12 separate triangles: needs welding.
    const TriangleMesh c = shapes::cube_grid(2);
    const TriangleMesh soup = test::soup_of(c);
    write_mesh(tmp.file("soup.obj"), soup);
    const auto ok = run_cli("simplify '" + tmp.file("soup.obj") + "' -o '" + tmp.file("a.ply") + "' --faces 24 --json");
    ASSERT_EQ(ok.exit_code, 0) << ok.err;
    EXPECT_NE(ok.out.find("\"welded_vertices\": " + std::to_string(soup.num_vertices() - c.num_vertices())), std::string::npos)
        << ok.out;
    const TriangleMesh out = read_mesh(tmp.file("a.ply")).mesh;
    const MeshInfo info = compute_info(out);
    EXPECT_EQ(test::welded_boundary_edges(out), 0u) << "closed where its creases' split vertices are welded";
    EXPECT_TRUE(info.manifold());
    EXPECT_LE(info.faces, 24u);
    const auto refused = run_cli("simplify '" + tmp.file("soup.obj") + "' -o '" + tmp.file("b.ply") + "' --faces 24 --no-repair");
    EXPECT_EQ(refused.exit_code, 1);
    EXPECT_NE(refused.err.find("needs repair"), std::string::npos) << refused.err;
    EXPECT_NE(refused.err.find("soup.obj"), std::string::npos);
    EXPECT_FALSE(fs::exists(tmp.file("b.ply")));
}

// simplify -> tessellate on the command line gives the PN surface simplify measured: the base's
// own normals by default, its split creases watertight through the float32 file.
TEST(TessellateCli, UsesTheBasesNormalsAndItsSplitCreases) {
    TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::dome_cylinder(48));
    const auto s = run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("base.ply") + "' --faces 300 --crease-angle 40 --json");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    const auto report = nlohmann::json::parse(s.out);
    EXPECT_GT(report["crease_copies"].get<std::size_t>(), 0u) << "the rim is stored as split vertices";
    const TriangleMesh base = read_mesh(tmp.file("base.ply")).mesh;
    ASSERT_TRUE(base.has_normals());
    const TriangleMesh expected = tessellate(base, 4, 1, 0.0);
    for (const std::string& flags : {std::string(), std::string(" --angle-weighted-normals")}) {
        const auto t = run_cli("tessellate '" + tmp.file("base.ply") + "' -o '" + tmp.file("t.ply") + "' --factor 4" + flags);
        ASSERT_EQ(t.exit_code, 0) << t.err;
        TriangleMesh got = read_mesh(tmp.file("t.ply")).mesh;
        ASSERT_EQ(got.num_vertices(), expected.num_vertices());
        double worst = 0;
        for (std::size_t v = 0; v < got.num_vertices(); ++v) worst = std::max(worst, norm(got.positions[v] - expected.positions[v]));
        if (flags.empty()) EXPECT_LT(worst, 1e-6) << "the file's normals define the surface";
        else EXPECT_GT(worst, 1e-5) << "recomputed normals give another surface";
        RepairOptions weld;
        weld.orient = false;
        repair(got, weld);
        EXPECT_TRUE(compute_info(got).closed()) << flags << ": both sides of each crease meet";
    }
}

// --qem-trial on the command line: the report and the JSON say which base was kept and the two
// RMS figures it chose by; with --max-error it is refused before any file is written.
TEST(SimplifyCli, QemTrialReportsItsChoiceAndRefusesAnErrorBound) {
    TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::torus(60, 30));
    const auto j = run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("a.ply") + "' --faces 300 --qem-trial --json");
    ASSERT_EQ(j.exit_code, 0) << j.err;
    const auto report = nlohmann::json::parse(j.out);
    const auto& q = report["candidates"];
    ASSERT_TRUE(q.is_object()) << j.out;
    std::map<std::string, nlohmann::json> tried;
    for (const auto& c : q["tried"]) tried[c["name"].get<std::string>()] = c;
    ASSERT_EQ(tried.size(), 2u) << "without creases: the PN metric's base and flat QEM's";
    const double pn = tried.at("pn")["rms"].get<double>(), qem = tried.at("qem")["rms"].get<double>();
    EXPECT_GT(pn, 0);
    EXPECT_GT(qem, 0);
    // The lower RMS is kept; a near tie (within 5 %) goes to the lower maximum of the same check.
    const bool tie = q["near_tie"].get<bool>();
    EXPECT_EQ(tie, std::max(pn, qem) <= 1.05 * std::min(pn, qem));
    const auto max_of = [&](const char* k) { return tried.at(k).value("max", 0.0); };
    const bool take_qem = tie ? max_of("qem") < max_of("pn") : qem < pn;
    if (tie) {
        EXPECT_GT(std::min(max_of("pn"), max_of("qem")), 0.0);
    }
    EXPECT_EQ(q["kept"].get<std::string>(), take_qem ? "qem" : "pn");
    const auto text = run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("b.ply") + "' --faces 300 --qem-trial");
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_NE(text.err.find("candidates    RMS of each placed PN surface"), std::string::npos) << text.err;
    // The default measures flat QEM's own output and tries the candidates only where its PN
    // surface is not within 0.8x of that RMS.
    const auto d = nlohmann::json::parse(
        run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("c.ply") + "' --faces 300 --json").out);
    ASSERT_TRUE(d["flat_reference"].is_object()) << d.dump();
    const double flat_rms = d["flat_reference"]["rms"].get<double>();
    EXPECT_GT(flat_rms, 0.0);
    if (d["candidates"].is_null()) {
        const auto& fit = d["fit"];
        EXPECT_LE(fit[fit["kept"].get<bool>() ? "rms_after" : "rms_before"].get<double>(), 0.8 * flat_rms) << d.dump();
    } else {
        EXPECT_GT(d["candidates"]["tried"][0]["rms"].get<double>(), 0.8 * flat_rms) << d.dump();
        EXPECT_EQ(d["candidates"]["tried"][0]["name"], "pn");
    }
    const auto bad = run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("d.ply") + "' --faces 300 --qem-trial --max-error 0.01");
    EXPECT_EQ(bad.exit_code, 2) << "a usage error";
    EXPECT_NE(bad.err.find("QEM trial"), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(tmp.file("d.ply")));
}

// --hausdorff-pass on the command line: the JSON gives the check's figures before and after
// (kept: a lower maximum for at most 1 % more RMS; undone: the same figures), the text report a
// line; with --max-error or --metric qem it is refused before any file is written.
TEST(SimplifyCli, HausdorffPassReportsItsFiguresAndRefusesWhatItCannotDo) {
    TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::dome_cylinder(48));
    const auto j = run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("a.ply") + "' --faces 200 --hausdorff-pass --json");
    ASSERT_EQ(j.exit_code, 0) << j.err;
    const auto h = nlohmann::json::parse(j.out)["hausdorff_pass"];
    ASSERT_TRUE(h.is_object()) << j.out;
    const double before = h["max_before"].get<double>(), after = h["max_after"].get<double>();
    EXPECT_GT(before, 0);
    if (h["kept"].get<bool>()) {
        EXPECT_LT(after, before);
        EXPECT_LE(h["rms_after"].get<double>(), 1.01 * h["rms_before"].get<double>());
    } else {
        EXPECT_EQ(after, before);
    }
    // The default's pass aims for flat QEM's own maximum, the one it measured.
    const auto root = nlohmann::json::parse(j.out);
    ASSERT_TRUE(root["flat_reference"].is_object());
    EXPECT_EQ(h["trial_flat_max"].get<double>(), root["flat_reference"]["max"].get<double>());
    const auto text = run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("b.ply") + "' --faces 200 --hausdorff-pass");
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_NE(text.err.find("hausdorff     maximum of the check"), std::string::npos) << text.err;
    for (const std::string& flags : {std::string(" --max-error 0.01"), std::string(" --metric qem")}) {
        const auto bad = run_cli("simplify '" + tmp.file("in.ply") + "' -o '" + tmp.file("d.ply") + "' --faces 200 --hausdorff-pass" + flags);
        EXPECT_EQ(bad.exit_code, 2) << flags << ": a usage error";
        EXPECT_NE(bad.err.find("Hausdorff pass"), std::string::npos) << bad.err;
        EXPECT_FALSE(fs::exists(tmp.file("d.ply")));
    }
}

TEST(ResourceBounds, MaxMemoryIsABudgetRefusedBeforeWorkOnlyWhereNothingFits) {
    TempDir tmp;
    // 40,000 faces to 1000: estimates (src/pipeline/memory_budget.cpp) of 140.5 MiB for pn (140.4
    // with the small tree, 128.2 without the default's candidates), 87.9 for qem measured, 87.4
    // unmeasured, 320 for pn with --max-error; measured peaks 82.5 to 82.9 MiB.
    write_mesh(tmp.file("t.ply"), shapes::torus(200, 100));
    const std::string base = "simplify '" + tmp.file("t.ply") + "' -o '" + tmp.file("o.ply") + "' --faces 1000";
    const auto refused = run_cli(base + " -q --max-memory 120");
    EXPECT_EQ(refused.exit_code, 2);
    EXPECT_NE(refused.err.find(tmp.file("t.ply") + ": simplifying 40000 faces needs about 128 MiB even with the small "
                               "closest-point tree, above the memory budget of 120 MiB"),
              std::string::npos)
        << refused.err;
    EXPECT_FALSE(fs::exists(tmp.file("o.ply")));
    EXPECT_EQ(run_cli(base + " -q --max-memory 120 --metric qem").exit_code, 0);
    const auto lean = run_cli(base + " --max-memory 130");
    EXPECT_EQ(lean.exit_code, 0) << lean.err;
    EXPECT_NE(lean.err.find("memory        about 128 MiB estimated within the budget of 130, with the small closest-point tree, "
                            "flat QEM's candidates left out"),
              std::string::npos)
        << lean.err;
    const auto roomy = run_cli(base + " --max-memory 141");
    EXPECT_NE(roomy.err.find("memory        about 140 MiB estimated within the budget of 141, with the fast closest-point tree\n"),
              std::string::npos)
        << roomy.err;
    EXPECT_EQ(run_cli(base + " -q --max-memory 87.5 --metric qem --no-measure").exit_code, 0);
    EXPECT_EQ(run_cli(base + " -q --max-memory 87.5 --metric qem").exit_code, 2);
    EXPECT_EQ(run_cli(base + " -q --max-memory 310 --max-error 0.01").exit_code, 2);
}

}  // namespace
}  // namespace pnsimp
