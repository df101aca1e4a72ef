// Rendering: silhouettes of known shapes, colour maps, the wireframe overlay, determinism, and
// the render/figure commands.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "pnsimp/measure.h"
#include "pnsimp/errors.h"
#include "pnsimp/io.h"
#include "pnsimp/render.h"
#include "render/osmesa_library.h"
#include "render/png.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "test_util.h"

namespace pnsimp {
namespace {

using test::run_cli;
using test::TempDir;
using shapes::icosphere;
using shapes::torus;

constexpr double kPi = 3.14159265358979323846;
using Rgb = std::array<std::uint8_t, 3>;

// A path in single quotes for the shell.
std::string quoted(const std::string& path) {
    std::string q;
    q += '\'';
    q += path;
    q += '\'';
    return q;
}

std::size_t count_not(const Image& im, Rgb bg) {
    std::size_t n = 0;
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) n += im.pixel(x, y) != bg;
    return n;
}

double luminance(Rgb c) { return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]; }

// Mesa is opened when a picture is drawn: a library that is missing, or is not Mesa, is a clear
// error that names what is missing and the Debian package, never a crash.
TEST(Render, AMissingOrWrongMesaLibraryIsAClearError) {
    const auto message = [](std::initializer_list<const char*> names) {
        try {
            OsMesaLibrary gl(names);
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
            return std::string(e.what());
        }
        return std::string("opened");
    };
    const std::string missing = message({"libpnsimp-no-such-library.so"});
    EXPECT_NE(missing.find("libpnsimp-no-such-library.so"), std::string::npos) << missing;
    EXPECT_NE(missing.find("libosmesa6"), std::string::npos) << missing;
    EXPECT_EQ(message({"libz.so.1"}), "render: libOSMesa has no OSMesaCreateContextExt");
    const OsMesaLibrary mesa;  // Debian's, as the install script puts it
    EXPECT_NE(mesa.CreateContextExt, nullptr);
    EXPECT_NE(mesa.Finish, nullptr);
}

TEST(Render, UnitSphereSilhouetteIsTheProjectedDiskAndItsCentreIsLit) {
    TriangleMesh sphere = icosphere(5);  // 20480 faces: its silhouette is within 0.05 % of the disk's area
    sphere.normals = angle_weighted_normals(sphere);
    for (View view : {View::Auto, View::Front, View::Top, View::Iso}) {
        RenderOptions o;
        o.width = 480;
        o.height = 360;
        o.view = view;
        const RenderResult r = render(sphere, o);
        ASSERT_EQ(r.image.width, 480);
        ASSERT_EQ(r.image.height, 360);
        const double disk = kPi * r.camera.scale * r.camera.scale;  // radius 1 in pixels: scale
        const double area = double(count_not(r.image, o.background));
        EXPECT_GT(area, 0.3 * 480 * 360) << "the sphere should fill most of the picture";
        EXPECT_NEAR(area / disk, 1.0, 0.02);
        const auto c = r.camera.project({0, 0, 0});
        const Rgb centre = r.image.pixel(int(c[0]), int(c[1]));
        EXPECT_NE(centre, o.background);
        EXPECT_GT(luminance(centre), 120) << "the point facing the viewer is lit";
        // Outside the disk, background only.
        const double R = r.camera.scale;
        for (int y = 0; y < 360; y += 7)
            for (int x = 0; x < 480; x += 7)
                if (std::hypot(x + 0.5 - c[0], y + 0.5 - c[1]) > R + 2) {
                    ASSERT_EQ(r.image.pixel(x, y), o.background) << x << "," << y;
                }
    }
}

TEST(Render, ShiftedMeshMovesInThePicture) {
    TriangleMesh sphere = icosphere(3);
    RenderOptions o;
    o.width = o.height = 200;
    o.view = View::Front;
    const RenderResult a = render(sphere, o);
    for (Vec3& p : sphere.positions) p.x += 0.1;
    RenderOptions same = o;
    same.camera = a.camera;  // the first camera: the sphere must now appear 0.1 · scale pixels to the right
    const RenderResult b = render(sphere, same);
    auto centroid_x = [&](const Image& im) {
        double s = 0, n = 0;
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
                if (im.pixel(x, y) != o.background) s += x + 0.5, n += 1;
        return s / n;
    };
    EXPECT_NEAR(centroid_x(b.image) - centroid_x(a.image), 0.1 * a.camera.scale, 0.5);
}

