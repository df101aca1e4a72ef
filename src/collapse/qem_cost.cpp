// Garland & Heckbert's plane quadrics and boundary planes (docs/method.md#flat-qem).
#include "collapse/qem_cost.h"

#include "util/parallel_ranges.h"
#include "util/progress_check.h"

namespace pnsimp {

void add_boundary_planes(const CollapseMesh& m, BigVector<Quadric>& vertex_quadric, double weight, bool by_squared_length,
                         OpenEdges which, const BigVector<char>* frozen) {
    for (std::size_t f = 0; f < m.tri.size(); ++f) {
        const Triangle& t = m.tri[f];
        const Vec3 fn = normalized(cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]]));
        if (squared_norm(fn) == 0) continue;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i = t[std::size_t(k)], j = t[std::size_t((k + 1) % 3)];
            if (!m.boundary[i] || !m.boundary[j]) continue;
            if (which != OpenEdges::All && ((*frozen)[i] && (*frozen)[j]) != (which == OpenEdges::OnlyBetweenFrozen)) continue;
            int uses = 0;
            for (auto g : m.vertex_faces[i]) {
                const Triangle& u = m.tri[g];
                if (u[0] == j || u[1] == j || u[2] == j) ++uses;
            }
            if (uses != 1) continue;
            const Vec3 e = m.pos[j] - m.pos[i];
            const Vec3 n = normalized(cross(e, fn));
            const double w = weight * (by_squared_length ? squared_norm(e) : 1.0);
            const Quadric q = Quadric::plane(n, -dot(n, m.pos[i]), w);
            vertex_quadric[i] += q;
            vertex_quadric[j] += q;
        }
    }
}

QemCost::QemCost(const CollapseMesh& m, const QemCostConfig& config, const std::function<bool(double)>& progress)
    : m_(m) {
    vertex_quadric_.assign(m.pos.size(), Quadric{});
    // Each face's plane, weighted by its area, computed on all threads and summed in face order
    // (the serial result bit for bit).
    struct FacePlane {
        Quadric K;
        bool used = false;
    };
    parallel_compute_serial_consume<FacePlane>(
        m.tri.size(), config.threads,
        [&](std::size_t f) {
            FacePlane q;
            const Triangle& t = m.tri[f];
            const Vec3 &p0 = m.pos[t[0]], &p1 = m.pos[t[1]], &p2 = m.pos[t[2]];
            const double area = 0.5 * norm(cross(p1 - p0, p2 - p0));
            if (area > 0) {
                q.K = Quadric::triangle(p0, p1, p2, area);
                q.used = true;
            }
            return q;
        },
        [&](std::size_t f, const FacePlane& q) {
            if (!q.used) return;
            for (auto v : m.tri[f]) vertex_quadric_[v] += q.K;
        },
        [&] { report_progress(progress, 0.0, "simplification"); });
    add_own_boundary_planes(m, vertex_quadric_, config.boundary_weight, /*by_squared_length=*/true);
}

QemCost::QemCost(const CollapseMesh& m, const QemCostConfig& config, CarriedQuadrics carried)
    : m_(m), vertex_quadric_(std::move(carried.vertex)) {
    add_boundary_planes(m, vertex_quadric_, config.boundary_weight, /*by_squared_length=*/true, OpenEdges::OnlyBetweenFrozen,
                        &carried.was_frozen);
}

}  // namespace pnsimp
