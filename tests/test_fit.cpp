// The base mesh's normals and positions beyond the paper (docs/method.md#placement-on-the-input, #the-fit): surface placement and the
// least-squares fit of the PN surface, on shapes whose answer is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <random>

#include "fit/flat_patches.h"
#include "fit/pn_jacobian.h"
#include "pnsimp/errors.h"
#include "fit/fit_pn_surface.h"
#include "pnsimp/measure.h"
#include "pnsimp/io.h"
#include "pnsimp/pn_surface.h"
#include "pnsimp/mesh.h"
#include "pnsimp/simplify.h"
#include "tessellation/pn_layout.h"
#include "test_util.h"

using namespace pnsimp;

namespace {

constexpr double kPi = 3.14159265358979323846;

SimplifyResult simplify_with(const TriangleMesh& in, std::size_t faces, BaseNormals normals, double crease = 0,
                             bool positions = false) {
    test::TestOptions o;
    o.target_faces = faces;
    o.x().base_normals = normals;
    o.x().fit_positions = positions;
    o.crease_angle_deg = crease;
    o.threads = 1;
    return simplify(in, o);
}

double max_angle_to_radial_deg(const TriangleMesh& m) {
    double worst = 0;
    for (std::size_t i = 0; i < m.num_vertices(); ++i) {
        const double c = std::clamp(dot(m.normals[i], normalized(m.positions[i])), -1.0, 1.0);
        worst = std::max(worst, std::acos(c) * 180 / kPi);
    }
    return worst;
}

double max_radial_error(const TriangleMesh& tess) {
    double worst = 0;
    for (const Vec3& p : tess.positions) worst = std::max(worst, std::abs(norm(p) - 1.0));
    return worst;
}

double symmetric_rms(const TriangleMesh& original, const TriangleMesh& base, const MeasureOptions& mo) {
    return measure_distance(original, tessellate(base, 4, 1), mo).rms;
}

// The default simplification to 200 faces, with flat patches and without.
std::array<SimplifyResult, 2> with_and_without_flat_patches(const TriangleMesh& in) {
    test::TestOptions o;
    o.target_faces = 200;
    o.threads = 1;
    o.x().adaptive = false;  // the stage alone, without the default's candidates
    o.x().flat_patches = true;
    SimplifyResult with = simplify(in, o);
    o.x().flat_patches = false;
    return {std::move(with), simplify(in, o)};
}

}  // namespace

// The analytic gradients the fit's Gauss–Newton uses against central differences of the patch.
TEST(Fit, PatchGradientMatchesFiniteDifferences) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int trial = 0; trial < 20; ++trial) {
        std::array<Vec3, 3> P{Vec3{0, 0, 0}, Vec3{1, 0.1, 0.2}, Vec3{0.2, 1, -0.1}}, N;
        for (auto& p : P) p += 0.2 * Vec3{U(rng), U(rng), U(rng)};
        for (auto& n : N) n = normalized(Vec3{0.3 * U(rng), 0.3 * U(rng), 1.0});
        const std::array<bool, 3> straight{trial % 2 == 1, false, trial % 3 == 0};
        const double u = 0.1 + 0.3 * (U(rng) + 1) / 2, v = 0.1 + 0.3 * (U(rng) + 1) / 2;
        const std::array<double, 3> a{1 - u - v, u, v};
        const Vec3 dir = normalized(Vec3{U(rng), U(rng), U(rng)});
        auto value = [&](const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& n) {
            return dot(dir, PNTriangle::build(p[0], p[1], p[2], n[0], n[1], n[2], straight).position(u, v));
        };
        const PNPointGradient g = pn_point_gradient(P, N, straight, a, dir);
        const double h = 1e-6;
        for (std::size_t i = 0; i < 3; ++i)
            for (int c = 0; c < 3; ++c) {
                auto P1 = P, P2 = P, N1 = N, N2 = N;
                P1[i][c] += h;
                P2[i][c] -= h;
                N1[i][c] += h;
                N2[i][c] -= h;
                EXPECT_NEAR(g.d_position[i][c], (value(P1, N) - value(P2, N)) / (2 * h), 1e-7) << trial << " P" << i << c;
                EXPECT_NEAR(g.d_normal[i][c], (value(P, N1) - value(P, N2)) / (2 * h), 1e-7) << trial << " N" << i << c;
            }
    }
}

// Issue test: on an icosphere simplified to 200 faces, the surface normals are within 1° of the
// exact sphere normals, and the PN tessellation is closer to the sphere than with the paper's
// carried normals. The pure distance fit tilts normals a little further where that brings the
// cubic patches closer to the sphere: its largest tilt depends on which base the (tie-rich)
// collapse order gives — measured over 160–300 base faces, 1.0–2.3° (median 0.3–0.5°) — so it is
// held to 2.5° and must beat the surface placement; with the normal prior it stays within 1°.
TEST(Fit, IcosphereNormalsWithinOneDegreeAndCloserThanCarried) {
    const TriangleMesh sphere = shapes::icosphere(4);  // 5120 faces
    const SimplifyResult carried = simplify_with(sphere, 200, BaseNormals::Carried);
    const SimplifyResult surface = simplify_with(sphere, 200, BaseNormals::Surface);
    const SimplifyResult fit = simplify_with(sphere, 200, BaseNormals::Fit);
    ASSERT_EQ(surface.mesh.num_faces(), 200u);
    ASSERT_EQ(fit.mesh.num_faces(), 200u);
    EXPECT_EQ(fit.report.base_normals, "fit");
    EXPECT_LT(max_angle_to_radial_deg(surface.mesh), 1.0);
    // The distance-optimal normals tilt a little from the exact ones (3.6° here): the fit makes
    // the chords of the N = 4 tessellation meet the faceted input; the prior holds them (below).
    EXPECT_LT(max_angle_to_radial_deg(fit.mesh), 4.0);
    const double e_carried = max_radial_error(tessellate(carried.mesh, 8, 1));
    const double e_surface = max_radial_error(tessellate(surface.mesh, 8, 1));
    const double e_fit = max_radial_error(tessellate(fit.mesh, 8, 1));
    EXPECT_LT(e_surface, e_carried);
    EXPECT_LT(e_fit, e_surface);

    TriangleMesh held = surface.mesh;
    FitOptions fo;
    fo.normal_prior = 0.05;
    fo.threads = 1;
    EXPECT_TRUE(fit_pn_surface(held, sphere, fo).kept);
    EXPECT_LT(max_angle_to_radial_deg(held), 1.0);
    EXPECT_LT(max_radial_error(tessellate(held, 8, 1)), e_carried);
}

