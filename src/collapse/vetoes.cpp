// The legality filters of a collapse (docs/method.md#vetoes).
#include "collapse/vetoes.h"

namespace pnsimp {

Veto veto(const CollapseMesh& m, std::uint32_t a, std::uint32_t b, const Vec3& position, const Vec3& normal,
          const VetoRules& rules) {
    {
        const bool crease = m.is_crease(a, b);
        if (!m.removable(a, crease) && !m.removable(b, crease)) return Veto::Locked;
    }
    // Faces on the edge and their opposite vertices.
    std::uint32_t opposite[2];
    int shared = 0;
    for (auto f : m.vertex_faces[a]) {
        const Triangle& t = m.tri[f];
        if (t[0] != b && t[1] != b && t[2] != b) continue;
        if (shared == 2) return Veto::Link;  // non-manifold edge
        for (auto v : t)
            if (v != a && v != b) opposite[shared] = v;
        ++shared;
    }
    if (shared == 0) return Veto::Link;
    if (shared == 2 && m.boundary[a] && m.boundary[b]) return Veto::Boundary;  // would pinch
    // Link condition: the common neighbours of a and b are exactly the opposite vertices.
    int common = 0;
    for (const auto& na : m.neighbors[a]) {
        if (na.v == b) continue;
        for (const auto& nb : m.neighbors[b])
            if (nb.v == na.v) {
                if (na.v != opposite[0] && (shared < 2 || na.v != opposite[1])) return Veto::Link;
                ++common;
            }
    }
    if (common != shared) return Veto::Link;
    const std::size_t degree = m.neighbors[a].size() + m.neighbors[b].size() - 2 - std::size_t(common);
    const bool on_boundary = m.boundary[a] || m.boundary[b];
    if (degree < (on_boundary ? 2u : 3u)) return Veto::Link;
    // Normal change of every surviving face around the new vertex.
    for (auto v : {a, b})
        for (auto f : m.vertex_faces[v]) {
            const Triangle& t = m.tri[f];
            int ends = 0;
            for (auto w : t) ends += (w == a || w == b);
            if (ends == 2) continue;  // removed by the collapse
            Vec3 p[3];
            for (int k = 0; k < 3; ++k) p[k] = (t[std::size_t(k)] == v) ? position : m.pos[t[std::size_t(k)]];
            const Vec3 before = cross(m.pos[t[1]] - m.pos[t[0]], m.pos[t[2]] - m.pos[t[0]]);
            const Vec3 after = cross(p[1] - p[0], p[2] - p[0]);
            const double la = norm(after);
            const double scale = squared_norm(p[1] - p[0]) + squared_norm(p[2] - p[0]) + squared_norm(p[2] - p[1]);
            if (!(la > 1e-10 * scale)) return Veto::Flip;  // sliver or zero area
            const double lb = norm(before);
            if (lb > 0 && dot(before, after) < rules.cos_max_change * la * lb) return Veto::Flip;
            // Against the input: the face must face the same side as the input surface its three
            // vertices stand for, or repeated small turns could flip it in the end.
            Vec3 ref{};
            for (auto w : t) ref += (w == a || w == b) ? m.region_normal[a] + m.region_normal[b] : m.region_normal[w];
            if (dot(ref, after) <= rules.cos_max_region * norm(ref) * la) return Veto::Flip;
            // The vertex normal must stay on the outer side of its faces, or the patch folds.
            if (rules.normal_side && dot(normal, after) <= 0) return Veto::Flip;
        }
    return Veto::None;
}

}  // namespace pnsimp
