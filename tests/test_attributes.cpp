// Attributes through simplification and tessellation (docs/method.md#attributes): seams kept
// exactly, each side of a seam with its own values, colours within a bound, and materials.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "collapse/attribute_quadrics.h"
#include "pnsimp/measure.h"
#include "pnsimp/pn_surface.h"
#include "test_util.h"

namespace pnsimp {
namespace {

// A cube [-0.5, 0.5]³ whose six sides are n×n grids with vertices of their own: side s has
// uv = ((s + a)/6, b) for its local coordinates (a, b) ∈ [0, 1]², an atlas of six squares, so
// all twelve edges are seams; sides 0–2 use material 0, sides 3–5 material 1; even sides are
// group 0, odd ones group 1.
TriangleMesh textured_cube(int n) {
    TriangleMesh m;
    m.materials = {"first", "second"};
    m.groups = {"even sides", "odd sides"};
    int side = 0;
    for (int ax = 0; ax < 3; ++ax)
        for (int sign : {1, -1}) {
            int t1 = (ax + 1) % 3, t2 = (ax + 2) % 3;
            if (sign < 0) std::swap(t1, t2);  // t1 × t2 = sign · e_ax: counter-clockwise outward
            const auto base = std::uint32_t(m.positions.size());
            for (int j = 0; j <= n; ++j)
                for (int i = 0; i <= n; ++i) {
                    Vec3 p;
                    p[ax] = 0.5 * sign;
                    p[t1] = double(i) / n - 0.5;
                    p[t2] = double(j) / n - 0.5;
                    m.positions.push_back(p);
                    m.uvs.push_back({(side + double(i) / n) / 6.0, double(j) / n});
                }
            auto id = [&](int i, int j) { return base + std::uint32_t(j * (n + 1) + i); };
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
                    m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
                    m.face_materials.push_back(side < 3 ? 0 : 1);
                    m.face_materials.push_back(side < 3 ? 0 : 1);
                    m.face_groups.push_back(std::uint32_t(side % 2));
                    m.face_groups.push_back(std::uint32_t(side % 2));
                }
            ++side;
        }
    return m;
}

// A latitude–longitude unit sphere, nu segments by nv rings: u = φ/2π, v = 1 − θ/π. Its seam
// (φ = 0, where u is 0 on one side and 1 on the other) is a chart meeting itself; each pole
// triangle has a pole vertex of its own with u at the middle of its segment.
TriangleMesh uv_sphere(int nu, int nv) {
    TriangleMesh m;
    auto point = [&](int i, int j) {
        const double th = std::numbers::pi * j / nv, ph = 2 * std::numbers::pi * i / nu;
        return Vec3{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
    };
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            m.positions.push_back(j == 0 ? Vec3{0, 0, 1} : j == nv ? Vec3{0, 0, -1} : point(i % nu, j));
            m.uvs.push_back({j == 0 || j == nv ? (i + 0.5) / nu : double(i) / nu, 1.0 - double(j) / nv});
        }
    auto id = [&](int i, int j) { return std::uint32_t(j * (nu + 1) + i); };
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            if (j != nv - 1) m.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
            // The last row meets the south pole at segment i's own copy of it.
            if (j != 0) m.triangles.push_back({id(i, j), j == nv - 1 ? id(i, nv) : id(i + 1, j + 1), id(i + 1, j)});
        }
    return m;
}

// Every output vertex at an input vertex's position (to rounding: the output is computed in a
// unit frame and scaled back) has one of the input's uvs there, bit for bit.
void expect_uvs_of_input_positions(const TriangleMesh& in, const TriangleMesh& out, std::size_t at_least) {
    std::size_t checked = 0;
    for (std::size_t v = 0; v < out.positions.size(); ++v) {
        std::set<Vec2> here;
        for (std::size_t w = 0; w < in.positions.size(); ++w)
            if (norm(in.positions[w] - out.positions[v]) < 1e-14) here.insert(in.uvs[w]);
        if (here.empty()) continue;
        ++checked;
        EXPECT_TRUE(here.count(out.uvs[v])) << "vertex " << v << " uv " << out.uvs[v][0] << " " << out.uvs[v][1];
    }
    EXPECT_GE(checked, at_least);
}