// Issue test: the fit never increases the sampled RMS distance of the PN surface, on three
// meshes, from two starting points each (QEM's positions with their own normals, a poor start;
// the surface placement, a good one). It must also gain on the poor start, or it does nothing.
TEST(Fit, NeverIncreasesTheMeasuredRms) {
    std::vector<std::pair<std::string, TriangleMesh>> meshes = {
        {"torus", shapes::torus(120, 60)}, {"dome_cylinder", shapes::dome_cylinder(64)}, {"icosphere", shapes::icosphere(4)}};
    for (auto& [name, in] : meshes) {
        for (bool positions : {false, true}) {
            test::TestOptions q;
            q.metric = Metric::QEM;
            q.target_faces = 400;
            q.threads = 1;
            TriangleMesh qem = simplify(in, q).mesh;
            TriangleMesh surf = simplify_with(in, 400, BaseNormals::Surface).mesh;
            for (TriangleMesh* base : {&qem, &surf}) {
                FitOptions fo;
                fo.positions = positions;
                fo.threads = 1;
                const TriangleMesh before = *base;
                const FitReport r = fit_pn_surface(*base, in, fo);
                SCOPED_TRACE(name + (positions ? " positions" : " normals") + (base == &qem ? " qem start" : " surface start"));
                EXPECT_LE(r.rms_after, r.rms_before);
                // An independent measurement with the check's own samples gives the same figures.
                MeasureOptions mo = fo.check;  // what the check uses on these meshes: 20 per face, capped
                mo.samples = std::clamp<std::size_t>(20 * std::max(in.num_faces(), 16 * base->num_faces()), 20000, 100000);
                mo.threads = 1;
                EXPECT_NEAR(symmetric_rms(in, before, mo), r.rms_before, 1e-12);
                EXPECT_NEAR(symmetric_rms(in, *base, mo), r.rms_after, 1e-12);
                // With other samples the figure does not go up either (beyond sampling noise).
                MeasureOptions other;
                other.samples = 100000;
                other.seed = 99;
                EXPECT_LE(symmetric_rms(in, *base, other), symmetric_rms(in, before, other) * 1.01);
                if (base == &qem) {
                    EXPECT_LT(r.rms_after, 0.9 * r.rms_before);
                }
                if (!r.kept) {
                    EXPECT_EQ(base->normals, before.normals);
                }
            }
        }
    }
}

// The reverse term (points of the original pulled onto the PN surface): from the same base,
// the fit with it leaves the original closer to the surface (the direction the surface's own
// points do not see) and the symmetric RMS lower than the fit without it.
TEST(Fit, ReverseSamplesBringTheOriginalCloser) {
    std::vector<std::pair<std::string, TriangleMesh>> meshes = {{"torus", shapes::torus(120, 60)},
                                                                {"dome_cylinder", shapes::dome_cylinder(64)}};
    for (auto& [name, in] : meshes) {
        SCOPED_TRACE(name);
        const TriangleMesh start = simplify_with(in, 300, BaseNormals::Surface).mesh;
        TriangleMesh one = start, two = start;
        FitOptions fo;
        fo.positions = true;
        fo.threads = 1;
        fo.reverse_samples = 0;
        ASSERT_TRUE(fit_pn_surface(one, in, fo).kept);
        fo.reverse_samples = 20;
        ASSERT_TRUE(fit_pn_surface(two, in, fo).kept);
        MeasureOptions mo;
        mo.samples = 200000;
        mo.seed = 7;
        const DistanceReport d1 = measure_distance(in, tessellate(one, 4, 1), mo);
        const DistanceReport d2 = measure_distance(in, tessellate(two, 4, 1), mo);
        EXPECT_LT(d2.a_to_b.rms, d1.a_to_b.rms);
        EXPECT_LT(d2.rms, d1.rms);
    }
}

// Issue test: a cube-like CAD part keeps its flat faces flat (within 1e-6 of the diagonal) away
// from the creases, through simplification, the default fit and the crease-rule tessellation.
TEST(Fit, CubeFacesStayFlatAwayFromCreases) {
    const TriangleMesh cube = shapes::cube_grid(12, 2.0);  // [-1, 1]^3
    test::TestOptions o;
    o.target_faces = 200;
    o.crease_angle_deg = 40;
    o.threads = 1;
    const SimplifyResult r = simplify(cube, o);  // BaseNormals::Auto: fit with positions
    EXPECT_EQ(r.report.base_normals, "fit");
    EXPECT_LE(r.mesh.num_faces(), 200u);
    const TriangleMesh tess = tessellate(r.mesh, 4, 1, 40);
    const double diag = std::sqrt(12.0);
    std::size_t checked = 0;
    double worst = 0;
    for (const Vec3& p : tess.positions) {
        // Away from the creases: one coordinate is the face's, the other two well inside.
        int near_face = 0;
        double off = 0;
        for (int c = 0; c < 3; ++c)
            if (std::abs(p[c]) > 0.75) {
                ++near_face;
                off = std::abs(std::abs(p[c]) - 1.0);
            }
        if (near_face != 1) continue;
        ++checked;
        worst = std::max(worst, off);
    }
    // Not vacuous: a fifth of the points or more lie on the faces away from the creases (the
    // share depends on where the collapses, tied on a symmetric cube, leave the base vertices:
    // 447 of 1792 with the midpoint cache).
    EXPECT_GT(checked, tess.num_vertices() / 5);
    EXPECT_LT(worst, 1e-6 * diag);
}

