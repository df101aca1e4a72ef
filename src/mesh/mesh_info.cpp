// Topology and hygiene figures of a triangle mesh (`pnsimp info`); definitions in triangle_mesh.h.
#include <algorithm>
#include <cstring>
#include <numeric>
#include <unordered_map>

#include "mesh/topology.h"
#include "mesh/union_find.h"
#include "tessellation/pn_layout.h"
#include "pnsimp/triangle_mesh.h"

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

std::vector<char> non_manifold_vertex_flags(const TriangleMesh& mesh) {
    const std::size_t nv = mesh.positions.size(), nf = mesh.triangles.size();
    std::vector<char> flags(nv, 0);
    // Non-manifold vertices: the link of v (opposite edges of its triangles) is one
    // edge-connected piece iff the triangles around v form one fan.
    std::vector<std::uint32_t> start(nv + 1, 0), incident(3 * nf);
    for (const Triangle& t : mesh.triangles)
        if (!is_degenerate(t))
            for (auto v : t) ++start[v + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t f = 0; f < nf; ++f)
            if (!is_degenerate(mesh.triangles[f]))
                for (auto v : mesh.triangles[f]) incident[fill[v]++] = std::uint32_t(f);
    }
    std::vector<std::uint32_t> link;
    std::vector<std::uint32_t> parent;
    for (std::size_t v = 0; v < nv; ++v) {
        const std::uint32_t b = start[v], e = start[v + 1];
        if (e - b < 2) continue;
        link.clear();
        for (std::uint32_t i = b; i < e; ++i)
            for (auto w : mesh.triangles[incident[i]])
                if (w != v) link.push_back(w);
        std::sort(link.begin(), link.end());
        link.erase(std::unique(link.begin(), link.end()), link.end());
        parent.resize(link.size());
        std::iota(parent.begin(), parent.end(), 0u);
        auto find = [&](std::uint32_t x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        auto local = [&](std::uint32_t w) {
            return std::uint32_t(std::lower_bound(link.begin(), link.end(), w) - link.begin());
        };
        std::size_t pieces = link.size();
        for (std::uint32_t i = b; i < e; ++i) {
            std::uint32_t other[2], n = 0;
            for (auto w : mesh.triangles[incident[i]])
                if (w != v) other[n++] = w;
            const auto x = find(local(other[0])), y = find(local(other[1]));
            if (x != y) {
                parent[x] = y;
                --pieces;
            }
        }
        if (pieces > 1) flags[v] = 1;
    }

    return flags;
}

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

    if (mesh.has_normals()) {
        const PNLayout layout = pn_layout(mesh, 0.0);
        info.split_crease_edges = std::size_t(std::count_if(layout.twin.begin(), layout.twin.end(),
                                                            [](std::uint32_t t) { return t != UINT32_MAX; })) / 2;
    }

    for (const Triangle& t : mesh.triangles) {
        if (is_degenerate(t)) ++info.degenerate_faces;
        const Vec3& a = mesh.positions[t[0]];
        if (squared_norm(cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a)) == 0)
            ++info.zero_area_faces;
    }

    // Directed edges as sortable keys: (min, max) << 1 | (direction a > b).
    std::vector<std::uint64_t> keys;
    keys.reserve(3 * nf);
    for (const Triangle& t : mesh.triangles) {
        for (int k = 0; k < 3; ++k) {
            const std::uint64_t a = t[k], b = t[(k + 1) % 3];
            if (a == b) continue;
            const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
            keys.push_back(((lo << 32 | hi) << 1) | (a > b ? 1u : 0u));
        }
    }
    std::sort(keys.begin(), keys.end());
    UnionFind boundary(nv);
    std::vector<char> on_boundary(nv, 0);
    for (std::size_t i = 0; i < keys.size();) {
        std::size_t j = i;
        const std::uint64_t e = keys[i] >> 1;
        while (j < keys.size() && (keys[j] >> 1) == e) ++j;
        const std::size_t uses = j - i;
        ++info.edges;
        const auto lo = std::uint32_t(e >> 32), hi = std::uint32_t(e & 0xffffffffu);
        if (uses == 1) {
            ++info.boundary_edges;
            boundary.unite(lo, hi);
            on_boundary[lo] = on_boundary[hi] = 1;
        } else if (uses > 2) {
            ++info.non_manifold_edges;
        } else if ((keys[i] & 1) == (keys[i + 1] & 1)) {
            ++info.misoriented_edges;
        }
        i = j;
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
