// Helpers shared by the tests: a private temporary folder, running the CLI, finding shared data.
#pragma once
#include <gtest/gtest.h>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include <optional>

#include "pnsimp/errors.h"
#include "pnsimp/expert.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"

namespace pnsimp::test {

namespace fs = std::filesystem;

/// The message of the pnsimp::Error that f() throws, its kind checked; a test failure (and an
/// empty message) where f() throws nothing.
template <class F>
std::string error_of(F&& f, ErrorKind kind) {
    try {
        f();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), kind) << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no pnsimp::Error thrown";
    return {};
}

/// Real-mesh tests skip inputs above this many faces in sanitizer builds (they run 10–20× slower
/// there); the release suite runs them all.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr std::size_t kSanitizerMaxFaces = 60000;
#else
constexpr std::size_t kSanitizerMaxFaces = SIZE_MAX;
#endif

/// SimplifyOptions with the research knobs beside them, and the library's defaults of before
/// repair and the measurement moved into simplify(): no repair, no measurement (tests that want
/// them set them). x() starts the knobs from the quality's own.
struct TestOptions : SimplifyOptions {
    TestOptions() {
        repair.reset();
        measure = false;
    }
    ExpertOptions& x() {
        if (!expert) expert = expert_options(*this);
        return *expert;
    }
    std::optional<ExpertOptions> expert;
};
inline SimplifyResult simplify(const TriangleMesh& m, const TestOptions& o) {
    return o.expert ? pnsimp::simplify(m, o, *o.expert) : pnsimp::simplify(m, static_cast<const SimplifyOptions&>(o));
}
inline SimplifyResult simplify(TriangleMesh&& m, const TestOptions& o) {
    return o.expert ? pnsimp::simplify(std::move(m), o, *o.expert)
                    : pnsimp::simplify(std::move(m), static_cast<const SimplifyOptions&>(o));
}

/// The default on a small faceted part (a cube of 10 × 10 squares a side, to 12 faces: flat QEM is
/// exact there, so the candidates run), on one thread, where flat QEM's own collapses follow the
/// first ones, and on two, where they run beside them.
struct OneAndTwoThreads {
    SimplifyResult one, two;
};
inline OneAndTwoThreads cube_on_one_and_two_threads(bool measure) {
    const TriangleMesh cube = shapes::cube_grid(10, 2.0);
    SimplifyOptions o;
    o.target_faces = 12;
    o.measure = measure;
    o.threads = 1;
    OneAndTwoThreads r{simplify(cube, o), {}};
    o.threads = 2;
    r.two = simplify(cube, o);
    return r;
}

/// The report's figures of candidate `name` (rms, max 0: not among the candidates or not measured).
inline SimplifyReport::CandidateReport candidate(const SimplifyReport& s, const std::string& name) {
    for (const auto& c : s.candidates)
        if (c.name == name) return c;
    return {name, 0, 0};
}

/// Boundary edges left after welding equal positions: 0 for a watertight tessellation of a
/// closed base (split creases included).
inline std::size_t welded_boundary_edges(TriangleMesh m) {
    m.uvs.clear();  // geometry only: repair keeps attribute seams
    m.uvs1.clear();
    m.colors.clear();
    RepairOptions ro;
    ro.orient = false;
    repair(m, ro);
    return compute_info(m).boundary_edges;
}

/// A gtest parameter name made of a data path: every character that is not a letter or digit
/// becomes '_' ("scan/bunny.off" -> "scan_bunny_off").
inline std::string name_of_path(std::string s) {
    for (char& c : s)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return s;
}

/// The same triangles as a polygon soup: every triangle with three vertices of its own.
inline TriangleMesh soup_of(const TriangleMesh& mesh) {
    TriangleMesh soup;
    for (const Triangle& t : mesh.triangles) {
        const auto b = std::uint32_t(soup.positions.size());
        for (auto v : t) soup.positions.push_back(mesh.positions[v]);
        soup.triangles.push_back({b, b + 1, b + 2});
    }
    return soup;
}

/// A fresh folder under the system temp dir, removed when the object dies.
class TempDir {
public:
    TempDir() {
        std::random_device rd;
        path_ = fs::temp_directory_path() / ("pnsimp-test-" + std::to_string(rd()) + std::to_string(rd()));
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    std::string file(const std::string& name) const { return (path_ / name).string(); }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}
inline std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

struct CliResult {
    int exit_code = -1;  ///< exit status, or 128 + signal
    std::string out, err;
};

/// Runs the pnsimp binary with `args` (already shell-quoted as needed).
inline CliResult run_cli(const std::string& args) {
    TempDir tmp;
    const std::string o = tmp.file("stdout"), e = tmp.file("stderr");
    const std::string cmd = std::string("'") + PNSIMP_CLI + "' " + args + " >'" + o + "' 2>'" + e + "' </dev/null";
    const int status = std::system(cmd.c_str());
    CliResult r;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
    r.out = read_text(o);
    r.err = read_text(e);
    return r;
}

/// ../shared/data beside the project, or empty when this machine has none.
inline std::string shared_data() {
    const fs::path p(PNSIMP_SHARED_DATA);
    std::error_code ec;
    return fs::is_directory(p, ec) ? fs::canonical(p).string() : std::string();
}

#define PNSIMP_REQUIRE_SHARED_DATA()                                                       \
    do {                                                                                   \
        if (pnsimp::test::shared_data().empty())                                           \
            GTEST_SKIP() << "../shared/data is absent on this machine; skipping real-mesh test"; \
    } while (0)

}  // namespace pnsimp::test
