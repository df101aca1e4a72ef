// PN surface layout: creases and corner normals over the mesh's edges (docs/method.md#creases).
#include "tessellation/pn_layout.h"

#include "mesh/creases.h"

namespace pnsimp {

PNLayout pn_layout(const TriangleMesh& base, double crease_angle_deg) {
    PNLayout L;
    enumerate_edges(base.triangles, L);
    refresh_layout(base, crease_angle_deg, L);
    return L;
}

void refresh_layout(const TriangleMesh& base, double crease_angle_deg, PNLayout& L) {
    const std::size_t nf = L.faces.size();
    L.corner_normal.resize(3 * nf);
    for (std::size_t i = 0; i < nf; ++i)
        for (std::size_t k = 0; k < 3; ++k) L.corner_normal[3 * i + k] = base.normals[base.triangles[L.faces[i]][k]];
    L.twin = split_crease_twins(base.positions, base.normals, L);
    L.crease.assign(L.edges.size(), 0);
    for (std::size_t e = 0; e < L.edges.size(); ++e) L.crease[e] = L.twin[e] != UINT32_MAX;
    L.on_crease.assign(base.positions.size(), 0);
    if (!(crease_angle_deg > 0)) return;
    // The angle rule: a vertex on such a crease gives each corner its sector's normal.
    const std::vector<char> dihedral = dihedral_creases(base.positions, base.triangles, L, crease_angle_deg);
    for (std::size_t e = 0; e < L.edges.size(); ++e)
        if (dihedral[e]) {
            L.crease[e] = 1;
            const Triangle& t = base.triangles[L.faces[L.edge_slot_a[e] / 3]];
            L.on_crease[t[L.edge_slot_a[e] % 3]] = L.on_crease[t[(L.edge_slot_a[e] % 3 + 1) % 3]] = 1;
        }
    const std::vector<Vec3> sector = sector_normal_sums(base.positions, base.triangles, L, L.crease);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t v = base.triangles[L.faces[s / 3]][s % 3];
        if (!L.on_crease[v]) continue;
        const Vec3 n = normalized(sector[s]);
        if (squared_norm(n) > 0) L.corner_normal[s] = n;
    }
}

}  // namespace pnsimp
