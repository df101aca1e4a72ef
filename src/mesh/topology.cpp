// The shared mesh topology: unique edges, faces around vertices, non-manifold vertices.
#include "mesh/topology.h"

#include <algorithm>
#include <numeric>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "util/huge_page_allocator.h"
#include "util/parallel_ranges.h"

namespace pnsimp {

std::uint32_t MeshEdges::find(std::uint32_t a, std::uint32_t b) const {
    const std::uint64_t k = key(a, b);
    const auto it = std::lower_bound(edges.begin(), edges.end(), k);
    return it != edges.end() && *it == k ? std::uint32_t(it - edges.begin()) : UINT32_MAX;
}

namespace {

// The non-degenerate faces, in mesh order, and one more than the largest vertex index they use
// (from the indices: callers may pass connectivity alone, no positions).
std::size_t non_degenerate_faces(const std::vector<Triangle>& triangles, std::vector<std::uint32_t>& faces) {
    faces.clear();
    faces.reserve(triangles.size());
    for (std::size_t f = 0; f < triangles.size(); ++f)
        if (!is_degenerate(triangles[f])) faces.push_back(std::uint32_t(f));
    std::size_t nv = 0;
    for (std::uint32_t f : faces)
        for (std::uint32_t v : triangles[f]) nv = std::max<std::size_t>(nv, v + std::size_t(1));
    return nv;
}

// The unique edges of the slots of `faces` (slot 3i + k: corner k to k + 1 of faces[i]) in
// (lo, hi) order, by a counting sort on lo and a sort on hi within each lo's few slots: linear,
// where sorting the keys and searching each slot's was not. Calls edge(lo, hi, first, last) for
// each, with its slots as the (hi, slot) pairs [first, last), in slot order. The sort's arrays
// are freed before it returns. `in_parallel`: the lo's run in blocks on all cores, in no order,
// for an edge() that writes only outputs of its own slots.
template <class Edge>
void for_each_edge(const std::vector<Triangle>& triangles, const std::vector<std::uint32_t>& faces, std::size_t nv,
                   bool in_parallel, Edge&& edge) {
    const std::size_t slots = 3 * faces.size();
    const auto ends = [&](std::size_t s) {
        const Triangle& t = triangles[faces[s / 3]];
        const std::uint32_t a = t[s % 3], b = t[(s % 3 + 1) % 3];
        return std::pair{std::min(a, b), std::max(a, b)};
    };
    std::vector<std::uint32_t> start(nv + 1, 0), by_lo;
    resize_on_huge_pages(by_lo, slots);
    for (std::size_t s = 0; s < slots; ++s) ++start[ends(s).first + 1];
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    {
        std::vector<std::uint32_t> next(start.begin(), start.end() - 1);
        for (std::size_t s = 0; s < slots; ++s) by_lo[next[ends(s).first]++] = std::uint32_t(s);
    }
    const auto lows = [&](std::size_t from, std::size_t to) {
        std::vector<std::pair<std::uint32_t, std::uint32_t>> run;  // (hi, slot) of one lo
        for (std::size_t v = from; v < to; ++v) {
            run.clear();
            for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) run.push_back({ends(by_lo[k]).second, by_lo[k]});
            std::sort(run.begin(), run.end());
            for (std::size_t k = 0, e = 0; k < run.size(); k = e) {
                for (e = k + 1; e < run.size() && run[e].first == run[k].first;) ++e;
                edge(std::uint32_t(v), run[k].first, run.data() + k, run.data() + e);
            }
        }
    };
    if (in_parallel)
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 4096),
                          [&](const tbb::blocked_range<std::size_t>& r) { lows(r.begin(), r.end()); });
    else
        lows(0, nv);
}

}  // namespace

void enumerate_edges(const std::vector<Triangle>& triangles, MeshEdges& L) {
    const std::size_t nv = non_degenerate_faces(triangles, L.faces);
    const std::size_t nf = L.faces.size();
    L.edges.clear();
    // Room for every slot's edge: a large reservation is only address space until it is written,
    // where growing by doubling held the old and the new array at once.
    reserve_on_huge_pages(L.edges, 3 * nf);
    resize_on_huge_pages(L.edge_of, 3 * nf);
    for_each_edge(triangles, L.faces, nv, false, [&](std::uint32_t lo, std::uint32_t hi, const auto* first, const auto* last) {
        L.edges.push_back(std::uint64_t(lo) << 32 | hi);
        for (; first != last; ++first) L.edge_of[first->second] = std::uint32_t(L.edges.size() - 1);
    });  // the counting sort's arrays go before the per-edge ones are filled
    const std::size_t ne = L.edges.size();
    L.edge_uses.assign(ne, 0);
    L.edge_slot_a.assign(ne, UINT32_MAX);
    L.edge_slot_b.assign(ne, UINT32_MAX);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t e = L.edge_of[s];
        (L.edge_uses[e]++ == 0 ? L.edge_slot_a[e] : L.edge_slot_b[e]) = std::uint32_t(s);
    }
}