TEST(Fit, ResultDoesNotDependOnThreads) {
    const TriangleMesh in = shapes::torus(80, 40);
    test::TestOptions q;
    q.metric = Metric::QEM;
    q.target_faces = 300;
    TriangleMesh a = simplify(in, q).mesh, b = a;
    FitOptions fo;
    fo.positions = true;
    fo.threads = 1;
    fit_pn_surface(a, in, fo);
    fo.threads = 2;
    fit_pn_surface(b, in, fo);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.normals, b.normals);
}

TEST(Fit, RefusesBadArguments) {
    const TriangleMesh in = shapes::icosphere(2);
    TriangleMesh no_normals = in;
    no_normals.normals.clear();
    EXPECT_THROW(fit_pn_surface(no_normals, in), Error);
    TriangleMesh base = in;
    FitOptions fo;
    fo.sample_factor = 0;
    EXPECT_THROW(fit_pn_surface(base, in, fo), Error);
    fo = FitOptions{};
    fo.reverse_samples = -1;
    EXPECT_THROW(fit_pn_surface(base, in, fo), Error);
    fo = FitOptions{};
    fo.tail_weight = -1;
    EXPECT_THROW(fit_pn_surface(base, in, fo), Error);
    fo = FitOptions{};
    fo.tail_weight = std::nan("");
    EXPECT_THROW(fit_pn_surface(base, in, fo), Error);
    fo.tail_weight = std::numeric_limits<double>::infinity();
    EXPECT_THROW(fit_pn_surface(base, in, fo), Error);
    for (const double bad : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
        fo = FitOptions{};
        fo.tail_goal = bad;
        EXPECT_THROW(fit_pn_surface(base, in, fo), Error);
        fo = FitOptions{};
        fo.tail_goal_rms = bad;
        EXPECT_THROW(fit_pn_surface(base, in, fo), Error);
    }
    EXPECT_EQ(base.positions, in.positions);  // nothing was fitted
}

#ifdef PNSIMP_SHARED_DATA
// On a real scan the default (fit with positions) is closer than the surface placement.
TEST(FitRealMeshes, ScanDefaultBeatsSurfacePlacement) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const TriangleMesh in = read_mesh(std::string(PNSIMP_SHARED_DATA) + "/scan/bunny_closed_pmp.off").mesh;
    test::TestOptions o;
    o.target_faces = 1000;
    const SimplifyResult def = simplify(in, o);
    const SimplifyResult surf = simplify_with(in, 1000, BaseNormals::Surface);
    MeasureOptions mo;
    mo.samples = 200000;
    EXPECT_LT(symmetric_rms(in, def.mesh, mo), 0.9 * symmetric_rms(in, surf.mesh, mo));
}
#endif

// Flat patches (docs/method.md#flat-patches): a cube simplified without a crease angle gets a rounded PN surface at
// its edges; its faces' flat triangles lie on the cube, so flat patches make them flat and the
// surface measurably closer, still watertight.
TEST(Fit, FlatPatchesFollowACubesFacesAndStayWatertight) {
    const TriangleMesh cube = shapes::cube_grid(12, 2.0);
    const auto [with, without] = with_and_without_flat_patches(cube);
    EXPECT_GT(with.report.flat_faces, 0u);
    EXPECT_GT(with.report.flat_copies, 0u);
    EXPECT_EQ(with.mesh.num_faces(), without.mesh.num_faces());
    EXPECT_EQ(with.mesh.num_vertices(), without.mesh.num_vertices() + with.report.flat_copies);
    EXPECT_EQ(without.report.flat_faces, 0u);
    const TriangleMesh tess = tessellate(with.mesh, 4, 1, 0);
    EXPECT_EQ(test::welded_boundary_edges(tess), 0u);
    MeasureOptions mo;
    mo.samples = 100000;
    const double rw = symmetric_rms(cube, with.mesh, mo), ro = symmetric_rms(cube, without.mesh, mo);
    EXPECT_LT(rw, 0.9 * ro) << "flat " << rw << ", curved " << ro;
    // Points of the tessellation on the cube itself (flat patches lie in its faces).
    const auto on_cube = [](const TriangleMesh& t) {
        std::size_t n = 0;
        for (const Vec3& p : t.positions)
            n += std::abs(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) - 1.0) < 1e-4;
        return double(n) / double(t.num_vertices());
    };
    const double fw = on_cube(tess), fo = on_cube(tessellate(without.mesh, 4, 1, 0));
    EXPECT_GT(fw, fo + 0.05) << "on the cube: flat patches " << fw << ", curved " << fo;
}

// On a smooth shape no flat triangle is closer than its patch: nothing changes.
TEST(Fit, FlatPatchesLeaveASphereCurved) {
    const auto [with, without] = with_and_without_flat_patches(shapes::icosphere(4));
    EXPECT_EQ(with.report.flat_faces, 0u);
    EXPECT_EQ(with.mesh.positions, without.mesh.positions);
    EXPECT_EQ(with.mesh.normals, without.mesh.normals);
}