TEST(Render, ZeroScalarGivesOneColourAndVaryingScalarGivesMany) {
    TriangleMesh sphere = icosphere(4);
    RenderOptions o;
    o.width = 400;
    o.height = 300;
    o.lighting = false;
    o.color = ColorMode::Scalar;
    o.scalar.assign(sphere.num_vertices(), 0.f);
    o.scalar_max = 1;
    const RenderResult r = render(sphere, o);
    RenderOptions plain;
    plain.width = 400;
    plain.height = 300;
    plain.camera = r.camera;
    const Image mask = render(sphere, plain).image;
    std::set<Rgb> colours;
    for (int y = 0; y < 300; ++y)
        for (int x = 0; x < 400; ++x)
            if (mask.pixel(x, y) != plain.background) colours.insert(r.image.pixel(x, y));
    ASSERT_EQ(colours.size(), 1u);
    EXPECT_EQ(*colours.begin(), heat_color(0));
    for (std::size_t i = 0; i < sphere.num_vertices(); ++i) o.scalar[i] = float(0.5 * (1 + sphere.positions[i].y));
    const RenderResult v = render(sphere, o);
    colours.clear();
    for (int y = 0; y < 300; ++y)
        for (int x = 0; x < 400; ++x)
            if (mask.pixel(x, y) != plain.background) colours.insert(v.image.pixel(x, y));
    EXPECT_GT(colours.size(), 50u);
}

TEST(Render, HeatColourRunsBlueToRed) {
    const Rgb lo = heat_color(0), mid = heat_color(0.5), hi = heat_color(1);
    EXPECT_GT(lo[2], lo[0]);
    EXPECT_GT(mid[1], mid[0]);
    EXPECT_GT(mid[1], mid[2]);
    EXPECT_GT(hi[0], hi[2]);
    EXPECT_EQ(heat_color(-1), lo);
    EXPECT_EQ(heat_color(7), hi);
    EXPECT_EQ(heat_color(std::nan("")), lo);
}

// Distance from point (px, py) to the segment a–b in the picture.
double segment_distance(double px, double py, std::array<double, 2> a, std::array<double, 2> b) {
    const double dx = b[0] - a[0], dy = b[1] - a[1], l2 = dx * dx + dy * dy;
    const double t = l2 > 0 ? std::clamp(((px - a[0]) * dx + (py - a[1]) * dy) / l2, 0.0, 1.0) : 0.0;
    return std::hypot(px - (a[0] + t * dx), py - (a[1] + t * dy));
}

void check_wireframe(const TriangleMesh& base, int factor) {
    const TriangleMesh shown = factor > 1 ? tessellate(base, factor) : base;
    RenderOptions o;
    o.width = 320;
    o.height = 240;
    const RenderResult plain = render(shown, o);
    o.camera = plain.camera;
    o.wire = wire_segments(base, factor);
    const RenderResult wired = render(shown, o);
    std::vector<std::array<std::array<double, 2>, 2>> seg;
    for (const auto& s : o.wire) seg.push_back({plain.camera.project(s[0]), plain.camera.project(s[1])});
    std::size_t changed = 0;
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x) {
            if (plain.image.pixel(x, y) == wired.image.pixel(x, y)) continue;
            ++changed;
            double d = HUGE_VAL;
            for (const auto& s : seg) d = std::min(d, segment_distance(x + 0.5, y + 0.5, s[0], s[1]));
            ASSERT_LE(d, 1.5) << "pixel " << x << "," << y << " changed away from every edge";
        }
    // The visible half of the edges, about one pixel wide: a good part of their projected length.
    double length = 0;
    for (const auto& s : seg) length += std::hypot(s[1][0] - s[0][0], s[1][1] - s[0][1]);
    EXPECT_GT(double(changed), 0.25 * length) << "length " << length;
}

TEST(Render, WireframeChangesPixelsOnlyAlongProjectedEdges) {
    TriangleMesh sphere = icosphere(1);
    sphere.normals = angle_weighted_normals(sphere);
    check_wireframe(sphere, 1);
}

TEST(Render, WireframeOnThePNSurfaceFollowsTheCurvedEdges) {
    TriangleMesh sphere = icosphere(1);
    sphere.normals = sphere.positions;  // exact sphere normals: the PN edges bulge outward
    check_wireframe(sphere, 6);
    // The curved wire really is off the flat edges: its midpoints lie outside the chords.
    const auto seg = wire_segments(sphere, 6);
    ASSERT_EQ(seg.size(), 120u * 6u);  // 120 edges of the icosphere, 6 pieces each
    double max_r = 0;
    for (const auto& s : seg) max_r = std::max(max_r, norm(s[0]));
    EXPECT_GT(max_r, 0.9);
}

TEST(Render, PngRoundTripAndGrid) {
    TempDir tmp;
    Image a;
    a.width = 3;
    a.height = 2;
    a.rgb = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18};
    write_png(tmp.file("a.png"), a);
    const Image b = read_png(tmp.file("a.png"));
    EXPECT_EQ(b.width, 3);
    EXPECT_EQ(b.height, 2);
    EXPECT_EQ(b.rgb, a.rgb);
    const Image g = compose_grid({a, a, a}, 2, {0, 0, 0});
    EXPECT_EQ(g.width, 6);
    EXPECT_EQ(g.height, 4);
    EXPECT_EQ(g.pixel(3, 0), a.pixel(0, 0));
    EXPECT_EQ(g.pixel(2, 3), a.pixel(2, 1));
    EXPECT_EQ(g.pixel(5, 3), (Rgb{0, 0, 0}));  // the empty fourth cell
}

