// Creases: the dihedral rule, sectors, split creases (docs/method.md#creases).
#include "mesh/creases.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "pnsimp/errors.h"

namespace pnsimp {

std::vector<char> dihedral_creases(const std::vector<Vec3>& P, const std::vector<Triangle>& T, const MeshEdges& L,
                                   double angle_deg) {
    const std::size_t nf = L.faces.size(), ne = L.edges.size();
    std::vector<char> crease(ne, 0);
    if (!(angle_deg > 0)) return crease;
    std::vector<Vec3> fn(nf);
    for (std::size_t i = 0; i < nf; ++i) {
        const Triangle& t = T[L.faces[i]];
        fn[i] = normalized(cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]));
    }
    const double cos_max = std::cos(angle_deg * std::numbers::pi / 180.0);
    for (std::size_t e = 0; e < ne; ++e)
        if (L.edge_uses[e] == 2 && dot(fn[L.edge_slot_a[e] / 3], fn[L.edge_slot_b[e] / 3]) < cos_max) crease[e] = 1;
    return crease;
}

namespace {

/// The angle (radians) between two directions: 0 where a line runs straight on.
double turn_angle(const Vec3& d1, const Vec3& d2) {
    const double n = norm(d1) * norm(d2);
    return n > 0 ? std::acos(std::clamp(dot(d1, d2) / n, -1.0, 1.0)) : 0.0;
}

}  // namespace

void prune_crease_lines(const std::vector<Vec3>& P, const MeshEdges& E, std::vector<char>& crease,
                        const CreaseLineRule& rule) {
    if (rule.min_edges < 2 && rule.min_length == 0 && !(rule.max_mean_turn_deg > 0)) return;

    // Each vertex's edges, in edge order.
    std::size_t nv = 0;
    for (std::uint64_t k : E.edges) nv = std::max<std::size_t>(nv, MeshEdges::hi(k) + std::size_t(1));
    std::vector<std::uint32_t> start(nv + 1, 0), at(2 * E.num_edges());
    for (std::uint64_t k : E.edges) ++start[MeshEdges::lo(k) + 1], ++start[MeshEdges::hi(k) + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::uint32_t e = 0; e < E.num_edges(); ++e)
            at[fill[MeshEdges::lo(E.edges[e])]++] = at[fill[MeshEdges::hi(E.edges[e])]++] = e;
    }
    const auto other = [&](std::uint32_t e, std::uint32_t v) {
        const std::uint32_t lo = MeshEdges::lo(E.edges[e]);
        return lo == v ? MeshEdges::hi(E.edges[e]) : lo;
    };
    std::vector<std::uint32_t> degree(nv, 0);
    const auto count_degrees = [&] {
        for (std::uint32_t v = 0; v < nv; ++v) {
            degree[v] = 0;
            for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) degree[v] += crease[at[k]] ? 1u : 0u;
        }
    };
    count_degrees();
    std::vector<std::uint32_t> chain;
    for (bool changed = true; changed;) {
        changed = false;
        std::vector<char> seen(E.num_edges(), 0);
        for (std::uint32_t a = 0; a < nv; ++a)
            for (std::uint32_t k0 = start[a]; k0 < start[a + 1]; ++k0) {
                const std::uint32_t e0 = at[k0];
                if (!crease[e0] || seen[e0]) continue;
                // The chain through e0: walk both ways through vertices with two crease edges.
                chain.assign(1, e0);
                seen[e0] = 1;
                const std::uint32_t b = other(e0, a);
                double length = norm(P[a] - P[b]), turn = 0;
                std::size_t turns = 0;
                for (auto [prev, cur] : {std::pair{a, b}, std::pair{b, a}}) {
                    while (degree[cur] == 2) {
                        std::uint32_t next = UINT32_MAX;
                        for (std::uint32_t k = start[cur]; k < start[cur + 1]; ++k)
                            if (crease[at[k]] && other(at[k], cur) != prev) next = at[k];
                        if (next == UINT32_MAX) break;
                        const std::uint32_t to = other(next, cur);
                        // A closed line's last turn (back onto e0) counts once.
                        if (!seen[next] || (next == e0 && cur == a)) {
                            turn += turn_angle(P[cur] - P[prev], P[to] - P[cur]);
                            ++turns;
                        }
                        if (seen[next]) break;
                        seen[next] = 1;
                        chain.push_back(next);
                        length += norm(P[to] - P[cur]);
                        prev = cur;
                        cur = to;
                    }
                }
                const bool straight = !(rule.max_mean_turn_deg > 0) ||
                                      turn <= double(turns) * rule.max_mean_turn_deg * (std::numbers::pi / 180);
                if (chain.size() >= rule.min_edges && length >= rule.min_length && straight) continue;
                for (auto e : chain) crease[e] = 0;
                changed = true;
            }
        if (changed) count_degrees();
    }
}