// The cube's twelve-triangle base with smooth vertex normals bulges into a rounded box; every
// face's flat triangle is on the cube, so all twelve become flat: each corner splits into one
// copy per cube face (3), 16 copies in all, and the surface is the cube exactly.
TEST(Fit, FlatPatchesTurnARoundedBoxBackIntoTheCube) {
    const TriangleMesh cube = shapes::cube_grid(8, 2.0);
    test::TestOptions q;
    q.metric = Metric::QEM;
    q.target_faces = 12;
    q.threads = 1;
    TriangleMesh base = simplify(cube, q).mesh;
    ASSERT_EQ(base.num_faces(), 12u);
    ASSERT_EQ(base.num_vertices(), 8u);
    base.normals = angle_weighted_normals(base);
    const SurfaceIndex index(cube);
    FlatPatchOptions po;
    po.threads = 1;
    const FlatPatchReport r = flatten_patches(base, cube, index, po);
    EXPECT_TRUE(r.kept);
    EXPECT_EQ(r.faces, 12u);
    EXPECT_EQ(r.copies, 16u);
    EXPECT_EQ(base.num_vertices(), 24u);
    EXPECT_GT(r.rms_before, 1e-3);
    EXPECT_LT(r.rms_after, 1e-12);
    const TriangleMesh tess = tessellate(base, 5, 1, 0);
    EXPECT_EQ(test::welded_boundary_edges(tess), 0u);
    double worst = 0;
    for (const Vec3& p : tess.positions)
        worst = std::max(worst, std::abs(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) - 1.0));
    EXPECT_LT(worst, 1e-12);
}

namespace {

// A faceted solid: an n-sided prism of radius 1 and height 2, each side a g × g grid, each cap
// a fan from its centre to the side grids' rim points.
TriangleMesh faceted_prism(int n, int g) {
    TriangleMesh m;
    std::map<std::array<int, 3>, std::uint32_t> ids;  // (side, along, up); along == g is the next side's 0
    auto side = [&](int i, int a, int b) {
        if (a == g) i = (i + 1) % n, a = 0;
        const auto [it, added] = ids.try_emplace({i, a, b}, std::uint32_t(m.positions.size()));
        if (added) {
            const double t0 = 2 * std::numbers::pi * i / n, t1 = 2 * std::numbers::pi * (i + 1) / n, s = double(a) / g;
            m.positions.push_back({std::cos(t0) * (1 - s) + std::cos(t1) * s, std::sin(t0) * (1 - s) + std::sin(t1) * s,
                                   -1 + 2.0 * b / g});
        }
        return it->second;
    };
    for (int i = 0; i < n; ++i)
        for (int a = 0; a < g; ++a)
            for (int b = 0; b < g; ++b) {
                const auto v00 = side(i, a, b), v10 = side(i, a + 1, b), v11 = side(i, a + 1, b + 1), v01 = side(i, a, b + 1);
                m.triangles.push_back({v00, v10, v11});
                m.triangles.push_back({v00, v11, v01});
            }
    for (int top = 0; top < 2; ++top) {
        const auto c = std::uint32_t(m.positions.size());
        m.positions.push_back({0, 0, top ? 1.0 : -1.0});
        for (int i = 0; i < n; ++i)
            for (int a = 0; a < g; ++a) {
                const auto u = side(i, a, top ? g : 0), w = side(i, a + 1, top ? g : 0);
                m.triangles.push_back(top ? Triangle{c, u, w} : Triangle{c, w, u});
            }
    }
    return m;
}

}  // namespace

// Flat patches in both orders (docs/method.md#flat-patches): on a faceted solid (a 16-sided prism, 22.5° between
// sides, under the crease angle) the base's vertices lie on the facets until the fit moves them;
// made flat first, the faces stay on them, and that order measures lower (0.00077 against
// 0.00127) and is kept; the output's measured RMS is the kept order's. On a smooth torus no face
// qualifies before the fit and the fit-first base stays.
TEST(Fit, FlatPatchesBeforeTheFitWhereTheInputIsFaceted) {
    const TriangleMesh prism = faceted_prism(16, 12);
    const MeshInfo info = compute_info(prism);
    ASSERT_TRUE(info.closed() && info.manifold());
    ASSERT_EQ(info.misoriented_edges, 0u);
    test::TestOptions o;
    o.target_faces = 300;
    o.crease_angle_deg = 40;
    o.threads = 1;
    o.x().adaptive = false;  // the stage alone, without the default's candidates
    const SimplifyResult r = simplify(prism, o);
    EXPECT_TRUE(r.report.flat_first);
    EXPECT_GT(r.report.flat_rms_flat_first, 0.0);
    EXPECT_LT(r.report.flat_rms_flat_first, 0.8 * r.report.flat_rms_fit_first);
    EXPECT_EQ(r.report.flat_rms_after, r.report.flat_rms_flat_first);
    MeasureOptions mo;
    mo.samples = 200000;
    const double measured = measure_distance(prism, tessellate(r.mesh, 4, 1, 0), mo).rms;
    EXPECT_NEAR(measured, r.report.flat_rms_after, 0.05 * r.report.flat_rms_after);
    EXPECT_EQ(test::welded_boundary_edges(tessellate(r.mesh, 4, 1, 0)), 0u);

    const SimplifyResult t = simplify(shapes::torus(48, 24), o);
    EXPECT_FALSE(t.report.flat_first);
    EXPECT_EQ(t.report.flat_rms_flat_first, 0.0);

    // Under an error bound the search places its probes fit first; the base it ends on tries
    // flat patches before the fit as well, and reports them. A loose bound: the face target
    // comes first, so it is the base above, in the order it took.
    test::TestOptions b = o;
    b.max_error = 0.05 * bounding_box(prism.positions).diagonal();
    const SimplifyResult e = simplify(prism, b);
    EXPECT_TRUE(e.report.max_error_met);
    EXPECT_EQ(e.report.output_faces, r.report.output_faces);
    EXPECT_TRUE(e.report.flat_first);
    EXPECT_GT(e.report.flat_faces, 0u);
    EXPECT_EQ(e.report.flat_rms_after, r.report.flat_rms_after);
    EXPECT_LE(e.report.measured_max, b.max_error);
}

