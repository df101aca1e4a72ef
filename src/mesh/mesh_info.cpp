// Topology and hygiene figures of a triangle mesh (`pnsimp info`); definitions in triangle_mesh.h.
#include <algorithm>
#include <cstring>
#include <map>
#include <numeric>
#include <unordered_map>

#include "mesh/topology.h"
#include "mesh/union_find.h"
#include "mesh/creases.h"
#include "pnsimp/mesh.h"

namespace pnsimp {
namespace {

struct PositionHash {
    std::size_t operator()(const Vec3& p) const {
        std::uint64_t h = 1469598103934665603ull, w;
        for (int k = 0; k < 3; ++k) {
            double d = p[k] == 0.0 ? 0.0 : p[k];  // +0 and −0 are the same position
            std::memcpy(&w, &d, 8);
            h = (h ^ w) * 1099511628211ull;
            h ^= h >> 29;
        }
        return h;
    }
};

}  // namespace

MeshInfo compute_info(const TriangleMesh& mesh) {
    MeshInfo info;
    const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    info.vertices = nv;
    info.faces = nf;
    info.bbox = bounding_box(mesh.positions);

    std::vector<char> referenced(nv, 0);
    for (const Triangle& t : mesh.triangles)
        for (auto v : t) referenced[v] = 1;
    const std::size_t nref = std::count(referenced.begin(), referenced.end(), 1);
    info.unreferenced_vertices = nv - nref;

    {
        std::unordered_map<Vec3, std::uint32_t, PositionHash> seen;
        seen.reserve(nv);
        for (std::size_t i = 0; i < nv; ++i)
            if (!seen.emplace(mesh.positions[i], std::uint32_t(i)).second) ++info.duplicate_positions;
    }

    const MeshEdges E = mesh_edges(mesh.triangles);
    if (mesh.has_normals()) {
        const std::vector<std::uint32_t> twin = split_crease_twins(mesh.positions, mesh.normals, E);
        info.split_crease_edges = std::size_t(std::count_if(twin.begin(), twin.end(),
                                                            [](std::uint32_t t) { return t != UINT32_MAX; })) / 2;
    }

    for (const Triangle& t : mesh.triangles) {
        if (is_degenerate(t)) ++info.degenerate_faces;
        const Vec3& a = mesh.positions[t[0]];
        if (squared_norm(cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a)) == 0)
            ++info.zero_area_faces;
    }

    // A face with a repeated index, (a, a, b), still names the edge (a, b), once each way: these
    // figures count it (as an independent reader of the file does), on top of the edges of the
    // non-degenerate faces; an edge that only such faces name is one more edge.
    std::vector<std::uint32_t> extra(E.num_edges(), 0);
    std::map<std::uint64_t, std::uint32_t> degenerate_only;
    for (const Triangle& t : mesh.triangles) {
        if (!is_degenerate(t) || (t[0] == t[1] && t[1] == t[2])) continue;
        const std::uint32_t a = t[0], b = t[0] == t[1] ? t[2] : t[1];
        if (const std::uint32_t e = E.find(a, b); e != UINT32_MAX) extra[e] += 2;
        else degenerate_only[MeshEdges::key(a, b)] += 2;
    }
    UnionFind boundary(nv);
    std::vector<char> on_boundary(nv, 0);
    info.edges = E.num_edges() + degenerate_only.size();
    for (const auto& [key, uses] : degenerate_only) info.non_manifold_edges += uses > 2;
    for (std::size_t e = 0; e < E.num_edges(); ++e) {
        const std::uint32_t lo = MeshEdges::lo(E.edges[e]), hi = MeshEdges::hi(E.edges[e]);
        const std::uint32_t uses = E.edge_uses[e] + extra[e];
        if (uses == 1) {
            ++info.boundary_edges;
            boundary.unite(lo, hi);
            on_boundary[lo] = on_boundary[hi] = 1;
        } else if (uses > 2) {
            ++info.non_manifold_edges;
        } else if (extra[e] == 0 &&
                   E.slot_forward(mesh.triangles, E.edge_slot_a[e]) == E.slot_forward(mesh.triangles, E.edge_slot_b[e])) {
            ++info.misoriented_edges;
        }
    }
    for (std::size_t v = 0; v < nv; ++v)
        if (on_boundary[v] && boundary.find(std::uint32_t(v)) == v) ++info.boundary_loops;

    // Components: triangles sharing a vertex index.
    UnionFind comp(nv);
    for (const Triangle& t : mesh.triangles) {
        comp.unite(t[0], t[1]);
        comp.unite(t[1], t[2]);
    }
    for (std::size_t v = 0; v < nv; ++v)
        if (referenced[v] && comp.find(std::uint32_t(v)) == v) ++info.components;

    {
        const std::vector<char> nm = non_manifold_vertex_flags(mesh);
        info.non_manifold_vertices = std::size_t(std::count(nm.begin(), nm.end(), 1));
    }

    info.euler_characteristic = (long long)nref - (long long)info.edges + (long long)nf;
    if (info.manifold()) {
        const long long g2 = 2 * (long long)info.components - info.euler_characteristic -
                             (long long)info.boundary_loops;
        info.genus = g2 >= 0 && g2 % 2 == 0 ? int(g2 / 2) : -1;
    }
    return info;
}

}  // namespace pnsimp
