// PN surface layout: unique edges, creases and corner normals (SPEC §1 tessellation, §7 creases).
#include "tessellation/pn_layout.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace pnsimp {
namespace {

// SPEC §7 crease rule: a vertex on a crease gives each corner its sector's angle-weighted normal.
void mark_creases(const TriangleMesh& base, double angle_deg, PNLayout& L) {
    const std::size_t nf = L.faces.size(), ne = L.edges.size();
    const auto& P = base.positions;
    std::vector<Vec3> fn(nf);
    for (std::size_t i = 0; i < nf; ++i) {
        const Triangle& t = base.triangles[L.faces[i]];
        fn[i] = normalized(cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]));
    }
    const auto &uses = L.edge_uses, &slot_a = L.edge_slot_a, &slot_b = L.edge_slot_b;
    const double cos_max = std::cos(angle_deg * 3.14159265358979323846 / 180.0);
    for (std::size_t e = 0; e < ne; ++e)
        if (uses[e] == 2 && dot(fn[slot_a[e] / 3], fn[slot_b[e] / 3]) < cos_max) {
            L.crease[e] = 1;
            const Triangle& t = base.triangles[L.faces[slot_a[e] / 3]];
            L.on_crease[t[slot_a[e] % 3]] = L.on_crease[t[(slot_a[e] % 3 + 1) % 3]] = 1;
        }
    const std::vector<Vec3> sector = sector_normal_sums(base, L, L.crease);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t v = base.triangles[L.faces[s / 3]][s % 3];
        if (!L.on_crease[v]) continue;
        const Vec3 n = normalized(sector[s]);
        if (squared_norm(n) > 0) L.corner_normal[s] = n;
    }
}

// Split creases: edges of one face each whose end positions coincide and whose normals differ.
void mark_split_creases(const TriangleMesh& base, PNLayout& L) {
    const std::size_t ne = L.edges.size();
    const auto& uses = L.edge_uses;
    const auto& P = base.positions;
    struct Open {
        Vec3 lo, hi;  // end positions, lo before hi in position_less
        std::uint32_t edge;
    };
    std::vector<Open> open;
    for (std::size_t e = 0; e < ne; ++e) {
        if (uses[e] != 1) continue;
        const Vec3 &a = P[L.edges[e] >> 32], &b = P[std::uint32_t(L.edges[e])];
        if (a == b || !std::isfinite(a.x + a.y + a.z + b.x + b.y + b.z)) continue;  // (a sort needs order)
        open.push_back(position_less(a, b) ? Open{a, b, std::uint32_t(e)} : Open{b, a, std::uint32_t(e)});
    }
    if (open.size() < 2) return;
    const auto key_less = [](const Open& x, const Open& y) {
        if (x.lo != y.lo) return position_less(x.lo, y.lo);
        if (x.hi != y.hi) return position_less(x.hi, y.hi);
        return x.edge < y.edge;
    };
    std::sort(open.begin(), open.end(), key_less);
    const auto& N = base.normals;
    const auto end_at = [&](std::uint32_t e, const Vec3& p) {  // the end of edge e at position p
        const auto a = std::uint32_t(L.edges[e] >> 32);
        return P[a] == p ? a : std::uint32_t(L.edges[e]);
    };
    for (std::size_t i = 0; i + 1 < open.size();) {
        std::size_t j = i + 1;
        while (j < open.size() && open[j].lo == open[i].lo && open[j].hi == open[i].hi) ++j;
        if (j - i == 2) {  // exactly two: a pair (more would be a non-manifold seam; left open)
            const std::uint32_t e = open[i].edge, f = open[i + 1].edge;
            const bool differ = N[end_at(e, open[i].lo)] != N[end_at(f, open[i].lo)] ||
                                N[end_at(e, open[i].hi)] != N[end_at(f, open[i].hi)];
            if (differ) {
                L.crease[e] = L.crease[f] = 1;
                L.twin[e] = f;
                L.twin[f] = e;
            }
        }
        i = j;
    }
}

}  // namespace