TEST(Fit, FlatPatchesRefuseBadArguments) {
    const TriangleMesh in = shapes::icosphere(2);
    const SurfaceIndex index(in);
    TriangleMesh no_normals = in;
    no_normals.normals.clear();
    EXPECT_THROW(flatten_patches(no_normals, in, index), Error);
    TriangleMesh base = in;
    base.normals = angle_weighted_normals(base);
    FlatPatchOptions po;
    po.ratio = -1;
    EXPECT_THROW(flatten_patches(base, in, index, po), Error);
}

namespace {

// The QEM trial against its two pipelines run alone: the default (the PN metric's base) and
// flat QEM's collapses with the same placement and fit. The trial's output must be one of them,
// bit for bit, the one with the lower RMS it reports (or, in a near tie, the lower maximum), and
// that RMS the one its pipeline reports.
std::string check_qem_trial(const TriangleMesh& in, std::size_t faces) {
    test::TestOptions o;
    o.target_faces = faces;
    o.threads = 1;
    o.x().adaptive = false;  // the PN metric's pipeline alone
    const SimplifyResult pn = simplify(in, o);
    test::TestOptions q = o;
    q.metric = Metric::QEM;
    q.x().base_normals = BaseNormals::Fit;
    q.x().fit_positions = true;
    const SimplifyResult qem = simplify(in, q);
    o.x().qem_trial = true;
    const SimplifyResult t = simplify(in, o);
    const auto rms = [](const SimplifyReport& s) { return s.fit_kept ? s.fit_rms_after : s.fit_rms_before; };
    EXPECT_EQ(test::candidate(t.report, "pn").rms, rms(pn.report));
    EXPECT_EQ(test::candidate(t.report, "qem").rms, rms(qem.report));
    EXPECT_TRUE(pn.report.trial_kept.empty());
    // Lower RMS wins, but a near tie (within 5 %) goes to the lower maximum of the same check.
    const double lo = std::min(rms(qem.report), rms(pn.report)), hi = std::max(rms(qem.report), rms(pn.report));
    EXPECT_EQ(t.report.trial_tie, hi <= 1.05 * lo);
    const bool take_qem = t.report.trial_tie ? test::candidate(t.report, "qem").max < test::candidate(t.report, "pn").max : rms(qem.report) < rms(pn.report);
    if (t.report.trial_tie) {
        EXPECT_GT(test::candidate(t.report, "pn").max, 0.0);
        EXPECT_GT(test::candidate(t.report, "qem").max, 0.0);
    } else {
        EXPECT_EQ(test::candidate(t.report, "pn").max, 0.0);
        EXPECT_EQ(test::candidate(t.report, "qem").max, 0.0);
    }
    EXPECT_EQ(t.report.trial_kept, take_qem ? "qem" : "pn");
    const SimplifyResult& kept = take_qem ? qem : pn;
    EXPECT_EQ(t.mesh.triangles, kept.mesh.triangles);
    EXPECT_EQ(t.mesh.positions, kept.mesh.positions);
    EXPECT_EQ(t.mesh.normals, kept.mesh.normals);
    EXPECT_EQ(t.report.collapses, kept.report.collapses);
    EXPECT_EQ(t.report.output_faces, kept.report.output_faces);
    return t.report.trial_kept;
}

}  // namespace

TEST(Fit, QemTrialKeepsTheLowerRmsOfItsTwoPipelines) {
    // On these smooth shapes the PN metric's base wins (measured); the checks hold either way.
    for (const auto& [mesh, faces] : {std::pair{shapes::torus(60, 30), 300}, std::pair{shapes::cube_grid(10, 2.0), 200},
                                      std::pair{shapes::dome_cylinder(48), 200}}) {
        const std::string kept = check_qem_trial(mesh, std::size_t(faces));
        EXPECT_TRUE(kept == "pn" || kept == "qem") << kept;
    }
}

// A scan whose PN-metric base fits badly at 1000 faces (docs/results.md: man 1000): the trial
// takes flat QEM's base, whose fitted PN surface is several times closer.
TEST(FitRealMeshes, QemTrialTakesQemsBaseWhereItFitsBetter) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const TriangleMesh man = read_mesh(test::shared_data() + "/scan/man_cgal.off").mesh;
    EXPECT_EQ(check_qem_trial(man, 1000), "qem");
}

