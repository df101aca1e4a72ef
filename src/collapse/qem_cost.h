// Garland & Heckbert 1997's cost model (internal; docs/method.md#flat-qem): area-weighted planes
// of the flat input faces, summed per vertex, plus the boundary-preserving planes.
#pragma once
#include <cstdint>
#include <functional>

#include "collapse/collapse_mesh.h"
#include "quadric/quadric.h"

namespace pnsimp {

/// Garland & Heckbert's boundary planes (1997 §6.1), added to `vertex_quadric` in face order:
/// through each open edge, perpendicular to its face, times `weight` and, with
/// `by_squared_length`, the edge's squared length (a face plane of that size; PN's planes are
/// unweighted, so it weighs one like a sub-triangle plane).
///
/// Which open edges get one: all; none between two vertices flagged in `frozen` (a tile, where
/// such an edge may be a cut between tiles rather than a boundary); or only those (the stitched
/// mesh of a tiled run, where the cuts are closed again; docs/method.md#tiles).
enum class OpenEdges { All, NotBetweenFrozen, OnlyBetweenFrozen };
void add_boundary_planes(const CollapseMesh& m, BigVector<Quadric>& vertex_quadric, double weight, bool by_squared_length,
                         OpenEdges which = OpenEdges::All, const BigVector<char>* frozen = nullptr);
/// The boundary planes a cost model's own constructor adds: every open edge's, except those
/// between frozen vertices where the mesh has some.
inline void add_own_boundary_planes(const CollapseMesh& m, BigVector<Quadric>& vertex_quadric, double weight,
                                    bool by_squared_length) {
    if (m.frozen.empty()) add_boundary_planes(m, vertex_quadric, weight, by_squared_length);
    else add_boundary_planes(m, vertex_quadric, weight, by_squared_length, OpenEdges::NotBetweenFrozen, &m.frozen);
}

/// What a tiled run's tiles hand on to the run on their stitched mesh (docs/method.md#tiles),
/// per vertex and per edge id of that mesh: the quadrics its vertices and edges have summed so
/// far (edges: PN only), and which vertices were frozen (their open edges get boundary planes
/// only now).
struct CarriedQuadrics {
    BigVector<Quadric> vertex, edge;
    BigVector<char> was_frozen;
};

struct QemCostConfig {
    double boundary_weight = 10;  ///< relative to a face plane of the edge's squared length
    int threads = 0;              ///< for the face quadrics; the result does not depend on it
};

class QemCost {
public:
    /// QEM keeps boundaries by its planes, not by pinning their vertices.
    static constexpr bool kPinsBoundary = false;
    /// A collapse changes only the costs of the edges at the new vertex.
    static constexpr bool kTwoRing = false;
    /// A face must face the same side as the input region its vertices stand for (within 90°):
    /// at a CAD part's thin walls and corners the region normals average perpendicular faces, and
    /// a tighter cone refused exact collapses there until none was left.
    static constexpr double kRegionCos = 0.0;
    static constexpr bool kNormalSide = false;

    /// `progress` (at 0) is asked between blocks of faces.
    QemCost(const CollapseMesh& mesh, const QemCostConfig& config, const std::function<bool(double)>& progress = {});
    /// From the quadrics a tiled run's tiles carried (`carried.vertex`: one per vertex).
    QemCost(const CollapseMesh& mesh, const QemCostConfig& config, CarriedQuadrics carried);

    /// The normal the new vertex carries (the lower end's, if the mesh carries normals).
    Vec3 collapse_normal(std::uint32_t a, std::uint32_t /*b*/) const { return m_.normal.empty() ? Vec3{} : m_.normal[a]; }
    Quadric quadric(std::uint32_t a, std::uint32_t b, const Vec3& /*normal*/, std::uint32_t /*edge*/) const {
        return vertex_quadric_[a] + vertex_quadric_[b];
    }
    double scale(std::uint32_t, std::uint32_t, double cost) const { return cost; }
    void start(const std::function<bool(double)>&) {}
    void before_collapse(std::uint32_t, std::uint32_t) {}
    void merge_edge(std::uint32_t, std::uint32_t) {}
    void after_collapse(std::uint32_t keep, std::uint32_t gone) { vertex_quadric_[keep] += vertex_quadric_[gone]; }
    /// v̂ᵀ Q v̂ of collapsing (a, b) to `position` (tests).
    double cost_at(std::uint32_t a, std::uint32_t b, const Vec3& position) const {
        return quadric(a, b, {}, UINT32_MAX).evaluate(position);
    }

    const BigVector<Quadric>& vertex_quadrics() const { return vertex_quadric_; }

private:
    const CollapseMesh& m_;
    BigVector<Quadric> vertex_quadric_;
};

}  // namespace pnsimp