TEST(Attributes, TexturedCubeKeepsItsSeamsCornerUvsAndMaterialsExactly) {
    const TriangleMesh in = textured_cube(4);
    ASSERT_EQ(in.num_faces(), 192u);
    test::TestOptions o;
    o.target_faces = 12;
    for (Metric metric : {Metric::PN, Metric::QEM}) {
        o.metric = metric;
        const SimplifyResult r = test::simplify(in, o);
        const TriangleMesh& m = r.mesh;
        ASSERT_EQ(m.num_faces(), 12u);
        // 8 corners, each once per side around it; nothing else.
        EXPECT_EQ(m.num_vertices(), 24u);
        ASSERT_EQ(m.uvs.size(), m.num_vertices());
        ASSERT_EQ(m.face_materials.size(), 12u);
        EXPECT_EQ(m.materials, in.materials);
        EXPECT_GT(r.report.attribute_seam_edges, 0u);
        for (std::size_t f = 0; f < 12; ++f) {
            const Triangle& t = m.triangles[f];
            const Vec3 n = normalized(cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
            int ax = 0;
            for (int k = 1; k < 3; ++k)
                if (std::abs(n[k]) > std::abs(n[ax])) ax = k;
            const int sign = n[ax] > 0 ? 1 : -1, side = 2 * ax + (sign > 0 ? 0 : 1);
            EXPECT_EQ(m.face_materials[f], side < 3 ? 0u : 1u);
            EXPECT_EQ(m.face_groups[f], std::uint32_t(side % 2));
            int t1 = (ax + 1) % 3, t2 = (ax + 2) % 3;
            if (sign < 0) std::swap(t1, t2);
            for (auto v : t) {
                const Vec3& p = m.positions[v];
                // A corner of the cube, with its side's uv bit for bit.
                EXPECT_EQ(std::abs(p.x), 0.5);
                EXPECT_EQ(std::abs(p.y), 0.5);
                EXPECT_EQ(std::abs(p.z), 0.5);
                const double a = p[t1] > 0 ? 1.0 : 0.0, b = p[t2] > 0 ? 1.0 : 0.0;
                EXPECT_EQ(m.uvs[v][0], (side + a) / 6.0) << "face " << f;
                EXPECT_EQ(m.uvs[v][1], b) << "face " << f;
            }
        }
        // The copies share position and normal: welded, the cube is closed.
        EXPECT_EQ(test::welded_boundary_edges(m), 0u);
    }
}

TEST(Attributes, UvSphereKeepsBothSidesOfItsSeam) {
    const TriangleMesh in = uv_sphere(32, 16);
    test::TestOptions o;
    o.target_faces = 200;
    const SimplifyResult r = test::simplify(in, o);
    const TriangleMesh& m = r.mesh;
    ASSERT_EQ(m.uvs.size(), m.num_vertices());
    EXPECT_LE(m.num_faces(), 200u);
    // The seam (its 15 inner points and the poles) at least, on both sides.
    expect_uvs_of_input_positions(in, m, 2 * 15 + 2);
    // No face takes its uvs from both sides of the seam (u near 0 and near 1), and every uv is
    // the sphere's own at its vertex, within the output's distance from the input.
    std::size_t seam_faces = 0;
    for (const Triangle& t : m.triangles) {
        double lo = 1, hi = 0;
        for (auto v : t) lo = std::min(lo, m.uvs[v][0]), hi = std::max(hi, m.uvs[v][0]);
        EXPECT_LT(hi - lo, 0.75);  // a face across the seam would span nearly all of u

        bool zero = false, one = false;
        for (auto v : t) zero = zero || m.uvs[v][0] == 0.0, one = one || m.uvs[v][0] == 1.0;
        seam_faces += zero || one;
        for (auto v : t) {
            const Vec3 p = normalized(m.positions[v]);
            if (std::hypot(p.x, p.y) < 1e-6) continue;  // a pole: u is the segment's
            double u = std::atan2(p.y, p.x) / (2 * std::numbers::pi);
            if (u < 0) u += 1;
            if (m.uvs[v][0] > 0.9 && u < 0.1) u += 1;  // the u = 1 side of the seam
            if (m.uvs[v][0] < 0.1 && u > 0.9) u -= 1;
            EXPECT_NEAR(m.uvs[v][0], u, 0.01);
            EXPECT_NEAR(m.uvs[v][1], 1 - std::acos(std::clamp(p.z, -1.0, 1.0)) / std::numbers::pi, 0.01);
        }
    }
    EXPECT_GT(seam_faces, 4u);  // both sides of the seam are drawn
    EXPECT_EQ(test::welded_boundary_edges(m), 0u);
    // The two sides of the seam draw the same curved edge: the tessellation is watertight.
    EXPECT_EQ(test::welded_boundary_edges(tessellate(m, 5)), 0u);
}

TEST(Attributes, ColoursOfASphereStayWithinTheirBoundThroughSimplificationAndTessellation) {
    TriangleMesh in = shapes::icosphere(4);  // 5120 faces
    auto f = [](const Vec3& p) {
        return Rgba{float(0.5 + 0.5 * p.x), float(0.5 + 0.5 * p.y), float(0.5 + 0.5 * p.z), 1.0f};
    };
    for (const Vec3& p : in.positions) in.colors.push_back(f(p));
    test::TestOptions o;
    o.target_faces = 500;
    const SimplifyResult r = test::simplify(in, o);
    const TriangleMesh& m = r.mesh;
    ASSERT_EQ(m.colors.size(), m.num_vertices());
    EXPECT_EQ(r.report.attribute_seam_edges, 0u);
    EXPECT_EQ(r.report.attribute_copies, 0u);  // a continuous colour splits nothing
    // f is linear with slope 0.5: a vertex's colour is f at its closest point on the input, so
    // off by at most half the vertex's distance from the input (and float rounding).
    const SurfaceIndex input_index(in);
    for (std::size_t v = 0; v < m.num_vertices(); ++v) {
        const double d = input_index.closest(m.positions[v]).distance;
        const Rgba want = f(m.positions[v]);
        for (int k = 0; k < 4; ++k) EXPECT_NEAR(m.colors[v][std::size_t(k)], want[std::size_t(k)], 0.5 * d + 1e-6);
    }
    // Tessellated, colours are linear over each patch: every point's colour lies between its face's
    // corners', and the PN surface stays within 0.01 of the sphere, so colours within 0.01 of f.
    const TriangleMesh t = tessellate(m, 4);
    ASSERT_EQ(t.colors.size(), t.num_vertices());
    double worst = 0;
    for (std::size_t v = 0; v < t.num_vertices(); ++v) {
        const Rgba want = f(normalized(t.positions[v]));
        for (int k = 0; k < 3; ++k) worst = std::max(worst, double(std::abs(t.colors[v][std::size_t(k)] - want[std::size_t(k)])));
    }
    EXPECT_LT(worst, 0.01);
    for (std::size_t fi = 0; fi < m.num_faces(); ++fi)
        for (std::size_t s = 0; s < 16; ++s)
            for (auto v : t.triangles[fi * 16 + s])
                for (int k = 0; k < 3; ++k) {
                    float lo = 2, hi = -1;
                    for (auto c : m.triangles[fi]) lo = std::min(lo, m.colors[c][std::size_t(k)]), hi = std::max(hi, m.colors[c][std::size_t(k)]);
                    EXPECT_GE(t.colors[v][std::size_t(k)], lo - 1e-6f);
                    EXPECT_LE(t.colors[v][std::size_t(k)], hi + 1e-6f);
                }
}

TEST(Attributes, TessellationKeepsMaterialsPerSubTriangle) {
    const TriangleMesh in = textured_cube(2);
    test::TestOptions o;
    o.target_faces = 12;
    const SimplifyResult r = test::simplify(in, o);
    const TriangleMesh t = tessellate(r.mesh, 3);
    ASSERT_EQ(t.face_materials.size(), t.num_faces());
    for (std::size_t f = 0; f < r.mesh.num_faces(); ++f)
        for (std::size_t s = 0; s < 9; ++s) EXPECT_EQ(t.face_materials[9 * f + s], r.mesh.face_materials[f]);
    EXPECT_EQ(t.uvs.size(), t.num_vertices());
}

TEST(Attributes, RepairWeldsOnlyVerticesWithEqualAttributes) {
    TriangleMesh m = textured_cube(2);
    const std::size_t before = m.num_vertices();
    const RepairReport rr = repair(m);
    EXPECT_EQ(rr.welded_vertices, 0u);  // every copy differs in uv
    EXPECT_EQ(m.num_vertices(), before);
    m.uvs.assign(m.num_vertices(), Vec2{0.25, 0.5});  // now equal everywhere: the copies weld
    repair(m);
    EXPECT_EQ(m.num_vertices(), 26u);  // the 3×3×3 grid's surface points
    EXPECT_EQ(m.face_materials.size(), m.num_faces());
}

}  // namespace
}  // namespace pnsimp