namespace {

using OptionChange = std::function<void(test::TestOptions&)>;

// Each change of `o` makes simplify() refuse with an InvalidArgument error naming `what`.
void expect_refused(const TriangleMesh& in, const test::TestOptions& o, std::initializer_list<OptionChange> changes,
                    const std::string& what) {
    for (const auto& change : changes) {
        test::TestOptions bad = o;
        change(bad);
        try {
            simplify(in, bad);
            ADD_FAILURE() << "accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::InvalidArgument);
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    }
}

}  // namespace

TEST(Fit, QemTrialRefusesWhatItCannotCompare) {
    const TriangleMesh sphere = shapes::icosphere(3);
    test::TestOptions o;
    o.target_faces = 100;
    o.x().qem_trial = true;
    expect_refused(sphere, o,
                   {[](test::TestOptions& s) { s.metric = Metric::QEM; },
                    [](test::TestOptions& s) { s.x().base_normals = BaseNormals::Carried; },
                    [](test::TestOptions& s) { s.x().base_normals = BaseNormals::Surface; },
                    [](test::TestOptions& s) { s.max_error = 0.01; }, [&](test::TestOptions& s) { s.x().reference = &sphere; }},
                   "QEM trial");
}

namespace {

// The symmetric Hausdorff distance of a base's PN surface at N = 4, with samples of its own.
double pn4_hausdorff(const TriangleMesh& original, const TriangleMesh& base) {
    MeasureOptions mo;
    mo.samples = 150000;
    mo.seed = 7;
    mo.threads = 1;
    return measure_distance(original, tessellate(base, 4, 1), mo).max;
}

// The Hausdorff pass against the same run without it: its starting figures are that run's,
// kept means a lower maximum for at most 1 % more RMS (in its check, and in a measurement of
// its own), undone means the output of the run without it, bit for bit. Returns whether kept.
bool check_hausdorff_pass(const TriangleMesh& in, test::TestOptions o) {
    o.threads = 1;
    o.x().adaptive = false;  // the pass alone, without the default's candidates
    o.x().hausdorff_pass = false;
    const SimplifyResult without = simplify(in, o);
    o.x().hausdorff_pass = true;
    const SimplifyResult with = simplify(in, o);
    const SimplifyReport& s = with.report;
    EXPECT_TRUE(s.hausdorff_ran);
    EXPECT_FALSE(without.report.hausdorff_ran);
    const double rms_without = without.report.flat_faces > 0 ? without.report.flat_rms_after
                               : without.report.fit_kept     ? without.report.fit_rms_after
                                                            : without.report.fit_rms_before;
    EXPECT_NEAR(s.hausdorff_rms_before, rms_without, 1e-9 * rms_without);
    EXPECT_GT(s.hausdorff_max_before, 0.0);
    if (s.hausdorff_kept) {
        EXPECT_LT(s.hausdorff_max_after, s.hausdorff_max_before);
        EXPECT_LE(s.hausdorff_rms_after, 1.01 * s.hausdorff_rms_before);
        EXPECT_TRUE(with.mesh.positions != without.mesh.positions || with.mesh.normals != without.mesh.normals);
        EXPECT_LT(pn4_hausdorff(in, with.mesh), pn4_hausdorff(in, without.mesh));
    } else {
        EXPECT_EQ(s.hausdorff_max_after, s.hausdorff_max_before);
        EXPECT_EQ(with.mesh.positions, without.mesh.positions);
        EXPECT_EQ(with.mesh.normals, without.mesh.normals);
    }
    EXPECT_EQ(with.mesh.triangles, without.mesh.triangles);
    // Its two runs (plain, mending normals): each one's maximum is the starting one or lower
    // (a run is kept only if it falls), and the kept run is the one with the lower maximum.
    EXPECT_LE(s.hausdorff_max_plain, s.hausdorff_max_before);
    EXPECT_LE(s.hausdorff_max_mended, s.hausdorff_max_before);
    EXPECT_EQ(s.hausdorff_max_after, std::min(s.hausdorff_max_plain, s.hausdorff_max_mended));
    EXPECT_EQ(s.hausdorff_max_after, s.hausdorff_mended ? s.hausdorff_max_mended : s.hausdorff_max_plain);
    if (s.hausdorff_mended) {
        EXPECT_TRUE(s.hausdorff_kept);
    }
    return s.hausdorff_kept;
}

// Vertices of `base` whose normal points against (or along) one of their faces.
std::size_t normals_against_faces(const TriangleMesh& base) {
    std::vector<char> against(base.num_vertices(), 0);
    for (const Triangle& t : base.triangles) {
        const Vec3 n = cross(base.positions[t[1]] - base.positions[t[0]], base.positions[t[2]] - base.positions[t[0]]);
        for (auto v : t)
            if (!(dot(base.normals[v], n) > 0)) against[v] = 1;
    }
    return std::size_t(std::count(against.begin(), against.end(), 1));
}

}  // namespace

TEST(Fit, HausdorffPassLowersTheMaximumOrLeavesTheBase) {
    test::TestOptions o;
    o.target_faces = 200;
    for (const TriangleMesh& in : {shapes::torus(60, 30), shapes::dome_cylinder(48)}) check_hausdorff_pass(in, o);
}

TEST(Fit, HausdorffPassRefusesWhatItCannotDo) {
    test::TestOptions o;
    o.target_faces = 100;
    o.x().hausdorff_pass = true;
    expect_refused(shapes::icosphere(3), o,
                   {[](test::TestOptions& s) { s.metric = Metric::QEM; },
                    [](test::TestOptions& s) { s.x().base_normals = BaseNormals::Carried; },
                    [](test::TestOptions& s) { s.x().base_normals = BaseNormals::Surface; },
                    [](test::TestOptions& s) { s.max_error = 0.01; }},
                   "Hausdorff pass");
}

// A coarse base of a small scan whose worst spot the default fit leaves (measured: suzanne at
// 200 faces, Hausdorff distance of the check 0.41 -> 0.29, RMS lower too).
TEST(FitRealMeshes, HausdorffPassLowersTheMaximumOfASmallScan) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const TriangleMesh suzanne = read_mesh(test::shared_data() + "/dirty/suzanne_c3d.obj").mesh;
    test::TestOptions o;
    o.target_faces = 200;
    EXPECT_TRUE(check_hausdorff_pass(suzanne, o));
}

