// The tessellation (docs/method.md#tessellation): exact counts, watertightness, and accuracy on spheres.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <utility>

#include "pnsimp/errors.h"
#include "pnsimp/mesh.h"
#include "pnsimp/pn_surface.h"
#include "tessellation/pn_layout.h"
#include "test_util.h"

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

// Progress: from 0 to 1 in order, watching changes nothing, and a cancel at any call stops the
// work. At N = 128 a face makes 16,384 triangles, so the 80 faces fill more than one slab of about
// a million points, and the uvs' pass adds its own calls.
TEST(Tessellate, ProgressRisesToOneAndACancelAtAnyCallStopsIt) {
    TriangleMesh base = shapes::icosphere(1);
    for (const Vec3& p : base.positions) base.uvs.push_back({float(p.x), float(p.y)});
    const TriangleMesh plain = tessellate(base, 128, 0, 0.0);
    std::vector<double> seen;
    const TriangleMesh watched = tessellate(base, 128, 0, 0.0, [&](double f) { seen.push_back(f); return true; });
    EXPECT_EQ(watched.positions, plain.positions);
    EXPECT_EQ(watched.triangles, plain.triangles);
    EXPECT_EQ(watched.uvs, plain.uvs);
    ASSERT_GE(seen.size(), 6u) << "0, the edges, two slabs of patches, two of uvs";
    EXPECT_EQ(seen.front(), 0.0);
    EXPECT_EQ(seen.back(), 1.0);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_GT(std::count_if(seen.begin(), seen.end(), [](double f) { return f > 0 && f < 1; }), 1);
    for (std::size_t k : {std::size_t(1), seen.size() / 2, seen.size()}) {  // the first, a patch slab, the uvs' last
        std::size_t calls = 0;
        try {
            tessellate(base, 128, 0, 0.0, [&](double) { return ++calls < k; });
            ADD_FAILURE() << "not cancelled at call " << k;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Cancelled);
            EXPECT_EQ(calls, k);
        }
    }
}

// An output the machine cannot hold is refused before anything is allocated, with its size:
// the allocation itself would not fail, the kernel would kill the process as the pages fill.
TEST(Tessellate, AnOutputBeyond32BitIndicesOrThisMachinesMemoryIsRefusedUpFront) {
    const auto message = [](const TriangleMesh& base, int n) {
        return pnsimp::test::error_of([&] { tessellate(base, n); }, ErrorKind::InvalidArgument);
    };
    TriangleMesh big = shapes::torus(64, 40);  // 5120 faces: 5.4e9 triangles at N = 1024
    big.normals = angle_weighted_normals(big);
    EXPECT_NE(message(big, 1024).find("beyond 32-bit indices"), std::string::npos) << message(big, 1024);
    // 4000 faces at N = 1024: 4.2e9 triangles, within 32 bits, and some 150 GiB of arrays.
    const double memory = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
    if (!(memory < 128.0 * (1u << 30))) GTEST_SKIP() << "a machine of 128 GiB or more could hold it";
    TriangleMesh four = shapes::torus(50, 40);
    four.normals = angle_weighted_normals(four);
    ASSERT_EQ(four.num_faces(), 4000u);
    const std::string m = message(four, 1024);
    EXPECT_NE(m.find("more than this machine's"), std::string::npos) << m;
    EXPECT_NE(m.find("4000 faces"), std::string::npos) << m;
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

namespace {

// A tetrahedron at skew coordinates with every vertex split per face (a face's own three
// vertices), each copy carrying its face's normal: every edge a split crease.
TriangleMesh split_tetrahedron() {
    const std::array<Vec3, 4> p = {Vec3{0.1234, -0.3071, 0.2213}, Vec3{1.0377, 0.1419, -0.2903},
                                   Vec3{0.2969, 0.9811, 0.1777}, Vec3{0.4441, 0.3137, 1.1093}};
    const std::array<Triangle, 4> faces = {Triangle{0, 2, 1}, Triangle{0, 1, 3}, Triangle{1, 2, 3}, Triangle{0, 3, 2}};
    TriangleMesh m;
    for (const Triangle& t : faces) {
        const Vec3 n = normalized(cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]));
        const auto first = std::uint32_t(m.positions.size());
        for (auto v : t) {
            m.positions.push_back(p[v]);
            m.normals.push_back(n);
        }
        m.triangles.push_back({first, first + 1, first + 2});
    }
    return m;
}

}  // namespace

