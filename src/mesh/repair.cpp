// The repair front end: weld, drop degenerate and duplicate faces, split non-manifold vertices,
// orient components, drop unreferenced vertices. Index-based throughout (sorts, CSR adjacency).
#include "pnsimp/mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "mesh/topology.h"
#include "mesh/union_find.h"
#include "mesh/vertex_attributes.h"
#include "util/huge_page_allocator.h"
#include "util/progress_check.h"

namespace pnsimp {
namespace {

// Welding: representative of each vertex (the lowest index of its group).
// Vertices with different attributes (a seam) are never welded: the seam would be lost.
std::vector<std::uint32_t> weld_map(const TriangleMesh& m, double tolerance) {
    const std::vector<Vec3>& P = m.positions;
    const std::size_t n = P.size();
    std::vector<std::uint32_t> rep(n);
    std::iota(rep.begin(), rep.end(), 0u);
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    auto key = [&](std::uint32_t i) { return std::array<double, 3>{P[i].x, P[i].y, P[i].z}; };
    if (tolerance <= 0) {
        // Equal positions in index order (the order a stable sort leaves them in), on all cores.
        tbb::parallel_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            const auto ka = key(a), kb = key(b);
            return ka < kb || (ka == kb && a < b);
        });
        // Within a run of equal positions, each vertex joins the first earlier one with its attributes.
        for (std::size_t i = 1, run = 0; i < n; ++i) {
            if (!(key(order[i]) == key(order[i - 1]))) {
                run = i;
                continue;
            }
            for (std::size_t j = run; j < i; ++j)
                if (rep[order[j]] == order[j] && same_attributes(m, order[i], order[j])) {
                    rep[order[i]] = order[j];  // runs keep the lowest index
                    break;
                }
        }
        return rep;
    }
    // Tolerance: a grid of cells of that size; pairs in neighbouring cells closer than it join.
    const double cell = tolerance;
    auto cell_of = [&](const Vec3& p) {
        return std::array<long long, 3>{(long long)std::floor(p.x / cell), (long long)std::floor(p.y / cell),
                                        (long long)std::floor(p.z / cell)};
    };
    struct Hash {
        std::size_t operator()(const std::array<long long, 3>& c) const {
            return std::size_t(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
        }
    };
    std::unordered_map<std::array<long long, 3>, std::vector<std::uint32_t>, Hash> grid;
    grid.reserve(n);
    for (std::uint32_t i = 0; i < n; ++i) grid[cell_of(P[i])].push_back(i);
    UnionFind uf(n);
    const double t2 = tolerance * tolerance;
    for (std::uint32_t i = 0; i < n; ++i) {
        const auto c = cell_of(P[i]);
        for (long long dx = -1; dx <= 1; ++dx)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dz = -1; dz <= 1; ++dz) {
                    const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
                    if (it == grid.end()) continue;
                    for (std::uint32_t j : it->second)
                        if (j > i && squared_norm(P[j] - P[i]) <= t2 && same_attributes(m, i, j)) uf.unite(i, j);
                }
    }
    std::vector<std::uint32_t> lowest(n, UINT32_MAX);
    for (std::uint32_t i = 0; i < n; ++i) {
        std::uint32_t& l = lowest[uf.find(i)];
        if (l == UINT32_MAX) l = i;  // i runs upward: the first seen is the lowest
        rep[i] = l;
    }
    return rep;
}

// The faces at a vertex in fans: faces joined where they share an edge (v, w), by union–find over
// their sorted spokes. The scratch is kept from vertex to vertex.
struct Fans {
    std::vector<std::uint32_t> parent;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> spokes;  // (w, local face)