namespace pnsimp {
namespace {

// The attribute quadric of a collapse is the weighted variance of the merged faces' linear
// predictions: zero for a field that is linear over the whole plane, positive where it bends.
TEST(Attributes, AttributeQuadricsVanishOnALinearFieldAndNotOnACurvedOne) {
    const TriangleMesh grid = shapes::plane_grid(4);
    const CollapseMesh m(grid, {}, CreaseRules{});
    for (int curved = 0; curved < 2; ++curved) {
        CornerAttributes corners{1, {}};
        for (const Triangle& t : grid.triangles)
            for (auto v : t) {
                const Vec3& p = grid.positions[v];
                corners.values.push_back(curved ? p.x * p.x : 2 * p.x + 3 * p.y + 1);
            }
        const AttributeQuadrics q(m, corners, 1.0);
        double largest = 0;
        for (std::uint32_t a = 0; a < m.pos.size(); ++a)
            for (const auto& n : m.neighbors[a]) largest = std::max(largest, q.cost(a, n.v, 0.5 * (m.pos[a] + m.pos[n.v])));
        if (curved) EXPECT_GT(largest, 1e-4);
        else EXPECT_LT(largest, 1e-24);
    }
}

}  // namespace
}  // namespace pnsimp

#include <nlohmann/json.hpp>

