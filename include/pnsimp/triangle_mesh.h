// pnsimp — the indexed triangle mesh every function takes and returns, and its diagnostics.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pnsimp/vec3.h"

namespace pnsimp {

using Triangle = std::array<std::uint32_t, 3>;

/// An indexed triangle mesh. #V positions, #F triangles (counter-clockwise = outward), and
/// either no normals or exactly #V unit vertex normals. Indices are < #V (readers guarantee it;
/// `validate` checks it). Degenerate triangles (a repeated index) may be present after reading.
struct TriangleMesh {
    std::vector<Vec3> positions;
    std::vector<Triangle> triangles;
    std::vector<Vec3> normals;  ///< empty, or one unit normal per vertex

    std::size_t num_vertices() const { return positions.size(); }
    std::size_t num_faces() const { return triangles.size(); }
    bool has_normals() const { return !normals.empty() && normals.size() == positions.size(); }
};

/// A triangle that repeats a vertex index (no surface, no edges of its own).
inline bool is_degenerate(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

/// Axis-aligned bounding box of the referenced and unreferenced positions alike.
struct BoundingBox {
    Vec3 min, max;
    double diagonal() const;
};
BoundingBox bounding_box(const std::vector<Vec3>& positions);

/// Throws Error(InvalidMesh) naming `source` if a position is NaN/Inf, an index is out of
/// range, or normals are present with the wrong count. Cheap: O(V + F).
void validate(const TriangleMesh& mesh, const std::string& source);

/// Angle-weighted vertex normals (Thürmer & Wüthrich 1998) of the triangles' geometry.
/// Vertices with no non-degenerate face get (0, 0, 1) as a documented fallback.
std::vector<Vec3> angle_weighted_normals(const TriangleMesh& mesh);

/// Topology and hygiene figures, as `pnsimp info` prints them. Definitions:
/// - edges: undirected vertex pairs of the non-degenerate triangles; boundary edge: used by one
///   triangle; non-manifold edge: used by three or more.
/// - boundary loops: connected components of the graph of boundary edges.
/// - non-manifold vertex: a vertex whose incident triangles do not form one edge-connected fan.
/// - components: connected components of triangles sharing a vertex index.
/// - chi = V_referenced − E + F; genus = (2·components − chi − boundary loops) / 2, given only
///   when the mesh is manifold (no non-manifold edge or vertex), else −1.
/// - duplicate positions: vertices whose exact position another (earlier) vertex has.
/// - degenerate faces: a repeated index; zero-area faces: exact zero cross product (includes
///   degenerate ones).
/// - misoriented edges: manifold interior edges whose two faces run it the same direction.
/// - split crease edges (only for a mesh with normals): pairs of boundary edges at the same two
///   positions whose vertices' normals differ: creases stored as split vertices (SPEC §7), which
///   the tessellation reads as creases; they count among the boundary edges too.
struct MeshInfo {
    std::size_t vertices = 0, faces = 0;
    std::size_t unreferenced_vertices = 0, duplicate_positions = 0;
    std::size_t degenerate_faces = 0, zero_area_faces = 0;
    std::size_t edges = 0, boundary_edges = 0, non_manifold_edges = 0, boundary_loops = 0;
    std::size_t non_manifold_vertices = 0, misoriented_edges = 0, components = 0;
    std::size_t split_crease_edges = 0;
    long long euler_characteristic = 0;
    int genus = -1;  ///< −1 when not manifold
    BoundingBox bbox;
    bool manifold() const { return non_manifold_edges == 0 && non_manifold_vertices == 0; }
    bool closed() const { return boundary_edges == 0; }
};
MeshInfo compute_info(const TriangleMesh& mesh);

}  // namespace pnsimp