    std::uint32_t find(std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    // Groups the k faces inc[0 .. k) at v; whether they make one fan.
    bool group(const std::vector<Triangle>& triangles, std::uint32_t v, const std::uint32_t* inc, std::uint32_t k) {
        parent.resize(k);
        std::iota(parent.begin(), parent.end(), 0u);
        spokes.clear();
        for (std::uint32_t i = 0; i < k; ++i)
            for (auto w : triangles[inc[i]])
                if (w != v) spokes.push_back({w, i});
        std::sort(spokes.begin(), spokes.end());
        for (std::size_t s = 1; s < spokes.size(); ++s)
            if (spokes[s].first == spokes[s - 1].first) parent[find(spokes[s].second)] = find(spokes[s - 1].second);
        const std::uint32_t first = find(0);
        for (std::uint32_t i = 1; i < k; ++i)
            if (find(i) != first) return false;
        return true;
    }
};

std::size_t split_non_manifold(TriangleMesh& m) {
    const VertexFaces vf = vertex_faces(m.triangles, m.positions.size(), /*skip_degenerate=*/false);
    const std::vector<std::uint32_t>&start = vf.start, &inc = vf.faces;
    const std::size_t nv = m.positions.size();
    // Most inputs have no such vertex, so one is looked for on all cores first, in the faces as
    // they are. Where there is one, the vertices are split one after the other, each seeing the
    // copies made before it (which can part the fans of its neighbours), as they always were.
    const bool any = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, nv, 4096), false,
        [&](const tbb::blocked_range<std::size_t>& r, bool found) {
            Fans fans;
            for (std::size_t v = r.begin(); v < r.end() && !found; ++v) {
                const std::uint32_t b = start[v], k = start[v + 1] - b;
                found = k >= 2 && !fans.group(m.triangles, std::uint32_t(v), inc.data() + b, k);
            }
            return found;
        },
        [](bool x, bool y) { return x || y; });
    if (!any) return 0;
    std::size_t added = 0;
    Fans fans;
    std::vector<std::uint32_t> copy_of;
    for (std::uint32_t v = 0; v < nv; ++v) {
        const std::uint32_t b = start[v], k = start[v + 1] - b;
        if (k < 2 || fans.group(m.triangles, v, inc.data() + b, k)) continue;
        // The fan of the first face keeps v; every other fan gets a copy.
        copy_of.assign(k, UINT32_MAX);
        const std::uint32_t keep = fans.find(0);
        for (std::uint32_t i = 0; i < k; ++i) {
            const std::uint32_t r = fans.find(i);
            if (r == keep) continue;
            if (copy_of[r] == UINT32_MAX) {
                copy_of[r] = std::uint32_t(m.positions.size());
                append_vertex_copy(m, v);
                ++added;
            }
            for (auto& x : m.triangles[inc[b + i]])
                if (x == v) x = copy_of[r];
        }
    }
    return added;
}

void orient(TriangleMesh& m, RepairReport& report, const std::function<bool(double)>& progress) {
    // Faces meet across manifold edges (two faces): per slot of the non-degenerate faces, the
    // slot across its edge. That is the repair's peak, so it is all that is kept (12 bytes per
    // face, where the edge list and a per-face adjacency took 54).
    const SlotPartners P = slot_partners(m.triangles);
    report_progress(progress, 0.7, "repair");
    const std::size_t nf = P.faces.size();  // faces are numbered i, as P.faces[i], from here on
    // A face's neighbours, each with whether it runs their edge the same way (inconsistent), in
    // the order of their index: the order the search visits them in.
    const auto neighbours = [&](std::uint32_t i, std::array<std::array<std::uint32_t, 2>, 3>& out) {
        std::size_t n = 0;
        for (std::uint32_t s = 3 * i; s < 3 * i + 3; ++s)
            if (const std::uint32_t o = P.partner[s]; o != UINT32_MAX)
                out[n++] = {o / 3, std::uint32_t(slot_runs_forward(m.triangles, P.faces, s) ==
                                                  slot_runs_forward(m.triangles, P.faces, o))};
        const auto order = [&](std::size_t x, std::size_t y) {
            if (out[y] < out[x]) std::swap(out[x], out[y]);
        };
        if (n > 1) order(0, 1);  // three at most: a sorting network
        if (n > 2) order(1, 2), order(0, 1);
        return n;
    };

    std::vector<int> flip(nf, -1);  // -1 unvisited, 0 keep, 1 flip
    std::vector<std::uint32_t> component, stack;
    std::array<std::array<std::uint32_t, 2>, 3> adjacent;
    for (std::uint32_t seed = 0; seed < nf; ++seed) {
        if (flip[seed] != -1) continue;
        component.clear();
        stack.assign(1, seed);
        flip[seed] = 0;
        bool ok = true, closed = true;
        while (!stack.empty()) {
            const std::uint32_t f = stack.back();
            stack.pop_back();
            component.push_back(f);
            const std::size_t n = neighbours(f, adjacent);
            if (n != 3) closed = false;
            for (std::size_t i = 0; i < n; ++i) {
                const std::uint32_t g = adjacent[i][0];
                const int want = flip[f] ^ int(adjacent[i][1]);
                if (flip[g] == -1) {
                    flip[g] = want;
                    stack.push_back(g);
                } else if (flip[g] != want) {
                    ok = false;
                }
            }
        }
        if (!ok) {
            ++report.non_orientable_components;
            for (std::uint32_t f : component) flip[f] = 0;
            continue;
        }
        // Which way round: closed components outward (positive volume after flipping); open ones
        // as most of their area already was.
        double volume = 0, area_flipped = 0, area = 0;
        for (std::uint32_t f : component) {
            const Triangle& t = m.triangles[P.faces[f]];
            const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
            const double s = flip[f] ? -1.0 : 1.0;
            volume += s * dot(a, cross(b, c));
            const double ar = norm(cross(b - a, c - a));
            area += ar;
            if (flip[f]) area_flipped += ar;
        }
        const bool invert = closed ? volume < 0 : area_flipped > 0.5 * area;
        if (invert)
            for (std::uint32_t f : component) flip[f] ^= 1;
    }
    for (std::uint32_t f = 0; f < nf; ++f)
        if (flip[f] == 1) {
            Triangle& t = m.triangles[P.faces[f]];
            std::swap(t[1], t[2]);
            ++report.flipped_faces;
        }
}

}  // namespace