SlotPartners slot_partners(const std::vector<Triangle>& triangles) {
    SlotPartners P;
    const std::size_t nv = non_degenerate_faces(triangles, P.faces);
    P.partner.assign(3 * P.faces.size(), UINT32_MAX);
    for_each_edge(triangles, P.faces, nv, true, [&](std::uint32_t, std::uint32_t, const auto* first, const auto* last) {
        if (last - first != 2) return;
        P.partner[first[0].second] = first[1].second;
        P.partner[first[1].second] = first[0].second;
    });
    return P;
}

VertexFaces vertex_faces(const std::vector<Triangle>& triangles, std::size_t nv, bool skip_degenerate) {
    VertexFaces r;
    r.start.assign(nv + 1, 0);
    for (const Triangle& t : triangles)
        if (!skip_degenerate || !is_degenerate(t))
            for (auto v : t) ++r.start[v + 1];
    std::partial_sum(r.start.begin(), r.start.end(), r.start.begin());
    r.faces.resize(r.start[nv]);
    std::vector<std::uint32_t> fill(r.start.begin(), r.start.end() - 1);
    for (std::size_t f = 0; f < triangles.size(); ++f)
        if (!skip_degenerate || !is_degenerate(triangles[f]))
            for (auto v : triangles[f]) r.faces[fill[v]++] = std::uint32_t(f);
    return r;
}

namespace {
constexpr std::uint32_t kLinearLink = 32;  // faces at a vertex up to which its link is searched linearly
}  // namespace

std::vector<char> non_manifold_vertex_flags(const TriangleMesh& mesh, int threads) {
    const std::size_t nv = mesh.positions.size();
    std::vector<char> flags(nv, 0);
    // The link of v (the opposite edges of its triangles) is one edge-connected piece iff the
    // triangles around v form one fan. Each vertex is decided alone (a flag of its own), so the
    // vertices are split among the cores.
    const VertexFaces vf = vertex_faces(mesh.triangles, nv, /*skip_degenerate=*/true);
    parallel_ranges(nv, threads, 4096, [&](std::size_t lo, std::size_t hi) {
        std::vector<std::uint32_t> link, parent, ends;
        for (std::size_t v = lo; v < hi; ++v) {
            const std::uint32_t b = vf.begin(v), e = vf.end(v);
            if (e - b < 2) continue;
            // Each face's two other corners as indices into `link`, its distinct vertices. A vertex
            // has some six faces: there a linear search beats sorting the list and searching it
            // (which a fan of many faces needs).
            link.clear();
            ends.clear();
            const bool few = e - b <= kLinearLink;
            for (std::uint32_t i = b; i < e; ++i)
                for (auto w : mesh.triangles[vf.faces[i]]) {
                    if (w == v) continue;
                    if (!few) {
                        link.push_back(w);
                        continue;
                    }
                    const auto at = std::find(link.begin(), link.end(), w);
                    ends.push_back(std::uint32_t(at - link.begin()));
                    if (at == link.end()) link.push_back(w);
                }
            if (!few) {
                std::sort(link.begin(), link.end());
                link.erase(std::unique(link.begin(), link.end()), link.end());
                for (std::uint32_t i = b; i < e; ++i)
                    for (auto w : mesh.triangles[vf.faces[i]])
                        if (w != v) ends.push_back(std::uint32_t(std::lower_bound(link.begin(), link.end(), w) - link.begin()));
            }
            parent.resize(link.size());
            std::iota(parent.begin(), parent.end(), 0u);
            auto find = [&](std::uint32_t x) {
                while (parent[x] != x) x = parent[x] = parent[parent[x]];
                return x;
            };
            std::size_t pieces = link.size();
            for (std::size_t i = 0; i < ends.size(); i += 2) {
                const auto x = find(ends[i]), y = find(ends[i + 1]);
                if (x != y) {
                    parent[x] = y;
                    --pieces;
                }
            }
            if (pieces > 1) flags[v] = 1;
        }
    });
    return flags;
}

}  // namespace pnsimp
