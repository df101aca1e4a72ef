// Watertight tessellation of the PN surface of a base mesh (SPEC §1, "Tessellation").
// Output layout: [base vertices][E·(N−1) edge points][F·(N−1)(N−2)/2 interior points], so every
// face writes its own disjoint range and the result does not depend on the thread count.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "pnsimp/errors.h"
#include "pnsimp/pn_triangle.h"
#include "pnsimp/tessellate.h"

namespace pnsimp {
namespace {

bool degenerate(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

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

}  // namespace

TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads) {
    TriangleMesh out;
    tessellate_into(base, factor, out, threads);
    return out;
}

void tessellate_into(const TriangleMesh& base, int factor, TriangleMesh& out, int threads) {
    if (&base == &out) throw Error(ErrorKind::InvalidArgument, "tessellate_into: output must differ from the base mesh");
    if (factor < 1 || factor > 1024)
        throw Error(ErrorKind::InvalidArgument, "tessellation factor must be between 1 and 1024, got " + std::to_string(factor));
    if (!base.has_normals()) throw Error(ErrorKind::InvalidArgument, "tessellation needs a mesh with vertex normals");
    const std::size_t N = std::size_t(factor);
    const std::size_t nv = base.positions.size();

    std::vector<std::uint32_t> faces;  // non-degenerate base faces
    faces.reserve(base.triangles.size());
    for (std::size_t f = 0; f < base.triangles.size(); ++f)
        if (!degenerate(base.triangles[f])) faces.push_back(std::uint32_t(f));
    const std::size_t nf = faces.size();

    // Unique undirected edges; per face corner k, the edge (t[k], t[k+1]) id and direction.
    std::vector<std::uint64_t> keys(3 * nf);
    for (std::size_t i = 0; i < nf; ++i) {
        const Triangle& t = base.triangles[faces[i]];
        for (int k = 0; k < 3; ++k) {
            const std::uint64_t a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
            keys[3 * i + std::size_t(k)] = (std::min(a, b) << 32 | std::max(a, b));
        }
    }
    std::vector<std::uint64_t> edges(keys);
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    std::vector<std::uint32_t> edge_of(3 * nf);
    for (std::size_t i = 0; i < keys.size(); ++i)
        edge_of[i] = std::uint32_t(std::lower_bound(edges.begin(), edges.end(), keys[i]) - edges.begin());
    const std::size_t ne = edges.size();
    const std::size_t per_edge = N - 1, per_face = N >= 3 ? (N - 1) * (N - 2) / 2 : 0;

    const std::size_t total_v = nv + ne * per_edge + nf * per_face;
    out.positions.resize(total_v);
    out.normals.resize(total_v);
    std::copy(base.positions.begin(), base.positions.end(), out.positions.begin());
    std::copy(base.normals.begin(), base.normals.end(), out.normals.begin());
    out.triangles.resize(nf * N * N);
    const auto& P = base.positions;
    const auto& Nn = base.normals;

    // Edge points: the boundary cubic and quadratic normal of edge (lo, hi) depend only on it.
    run_parallel(ne, threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const auto lo = std::uint32_t(edges[i] >> 32), hi = std::uint32_t(edges[i]);
            const PNTriangle pn = PNTriangle::build(P[lo], P[hi], P[lo], Nn[lo], Nn[hi], Nn[lo]);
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
            const PNTriangle pn = PNTriangle::build(P[t[0]], P[t[1]], P[t[2]], Nn[t[0]], Nn[t[1]], Nn[t[2]]);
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
