// SPEC §1 tessellation: exact counts, watertightness, and accuracy on spheres.
#include <gtest/gtest.h>

#include <set>

#include "pnsimp/errors.h"
#include "pnsimp/shapes.h"
#include "pnsimp/tessellate.h"

using namespace pnsimp;

namespace {

double max_radial_error(const TriangleMesh& m, int samples_per_edge) {
    // Sample every triangle densely (flat interpolation of its corners) and take |‖p‖ − 1|.
    double worst = 0;
    const int n = samples_per_edge;
    for (const Triangle& t : m.triangles)
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j) {
                const double u = double(i) / n, v = double(j) / n;
                const Vec3 p = (1 - u - v) * m.positions[t[0]] + u * m.positions[t[1]] + v * m.positions[t[2]];
                worst = std::max(worst, std::abs(norm(p) - 1.0));
            }
    return worst;
}

}  // namespace

TEST(Tessellate, ExactCountsAndClosedManifoldOutput) {
    for (const TriangleMesh& base : {shapes::icosphere(1), shapes::torus(12, 8), shapes::cube_grid(3)}) {
        const MeshInfo bi = compute_info(base);
        ASSERT_TRUE(bi.closed() && bi.manifold());
        for (int n : {1, 2, 3, 4, 7, 8}) {
            const TriangleMesh t = tessellate(base, n);
            const std::size_t V = base.num_vertices(), E = bi.edges, F = base.num_faces();
            EXPECT_EQ(t.num_vertices(), V + E * (n - 1) + F * (n - 1) * (n - 2) / 2) << "N = " << n;
            EXPECT_EQ(t.num_faces(), F * n * n);
            const MeshInfo ti = compute_info(t);
            EXPECT_EQ(ti.boundary_edges, 0u);
            EXPECT_EQ(ti.non_manifold_edges, 0u);
            EXPECT_EQ(ti.non_manifold_vertices, 0u);
            EXPECT_EQ(ti.misoriented_edges, 0u);
            EXPECT_EQ(ti.genus, bi.genus);
            EXPECT_EQ(ti.duplicate_positions, 0u);
            EXPECT_EQ(ti.zero_area_faces, 0u);
            EXPECT_EQ(t.normals.size(), t.positions.size());
        }
    }
}

TEST(Tessellate, SameOutputForAnyThreadCount) {
    const TriangleMesh base = shapes::icosphere(3);
    const TriangleMesh a = tessellate(base, 5, 1), b = tessellate(base, 5, 2), c = tessellate(base, 5, 0);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.positions, c.positions);
    EXPECT_EQ(a.normals, c.normals);
}

TEST(Tessellate, FlatMeshStaysFlat) {
    const TriangleMesh t = tessellate(shapes::plane_grid(4), 6);
    for (const Vec3& p : t.positions) EXPECT_EQ(p.z, 0.0);
}

TEST(Tessellate, PNSphereIsCloserThanFlatAndImprovesWithRefinement) {
    double previous = 1e9;
    for (int level = 0; level <= 3; ++level) {
        const TriangleMesh base = shapes::icosphere(level);  // exact sphere normals
        const double flat = max_radial_error(base, 16);
        const double pn = max_radial_error(tessellate(base, 8), 4);
        EXPECT_LT(pn, flat) << "level " << level;
        EXPECT_LT(pn, previous) << "level " << level;
        previous = pn;
    }
}

TEST(Tessellate, RefusesBadArguments) {
    TriangleMesh m = shapes::icosphere(0);
    EXPECT_THROW(tessellate(m, 0), Error);
    EXPECT_THROW(tessellate(m, 2000), Error);
    m.normals.clear();
    EXPECT_THROW(tessellate(m, 2), Error);
}

TEST(Tessellate, CreaseRuleKeepsCubeFacesFlatAndStaysWatertight) {
    const TriangleMesh cube = shapes::cube_grid(3, 2.0);  // angle-weighted normals: bent at the creases
    const TriangleMesh plain = tessellate(cube, 6, 1, 0.0);
    const TriangleMesh creased = tessellate(cube, 6, 1, 40.0);
    auto off_faces = [](const TriangleMesh& m) {  // distance of the farthest point from the cube's surface
        double worst = 0;
        for (const Vec3& p : m.positions) {
            const double a = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
            worst = std::max(worst, std::abs(a - 1.0));
        }
        return worst;
    };
    const double diag = 2.0 * std::sqrt(3.0);
    EXPECT_LT(off_faces(creased), 1e-9 * diag);
    EXPECT_GT(off_faces(plain), 1e-3 * diag) << "without the rule the patches bulge at the creases";
    const MeshInfo i = compute_info(creased);
    EXPECT_TRUE(i.closed() && i.manifold());
    EXPECT_EQ(i.duplicate_positions, 0u);
    EXPECT_EQ(creased.num_faces(), cube.num_faces() * 36);
    // On a smooth shape with no edge over the angle, the rule changes nothing.
    const TriangleMesh s = shapes::icosphere(3);
    EXPECT_EQ(tessellate(s, 4, 1, 40.0).positions, tessellate(s, 4, 1, 0.0).positions);
}

TEST(Tessellate, EdgePathsRunAlongTheBaseEdgesOfTheOutput) {
    TriangleMesh base = shapes::torus(12, 8);
    base.normals = angle_weighted_normals(base);
    for (int N : {1, 2, 5}) {
        const TriangleMesh t = tessellate(base, N);
        const std::vector<std::uint32_t> paths = tessellation_edge_paths(base, N);
        const std::size_t E = 3 * base.num_faces() / 2;  // closed surface
        ASSERT_EQ(paths.size(), E * std::size_t(N + 1)) << "N = " << N;
        std::set<std::pair<std::uint32_t, std::uint32_t>> base_edges, out_edges;
        for (const auto& f : base.triangles)
            for (int k = 0; k < 3; ++k) base_edges.insert(std::minmax(f[std::size_t(k)], f[std::size_t((k + 1) % 3)]));
        for (const auto& f : t.triangles)
            for (int k = 0; k < 3; ++k) out_edges.insert(std::minmax(f[std::size_t(k)], f[std::size_t((k + 1) % 3)]));
        std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
        for (std::size_t e = 0; e < paths.size(); e += std::size_t(N) + 1) {
            const std::uint32_t a = paths[e], b = paths[e + std::size_t(N)];
            EXPECT_LT(a, b);
            EXPECT_TRUE(base_edges.count({a, b})) << "path ends are a base edge";
            EXPECT_TRUE(seen.insert({a, b}).second) << "each edge once";
            for (std::size_t k = 0; k < std::size_t(N); ++k)
                EXPECT_TRUE(out_edges.count(std::minmax(paths[e + k], paths[e + k + 1]))) << "consecutive points share an output edge";
        }
        EXPECT_EQ(seen.size(), base_edges.size());
    }
}