double equilateral_edge_length(const std::vector<Vec3>& P, const std::vector<Triangle>& T, double faces) {
    if (!(faces > 0)) return 0;
    double area = 0;
    for (const Triangle& t : T) area += 0.5 * norm(cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]));
    return std::sqrt(4 * area / (std::sqrt(3.0) * faces));
}

std::vector<Vec3> sector_normal_sums(const std::vector<Vec3>& P, const std::vector<Triangle>& T, const MeshEdges& L,
                                     const std::vector<char>& crease, std::vector<std::uint32_t>* root) {
    const std::size_t nf = L.faces.size(), ne = L.edges.size();
    const auto &uses = L.edge_uses, &slot_a = L.edge_slot_a, &slot_b = L.edge_slot_b;
    // Union of corners across non-crease interior edges, at each of the edge's ends.
    std::vector<std::uint32_t> parent(3 * nf);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    auto corner_of = [&](std::uint32_t face, std::uint32_t v) {
        const Triangle& t = T[L.faces[face]];
        return 3 * face + (t[0] == v ? 0u : t[1] == v ? 1u : 2u);
    };
    for (std::size_t e = 0; e < ne; ++e) {
        if (uses[e] != 2 || crease[e]) continue;
        const std::uint32_t fa = slot_a[e] / 3, fb = slot_b[e] / 3;
        const Triangle& t = T[L.faces[fa]];
        for (std::uint32_t v : {t[slot_a[e] % 3], t[(slot_a[e] % 3 + 1) % 3]}) {
            const std::uint32_t x = find(corner_of(fa, v)), y = find(corner_of(fb, v));
            if (x != y) parent[x] = y;
        }
    }
    // Angle-weighted unit face normals, summed per sector in slot order.
    std::vector<Vec3> sum(3 * nf, Vec3{});
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const Triangle& t = T[L.faces[s / 3]];
        const std::size_t k = s % 3;
        const Vec3 fn = normalized(cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]));
        const Vec3 e1 = normalized(P[t[(k + 1) % 3]] - P[t[k]]), e2 = normalized(P[t[(k + 2) % 3]] - P[t[k]]);
        sum[find(std::uint32_t(s))] += std::acos(std::clamp(dot(e1, e2), -1.0, 1.0)) * fn;
    }
    std::vector<Vec3> out(3 * nf);
    if (root) root->resize(3 * nf);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t r = find(std::uint32_t(s));
        out[s] = sum[r];
        if (root) (*root)[s] = r;
    }
    return out;
}

