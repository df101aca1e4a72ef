// The paper's PN metric: eq. 1–5 (docs/method.md#the-pn-metric), with its midpoint sums kept per
// edge (docs/method.md#kept-midpoint-sums).
#include "collapse/pn_cost.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "collapse/qem_cost.h"
#include "pnsimp/errors.h"
#include "quadric/pn_quadrics.h"
#include "util/parallel_ranges.h"
#include "util/progress_check.h"

namespace pnsimp {
namespace {

constexpr double kNotCached = std::numeric_limits<double>::quiet_NaN();
double trace(const Quadric& q) { return q.a00 + q.a11 + q.a22; }

void require_normals(const CollapseMesh& m) {
    if (m.normal.size() != m.pos.size())
        throw Error(ErrorKind::InvalidArgument, "collapse engine: the PN metric needs one normal per vertex");
}

}  // namespace

PnCost::PnCost(CollapseMesh& m, std::vector<double> weights, const PnCostConfig& config,
               const std::function<bool(double)>& progress)
    : m_(m), config_(config), weight_(weights.begin(), weights.end()) {
    require_normals(m);
    const auto step_done = [&] { report_progress(progress, 0.0, "simplification"); };
    assign_in_slabs(vertex_quadric_, m.pos.size(), Quadric{}, step_done);
    assign_in_slabs(edge_quadric_, m.num_edges(), Quadric{}, step_done);
    // The four sub-triangle planes of each face's PN patch, computed on all threads and summed in
    // face order (the serial result bit for bit).
    parallel_compute_serial_consume<std::array<Quadric, 4>>(
        m.tri.size(), config.threads,
        [&](std::size_t f) {
            const Triangle& t = m.tri[f];
            return pn_subtriangle_quadrics(m.pos[t[0]], m.pos[t[1]], m.pos[t[2]], m.normal[t[0]], m.normal[t[1]],
                                           m.normal[t[2]]);
        },
        [&](std::size_t f, const std::array<Quadric, 4>& K) {
            // docs/method.md#the-pn-metric: Q_v(i) += K(A_i); Q_m(i, j) += K(A_i) + K(A_j) + K(C).
            const Triangle& t = m.tri[f];
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t i = t[std::size_t(k)], j = t[std::size_t((k + 1) % 3)];
                vertex_quadric_[i] += K[std::size_t(k)];
                Quadric& e = edge_quadric_[m.edge_id(i, j)];
                e += K[std::size_t(k)];
                e += K[std::size_t((k + 1) % 3)];
                e += K[3];
            }
        },
        step_done);
    add_own_boundary_planes(m, vertex_quadric_, config.boundary_weight, /*by_squared_length=*/false);
}

PnCost::PnCost(CollapseMesh& m, std::vector<double> weights, const PnCostConfig& config, CarriedQuadrics carried)
    : m_(m),
      config_(config),
      weight_(weights.begin(), weights.end()),
      vertex_quadric_(std::move(carried.vertex)),
      edge_quadric_(std::move(carried.edge)) {
    require_normals(m);
    add_boundary_planes(m, vertex_quadric_, config.boundary_weight, /*by_squared_length=*/false, OpenEdges::OnlyBetweenFrozen,
                        &carried.was_frozen);
}

void PnCost::start(const std::function<bool(double)>& progress) {
    if (!config_.cache_midpoints) return;
    Quadric none;
    none.c = kNotCached;
    assign_in_slabs(midpoint_cache_, edge_quadric_.size(), none, [&] { report_progress(progress, 0.0, "simplification"); });
}

Quadric PnCost::midpoint_terms(std::uint32_t a, std::uint32_t b, const Vec3& normal) const {
    // Paper eq. 3: Q_w = Σ_p M_pᵀ Q_m(p) M_p over the edges (a, p) and (b, p), p ≠ a, b.
    Quadric qw;
    for (auto v : {a, b}) {
        const std::uint32_t other = v == a ? b : a;
        for (const auto& n : m_.neighbors[v])
            if (n.v != other) qw += pn_midpoint_transfer(edge_quadric_[n.edge], m_.pos[n.v], m_.normal[n.v], normal);
    }
    return qw;
}

