// The paper's cost model (internal; docs/method.md#the-pn-metric): vertex quadrics Q_v and
// edge-midpoint quadrics Q_m of the input's PN patches split in four, mixed with the edge-end
// term Q_e, optionally weighted by the feature metric, with each edge's midpoint sum Q_w kept
// between evaluations.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "collapse/collapse_mesh.h"
#include "collapse/qem_cost.h"
#include "quadric/quadric.h"

namespace pnsimp {

struct PnCostConfig {
    std::array<double, 3> lambda = {0.6, 0.39, 0.01};  ///< (Q_v, Q_w, Q_e), summing to 1
    bool normalized = true;       ///< each term over the trace of its 3×3 part before the mix
    double boundary_weight = 30;  ///< relative to one sub-triangle plane
    bool inherit_sum = false;     ///< a merged vertex's feature weight: the sum (else the larger)
    bool cache_midpoints = true;  ///< keep each edge's Q_w (docs/method.md#kept-midpoint-sums)
    int threads = 0;              ///< for the face quadrics; the result does not depend on it
};

class PnCost {
public:
    /// PN pins boundary vertices: its edge-end term would pull them off the boundary's line.
    static constexpr bool kPinsBoundary = true;
    /// A collapse changes the costs of every edge of the new vertex's neighbours too (their
    /// midpoint terms and normals involve it).
    static constexpr bool kTwoRing = true;
    /// A face must stay within 75° of the input region its vertices stand for: its patch bends by
    /// the angle between face and vertex normals, which the placement takes from that region.
    static constexpr double kRegionCos = 0.25;
    static constexpr bool kNormalSide = true;

    /// `mesh` must carry normals; `weights` empty or #V feature weights. `progress` (at 0) is
    /// asked between blocks of faces: the set-up takes seconds on millions of faces.
    PnCost(CollapseMesh& mesh, std::vector<double> weights, const PnCostConfig& config,
           const std::function<bool(double)>& progress = {});
    /// From the quadrics a tiled run's tiles carried (one per vertex and one per edge id).
    PnCost(CollapseMesh& mesh, std::vector<double> weights, const PnCostConfig& config, CarriedQuadrics carried);

    Vec3 collapse_normal(std::uint32_t a, std::uint32_t b) const { return m_.merged_normal(a, b); }
    /// λ1 Q_v + λ2 Q_w + λ3 Q_e of collapsing (a, b) with the new vertex's normal; `edge`: the
    /// edge's id, to use and fill its cached Q_w (UINT32_MAX: sum it, cache nothing).
    Quadric quadric(std::uint32_t a, std::uint32_t b, const Vec3& normal, std::uint32_t edge) const;
    /// The feature weight's factor (w_a + w_b), if there are weights.
    double scale(std::uint32_t a, std::uint32_t b, double cost) const {
        return weight_.empty() ? cost : cost * (weight_[a] + weight_[b]);
    }
    /// Before the first evaluation: the midpoint cache (`progress` at 0 asked as it is filled).
    void start(const std::function<bool(double)>& progress);
    void before_collapse(std::uint32_t keep, std::uint32_t gone);
    void merge_edge(std::uint32_t into, std::uint32_t from) { edge_quadric_[into] += edge_quadric_[from]; }
    void after_collapse(std::uint32_t keep, std::uint32_t gone);

    /// Unweighted v̂ᵀ Q v̂ of collapsing (a, b) to `position` (tests: an independent evaluation).
    double cost_at(std::uint32_t a, std::uint32_t b, const Vec3& position) const {
        return quadric(a, b, m_.merged_normal(a, b), UINT32_MAX).evaluate(position);
    }
    /// For tests: the edges whose Q_w is cached, and the largest difference of a cached Q_w's
    /// coefficients from its sum computed again, relative to that sum's trace.
    struct CacheCheck {
        std::size_t cached = 0;
        double max_relative_error = 0;
    };
    CacheCheck check_midpoint_cache() const;

    const BigVector<Quadric>& vertex_quadrics() const { return vertex_quadric_; }
    const BigVector<Quadric>& edge_quadrics() const { return edge_quadric_; }

private:
    Quadric midpoint_terms(std::uint32_t a, std::uint32_t b, const Vec3& normal) const;

    CollapseMesh& m_;
    const PnCostConfig config_;
    BigVector<double> weight_;
    BigVector<Quadric> vertex_quadric_, edge_quadric_;
    // Per edge id, its Q_w as last summed and updated since (c = NaN: not cached). Written by
    // quadric(), which the initial costs run in parallel, each on its own edges.
    mutable BigVector<Quadric> midpoint_cache_;
    std::vector<std::uint32_t> ring_;  // scratch of the cache update: the collapsed edge's ring
};

}  // namespace pnsimp