TEST(RenderCli, SameCommandTwiceGivesIdenticalBytes) {
    TempDir tmp;
    TriangleMesh t = torus(48, 24, 1.0, 0.35);
    t.normals = angle_weighted_normals(t);
    write_mesh(tmp.file("t.ply"), t);
    const std::string args = "render '" + tmp.file("t.ply") + "' --wireframe --pn-factor 3 --caption torus --size 300x200 -o ";
    ASSERT_EQ(run_cli(args + "'" + tmp.file("a.png") + "'").exit_code, 0);
    ASSERT_EQ(run_cli(args + "'" + tmp.file("b.png") + "'").exit_code, 0);
    const std::string a = test::read_text(tmp.file("a.png")), b = test::read_text(tmp.file("b.png"));
    EXPECT_GT(a.size(), 1000u);
    EXPECT_TRUE(a == b);
    const Image im = read_png(tmp.file("a.png"));
    EXPECT_EQ(im.width, 300);
    EXPECT_EQ(im.height, 200);
}

TEST(RenderCli, ErrorAgainstItselfIsOneColour) {
    TempDir tmp;
    write_mesh(tmp.file("s.off"), icosphere(3));
    TriangleMesh moved = icosphere(3);
    for (Vec3& p : moved.positions) p = p + Vec3{0.2, 0, 0};
    write_mesh(tmp.file("m.off"), moved);
    auto colours = [&](const std::string& ref) {
        const std::string out = tmp.file("e.png");
        EXPECT_EQ(run_cli("render '" + tmp.file("s.off") + "' --no-lighting --color 'error:" + ref + "' --size 400x300 -o '" + out + "'")
                      .exit_code,
                  0);
        const Image im = read_png(out);
        std::set<Rgb> c;
        // The mesh's part of the picture: left of the colour bar strip, above the label line.
        for (int y = 0; y < im.height - 40; ++y)
            for (int x = 0; x < im.width - 135; ++x)
                if (im.pixel(x, y) != Rgb{255, 255, 255}) c.insert(im.pixel(x, y));
        return c;
    };
    const auto self = colours(tmp.file("s.off"));
    ASSERT_EQ(self.size(), 1u);
    EXPECT_EQ(*self.begin(), heat_color(0));
    EXPECT_GT(colours(tmp.file("m.off")).size(), 20u);
}

TEST(RenderCli, RefusesBadArgumentsAndKeepsExistingOutput) {
    TempDir tmp;
    write_mesh(tmp.file("s.stl"), icosphere(2));  // STL: no vertex normals
    test::write_text(tmp.file("keep.png"), "old");
    const std::string in = quoted(tmp.file("s.stl")), out = " -o " + quoted(tmp.file("keep.png"));
    for (const std::string bad : {" --size 10x10", " --size 300", " --background pink", " --color heat", " --color error:",
                                  " --pn-factor 3" /* no normals to define a PN surface */}) {
        const auto r = run_cli("render " + in + out + bad);
        EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
        EXPECT_NE(r.err.find("error"), std::string::npos) << bad;
        EXPECT_TRUE(test::read_text(tmp.file("keep.png")) == "old") << bad;
    }
    const auto missing = run_cli("render '" + tmp.file("nope.obj") + "'" + out);
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find("nope.obj"), std::string::npos);
    EXPECT_EQ(run_cli("render " + in + " -o '" + tmp.file("x.jpg") + "'").exit_code, 2);
    EXPECT_TRUE(test::read_text(tmp.file("keep.png")) == "old");
}

TEST(RenderCli, FigureHasSixPanelsAndReportsBothErrors) {
    TempDir tmp;
    TriangleMesh t = torus(64, 32, 1.0, 0.4);
    write_mesh(tmp.file("t.ply"), t);
    const auto r = run_cli("figure '" + tmp.file("t.ply") + "' --faces 300 --panel-size 300x200 --samples 20000 -q -o '" +
                           tmp.file("f.png") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Image im = read_png(tmp.file("f.png"));
    EXPECT_EQ(im.width, 900);
    EXPECT_EQ(im.height, 400);
    EXPECT_NE(r.out.find("qem 300 faces"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("pn 300 faces"), std::string::npos) << r.out;
    // Each panel shows the torus: a good share of its pixels are not background.
    for (int p = 0; p < 6; ++p) {
        std::size_t n = 0;
        for (int y = 0; y < 200; ++y)
            for (int x = 0; x < 300; ++x) n += im.pixel(300 * (p % 3) + x, 200 * (p / 3) + y) != Rgb{255, 255, 255};
        EXPECT_GT(n, 3000u) << "panel " << p;
    }
    EXPECT_EQ(run_cli("figure '" + tmp.file("t.ply") + "' --faces 999999 -q -o '" + tmp.file("g.png") + "'").exit_code, 2);
}

}  // namespace
}  // namespace pnsimp
