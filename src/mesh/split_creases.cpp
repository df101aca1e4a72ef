// Creases as split vertices (SPEC §7): sectors of corners joined across non-crease edges.
#include "mesh/split_creases.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "mesh/union_find.h"
#include "pnsimp/errors.h"
#include "tessellation/pn_layout.h"

namespace pnsimp {

std::size_t split_creases(TriangleMesh& m, const std::vector<std::array<std::uint32_t, 2>>& creases) {
    if (creases.empty()) return 0;
    if (!m.has_normals()) throw Error(ErrorKind::InvalidArgument, "split_creases: the mesh has no normals");
    PNLayout L;
    enumerate_edges(m, L);
    const std::size_t nf = L.faces.size(), ne = L.edges.size();
    std::vector<char> crease(ne, 0);
    for (const auto& c : creases) {
        const std::uint64_t key = std::uint64_t(std::min(c[0], c[1])) << 32 | std::max(c[0], c[1]);
        const auto it = std::lower_bound(L.edges.begin(), L.edges.end(), key);
        if (it != L.edges.end() && *it == key) crease[std::size_t(it - L.edges.begin())] = 1;
    }
    std::vector<std::uint32_t> slot_a(ne, UINT32_MAX), slot_b(ne, UINT32_MAX), uses(ne, 0);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t e = L.edge_of[s];
        (uses[e]++ == 0 ? slot_a[e] : slot_b[e]) = std::uint32_t(s);
    }
    const auto vertex_of = [&](std::size_t s) { return m.triangles[L.faces[s / 3]][s % 3]; };
    const auto corner_of = [&](std::uint32_t face, std::uint32_t v) {
        const Triangle& t = m.triangles[L.faces[face]];
        return 3 * face + (t[0] == v ? 0u : t[1] == v ? 1u : 2u);
    };
    // Corners around a vertex are one sector where a non-crease interior edge joins them.
    UnionFind sectors(3 * nf);
    std::vector<char> on_crease(m.positions.size(), 0);
    for (std::size_t e = 0; e < ne; ++e) {
        if (uses[e] != 2) continue;
        const std::uint32_t a = vertex_of(slot_a[e]), b = vertex_of(slot_a[e] - slot_a[e] % 3 + (slot_a[e] % 3 + 1) % 3);
        if (crease[e]) {
            on_crease[a] = on_crease[b] = 1;
            continue;
        }
        for (std::uint32_t v : {a, b}) sectors.unite(corner_of(slot_a[e] / 3, v), corner_of(slot_b[e] / 3, v));
    }
    // Angle-weighted normal of each sector, and the vertex index each sector's corners use.
    std::vector<Vec3> sector_normal(3 * nf, Vec3{});
    const auto& P = m.positions;
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        if (!on_crease[vertex_of(s)]) continue;
        const Triangle& t = m.triangles[L.faces[s / 3]];
        const std::size_t k = s % 3;
        const Vec3 fn = normalized(cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]));
        const Vec3 e1 = normalized(P[t[(k + 1) % 3]] - P[t[k]]), e2 = normalized(P[t[(k + 2) % 3]] - P[t[k]]);
        sector_normal[sectors.find(std::uint32_t(s))] += std::acos(std::clamp(dot(e1, e2), -1.0, 1.0)) * fn;
    }
    const std::size_t nv0 = m.positions.size();
    std::vector<std::uint32_t> index_of(3 * nf, UINT32_MAX);  // per sector root
    std::vector<char> first_taken(nv0, 0);
    std::vector<std::uint32_t> sector_count(nv0, 0);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t v = vertex_of(s);
        if (!on_crease[v]) continue;
        const std::uint32_t r = sectors.find(std::uint32_t(s));
        if (index_of[r] == UINT32_MAX) {
            index_of[r] = v;  // provisional: counted below
            ++sector_count[v];
        }
    }
    std::fill(index_of.begin(), index_of.end(), UINT32_MAX);
    std::size_t added = 0;
    for (std::size_t s = 0; s < 3 * nf; ++s) {  // corners in face order: deterministic indices
        const std::uint32_t v = vertex_of(s);
        if (!on_crease[v] || sector_count[v] < 2) continue;
        const std::uint32_t r = sectors.find(std::uint32_t(s));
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
            const Vec3 n = normalized(sector_normal[r]);
            if (squared_norm(n) > 0) m.normals[index_of[r]] = n;
        }
        m.triangles[L.faces[s / 3]][s % 3] = index_of[r];
    }
    return added;
}

}  // namespace pnsimp