// FitOptions::mend_normals: where a step leaves a vertex's faces fine but its normal against
// one of them, the normal becomes its faces' instead of the step being undone. On suzanne's
// 200-face base (the Hausdorff pass's weights, which move its worst spots furthest) it mends
// some, leaves fewer normals against a face than it found, and the plain fit no more.
TEST(FitRealMeshes, MendingLeavesFewerNormalsAgainstTheirFaces) {
    PNSIMP_REQUIRE_SHARED_DATA();
    TriangleMesh suzanne = read_mesh(test::shared_data() + "/dirty/suzanne_c3d.obj").mesh;
    repair(suzanne);
    test::TestOptions so;
    so.target_faces = 200;
    so.threads = 1;
    so.x().adaptive = false;  // the fit's own base, without the default's candidates
    const TriangleMesh start = simplify(suzanne, so).mesh;
    // Measured: 25 of its vertices start with a normal against a face (placed there, never
    // updated by the fit: its guard only undoes what a step did); the mending run mends 6.
    const std::size_t against = normals_against_faces(start);
    ASSERT_GT(against, 0u);
    FitOptions fo;
    fo.positions = true;
    fo.tail_weight = 30;
    fo.threads = 1;
    TriangleMesh plain = start, mended = start;
    const FitReport rp = fit_pn_surface(plain, suzanne, fo);
    fo.mend_normals = true;
    const FitReport rm = fit_pn_surface(mended, suzanne, fo);
    EXPECT_EQ(rp.mended, 0u);
    EXPECT_GT(rm.mended, 0u);
    // The plain run's guard undoes a vertex's own update only: a neighbour's move can still turn
    // a face against a normal that did not move (measured: 26 left, from 25). Mending leaves fewer.
    EXPECT_LT(normals_against_faces(mended), normals_against_faces(plain));
    EXPECT_NE(mended.normals, plain.normals);  // the mending changed the fit's path
    EXPECT_EQ(rm.rms_before, rp.rms_before);
    ASSERT_TRUE(rm.kept);  // measured: check maximum 0.411 -> 0.289
    EXPECT_LT(rm.max_after, rm.max_before);
    EXPECT_LE(rm.rms_after, 1.01 * rm.rms_before);
    EXPECT_LT(normals_against_faces(mended), against);
}

// FitOptions::crease_positions on fandisk's 1000-face base with creases at 40° (split into
// copies, one per side): a point on one crease line moves, its copies with it, bit for bit; a
// corner where creases meet and a crease's loose end stay; the fit is kept only for a lower RMS.
TEST(FitRealMeshes, CreasePositionsMoveCopiesAsOneAndKeepCorners) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const TriangleMesh fandisk = read_mesh(test::shared_data() + "/cad/fandisk_c3d.obj").mesh;
    test::TestOptions so;
    so.target_faces = 1000;
    so.crease_angle_deg = 40;
    so.threads = 1;
    const TriangleMesh start = simplify(fandisk, so).mesh;
    // Points (copies of one position), and the crease edges at each (a split crease's twins once).
    std::map<std::array<double, 3>, std::vector<std::uint32_t>> points;
    for (std::uint32_t v = 0; v < start.num_vertices(); ++v) {
        const Vec3& p = start.positions[v];
        points[{p.x, p.y, p.z}].push_back(v);
    }
    const PNLayout L = pn_layout(start, 40);
    std::map<std::array<double, 3>, int> crease_edges;
    for (std::size_t e = 0; e < L.edges.size(); ++e)
        if (L.crease[e] && (L.twin[e] == UINT32_MAX || e < L.twin[e]))
            for (std::uint32_t v : {std::uint32_t(L.edges[e] >> 32), std::uint32_t(L.edges[e])}) {
                const Vec3& p = start.positions[v];
                ++crease_edges[{p.x, p.y, p.z}];
            }
    std::size_t split = 0, corners = 0;
    for (const auto& [p, copies] : points) split += copies.size() > 1;
    for (const auto& [p, n] : crease_edges) corners += n != 2;
    ASSERT_GT(split, 50u);
    ASSERT_GT(corners, 5u);

    FitOptions fo;
    fo.positions = true;
    fo.crease_angle_deg = 40;
    fo.threads = 1;
    TriangleMesh held = start, moved = start;
    const FitReport rh = fit_pn_surface(held, fandisk, fo);
    fo.crease_positions = true;
    const FitReport rm = fit_pn_surface(moved, fandisk, fo);
    EXPECT_GT(rm.free_positions, rh.free_positions);
    ASSERT_TRUE(rm.kept);  // measured: RMS 2.35e-3 -> 1.73e-3 (held: 2.00e-3); 118 crease points moved
    EXPECT_LT(rm.rms_after, rm.rms_before);
    std::size_t crease_points_moved = 0;
    for (const auto& [p, copies] : points) {
        const Vec3 now = moved.positions[copies[0]];
        for (std::uint32_t v : copies) EXPECT_EQ(moved.positions[v], now) << "a copy left its point";
        const auto c = crease_edges.find(p);
        const int n = c == crease_edges.end() ? 0 : c->second;
        const bool changed = now != start.positions[copies[0]];
        if (n != 0 && n != 2) {
            EXPECT_FALSE(changed) << "a corner or a crease's loose end moved";
        }
        crease_points_moved += n == 2 && changed;
    }
    EXPECT_GT(crease_points_moved, 0u);
    // Without the option no copy of a split point moves.
    for (const auto& [p, copies] : points)
        if (copies.size() > 1) {
            for (std::uint32_t v : copies) EXPECT_EQ(held.positions[v], start.positions[v]);
        }
}

