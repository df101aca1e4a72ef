// `pnsimp view`: one self-contained page that carries the input and each base's PN export
// (what the browser test, tests/viewer, then draws), and the refusals before anything is written.
#include <gtest/gtest.h>

#include <boost/archive/iterators/binary_from_base64.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/simplify.h"
#include "test_util.h"

namespace pnsimp {
namespace {

using test::run_cli;
using test::TempDir;

std::string from_base64(std::string s) {
    using namespace boost::archive::iterators;
    using Decoder = transform_width<binary_from_base64<std::string::const_iterator>, 8, 6>;
    const std::size_t pad = std::count(s.end() - std::min<std::size_t>(2, s.size()), s.end(), '=');
    std::replace(s.begin(), s.end(), '=', 'A');
    std::string out(Decoder(s.cbegin()), Decoder(s.cend()));
    out.erase(out.size() - std::min(pad, out.size()));
    return out;
}

// The JSON of the page's <script id="pnsimp-data">.
nlohmann::json page_data(const std::string& page) {
    const std::string open = "<script id=\"pnsimp-data\" type=\"application/json\">";
    const std::size_t a = page.find(open), b = page.find("</script>", a);
    EXPECT_NE(a, std::string::npos);
    return nlohmann::json::parse(page.substr(a + open.size(), b - a - open.size()));
}

TEST(ViewCli, OnePageCarriesTheInputAndEachBasesPnExportByteForByte) {
    TempDir tmp;
    const TriangleMesh input = shapes::torus(48, 24);
    write_mesh(tmp.file("in.ply"), input);
    SimplifyOptions o;
    o.target_faces = 200;
    const TriangleMesh base = simplify(input, o).mesh;
    o.target_faces = 60;
    const TriangleMesh coarse = simplify(input, o).mesh;
    write_mesh(tmp.file("base.ply"), base);
    write_mesh(tmp.file("coarse.ply"), coarse);
    const auto r = run_cli("view '" + tmp.file("in.ply") + "' '" + tmp.file("base.ply") + "' '" + tmp.file("coarse.ply") + "' -o '" +
                           tmp.file("v.html") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string page = test::read_text(tmp.file("v.html"));
    EXPECT_EQ(page.find("http"), std::string::npos) << "nothing fetched from elsewhere";
    EXPECT_EQ(page.find("<script src"), std::string::npos);
    EXPECT_NE(page.find("getContext('webgl2'"), std::string::npos) << "the viewer's script is inlined";
    const nlohmann::json d = page_data(page);
    const std::string positions = from_base64(d["input"]["positions"]), indices = from_base64(d["input"]["indices"]);
    ASSERT_EQ(positions.size(), input.num_vertices() * 3 * sizeof(float));
    ASSERT_EQ(indices.size(), input.num_faces() * 3 * sizeof(std::uint32_t));
    float p7[3];
    std::memcpy(p7, positions.data() + 7 * 3 * sizeof(float), sizeof p7);
    EXPECT_EQ(p7[1], float(read_mesh(tmp.file("in.ply")).mesh.positions[7].y));
    ASSERT_EQ(d["bases"].size(), 2u);
    EXPECT_EQ(d["bases"][0]["name"], "base.ply");
    const TriangleMesh read_base = read_mesh(tmp.file("base.ply")).mesh, read_coarse = read_mesh(tmp.file("coarse.ply")).mesh;
    EXPECT_EQ(from_base64(d["bases"][0]["pn"]), pn_export_bytes(read_base));
    EXPECT_EQ(from_base64(d["bases"][1]["pn"]), pn_export_bytes(read_coarse));
    // The heat map: one distance per input vertex, the largest given, and the coarser base further.
    EXPECT_EQ(from_base64(d["bases"][0]["heat"]).size(), input.num_vertices() * sizeof(float));
    EXPECT_GT(d["bases"][0]["heat_max"].get<double>(), 0.0);
    EXPECT_GT(d["bases"][1]["heat_max"].get<double>(), d["bases"][0]["heat_max"].get<double>());
}

TEST(ViewCli, TakesALodManifestsLevelsAndEscapesNamesInsideTheScript) {
    TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::icosphere(3));
    // A name that would end or confuse the script element if written raw ("<!--", "<script").
    const std::string odd = tmp.file("a<!--<script>b.ply");
    write_mesh(odd, simplify(shapes::icosphere(3), [] {
                        SimplifyOptions o;
                        o.target_faces = 80;
                        return o;
                    }()).mesh);
    const auto lod = run_cli("lod '" + tmp.file("in.ply") + "' -o '" + tmp.file("s") + "' --levels 50%,10% -q");
    ASSERT_EQ(lod.exit_code, 0) << lod.err;
    const auto r = run_cli("view '" + tmp.file("in.ply") + "' '" + odd + "' --lod '" + tmp.file("s.json") + "' -o '" + tmp.file("v.html") + "' -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string page = test::read_text(tmp.file("v.html"));
    const nlohmann::json d = page_data(page);
    ASSERT_EQ(d["bases"].size(), 3u) << "the base given and the manifest's two levels";
    EXPECT_EQ(d["bases"][0]["name"], "a<!--<script>b.ply");
    EXPECT_EQ(d["bases"][1]["name"], "s_lod0.ply");
    EXPECT_NE(page.find("a\\u003c!--\\u003cscript>b.ply"), std::string::npos);
    EXPECT_EQ(page.find("a<!--"), std::string::npos);
}

TEST(ViewCli, RefusesBadArgumentsBeforeWritingAnything) {
    TempDir tmp;
    write_mesh(tmp.file("in.ply"), shapes::icosphere(2));
    test::write_text(tmp.file("bad.json"), "{\"levels\": 3}");
    struct Case {
        std::string args, message;
        int code;
    };
    const std::string in = " '" + tmp.file("in.ply") + "'", page = " -o '" + tmp.file("v.html") + "'";
    std::vector<Case> cases;
    cases.push_back({in + " -o '" + tmp.file("v.png") + "'", "view writes an HTML page", 2});
    cases.push_back({in + " '" + tmp.file("none.ply") + "'" + page, "none.ply: cannot open", 1});
    cases.push_back({in + " --lod '" + tmp.file("bad.json") + "'" + page, "not a pnsimp lod manifest", 1});
    cases.push_back({in + " -o '" + tmp.file("no/v.html") + "'", "does not exist", 1});
    for (const auto& c : cases) {
        const auto r = run_cli("view " + c.args);
        EXPECT_EQ(r.exit_code, c.code) << c.args;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
        EXPECT_FALSE(std::filesystem::exists(tmp.file("v.html")));
    }
}

}  // namespace
}  // namespace pnsimp
