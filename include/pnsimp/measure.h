// pnsimp — Metro-style distance between two surfaces (Cignoni, Rocchini, Scopigno 1998; docs/method.md#measuring-the-output).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// Exact closest-point queries on a mesh's triangles through Embree's BVH (the triangles
/// projected in double precision, the tree's float culling kept conservative). Zero-area
/// triangles are left out (they add no surface). Of several equally close triangles the one
/// first in the mesh is returned. Safe to query from several threads at once. From 2^21 faces on
/// the triangles are cut into up to 16 spatial parts, each with its own tree, built one after the
/// other: building a tree takes a few times the tree's memory while it runs, so this keeps the
/// build's peak to one part's. The answers are the same.
/// Throws Error(InvalidMesh) if the mesh has no triangle with area.
class SurfaceIndex {
public:
    /// How the tree is built. The answers are the same either way (ties go to the first face).
    enum class Tree {
        Fast,   ///< for query speed (Embree's high-quality build): about 70 bytes per face
        Small,  ///< in spatial order (Embree's Morton build): about 20 bytes per face, queries
                ///< about 15 % slower (docs/performance.md#memory-on-large-inputs)
    };
    /// `progress`, if set, is called on the calling thread during the build (which takes about a
    /// second per million faces) with the fraction built; returning false stops the build with
    /// Error(Cancelled), as does an exception it throws (which then reaches the caller).
    explicit SurfaceIndex(const TriangleMesh& mesh, const std::function<bool(double)>& progress = {}, Tree tree = Tree::Fast);
    /// The same index without its own copy of the mesh: it reads `mesh`'s positions and (when
    /// every triangle has area) its triangles where they are, so `mesh` must outlive the index
    /// and stay unchanged. About 24 bytes per face less.
    static SurfaceIndex borrowing(const TriangleMesh& mesh, const std::function<bool(double)>& progress = {},
                                  Tree tree = Tree::Fast);
    /// An index over `mesh`, borrowed as borrowing() does, whose tree can follow the mesh's
    /// positions as they move: see refit(). Its tree is Embree's two-level one.
    static SurfaceIndex following(const TriangleMesh& mesh, const std::function<bool(double)>& progress = {});
    /// For an index made by following(), after the mesh's positions moved in place (the same
    /// triangles, in the same arrays): the tree's boxes are fitted to them again, several times
    /// faster than a new build, and the answers are those of a new index. Where the arrays were
    /// reallocated or a face gained or lost its area, it is built anew instead. Throws
    /// Error(InvalidArgument) for another index, and otherwise as the constructor does.
    void refit(const std::function<bool(double)>& progress = {});
    ~SurfaceIndex();
    SurfaceIndex(SurfaceIndex&&) noexcept;
    SurfaceIndex& operator=(SurfaceIndex&&) noexcept;

