// The repair front end: exact counts on constructed defects, and clean results on dirty meshes.
#include <gtest/gtest.h>

#include <set>

#include <random>

#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "test_util.h"

namespace pnsimp {
namespace {

double signed_volume(const TriangleMesh& m) {
    double v = 0;
    for (const Triangle& t : m.triangles) v += dot(m.positions[t[0]], cross(m.positions[t[1]], m.positions[t[2]])) / 6;
    return v;
}

// A cube (8 vertices, 12 triangles, closed) as a soup: 36 vertices, three per triangle.
TriangleMesh cube_soup() { return test::soup_of(shapes::cube_grid(1)); }

TEST(Repair, WeldsASoupIntoAClosedManifold) {
    TriangleMesh m = cube_soup();
    ASSERT_EQ(m.num_vertices(), 36u);
    const RepairReport r = repair(m);
    EXPECT_EQ(r.welded_vertices, 28u);
    EXPECT_EQ(r.unreferenced_vertices, 28u);
    EXPECT_EQ(m.num_vertices(), 8u);
    EXPECT_EQ(m.num_faces(), 12u);
    const MeshInfo i = compute_info(m);
    EXPECT_TRUE(i.closed());
    EXPECT_TRUE(i.manifold());
    EXPECT_EQ(i.misoriented_edges, 0u);
    EXPECT_NEAR(signed_volume(m), 1.0, 1e-12);  // unit cube, outward
}

TEST(Repair, WeldToleranceIsRelativeToTheDiagonal) {
    TriangleMesh m = cube_soup();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> jitter(-1e-7, 1e-7);
    for (Vec3& p : m.positions) p = p + Vec3{jitter(rng), jitter(rng), jitter(rng)};
    TriangleMesh exact = m;
    EXPECT_EQ(repair(exact).welded_vertices, 0u);  // no two positions are bit-identical any more
    RepairOptions o;
    o.weld = 1e-6;  // diagonal √3: 1.7e-6 > the largest pair distance 3.5e-7
    TriangleMesh tol = m;
    EXPECT_EQ(repair(tol, o).welded_vertices, 28u);
    EXPECT_EQ(tol.num_vertices(), 8u);
    o.weld = -1;  // off
    TriangleMesh none = cube_soup();
    EXPECT_EQ(repair(none, o).welded_vertices, 0u);
    EXPECT_EQ(none.num_vertices(), 36u);
}

TEST(Repair, RemovesDegenerateAndDuplicateFacesAndUnreferencedVertices) {
    TriangleMesh m = shapes::icosphere(2);
    const std::size_t nf = m.num_faces(), nv = m.num_vertices();
    m.triangles.push_back({0, 0, 1});
    m.triangles.push_back({5, 7, 5});
    m.triangles.push_back(m.triangles[3]);
    m.triangles.push_back({m.triangles[4][0], m.triangles[4][2], m.triangles[4][1]});  // reversed copy
    m.positions.push_back({9, 9, 9});
    m.positions.push_back({8, 8, 8});
    const RepairReport r = repair(m);
    EXPECT_EQ(r.degenerate_faces, 2u);
    EXPECT_EQ(r.duplicate_faces, 2u);
    EXPECT_EQ(r.unreferenced_vertices, 2u);
    EXPECT_EQ(r.flipped_faces, 0u);
    EXPECT_EQ(m.num_faces(), nf);
    EXPECT_EQ(m.num_vertices(), nv);
    EXPECT_TRUE(compute_info(m).closed());
}

TEST(Repair, OrientsShuffledAndInsideOutSpheresOutward) {
    TriangleMesh m = shapes::icosphere(3);
    std::mt19937 rng(11);
    std::size_t flipped = 0;
    for (Triangle& t : m.triangles)
        if (rng() % 3 == 0) std::swap(t[1], t[2]), ++flipped;
    ASSERT_GT(flipped, 100u);
    EXPECT_GT(compute_info(m).misoriented_edges, 0u);
    RepairReport r = repair(m);
    EXPECT_EQ(r.flipped_faces, flipped);
    EXPECT_EQ(compute_info(m).misoriented_edges, 0u);
    EXPECT_GT(signed_volume(m), 0);
    for (Triangle& t : m.triangles) std::swap(t[1], t[2]);  // inside out, consistently
    r = repair(m);
    EXPECT_EQ(r.flipped_faces, m.num_faces());
    EXPECT_GT(signed_volume(m), 0);
}

TEST(Repair, LeavesAMoebiusStripAsItIs) {
    TriangleMesh m;
    const int n = 24;
    for (int i = 0; i < n; ++i) {
        const double a = 2 * 3.14159265358979 * i / n, w = 0.3;
        for (int s : {-1, 1}) {
            const double r = 1 + s * w * std::cos(a / 2);
            m.positions.push_back({r * std::cos(a), r * std::sin(a), s * w * std::sin(a / 2)});
        }
    }
    for (int i = 0; i < n; ++i) {
        std::uint32_t a = std::uint32_t(2 * i), b = a + 1, c = std::uint32_t(2 * ((i + 1) % n)), d = c + 1;
        if (i == n - 1) std::swap(c, d);  // the half twist
        m.triangles.push_back({a, c, b});
        m.triangles.push_back({b, c, d});
    }
    const TriangleMesh before = m;
    const RepairReport r = repair(m);
    EXPECT_EQ(r.non_orientable_components, 1u);
    EXPECT_EQ(r.flipped_faces, 0u);
    EXPECT_EQ(m.triangles, before.triangles);
}

TEST(Repair, SplitsABowtieVertex) {
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    m.triangles = {{0, 1, 2}, {0, 3, 4}};
    ASSERT_EQ(compute_info(m).non_manifold_vertices, 1u);
    const RepairReport r = repair(m);
    EXPECT_EQ(r.split_vertices, 1u);
    EXPECT_EQ(m.num_vertices(), 6u);
    EXPECT_EQ(compute_info(m).non_manifold_vertices, 0u);
    EXPECT_EQ(m.positions[5], (Vec3{0, 0, 0}));
}

TEST(Repair, NothingToRepairOnACleanMesh) {
    TriangleMesh m = shapes::torus(30, 20);
    const TriangleMesh before = m;
    const RepairReport r = repair(m);
    EXPECT_FALSE(r.changed());
    EXPECT_EQ(r.summary(), "nothing to repair");
    EXPECT_EQ(m.triangles, before.triangles);
    EXPECT_EQ(m.positions, before.positions);
}

TEST(RepairRealMeshes, DirtyMeshesComeOutClean) {
    PNSIMP_REQUIRE_SHARED_DATA();
    for (const char* name : {"dirty/boeing_cgal.off", "dirty/blobby_shuffled_cgal.off", "dirty/Wuson_assimp.ply",
                             "dirty/teapot_c3d.obj", "thingi10k/thingi10k_40921.stl", "thingi10k/thingi10k_74450.stl"}) {
        TriangleMesh m = read_mesh(std::string(PNSIMP_SHARED_DATA) + "/" + name).mesh;
        if (!m.uvs.empty()) {
            // With its texture coordinates, repair welds only equal (position, uv) pairs: the
            // seams stay, every distinct pair a vertex.
            TriangleMesh with_uv = m;
            std::set<std::pair<std::array<double, 3>, Vec2>> pairs;
            for (std::size_t v = 0; v < m.num_vertices(); ++v) pairs.insert({{m.positions[v].x, m.positions[v].y, m.positions[v].z}, m.uvs[v]});
            const RepairReport ru = repair(with_uv);
            EXPECT_EQ(with_uv.num_vertices(), pairs.size() + ru.split_vertices) << name;  // and the non-manifold copies
        }
        // The geometry's repair, as simplify runs it (its attributes kept aside).
        m.uvs.clear();
        m.colors.clear();
        const RepairReport r = repair(m);
        EXPECT_TRUE(r.changed()) << name;
        const MeshInfo i = compute_info(m);
        EXPECT_EQ(i.duplicate_positions, r.split_vertices) << name;  // only the copies made at non-manifold vertices
        EXPECT_EQ(i.degenerate_faces, 0u) << name;
        EXPECT_EQ(i.unreferenced_vertices, 0u) << name;
        EXPECT_EQ(i.non_manifold_vertices, 0u) << name;
        if (i.non_manifold_edges == 0 && r.non_orientable_components == 0) {
            EXPECT_EQ(i.misoriented_edges, 0u) << name;
        }
    }
}

}  // namespace
}  // namespace pnsimp
