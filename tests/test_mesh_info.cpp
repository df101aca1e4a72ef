// `info` figures: hand-made meshes with argued answers, and every mesh of ../shared/data against
// its manifest.json.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "mesh/topology.h"
#include "pnsimp/io.h"
#include "pnsimp/mesh.h"
#include "test_util.h"

using namespace pnsimp;

TEST(MeshInfo, ClosedShapesHaveTheirGenus) {
    const MeshInfo s = compute_info(shapes::icosphere(2));
    EXPECT_EQ(s.vertices, 162u);
    EXPECT_EQ(s.faces, 320u);
    EXPECT_EQ(s.edges, 480u);
    EXPECT_EQ(s.genus, 0);
    EXPECT_EQ(s.euler_characteristic, 2);
    const MeshInfo t = compute_info(shapes::torus(10, 6));
    EXPECT_EQ(t.genus, 1);
    EXPECT_EQ(t.components, 1u);
    const MeshInfo c = compute_info(shapes::cube_grid(4));
    EXPECT_EQ(c.faces, 12u * 16u);
    EXPECT_EQ(c.vertices, 6u * 16u + 2u);  // V = E − F + 2 with E = 3F/2
    EXPECT_TRUE(c.closed() && c.manifold());
    EXPECT_EQ(c.misoriented_edges, 0u);
    const MeshInfo d = compute_info(shapes::dome_cylinder(16));
    EXPECT_TRUE(d.closed() && d.manifold());
    EXPECT_EQ(d.genus, 0);
}

// A vertex is non-manifold when its faces form more than one fan: two cones joined at their
// apex, k faces each. Both sizes of fan (a few faces, searched linearly; many, sorted) give the
// same answer (the apex has 2k faces: 32 and fewer are searched linearly), and a single cone's apex and rim are manifold.
TEST(MeshInfo, AVertexWhereTwoFansMeetIsNonManifoldWhateverTheirSize) {
    for (const int k : {3, 6, 16, 17, 40, 500}) {
        TriangleMesh m;
        m.positions.push_back({0, 0, 0});  // the apex of both cones
        for (int c = 0; c < 2; ++c)
            for (int i = 0; i < k; ++i) {
                const double a = 2 * 3.141592653589793 * i / k;
                m.positions.push_back({std::cos(a), std::sin(a), c ? -1.0 : 1.0});
            }
        for (std::uint32_t c = 0; c < 2; ++c)
            for (std::uint32_t i = 0; i < std::uint32_t(k); ++i)
                m.triangles.push_back({0, 1 + c * k + i, 1 + c * k + (i + 1) % k});
        const std::vector<char> both = non_manifold_vertex_flags(m);
        EXPECT_EQ(std::count(both.begin(), both.end(), 1), 1) << k;
        EXPECT_EQ(both[0], 1) << k;
        m.triangles.resize(std::size_t(k));  // one cone
        const std::vector<char> one = non_manifold_vertex_flags(m);
        EXPECT_EQ(std::count(one.begin(), one.end(), 1), 0) << k;
    }
}

TEST(MeshInfo, DefectsAreCounted) {
    TriangleMesh m;
    // Two triangles sharing edge 0–1 with the same direction (misoriented), one degenerate face,
    // one unreferenced vertex, one duplicate position, and a bow-tie vertex 0.
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {5, 5, 5}, {0, 1, 0}, {-1, 0, 1}, {-1, 1, 1}};
    m.triangles = {{0, 1, 2}, {0, 1, 3}, {2, 2, 1}, {0, 6, 7}};
    const MeshInfo i = compute_info(m);
    EXPECT_EQ(i.unreferenced_vertices, 2u);  // 4 and 5
    EXPECT_EQ(i.duplicate_positions, 1u);    // 5 repeats 2
    EXPECT_EQ(i.degenerate_faces, 1u);
    EXPECT_EQ(i.zero_area_faces, 1u);
    EXPECT_EQ(i.misoriented_edges, 1u);
    EXPECT_EQ(i.non_manifold_vertices, 1u);  // vertex 0: fan {0,1,2},{0,1,3} and separate {0,6,7}
    EXPECT_EQ(i.components, 1u);
    EXPECT_EQ(i.genus, -1);
    TriangleMesh nm;
    nm.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    nm.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    const MeshInfo j = compute_info(nm);
    EXPECT_EQ(j.non_manifold_edges, 1u);
    EXPECT_EQ(j.boundary_edges, 6u);
    EXPECT_EQ(j.boundary_loops, 1u);
}

TEST(MeshInfoRealMeshes, EveryMeshMatchesTheManifest) {
    PNSIMP_REQUIRE_SHARED_DATA();
    const std::string root = pnsimp::test::shared_data();
    const auto manifest = nlohmann::json::parse(pnsimp::test::read_text(root + "/manifest.json"));
    int checked = 0;
    for (const auto& row : manifest) {
        const std::string path = root + "/" + row["path"].get<std::string>();
        SCOPED_TRACE(path);
        if (!std::filesystem::exists(path)) {
            ADD_FAILURE() << "listed in manifest but missing";
            continue;
        }
        const ReadResult r = read_mesh(path);
        const MeshInfo i = compute_info(r.mesh);
        EXPECT_EQ(i.vertices, row["V"].get<std::size_t>());
        EXPECT_EQ(r.report.source_faces, row["F"].get<std::size_t>());
        EXPECT_EQ(i.faces, row["T"].get<std::size_t>());
        EXPECT_EQ(r.report.polygons_split, row["nontri"].get<std::size_t>());
        EXPECT_EQ(i.edges, row["E"].get<std::size_t>());
        EXPECT_EQ(i.boundary_edges, row["bnd_edges"].get<std::size_t>());
        EXPECT_EQ(i.boundary_loops, row["bnd_loops"].get<std::size_t>());
        EXPECT_EQ(i.non_manifold_edges, row["nm_edges"].get<std::size_t>());
        EXPECT_EQ(i.non_manifold_vertices, row["nm_verts"].get<std::size_t>());
        EXPECT_EQ(i.components, row["cc"].get<std::size_t>());
        EXPECT_EQ(i.euler_characteristic, row["chi"].get<long long>());
        if (row["genus"].is_null()) EXPECT_EQ(i.genus, -1);
        else EXPECT_EQ(i.genus, row["genus"].get<int>());
        EXPECT_EQ(i.duplicate_positions, row["dupV"].get<std::size_t>());
        EXPECT_EQ(i.unreferenced_vertices, row["unref"].get<std::size_t>());
        EXPECT_EQ(i.degenerate_faces, row["degen_idx"].get<std::size_t>());
        EXPECT_EQ(i.zero_area_faces, row["zero_area"].get<std::size_t>());
        EXPECT_EQ(i.misoriented_edges, row["orient_bad"].get<std::size_t>());
        EXPECT_NEAR(i.bbox.diagonal(), row["bbox_diag"].get<double>(), 1e-5 * row["bbox_diag"].get<double>());
        ++checked;
    }
    EXPECT_EQ(checked, int(manifest.size()));
}