    struct Hit {
        Vec3 point;           ///< closest point on the surface
        std::uint32_t face;   ///< index of its triangle in the mesh given to the constructor
        double distance;
    };
    Hit closest(const Vec3& query) const;
    /// The same answer as closest(query), searched only within (a hair more than) the distance
    /// to `near`, a point on the surface close to the query, e.g. the previous query's closest
    /// point when queries come in surface order: faster then. (Two candidates whose computed
    /// distances differ only by rounding may come out the other way round.)
    Hit closest(const Vec3& query, const Vec3& near) const;
    /// The number of triangles of the mesh given to the constructor (zero-area ones included).
    std::size_t num_faces() const;

private:
    SurfaceIndex(const TriangleMesh& mesh, const std::function<bool(double)>& progress, Tree tree, bool borrow,
                 std::size_t part_faces, bool follows);
    friend SurfaceIndex surface_index_in_parts(const TriangleMesh&, std::size_t, SurfaceIndex::Tree);  // tests' access
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// One direction, "from" surface sampled, distances to the "to" surface.
struct OneSidedDistance {
    double max = 0;   ///< over area, edge and vertex samples (Hausdorff)
    double mean = 0;  ///< over area samples
    double rms = 0;   ///< over area samples
    std::size_t area_samples = 0, edge_samples = 0, vertex_samples = 0;
};

/// The default area samples per direction: max(1,000,000, 10 × the larger face count).
inline std::size_t default_sample_count(std::size_t faces_a, std::size_t faces_b) {
    const std::size_t larger = faces_a > faces_b ? faces_a : faces_b;
    return larger > 100000 ? 10 * larger : 1000000;
}

struct DistanceReport {
    OneSidedDistance a_to_b, b_to_a;
    /// docs/method.md#measuring-the-output: max of the maxima; average of the two means; root of the average mean square.
    double max = 0, mean = 0, rms = 0;
    double diagonal = 0;  ///< bounding-box diagonal of A: relative figures are value / diagonal
};

struct MeasureOptions {
    /// Area samples per direction; 0 = default_sample_count() of the two meshes.
    std::size_t samples = 0;
    /// Edge samples per direction as a fraction of the area samples (they count for the max).
    double edge_sample_fraction = 0.1;
    std::uint64_t seed = 1;  ///< the same seed gives the same samples and the same report
    int threads = 0;         ///< 0 = all cores; the report does not depend on it
    /// Called from the calling thread with 0 while each closest-point tree is built, then with
    /// the fraction of the samples (and vertices) measured about every 65,000 of them (a fraction
    /// of a second); return false to cancel (Error(Cancelled)).
    std::function<bool(double)> progress;
};

/// Metro's samples of a surface: `area` area-uniform points on the faces (stratified over the
/// cumulative area, jittered by the seed), `edge` points uniform along the face sides. The
/// vertices are sampled separately. Deterministic for a seed, on every platform.
struct SurfaceSamples {
    std::vector<Vec3> area, edge;
    std::vector<std::uint32_t> area_face;  ///< the face each area sample lies on
};
SurfaceSamples sample_surface(const TriangleMesh& mesh, std::size_t area_samples, std::size_t edge_samples,
                              std::uint64_t seed);

/// Samples `from` (area-uniform points on its faces, points along its edges, its vertices) and
/// returns the distances of the samples to `to`, as Metro does. Deterministic for a seed.
OneSidedDistance one_sided_distance(const TriangleMesh& from, const SurfaceIndex& to, const MeasureOptions& options,
                                    std::vector<double>* vertex_distances = nullptr);

/// The same figures restricted to a region of A given per vertex of A (e.g. the top 30 % of the
/// feature metric, docs/method.md#feature-weights): a sample counts when its nearest vertex of A is in the region: for
/// samples on A, the nearest corner of their face; for samples on B, the nearest corner of the
/// face of A closest to them. Vertices of B count for the max when their closest point's
/// nearest corner is in the region. Figures are 0 for a direction with no sample in the region.
DistanceReport measure_distance_in_region(const TriangleMesh& a, const TriangleMesh& b,
                                          const std::vector<char>& a_region, const MeasureOptions& options = {});

/// The distance of each vertex of `from` to `to` (0 for unreferenced vertices): Metro's vertex
/// samples, which count for the maximum.
std::vector<double> vertex_distances(const TriangleMesh& from, const SurfaceIndex& to, int threads = 0);

/// Both directions and the symmetric figures. Throws Error(InvalidMesh) if either mesh has no
/// triangle with positive area.
DistanceReport measure_distance(const TriangleMesh& a, const TriangleMesh& b, const MeasureOptions& options = {});

/// The same with A's index already built (measuring many meshes against one reference).
DistanceReport measure_distance(const TriangleMesh& a, const SurfaceIndex& a_index, const TriangleMesh& b,
                                const MeasureOptions& options = {});

/// How far two surfaces' texture coordinates and colours are apart (docs/method.md#attributes):
/// each area sample's value (interpolated on its face) against the value at its closest point on
/// the other surface, both directions, as Euclidean distances (uv in texture units: multiply by
/// the texture's size for pixels; colours in RGBA [0, 1]). Symmetric figures as for distances;
/// p90 is the 90th percentile of both directions' samples together, which a sample that lands on
/// the other side of a seam (a jump of the whole chart) does not move as it moves the maximum.
struct AttributeDeviation {
    struct Figures {
        double max = 0, mean = 0, rms = 0, p90 = 0;
    };
    bool uv = false, color = false;  ///< measured: both meshes carry them
    Figures uv_figures, color_figures;
    std::size_t samples = 0;         ///< area samples per direction
};
AttributeDeviation measure_attribute_deviation(const TriangleMesh& a, const TriangleMesh& b, const MeasureOptions& options = {});

/// The figures as one JSON object, the keys `pnsimp measure --json` prints: "diagonal";
/// "a_to_b" and "b_to_a" (max, mean, rms, their _rel to the diagonal, area/edge/vertex samples);
/// "symmetric" (max, mean, rms and _rel); with `attributes`, "uv" and "colour" where measured
/// (max, mean, rms, p90), and "uv_pixels" (the same × texture_size) where texture_size > 0.
std::string measure_json(const DistanceReport& distance, const AttributeDeviation* attributes = nullptr,
                         double texture_size = 0);

}  // namespace pnsimp