std::vector<std::uint32_t> split_crease_twins(const std::vector<Vec3>& P, const std::vector<Vec3>& N, const MeshEdges& L) {
    const std::size_t ne = L.edges.size();
    std::vector<std::uint32_t> twin(ne, UINT32_MAX);
    struct Open {
        Vec3 lo, hi;  // end positions, lo before hi in position_less
        std::uint32_t edge;
    };
    std::vector<Open> open;
    for (std::size_t e = 0; e < ne; ++e) {
        if (L.edge_uses[e] != 1) continue;
        const Vec3 &a = P[MeshEdges::lo(L.edges[e])], &b = P[MeshEdges::hi(L.edges[e])];
        if (a == b || !std::isfinite(a.x + a.y + a.z + b.x + b.y + b.z)) continue;  // (a sort needs order)
        open.push_back(position_less(a, b) ? Open{a, b, std::uint32_t(e)} : Open{b, a, std::uint32_t(e)});
    }
    if (open.size() < 2) return twin;
    const auto key_less = [](const Open& x, const Open& y) {
        if (x.lo != y.lo) return position_less(x.lo, y.lo);
        if (x.hi != y.hi) return position_less(x.hi, y.hi);
        return x.edge < y.edge;
    };
    std::sort(open.begin(), open.end(), key_less);
    const auto end_at = [&](std::uint32_t e, const Vec3& p) {  // the end of edge e at position p
        const std::uint32_t a = MeshEdges::lo(L.edges[e]);
        return P[a] == p ? a : MeshEdges::hi(L.edges[e]);
    };
    for (std::size_t i = 0; i + 1 < open.size();) {
        std::size_t j = i + 1;
        while (j < open.size() && open[j].lo == open[i].lo && open[j].hi == open[i].hi) ++j;
        if (j - i == 2) {  // exactly two: a pair (more would be a non-manifold seam; left open)
            const std::uint32_t e = open[i].edge, f = open[i + 1].edge;
            const bool differ = N[end_at(e, open[i].lo)] != N[end_at(f, open[i].lo)] ||
                                N[end_at(e, open[i].hi)] != N[end_at(f, open[i].hi)];
            if (differ) {
                twin[e] = f;
                twin[f] = e;
            }
        }
        i = j;
    }
    return twin;
}

std::size_t split_creases(TriangleMesh& m, const std::vector<std::array<std::uint32_t, 2>>& creases) {
    if (creases.empty()) return 0;
    if (!m.has_normals()) throw Error(ErrorKind::InvalidArgument, "split_creases: the mesh has no normals");
    const MeshEdges L = mesh_edges(m.triangles);
    const std::size_t nf = L.faces.size(), ne = L.edges.size();
    std::vector<char> crease(ne, 0);
    for (const auto& c : creases)
        if (const std::uint32_t e = L.find(c[0], c[1]); e != UINT32_MAX) crease[e] = 1;
    // A vertex is on a crease if one of its edges is.
    std::vector<char> on_crease(m.positions.size(), 0);
    for (std::size_t e = 0; e < ne; ++e)
        if (crease[e]) on_crease[MeshEdges::lo(L.edges[e])] = on_crease[MeshEdges::hi(L.edges[e])] = 1;
    std::vector<std::uint32_t> root;
    const std::vector<Vec3> sector_normal = sector_normal_sums(m.positions, m.triangles, L, crease, &root);
    const auto vertex_of = [&](std::size_t s) { return m.triangles[L.faces[s / 3]][s % 3]; };
    const std::size_t nv0 = m.positions.size();
    std::vector<std::uint32_t> sector_count(nv0, 0);  // sectors around each vertex
    {
        std::vector<char> counted(3 * nf, 0);
        for (std::size_t s = 0; s < 3 * nf; ++s)
            if (on_crease[vertex_of(s)] && !counted[root[s]]) {
                counted[root[s]] = 1;
                ++sector_count[vertex_of(s)];
            }
    }
    std::vector<std::uint32_t> index_of(3 * nf, UINT32_MAX);  // per sector root: the vertex its corners use
    std::vector<char> first_taken(nv0, 0);
    std::size_t added = 0;
    for (std::size_t s = 0; s < 3 * nf; ++s) {  // corners in face order: deterministic indices
        const std::uint32_t v = vertex_of(s);
        if (!on_crease[v] || sector_count[v] < 2) continue;
        const std::uint32_t r = root[s];
        if (index_of[r] == UINT32_MAX) {
            if (!first_taken[v]) {
                first_taken[v] = 1;
                index_of[r] = v;
            } else {
                index_of[r] = std::uint32_t(m.positions.size());
                m.positions.push_back(m.positions[v]);
                m.normals.push_back(m.normals[v]);
                ++added;
            }
            const Vec3 n = normalized(sector_normal[s]);
            if (squared_norm(n) > 0) m.normals[index_of[r]] = n;
        }
        m.triangles[L.faces[s / 3]][s % 3] = index_of[r];
    }
    return added;
}

}  // namespace pnsimp