std::vector<Vec3> sector_normal_sums(const TriangleMesh& base, const PNLayout& L, const std::vector<char>& crease,
                                     std::vector<std::uint32_t>* root) {
    const std::size_t nf = L.faces.size(), ne = L.edges.size();
    const auto& P = base.positions;
    const auto &uses = L.edge_uses, &slot_a = L.edge_slot_a, &slot_b = L.edge_slot_b;
    // Union of corners across non-crease interior edges, at each of the edge's ends.
    std::vector<std::uint32_t> parent(3 * nf);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    auto corner_of = [&](std::uint32_t face, std::uint32_t v) {
        const Triangle& t = base.triangles[L.faces[face]];
        return 3 * face + (t[0] == v ? 0u : t[1] == v ? 1u : 2u);
    };
    for (std::size_t e = 0; e < ne; ++e) {
        if (uses[e] != 2 || crease[e]) continue;
        const std::uint32_t fa = slot_a[e] / 3, fb = slot_b[e] / 3;
        const Triangle& t = base.triangles[L.faces[fa]];
        for (std::uint32_t v : {t[slot_a[e] % 3], t[(slot_a[e] % 3 + 1) % 3]}) {
            const std::uint32_t x = find(corner_of(fa, v)), y = find(corner_of(fb, v));
            if (x != y) parent[x] = y;
        }
    }
    // Angle-weighted unit face normals, summed per sector in slot order.
    std::vector<Vec3> sum(3 * nf, Vec3{});
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const Triangle& t = base.triangles[L.faces[s / 3]];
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

void enumerate_edges(const TriangleMesh& base, PNLayout& L) {
    L.faces.clear();
    L.faces.reserve(base.triangles.size());
    for (std::size_t f = 0; f < base.triangles.size(); ++f)
        if (!is_degenerate(base.triangles[f])) L.faces.push_back(std::uint32_t(f));
    const std::size_t nf = L.faces.size();
    std::size_t nv = 0;  // from the indices: callers may pass connectivity alone (no positions)
    for (std::uint32_t f : L.faces)
        for (std::uint32_t v : base.triangles[f]) nv = std::max<std::size_t>(nv, v + std::size_t(1));
    // The unique edges in (lo, hi) order, by a counting sort on lo and a sort on hi within each
    // lo's few slots: linear, where sorting the keys and searching each slot's was not.
    const auto ends = [&](std::size_t s) {
        const Triangle& t = base.triangles[L.faces[s / 3]];
        const std::uint32_t a = t[s % 3], b = t[(s % 3 + 1) % 3];
        return std::pair{std::min(a, b), std::max(a, b)};
    };
    std::vector<std::uint32_t> start(nv + 1, 0), by_lo(3 * nf);
    for (std::size_t s = 0; s < 3 * nf; ++s) ++start[ends(s).first + 1];
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    {
        std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
        for (std::size_t s = 0; s < 3 * nf; ++s) by_lo[next[ends(s).first]++] = std::uint32_t(s);
    }
    L.edges.clear();
    L.edge_of.resize(3 * nf);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> run;  // (hi, slot) of one lo
    for (std::size_t v = 0; v < nv; ++v) {
        run.clear();
        for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) run.push_back({ends(by_lo[k]).second, by_lo[k]});
        std::sort(run.begin(), run.end());
        for (std::size_t k = 0; k < run.size(); ++k) {
            if (k == 0 || run[k].first != run[k - 1].first) L.edges.push_back(std::uint64_t(v) << 32 | run[k].first);
            L.edge_of[run[k].second] = std::uint32_t(L.edges.size() - 1);
        }
    }
    const std::size_t ne = L.edges.size();
    L.edge_uses.assign(ne, 0);
    L.edge_slot_a.assign(ne, UINT32_MAX);
    L.edge_slot_b.assign(ne, UINT32_MAX);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t e = L.edge_of[s];
        (L.edge_uses[e]++ == 0 ? L.edge_slot_a[e] : L.edge_slot_b[e]) = std::uint32_t(s);
    }
}

PNLayout pn_layout(const TriangleMesh& base, double crease_angle_deg) {
    PNLayout L;
    enumerate_edges(base, L);
    refresh_layout(base, crease_angle_deg, L);
    return L;
}

void refresh_layout(const TriangleMesh& base, double crease_angle_deg, PNLayout& L) {
    const std::size_t nf = L.faces.size();
    L.corner_normal.resize(3 * nf);
    for (std::size_t i = 0; i < nf; ++i)
        for (std::size_t k = 0; k < 3; ++k) L.corner_normal[3 * i + k] = base.normals[base.triangles[L.faces[i]][k]];
    L.crease.assign(L.edges.size(), 0);
    L.on_crease.assign(base.positions.size(), 0);
    L.twin.assign(L.edges.size(), UINT32_MAX);
    mark_split_creases(base, L);
    if (crease_angle_deg > 0) mark_creases(base, crease_angle_deg, L);
}

}  // namespace pnsimp