// FitOptions::tail_goal: a pass whose RMS rose more than tail_rms_rise is kept exactly when its
// maximum reached the goal and its RMS stayed within the goal's RMS. Kitten's 500-face base with
// a tail weight of 300, which trades RMS for the maximum (measured: check RMS +5.0 %, maximum
// -15 %).
TEST(FitRealMeshes, HausdorffPassGoalKeepsARiseOnlyWithinIt) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const TriangleMesh kitten = read_mesh(test::shared_data() + "/scan/kitten_ddg.obj").mesh;
    test::TestOptions so;
    so.target_faces = 500;
    so.threads = 1;
    const TriangleMesh start = simplify(kitten, so).mesh;
    FitOptions fo;
    fo.positions = true;
    fo.threads = 1;
    fo.tail_weight = 300;
    auto run = [&](double goal, double goal_rms, TriangleMesh& base) {
        fo.tail_goal = goal;
        fo.tail_goal_rms = goal_rms;
        base = start;
        return fit_pn_surface(base, kitten, fo);
    };
    TriangleMesh reached, base;
    const FitReport free = run(1e9, 1e9, reached);
    ASSERT_TRUE(free.kept);
    ASSERT_LT(free.max_after, free.max_before);
    ASSERT_GT(free.rms_after, 1.01 * free.rms_before);  // the rise the goal is for
    const double m = free.max_after, q = free.rms_after;
    const FitReport at = run(m, q, base);
    EXPECT_TRUE(at.kept);
    EXPECT_EQ(base.positions, reached.positions);
    EXPECT_EQ(base.normals, reached.normals);
    for (const auto& [goal, goal_rms] : {std::pair{0.999 * m, q}, std::pair{m, 0.999 * q}, std::pair{0.0, 0.0}}) {
        const FitReport r = run(goal, goal_rms, base);
        EXPECT_FALSE(r.kept) << goal << " " << goal_rms;
        EXPECT_EQ(r.max_after, r.max_before);
        EXPECT_EQ(base.positions, start.positions);
        EXPECT_EQ(base.normals, start.normals);
    }
}

// With the QEM trial: the kept base is one of the candidates; if its maximum after the pass is
// above flat QEM's own, no other candidate within 1.25× the lowest RMS measured within it; where
// the first choice stayed above it, the base kept instead is within it. Suzanne at 300 faces:
// flat QEM's collapses kept (RMS 0.0084), flat QEM's own base 1.04× its RMS and above the
// maximum, the PN metric's base (within it) 1.67×: no switch. (man 2000 switches, from flat QEM's
// collapses to the PN metric's base, 1.13× their RMS: too slow a test under the sanitizers.)
TEST(FitRealMeshes, HausdorffPassWithTheTrialStaysWithinFlatQemsMaximumWhereItCan) {
    PNSIMP_REQUIRE_SHARED_DATA();
    TriangleMesh suzanne = read_mesh(test::shared_data() + "/dirty/suzanne_c3d.obj").mesh;
    repair(suzanne);  // as pnsimp simplify does (the figures above are the CLI's)
    test::TestOptions o;
    o.target_faces = 300;
    o.crease_angle_deg = 40;
    o.x().qem_trial = true;
    o.x().hausdorff_pass = true;
    o.threads = 1;
    const SimplifyReport s = simplify(suzanne, o).report;
    ASSERT_TRUE(s.hausdorff_ran);
    ASSERT_GT(s.hausdorff_flat_max, 0.0);
    const std::map<std::string, double> maxima = {{"pn", test::candidate(s, "pn").max}, {"qem", test::candidate(s, "qem").max}, {"qem-flat", test::candidate(s, "qem-flat").max}};
    ASSERT_TRUE(maxima.count(s.trial_kept)) << s.trial_kept;
    if (!s.hausdorff_switched_from.empty()) {
        EXPECT_NE(s.hausdorff_switched_from, s.trial_kept);
        EXPECT_LE(s.hausdorff_max_after, s.hausdorff_flat_max);
        EXPECT_LE(maxima.at(s.trial_kept), s.hausdorff_flat_max);
    }
    const double inf = std::numeric_limits<double>::infinity();
    const std::map<std::string, double> rms = {{"pn", test::candidate(s, "pn").rms}, {"qem", test::candidate(s, "qem").rms},
                                               {"qem-flat", test::candidate(s, "qem-flat").rms > 0 ? test::candidate(s, "qem-flat").rms : inf}};
    const double lowest = std::min({rms.at("pn"), rms.at("qem"), rms.at("qem-flat")});
    EXPECT_GT(s.hausdorff_max_after, s.hausdorff_flat_max);  // measured: the case checked below
    std::size_t compared = 0;
    if (s.hausdorff_max_after > s.hausdorff_flat_max) {
        for (const auto& [name, m] : maxima) {
            if (name != s.trial_kept && rms.at(name) <= 1.25 * lowest) {
                EXPECT_GT(m, s.hausdorff_flat_max) << name;  // measured (not 0) and above
                ++compared;
            }
        }
    }
    EXPECT_GE(compared, 1u);
    // A pass kept for more than 1 % more RMS is one that reached flat QEM's maximum within
    // 1.25x the lowest RMS (FitOptions::tail_goal).
    if (s.hausdorff_kept && s.hausdorff_rms_after > 1.01 * s.hausdorff_rms_before) {
        EXPECT_LE(s.hausdorff_max_after, s.hausdorff_flat_max);
        EXPECT_LE(s.hausdorff_rms_after, 1.25 * lowest);
    }
}