#include "pnsimp/io.h"

namespace pnsimp {
namespace {

// The PN export carries the base's attributes in its vertex records and its materials in their
// own array, where the header says.
TEST(Attributes, PnExportCarriesUvsColoursAndMaterials) {
    TriangleMesh in = textured_cube(2);
    in.colors.assign(in.num_vertices(), Rgba{0.25f, 0.5f, 0.75f, 1.0f});
    test::TestOptions o;
    o.target_faces = 12;
    const TriangleMesh base = test::simplify(in, o).mesh;
    PNExportOptions po;
    po.float64 = true;
    const std::string bytes = pn_export_bytes(base, po);
    std::uint32_t len = 0;
    std::memcpy(&len, bytes.data() + 8, 4);
    const nlohmann::json h = nlohmann::json::parse(bytes.substr(12, len));
    const std::size_t stride = h["vertices"]["stride"], offset = h["vertices"]["offset"];
    EXPECT_EQ(stride, (6 + 2 + 4) * 8u);
    EXPECT_EQ(h["vertices"]["fields"].size(), 4u);
    for (std::size_t v = 0; v < base.num_vertices(); ++v) {
        double rec[12];
        std::memcpy(rec, bytes.data() + offset + v * stride, sizeof rec);
        EXPECT_EQ(rec[0], base.positions[v].x);
        EXPECT_EQ(rec[6], base.uvs[v][0]);
        EXPECT_EQ(rec[7], base.uvs[v][1]);
        EXPECT_EQ(rec[9], 0.5);
    }
    ASSERT_TRUE(h.contains("face_materials"));
    EXPECT_EQ(h["materials"], nlohmann::json(in.materials));
    const std::size_t mo = h["face_materials"]["offset"];
    ASSERT_EQ(bytes.size(), mo + 4 * base.num_faces());
    for (std::size_t f = 0; f < base.num_faces(); ++f) {
        std::uint32_t m = 0;
        std::memcpy(&m, bytes.data() + mo + 4 * f, 4);
        EXPECT_EQ(m, base.face_materials[f]);
    }
}

}  // namespace
}  // namespace pnsimp
