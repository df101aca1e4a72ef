// Watertight tessellation of the PN surface of a base mesh (SPEC §1, "Tessellation").
// Output layout: [base vertices][E·(N−1) edge points][F·(N−1)(N−2)/2 interior points], so every
// face writes its own disjoint range and the result does not depend on the thread count.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "pnsimp/errors.h"
#include "pnsimp/pn_triangle.h"
#include "pnsimp/tessellate.h"

namespace pnsimp {
namespace {

template <class F>
void run_parallel(std::size_t n, int threads, F&& f) {
    if (threads == 1 || n < 256) {
        f(std::size_t(0), n);
        return;
    }
    tbb::task_arena arena(threads <= 0 ? tbb::task_arena::automatic : threads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 128),
                          [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end()); });
    });
}

// The non-degenerate faces, their unique undirected edges sorted by (lo, hi) key, and per face
// corner k the id of edge (t[k], t[k+1]). This order defines the output layout.
void enumerate_edges(const TriangleMesh& base, std::vector<std::uint32_t>& faces, std::vector<std::uint64_t>& edges,
                     std::vector<std::uint32_t>& edge_of) {
    faces.clear();
    faces.reserve(base.triangles.size());
    for (std::size_t f = 0; f < base.triangles.size(); ++f)
        if (!is_degenerate(base.triangles[f])) faces.push_back(std::uint32_t(f));
    const std::size_t nf = faces.size();
    std::vector<std::uint64_t> keys(3 * nf);
    for (std::size_t i = 0; i < nf; ++i) {
        const Triangle& t = base.triangles[faces[i]];
        for (int k = 0; k < 3; ++k) {
            const std::uint64_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
            keys[3 * i + std::size_t(k)] = (std::min(a, b) << 32 | std::max(a, b));
        }
    }
    edges = keys;
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    edge_of.resize(3 * nf);
    for (std::size_t i = 0; i < keys.size(); ++i)
        edge_of[i] = std::uint32_t(std::lower_bound(edges.begin(), edges.end(), keys[i]) - edges.begin());
}

// SPEC §7 crease rule. An interior edge with exactly two faces whose normals differ by more than
// the angle is a crease; corners at a vertex are grouped into sectors joined across non-crease
// edges, and a vertex on a crease gives each corner its sector's angle-weighted normal.
void mark_creases(const TriangleMesh& base, const std::vector<std::uint32_t>& faces, const std::vector<std::uint32_t>& edge_of,
                  double angle_deg, std::vector<char>& crease, std::vector<Vec3>& corner_normal) {
    const std::size_t nf = faces.size(), ne = crease.size();
    const auto& P = base.positions;
    std::vector<Vec3> fn(nf);
    for (std::size_t i = 0; i < nf; ++i) {
        const Triangle& t = base.triangles[faces[i]];
        fn[i] = normalized(cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]));
    }
    std::vector<std::uint32_t> slot_a(ne, UINT32_MAX), slot_b(ne, UINT32_MAX), uses(ne, 0);
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t e = edge_of[s];
        (uses[e]++ == 0 ? slot_a[e] : slot_b[e]) = std::uint32_t(s);
    }
    const double cos_max = std::cos(angle_deg * 3.14159265358979323846 / 180.0);
    std::vector<char> on_crease(base.positions.size(), 0);
    for (std::size_t e = 0; e < ne; ++e)
        if (uses[e] == 2 && dot(fn[slot_a[e] / 3], fn[slot_b[e] / 3]) < cos_max) {
            crease[e] = 1;
            const Triangle& t = base.triangles[faces[slot_a[e] / 3]];
            on_crease[t[slot_a[e] % 3]] = on_crease[t[(slot_a[e] % 3 + 1) % 3]] = 1;
        }
    // Sectors: union of corners across non-crease interior edges, at each of the edge's ends.
    std::vector<std::uint32_t> parent(3 * nf);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    auto corner_of = [&](std::uint32_t face, std::uint32_t v) {
        const Triangle& t = base.triangles[faces[face]];
        return 3 * face + (t[0] == v ? 0u : t[1] == v ? 1u : 2u);
    };
    for (std::size_t e = 0; e < ne; ++e) {
        if (uses[e] != 2 || crease[e]) continue;
        const std::uint32_t fa = slot_a[e] / 3, fb = slot_b[e] / 3;
        const Triangle& t = base.triangles[faces[fa]];
        for (std::uint32_t v : {t[slot_a[e] % 3], t[(slot_a[e] % 3 + 1) % 3]}) {
            const std::uint32_t x = find(corner_of(fa, v)), y = find(corner_of(fb, v));
            if (x != y) parent[x] = y;
        }
    }
    std::vector<Vec3> sector(3 * nf, Vec3{});
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const Triangle& t = base.triangles[faces[s / 3]];
        const std::size_t k = s % 3;
        const Vec3 e1 = normalized(P[t[(k + 1) % 3]] - P[t[k]]), e2 = normalized(P[t[(k + 2) % 3]] - P[t[k]]);
        sector[find(std::uint32_t(s))] += std::acos(std::clamp(dot(e1, e2), -1.0, 1.0)) * fn[s / 3];
    }
    for (std::size_t s = 0; s < 3 * nf; ++s) {
        const std::uint32_t v = base.triangles[faces[s / 3]][s % 3];
        if (!on_crease[v]) continue;
        const Vec3 n = normalized(sector[find(std::uint32_t(s))]);
        if (squared_norm(n) > 0) corner_normal[s] = n;
    }
}

}  // namespace

