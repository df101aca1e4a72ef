// Creases as split vertices (SPEC §7): sectors of corners joined across non-crease edges.
#include "mesh/split_creases.h"

#include <algorithm>
#include <cmath>
#include <numeric>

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
    // A vertex is on a crease if one of its edges is.
    std::vector<char> on_crease(m.positions.size(), 0);
    for (std::size_t e = 0; e < ne; ++e)
        if (crease[e]) on_crease[L.edges[e] >> 32] = on_crease[std::uint32_t(L.edges[e])] = 1;
    std::vector<std::uint32_t> root;
    const std::vector<Vec3> sector_normal = sector_normal_sums(m, L, crease, &root);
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