std::string RepairReport::summary() const {
    std::string s;
    auto add = [&](std::size_t n, const char* one, const char* many) {
        if (!n) return;
        if (!s.empty()) s += ", ";
        s += std::to_string(n) + " " + (n == 1 ? one : many);
    };
    add(welded_vertices, "vertex welded", "vertices welded");
    add(degenerate_faces, "degenerate face removed", "degenerate faces removed");
    add(duplicate_faces, "duplicate face removed", "duplicate faces removed");
    add(split_vertices, "vertex copy made at a non-manifold vertex", "vertex copies made at non-manifold vertices");
    add(flipped_faces, "face re-oriented", "faces re-oriented");
    add(non_orientable_components, "non-orientable component left as it is", "non-orientable components left as they are");
    add(unreferenced_vertices, "unreferenced vertex removed", "unreferenced vertices removed");
    return s.empty() ? "nothing to repair" : s;
}

RepairReport repair(TriangleMesh& m, const RepairOptions& o) {
    RepairReport r;
    if (!m.normals.empty() && m.normals.size() != m.positions.size()) m.normals.clear();
    if (o.weld >= 0 && !m.positions.empty()) {
        const double tol = o.weld > 0 ? o.weld * bounding_box(m.positions).diagonal() : 0.0;
        const std::vector<std::uint32_t> rep = weld_map(m, tol);
        for (std::size_t i = 0; i < rep.size(); ++i) r.welded_vertices += rep[i] != i;
        if (r.welded_vertices)
            for (Triangle& t : m.triangles)
                for (auto& v : t) v = rep[v];
    }
    report_progress(o.progress, 0.2, "repair");
    if (o.remove_degenerate_faces) {
        const std::size_t before = m.triangles.size();
        std::vector<char> keep(before);
        for (std::size_t f = 0; f < before; ++f) keep[f] = !is_degenerate(m.triangles[f]);
        keep_faces(m, keep);
        r.degenerate_faces = before - m.triangles.size();
    }
    if (o.remove_duplicate_faces) {
        std::vector<std::pair<Triangle, std::uint32_t>> keyed;
        resize_on_huge_pages(keyed, m.triangles.size());
        for (std::uint32_t f = 0; f < m.triangles.size(); ++f) {
            Triangle k = m.triangles[f];
            std::sort(k.begin(), k.end());
            keyed[f] = {k, f};
        }
        tbb::parallel_sort(keyed.begin(), keyed.end());  // the keys are distinct (each names its face)
        std::vector<char> keep(m.triangles.size(), 1);
        for (std::size_t i = 1; i < keyed.size(); ++i)
            if (keyed[i].first == keyed[i - 1].first) keep[keyed[i].second] = 0;  // sorted by index within a key
        const std::size_t before = m.triangles.size();
        keep_faces(m, keep);
        r.duplicate_faces = before - m.triangles.size();
    }
    report_progress(o.progress, 0.4, "repair");
    if (o.split_non_manifold_vertices) r.split_vertices = split_non_manifold(m);
    report_progress(o.progress, 0.6, "repair");
    if (o.orient) orient(m, r, o.progress);
    report_progress(o.progress, 0.8, "repair");
    if (o.remove_unreferenced_vertices) {
        std::vector<std::uint32_t> remap(m.positions.size(), UINT32_MAX);
        for (const Triangle& t : m.triangles)
            for (auto v : t) remap[v] = 0;
        std::uint32_t next = 0;
        for (std::size_t i = 0; i < remap.size(); ++i)
            if (remap[i] == 0) {
                remap[i] = next;
                move_vertex(m, i, next);
                ++next;
            }
        r.unreferenced_vertices = m.positions.size() - next;
        resize_vertices(m, next);
        for (Triangle& t : m.triangles)
            for (auto& v : t) v = remap[v];
    }
    return r;
}

}  // namespace pnsimp