// Split vertices with different normals are read as creases with no angle given: straight
// edges, flat faces here, and both sides' edge points equal bit for bit (welded: closed).
TEST(Tessellate, SplitVerticesAreCreasesAndStayWatertight) {
    const TriangleMesh m = split_tetrahedron();
    for (int N : {2, 5, 7, 16}) {
        const TriangleMesh t = tessellate(m, N, 1, 0.0);
        EXPECT_EQ(test::welded_boundary_edges(t), 0u) << "N = " << N;
        double worst = 0;  // distance of each face's points from its base plane
        for (std::size_t f = 0; f < m.num_faces(); ++f) {
            const Triangle& b = m.triangles[f];
            const Vec3 n = m.normals[b[0]];
            for (std::size_t k = f * std::size_t(N * N); k < (f + 1) * std::size_t(N * N); ++k)
                for (auto v : t.triangles[k]) worst = std::max(worst, std::abs(dot(t.positions[v] - m.positions[b[0]], n)));
        }
        EXPECT_LT(worst, 1e-12) << "N = " << N << ": a split crease is straight, so flat normals give flat faces";
    }
}

// A split whose copies carry the same normal (a texture seam) is no crease: the surface is the
// one of the welded mesh.
TEST(Tessellate, SplitWithEqualNormalsIsNoCrease) {
    TriangleMesh welded = shapes::icosphere(1);
    welded.normals = angle_weighted_normals(welded);
    TriangleMesh seam = welded;  // faces using vertex 0 after the first get a copy of it
    bool first = true;
    for (Triangle& t : seam.triangles)
        for (auto& v : t)
            if (v == 0) {
                if (first) {
                    first = false;
                    continue;
                }
                v = std::uint32_t(seam.positions.size());
                seam.positions.push_back(welded.positions[0]);
                seam.normals.push_back(welded.normals[0]);
            }
    const int N = 6;
    const TriangleMesh a = tessellate(welded, N, 1, 0.0), b = tessellate(seam, N, 1, 0.0);
    std::set<std::array<double, 3>> pa, pb;
    for (const Triangle& t : a.triangles)
        for (auto v : t) pa.insert({a.positions[v].x, a.positions[v].y, a.positions[v].z});
    for (const Triangle& t : b.triangles)
        for (auto v : t) pb.insert({b.positions[v].x, b.positions[v].y, b.positions[v].z});
    double worst = 0;  // every point of the seamed surface is one of the welded surface's
    for (const auto& q : pb) {
        double best = 1e9;
        for (const auto& r : pa) best = std::min(best, std::hypot(q[0] - r[0], q[1] - r[1], q[2] - r[2]));
        worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 1e-12);
}

// enumerate_edges: every undirected edge once, in (lo, hi) order, from the triangles alone. A
// torus (χ = 0) has E = 3F/2 edges, each used by two faces; the vertex numbering is shuffled and
// half the faces turned, so lo is not the first corner, and a degenerate face is left out.
TEST(PnLayout, EnumeratesEachUndirectedEdgeOnceInOrder) {
    TriangleMesh m = shapes::torus(9, 7);
    std::vector<std::uint32_t> perm(m.num_vertices());
    std::iota(perm.begin(), perm.end(), 0u);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
        for (auto& v : m.triangles[f]) v = perm[v];
        if (f % 2) std::swap(m.triangles[f][1], m.triangles[f][2]);
    }
    const std::size_t nf = m.triangles.size();
    m.triangles.push_back({3, 3, 8});  // degenerate
    PNLayout L;
    enumerate_edges(m.triangles, L);
    ASSERT_EQ(L.faces.size(), nf);
    EXPECT_EQ(L.faces.back(), nf - 1);
    ASSERT_EQ(L.edges.size(), 3 * nf / 2);
    for (std::size_t e = 1; e < L.edges.size(); ++e) EXPECT_LT(L.edges[e - 1], L.edges[e]);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const Triangle& t = m.triangles[L.faces[s / 3]];
        const std::uint64_t a = t[s % 3], b = t[(s % 3 + 1) % 3];
        EXPECT_EQ(L.edges[L.edge_of[s]], std::min(a, b) << 32 | std::max(a, b)) << "slot " << s;
    }
    for (std::size_t e = 0; e < L.edges.size(); ++e) {
        EXPECT_EQ(L.edge_uses[e], 2u);
        EXPECT_LT(L.edge_slot_a[e], L.edge_slot_b[e]);
        EXPECT_EQ(L.edge_of[L.edge_slot_a[e]], e);
        EXPECT_EQ(L.edge_of[L.edge_slot_b[e]], e);
    }
    TriangleMesh bare;  // connectivity only, as the fit passes its welded copy
    bare.triangles = m.triangles;
    PNLayout B;
    enumerate_edges(bare.triangles, B);
    EXPECT_EQ(B.edges, L.edges);
    EXPECT_EQ(B.edge_of, L.edge_of);
}
