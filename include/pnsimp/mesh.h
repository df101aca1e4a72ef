// pnsimp — the indexed triangle mesh every function takes and returns: its 3-vectors, checks,
// normals, topology figures, the repair front end, and generated shapes for tests and demos.
#pragma once
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pnsimp {

/// A point or direction in double precision. Plain aggregate: {x, y, z}.
struct Vec3 {
    double x = 0, y = 0, z = 0;

    constexpr double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
    constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
    constexpr Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
    friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
constexpr Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(Vec3 a, double s) { return a *= s; }
constexpr Vec3 operator*(double s, Vec3 a) { return a *= s; }
constexpr Vec3 operator/(Vec3 a, double s) { return a *= (1.0 / s); }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
constexpr double squared_norm(const Vec3& a) { return dot(a, a); }
/// Unit vector along a; the zero vector stays zero (no NaN).
inline Vec3 normalized(const Vec3& a) {
    const double l = norm(a);
    return l > 0 ? a / l : Vec3{};
}
inline bool is_finite(const Vec3& a) {
    return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

using Triangle = std::array<std::uint32_t, 3>;
/// A texture coordinate (u, v), v up: OBJ's and OpenGL's convention (glTF's v = 1 − this v).
using Vec2 = std::array<double, 2>;
/// A vertex colour: linear red, green, blue, alpha in [0, 1].
using Rgba = std::array<float, 4>;

/// An indexed triangle mesh. #V positions, #F triangles (counter-clockwise = outward), and
/// either no normals or exactly #V unit vertex normals. Indices are < #V (readers guarantee it;
/// `validate` checks it). Degenerate triangles (a repeated index) may be present after reading.
///
/// Attributes are per vertex, as GPUs and glTF hold them: where a texture coordinate, colour or
/// material changes across an edge (a seam), the vertices there are stored once per side, at the
/// same position. simplify() keeps such seams and gives each side its own values
/// (docs/method.md#attributes).
struct TriangleMesh {
    std::vector<Vec3> positions;
    std::vector<Triangle> triangles;
    std::vector<Vec3> normals;  ///< empty, or one unit normal per vertex

    std::vector<Vec2> uvs;   ///< empty, or #V texture coordinates (glTF TEXCOORD_0, OBJ vt, PLY u v)
    std::vector<Vec2> uvs1;  ///< empty, or #V second texture coordinates (glTF TEXCOORD_1)
    std::vector<Rgba> colors;  ///< empty, or #V vertex colours (glTF COLOR_0, PLY red green blue alpha)
    /// Empty, or #F indices into `materials`: the material each face is drawn with.
    std::vector<std::uint32_t> face_materials;
    std::vector<std::string> materials;  ///< material names (OBJ usemtl, glTF material name or "material_<i>")
    /// Empty, or #F indices into `groups`: the named part each face belongs to (OBJ g).
    std::vector<std::uint32_t> face_groups;
    std::vector<std::string> groups;
    /// OBJ: the material libraries the file named (mtllib), as absolute paths, for the writer to
    /// name from the output's folder.
    std::vector<std::string> material_libraries;

    std::size_t num_vertices() const { return positions.size(); }
    std::size_t num_faces() const { return triangles.size(); }
    bool has_normals() const { return !normals.empty() && normals.size() == positions.size(); }
    /// Any per-vertex attribute besides normals, or per-face materials.
    bool has_attributes() const {
        return !uvs.empty() || !uvs1.empty() || !colors.empty() || !face_materials.empty() || !face_groups.empty();
    }
};

/// The attributes a mesh carries, in words ("uv, colour, 2 materials, 3 groups"; "none").
std::string describe_attributes(const TriangleMesh& mesh);

/// A triangle that repeats a vertex index (no surface, no edges of its own).
inline bool is_degenerate(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

/// Axis-aligned bounding box of the referenced and unreferenced positions alike.
struct BoundingBox {
    Vec3 min, max;
    double diagonal() const;
};
BoundingBox bounding_box(const std::vector<Vec3>& positions);

/// Throws Error(InvalidMesh) naming `source` if a position is NaN/Inf, an index is out of
/// range, normals or an attribute are present with the wrong count, an attribute is NaN/Inf or a
/// face's material is out of range. Cheap: O(V + F).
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
///   positions whose vertices' normals differ: creases stored as split vertices (docs/method.md#creases), which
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
    /// Closed once the creases stored as split vertices are welded: every boundary edge is a side
    /// of one (a simplified closed mesh with creases).
    bool closed_up_to_creases() const { return boundary_edges == 2 * split_crease_edges; }
};
MeshInfo compute_info(const TriangleMesh& mesh);

struct RepairOptions {
    /// Merge vertices closer than this fraction of the bounding-box diagonal (transitively, each
    /// group onto its lowest-index vertex, which keeps its position). 0: only bit-identical
    /// positions; negative: no welding.
    double weld = 0;
    bool remove_degenerate_faces = true;  ///< faces with a repeated vertex (also those welding makes)
    bool remove_duplicate_faces = true;   ///< same three vertices in any order: the first is kept
    bool split_non_manifold_vertices = true;  ///< one copy of the vertex per edge-connected fan of faces
    bool orient = true;  ///< orient each orientable component consistently (closed: outward)
    bool remove_unreferenced_vertices = true;
    /// Called between the steps with the fraction of them done; return false to cancel
    /// (Error(Cancelled)). Each step is one pass over the mesh (a fraction of a second a million faces).
    std::function<bool(double)> progress;
};

struct RepairReport {
    std::size_t welded_vertices = 0;        ///< vertices merged into another
    std::size_t degenerate_faces = 0;       ///< removed
    std::size_t duplicate_faces = 0;        ///< removed
    std::size_t split_vertices = 0;         ///< copies added at non-manifold vertices
    std::size_t flipped_faces = 0;          ///< faces turned over to agree with their component
    std::size_t non_orientable_components = 0;  ///< left as they were (e.g. a Möbius strip)
    std::size_t unreferenced_vertices = 0;  ///< removed
    bool changed() const {
        return welded_vertices || degenerate_faces || duplicate_faces || split_vertices || flipped_faces ||
               unreferenced_vertices;
    }
    /// "welded 12 vertices, removed 3 degenerate faces, ..." or "nothing to repair".
    std::string summary() const;
};

/// Repairs `mesh` in place: normals and attributes follow their vertices, materials their faces;
/// welding merges only vertices whose attributes are equal too, so seams stay. Deterministic.
/// Non-manifold edges (three or more faces) are kept: the simplifier locks them.
RepairReport repair(TriangleMesh& mesh, const RepairOptions& options = {});

}  // namespace pnsimp

namespace pnsimp::shapes {

/// Icosahedron subdivided `level` times (1-to-4), projected to the sphere of `radius` at the
/// origin. 20·4^level faces, closed, genus 0. Normals: the exact sphere normals.
TriangleMesh icosphere(int level, double radius = 1.0);

/// Axis-aligned cube [-s/2, s/2]^3 with every side an n×n grid of squares, 12·n² triangles,
/// closed, welded. Normals: angle-weighted.
TriangleMesh cube_grid(int n, double size = 1.0);

/// Flat square [0, s]^2 × {0} made of an n×n grid of squares (2n² triangles), one boundary loop.
/// Normals: +z.
TriangleMesh plane_grid(int n, double size = 1.0);

/// Torus around the z axis, major radius R, minor radius r, nu × nv quads. Closed, genus 1.
/// Normals: exact.
TriangleMesh torus(int nu, int nv, double major_radius = 1.0, double minor_radius = 0.35);

/// The demo shape: a capped cylinder, flat-bottomed with a sharp rim and a hemispherical dome on
/// top, radius 1, height 2 + 1; `segments` around (≥ 8). Closed, genus 0, curved and sharp regions.
TriangleMesh dome_cylinder(int segments);

}  // namespace pnsimp::shapes