std::vector<std::uint32_t> tessellation_edge_paths(const TriangleMesh& base, int factor) {
    if (factor < 1 || factor > 1024)
        throw Error(ErrorKind::InvalidArgument, "tessellation factor must be between 1 and 1024, got " + std::to_string(factor));
    std::vector<std::uint32_t> faces, edge_of;
    std::vector<std::uint64_t> edges;
    enumerate_edges(base, faces, edges, edge_of);
    const std::size_t N = std::size_t(factor), nv = base.positions.size();
    std::vector<std::uint32_t> paths;
    paths.reserve(edges.size() * (N + 1));
    for (std::size_t i = 0; i < edges.size(); ++i) {
        paths.push_back(std::uint32_t(edges[i] >> 32));
        for (std::size_t k = 1; k < N; ++k) paths.push_back(std::uint32_t(nv + i * (N - 1) + (k - 1)));
        paths.push_back(std::uint32_t(edges[i]));
    }
    return paths;
}

TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads) {
    TriangleMesh out;
    tessellate_into(base, factor, out, threads, 0.0);
    return out;
}

TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads, double crease_angle_deg) {
    TriangleMesh out;
    tessellate_into(base, factor, out, threads, crease_angle_deg);
    return out;
}

void tessellate_into(const TriangleMesh& base, int factor, TriangleMesh& out, int threads, double crease_angle_deg) {
    if (&base == &out) throw Error(ErrorKind::InvalidArgument, "tessellate_into: output must differ from the base mesh");
    if (factor < 1 || factor > 1024)
        throw Error(ErrorKind::InvalidArgument, "tessellation factor must be between 1 and 1024, got " + std::to_string(factor));
    if (!base.has_normals()) throw Error(ErrorKind::InvalidArgument, "tessellation needs a mesh with vertex normals");
    const std::size_t N = std::size_t(factor);
    const std::size_t nv = base.positions.size();

    std::vector<std::uint32_t> faces;
    std::vector<std::uint64_t> edges;
    std::vector<std::uint32_t> edge_of;
    enumerate_edges(base, faces, edges, edge_of);
    const std::size_t nf = faces.size();
    const std::size_t ne = edges.size();

    // Corner normals: the vertex normal, or, at a vertex on a crease, its sector's normal.
    std::vector<Vec3> corner_normal(3 * nf);
    for (std::size_t i = 0; i < nf; ++i)
        for (int k = 0; k < 3; ++k) corner_normal[3 * i + std::size_t(k)] = base.normals[base.triangles[faces[i]][std::size_t(k)]];
    std::vector<char> crease(ne, 0);
    std::vector<std::uint32_t> edge_first(ne, UINT32_MAX);  // first (face, corner) slot of each edge
    for (std::size_t s = 0; s < 3 * nf; ++s)
        if (edge_first[edge_of[s]] == UINT32_MAX) edge_first[edge_of[s]] = std::uint32_t(s);
    if (crease_angle_deg > 0)
        mark_creases(base, faces, edge_of, crease_angle_deg, crease, corner_normal);
    const std::size_t per_edge = N - 1, per_face = N >= 3 ? (N - 1) * (N - 2) / 2 : 0;

    const std::size_t total_v = nv + ne * per_edge + nf * per_face;
    out.positions.resize(total_v);
    out.normals.resize(total_v);
    std::copy(base.positions.begin(), base.positions.end(), out.positions.begin());
    std::copy(base.normals.begin(), base.normals.end(), out.normals.begin());
    out.triangles.resize(nf * N * N);
    const auto& P = base.positions;

    // Edge points: the boundary cubic and quadratic normal of edge (lo, hi) depend only on it
    // (and on the corner normals at its ends, which both of its faces share).
    run_parallel(ne, threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const auto lo = std::uint32_t(edges[i] >> 32), hi = std::uint32_t(edges[i]);
            const std::uint32_t s0 = edge_first[i], s1 = s0 - s0 % 3 + (s0 % 3 + 1) % 3;  // the edge's two corners
            const bool lo_first = base.triangles[faces[s0 / 3]][s0 % 3] == lo;
            const Vec3& nlo = corner_normal[lo_first ? s0 : s1];
            const Vec3& nhi = corner_normal[lo_first ? s1 : s0];
            const bool flat = crease[i];
            const PNTriangle pn = PNTriangle::build(P[lo], P[hi], P[lo], nlo, nhi, nlo, {flat, false, flat});
            for (std::size_t k = 1; k < N; ++k) {
                const double u = double(k) / double(N);
                const std::size_t o = nv + i * per_edge + (k - 1);
                out.positions[o] = pn.position(u, 0);
                out.normals[o] = pn.normal(u, 0);
            }
        }
    });

    run_parallel(nf, threads, [&](std::size_t b, std::size_t e) {
        std::vector<std::uint32_t> grid((N + 1) * (N + 2) / 2);
        for (std::size_t fi = b; fi < e; ++fi) {
            const Triangle& t = base.triangles[faces[fi]];
            const Vec3* cn = &corner_normal[3 * fi];
            const PNTriangle pn = PNTriangle::build(P[t[0]], P[t[1]], P[t[2]], cn[0], cn[1], cn[2],
                                                    {bool(crease[edge_of[3 * fi]]), bool(crease[edge_of[3 * fi + 1]]),
                                                     bool(crease[edge_of[3 * fi + 2]])});
            // Grid point (i, j): u = i/N toward corner 2, v = j/N toward corner 3.
            auto slot = [&](std::size_t i, std::size_t j) -> std::uint32_t& {
                return grid[j * (N + 1) - j * (j - 1) / 2 + i];  // rows of length N+1−j
            };
            slot(0, 0) = t[0];
            slot(N, 0) = t[1];
            slot(0, N) = t[2];
            // Edge k runs from corner k to corner k+1; step s ∈ (0, N) from corner k.
            auto edge_vertex = [&](int k, std::size_t s) {
                const std::size_t eid = edge_of[3 * fi + std::size_t(k)];
                const bool forward = t[std::size_t(k)] < t[std::size_t((k + 1) % 3)];
                return std::uint32_t(nv + eid * per_edge + (forward ? s : N - s) - 1);
            };
            for (std::size_t s = 1; s < N; ++s) {
                slot(s, 0) = edge_vertex(0, s);      // corner 1 → 2
                slot(N - s, s) = edge_vertex(1, s);  // corner 2 → 3
                slot(0, N - s) = edge_vertex(2, s);  // corner 3 → 1
            }
            std::size_t o = nv + ne * per_edge + fi * per_face;
            for (std::size_t j = 1; j < N; ++j)
                for (std::size_t i = 1; i + j < N; ++i, ++o) {
                    const double u = double(i) / double(N), v = double(j) / double(N);
                    out.positions[o] = pn.position(u, v);
                    out.normals[o] = pn.normal(u, v);
                    slot(i, j) = std::uint32_t(o);
                }
            Triangle* tri = out.triangles.data() + fi * N * N;
            for (std::size_t j = 0; j < N; ++j)
                for (std::size_t i = 0; i + j < N; ++i) {
                    *tri++ = {slot(i, j), slot(i + 1, j), slot(i, j + 1)};
                    if (i + j + 1 < N) *tri++ = {slot(i + 1, j), slot(i + 1, j + 1), slot(i, j + 1)};
                }
        }
    });
    for (Vec3& n : out.normals)
        if (squared_norm(n) == 0) n = {0, 0, 1};
}

}  // namespace pnsimp