Quadric PnCost::quadric(std::uint32_t a, std::uint32_t b, const Vec3& normal, std::uint32_t edge) const {
    // Paper eq. 1–5: Q = λ1 Q_v + λ2 Q_w + λ3 Q_e, with Q_w = Σ_p M_pᵀ Q_old(p) M_p summed edge by
    // edge (M_p is linear in Q_old).
    const auto& L = config_.lambda;
    const bool cache = edge != UINT32_MAX && !midpoint_cache_.empty();
    Quadric qw;
    if (cache && !std::isnan(midpoint_cache_[edge].c)) {
        qw = midpoint_cache_[edge];
    } else {
        qw = midpoint_terms(a, b, normal);
        // Cached only with the plain merged normal: the fallback's depends on the faces around.
        if (cache && CollapseMesh::plain_merge(m_.normal[a] + m_.normal[b])) midpoint_cache_[edge] = qw;
    }
    if (config_.normalized) {
        // Each term over the trace of its 3×3 part — for Q_v the weighted number of its planes,
        // for Q_w that of the planes as transferred by M_p, 6 for Q_e's two end points — so each
        // is a mean squared distance per constrained direction and the mix no longer drifts with
        // how many planes a term holds (docs/method.md#the-lambda-mix).
        const Quadric qv = vertex_quadric_[a] + vertex_quadric_[b];
        const double tv = qv.a00 + qv.a11 + qv.a22, tw = qw.a00 + qw.a11 + qw.a22;
        Quadric q = (L[2] / 6.0) * pn_edge_end_quadric(m_.pos[a], m_.pos[b]);
        if (tv > 0) q += (L[0] / tv) * qv;
        if (tw > 0) q += (L[1] / tw) * qw;
        return q;
    }
    Quadric q = L[0] * (vertex_quadric_[a] + vertex_quadric_[b]);
    q += L[1] * qw;
    q += L[2] * pn_edge_end_quadric(m_.pos[a], m_.pos[b]);
    return q;
}

// After collapsing (keep, gone), an edge (a, b) with neither end keep nor gone has the same
// merged normal, and of the terms of its Q_w only those of keep and gone (neighbours of a or b)
// changed: their position, normal and edge quadric. So those leave its cached sum before the
// collapse and keep's enters it after; the edges at keep are summed again.
void PnCost::before_collapse(std::uint32_t keep, std::uint32_t gone) {
    if (midpoint_cache_.empty()) return;
    const std::uint32_t round = m_.next_mark();
    ring_.clear();
    m_.mark[keep] = m_.mark[gone] = round;
    for (auto v : {keep, gone})
        for (const auto& n : m_.neighbors[v])
            if (m_.mark[n.v] != round) {
                m_.mark[n.v] = round;
                ring_.push_back(n.v);
            }
    for (auto a : ring_)
        for (const auto& e : m_.neighbors[a]) {
            if (e.v == keep || e.v == gone) continue;
            Quadric& q = midpoint_cache_[e.edge];
            if (std::isnan(q.c)) continue;
            const double before = trace(q);
            const Vec3 n = m_.merged_normal(a, e.v);  // its plain branch: sums are cached only then
            for (const auto& p : m_.neighbors[a])
                if (p.v == keep || p.v == gone)
                    q += -1.0 * pn_midpoint_transfer(edge_quadric_[p.edge], m_.pos[p.v], m_.normal[p.v], n);
            // The terms are positive semi-definite: a sum that lost nearly all its weight would be
            // mostly rounding now, and is summed again instead.
            if (!(trace(q) > 1e-3 * before)) q.c = kNotCached;
        }
}

void PnCost::after_collapse(std::uint32_t keep, std::uint32_t gone) {
    vertex_quadric_[keep] += vertex_quadric_[gone];
    if (!weight_.empty()) {
        double& w = weight_[keep];
        const double g = weight_[gone];
        w = config_.inherit_sum ? w + g : std::max(w, g);
    }
    if (midpoint_cache_.empty()) return;
    for (const auto& e : m_.neighbors[keep]) midpoint_cache_[e.edge].c = kNotCached;
    for (auto a : ring_) {  // each is a neighbour of keep now
        const Quadric& ak = edge_quadric_[m_.edge_id(a, keep)];
        for (const auto& e : m_.neighbors[a]) {
            if (e.v == keep) continue;
            Quadric& q = midpoint_cache_[e.edge];
            if (!std::isnan(q.c)) q += pn_midpoint_transfer(ak, m_.pos[keep], m_.normal[keep], m_.merged_normal(a, e.v));
        }
    }
}

PnCost::CacheCheck PnCost::check_midpoint_cache() const {
    CacheCheck r;
    if (midpoint_cache_.empty()) return r;
    for (std::uint32_t a = 0; a < m_.neighbors.size(); ++a)
        for (const auto& e : m_.neighbors[a]) {
            const Quadric& c = midpoint_cache_[e.edge];
            if (a > e.v || std::isnan(c.c)) continue;
            ++r.cached;
            const Quadric s = midpoint_terms(a, e.v, m_.merged_normal(a, e.v));
            const double d[10] = {c.a00 - s.a00, c.a01 - s.a01, c.a02 - s.a02, c.a11 - s.a11, c.a12 - s.a12,
                                  c.a22 - s.a22, c.b0 - s.b0,   c.b1 - s.b1,   c.b2 - s.b2,   c.c - s.c};
            double worst = 0;
            for (double x : d) worst = std::max(worst, std::abs(x));
            r.max_relative_error = std::max(r.max_relative_error, worst / std::max(trace(s), 1e-300));
        }
    return r;
}

}  // namespace pnsimp
