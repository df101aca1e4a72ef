// Watertight tessellation of the PN surface of a base mesh (docs/method.md#tessellation).
// Output layout: [base vertices][E·(N−1) edge points][F·(N−1)(N−2)/2 interior points], so every
// face writes its own disjoint range and the result does not depend on the thread count.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>

#include "pnsimp/errors.h"
#include "pnsimp/pn_surface.h"
#include "tessellation/patch_grid.h"
#include "mesh/creases.h"
#include "tessellation/pn_layout.h"
#include "util/parallel_ranges.h"
#include "util/progress_check.h"
#include "util/huge_page_allocator.h"
#include "util/machine_memory.h"

namespace pnsimp {

std::vector<std::uint32_t> tessellation_edge_paths(const TriangleMesh& base, int factor) {
    if (factor < 1 || factor > 1024)
        throw Error(ErrorKind::InvalidArgument, "tessellation factor must be between 1 and 1024, got " + std::to_string(factor));
    PNLayout layout;
    enumerate_edges(base.triangles, layout);
    const auto& edges = layout.edges;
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

namespace {

// A slab holds about this many output points (or triangles), so that the checkpoint between two
// slabs comes about every 0.1 s on two cores at any factor: a face makes N² triangles, an edge N − 1
// points.
constexpr std::size_t kPointsPerSlab = std::size_t(1) << 20;

std::size_t slab_of(std::size_t points_per_item) { return std::max<std::size_t>(1, kPointsPerSlab / points_per_item); }

// Attributes over the patches (docs/method.md#attributes): linear in the barycentric grid, as a
// GPU interpolates them, so the two sides of a seam keep their own values along the same curve;
// each sub-triangle is drawn with its base face's material.
template <class T>
void lerp_attribute(const std::vector<T>& in, std::vector<T>& out, const PNLayout& layout, const TriangleMesh& base,
                    std::size_t N, int threads, const std::function<void()>& between) {
    out.clear();
    if (in.empty()) return;
    const std::size_t nv = base.positions.size(), ne = layout.edges.size(), nf = layout.faces.size();
    const std::size_t per_edge = N - 1, per_face = N >= 3 ? (N - 1) * (N - 2) / 2 : 0;
    resize_in_slabs(out, nv + ne * per_edge + nf * per_face, 4 * kPointsPerSlab, between);
    std::copy(in.begin(), in.end(), out.begin());
    auto mix = [](const T& a, double wa, const T& b, double wb, const T& c, double wc) {
        T r{};
        for (std::size_t k = 0; k < r.size(); ++k)
            r[k] = static_cast<typename T::value_type>(wa * double(a[k]) + wb * double(b[k]) + wc * double(c[k]));
        return r;
    };
    for (std::size_t i = 0; i < ne; ++i) {
        const auto lo = std::uint32_t(layout.edges[i] >> 32), hi = std::uint32_t(layout.edges[i]);
        for (std::size_t k = 1; k < N; ++k) {
            const double t = double(k) / double(N);
            out[nv + i * per_edge + (k - 1)] = mix(in[lo], 1.0 - t, in[hi], t, in[hi], 0.0);
        }
    }
    parallel_ranges_in_slabs(nf, threads, 128, slab_of(N * N), between, [&](std::size_t b, std::size_t e) {
        for (std::size_t fi = b; fi < e; ++fi) {
            const Triangle& t = base.triangles[layout.faces[fi]];
            std::size_t o = nv + ne * per_edge + fi * per_face;
            for (std::size_t j = 1; j < N; ++j)
                for (std::size_t i = 1; i + j < N; ++i, ++o) {
                    const double u = double(i) / double(N), v = double(j) / double(N);
                    out[o] = mix(in[t[0]], 1.0 - u - v, in[t[1]], u, in[t[2]], v);
                }
        }
    });
}

void tessellate_attributes(const TriangleMesh& base, const PNLayout& layout, std::size_t N, int threads,
                           const std::function<void()>& between, TriangleMesh& out) {
    lerp_attribute(base.uvs, out.uvs, layout, base, N, threads, between);
    lerp_attribute(base.uvs1, out.uvs1, layout, base, N, threads, between);
    lerp_attribute(base.colors, out.colors, layout, base, N, threads, between);
    out.face_materials.clear();
    if (!base.face_materials.empty()) {
        out.face_materials.resize(layout.faces.size() * N * N);
        for (std::size_t fi = 0; fi < layout.faces.size(); ++fi)
            std::fill_n(out.face_materials.begin() + std::ptrdiff_t(fi * N * N), N * N, base.face_materials[layout.faces[fi]]);
    }
    out.face_groups.clear();
    if (!base.face_groups.empty()) {
        out.face_groups.resize(layout.faces.size() * N * N);
        for (std::size_t fi = 0; fi < layout.faces.size(); ++fi)
            std::fill_n(out.face_groups.begin() + std::ptrdiff_t(fi * N * N), N * N, base.face_groups[layout.faces[fi]]);
    }
    out.groups = base.groups;
    out.materials = base.materials;
    out.material_libraries = base.material_libraries;
}

// An output whose indices do not fit 32 bits, or whose arrays alone are larger than this
// machine's memory, is refused before anything is allocated: the allocation would not fail
// there, the kernel would kill the process as the pages fill (2,000 faces at N = 1024 are 2.1
// billion triangles, some 70 GiB).
void refuse_unless_it_fits(const TriangleMesh& base, std::size_t vertices, std::size_t triangles, int factor) {
    char what[160];
    std::snprintf(what, sizeof what, "tessellation at N = %d of %zu faces: %.3g vertices and %.3g triangles", factor,
                  base.num_faces(), double(vertices), double(triangles));
    if (vertices > std::numeric_limits<std::uint32_t>::max() || triangles > std::numeric_limits<std::uint32_t>::max())
        throw Error(ErrorKind::InvalidArgument, std::string(what) + ", beyond 32-bit indices; use a lower factor");
    const double per_vertex = 2 * sizeof(Vec3) + (base.uvs.empty() ? 0 : sizeof(Vec2)) + (base.uvs1.empty() ? 0 : sizeof(Vec2)) +
                              (base.colors.empty() ? 0 : sizeof(Rgba));
    const double per_triangle = sizeof(Triangle) + (base.face_materials.empty() ? 0 : sizeof(std::uint32_t)) +
                                (base.face_groups.empty() ? 0 : sizeof(std::uint32_t));
    const double bytes = double(vertices) * per_vertex + double(triangles) * per_triangle;
    const double memory = machine_memory_bytes();
    if (memory > 0 && bytes > memory) {
        char need[128];
        std::snprintf(need, sizeof need, " need %.1f GiB, more than this machine's %.1f GiB of memory; use a lower factor",
                      bytes / double(1u << 30), memory / double(1u << 30));
        throw Error(ErrorKind::InvalidArgument, what + std::string(need));
    }
}

}  // namespace

TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads) {
    TriangleMesh out;
    tessellate_into(base, factor, out, threads, 0.0);
    return out;
}

TriangleMesh tessellate(const TriangleMesh& base, int factor, int threads, double crease_angle_deg,
                        const std::function<bool(double)>& progress) {
    TriangleMesh out;
    tessellate_into(base, factor, out, threads, crease_angle_deg, progress);
    return out;
}

void tessellate_into(const TriangleMesh& base, int factor, TriangleMesh& out, int threads, double crease_angle_deg,
                     const std::function<bool(double)>& progress) {
    if (&base == &out) throw Error(ErrorKind::InvalidArgument, "tessellate_into: output must differ from the base mesh");
    if (factor < 1 || factor > 1024)
        throw Error(ErrorKind::InvalidArgument, "tessellation factor must be between 1 and 1024, got " + std::to_string(factor));
    if (!base.has_normals()) throw Error(ErrorKind::InvalidArgument, "tessellation needs a mesh with vertex normals");
    const std::size_t N = std::size_t(factor);
    const std::size_t nv = base.positions.size();

    const PNLayout layout = pn_layout(base, crease_angle_deg);
    const auto& faces = layout.faces;
    const auto& edges = layout.edges;
    const auto& edge_of = layout.edge_of;
    const auto& crease = layout.crease;
    const auto& corner_normal = layout.corner_normal;  // the vertex normal, or its sector's on a crease
    const std::size_t nf = faces.size();
    const std::size_t ne = edges.size();
    const auto& edge_first = layout.edge_slot_a;  // first (face, corner) slot of each edge
    const std::size_t per_edge = N - 1, per_face = N >= 3 ? (N - 1) * (N - 2) / 2 : 0;

    const std::size_t total_v = nv + ne * per_edge + nf * per_face;
    refuse_unless_it_fits(base, total_v, nf * N * N, factor);
    // Progress is the share of the edge points and patches written; the attributes' passes, which
    // come last and are cheaper, report 1.
    const double work = double(ne * per_edge) + double(nf * N * N);
    std::size_t edges_done = 0, faces_done = 0;
    const auto checkpoint = [&](std::size_t& count, std::size_t slab, std::size_t n) {
        count = std::min(n, count + slab);
        const double written = double(edges_done * per_edge) + double(faces_done * N * N);
        report_progress(progress, work > 0 ? written / work : 1.0, "tessellation");
    };
    const auto at_zero = [&] { report_progress(progress, 0.0, "tessellation"); };
    at_zero();
    // Gigabytes of output take seconds to allocate and clear: on huge pages, in slabs, each a
    // cancel point.
    resize_in_slabs(out.positions, total_v, 4 * kPointsPerSlab, at_zero);
    resize_in_slabs(out.normals, total_v, 4 * kPointsPerSlab, at_zero);
    std::copy(base.positions.begin(), base.positions.end(), out.positions.begin());
    // A vanishing normal (a patch whose normal sum cancels, or a zero base normal) is written as +z.
    const auto nonzero = [](const Vec3& n) { return squared_norm(n) == 0 ? Vec3{0, 0, 1} : n; };
    std::transform(base.normals.begin(), base.normals.end(), out.normals.begin(), nonzero);
    resize_in_slabs(out.triangles, nf * N * N, 4 * kPointsPerSlab, at_zero);
    const auto& P = base.positions;

    // Edge points: the boundary cubic and quadratic normal of edge (lo, hi) depend only on it
    // (and on the corner normals at its ends, which both of its faces share), evaluated from lo,
    // with the corner normals of the first face that lists it (docs/pn-export.md).
    const std::size_t edge_slab = slab_of(std::max<std::size_t>(1, per_edge));
    const auto edge_points_done = [&] { checkpoint(edges_done, edge_slab, ne); };
    parallel_ranges_in_slabs(ne, threads, 128, edge_slab, edge_points_done, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const auto lo = std::uint32_t(edges[i] >> 32), hi = std::uint32_t(edges[i]);
            const std::uint32_t s0 = edge_first[i], s1 = s0 - s0 % 3 + (s0 % 3 + 1) % 3;  // the edge's two corners
            const bool lo_first = base.triangles[faces[s0 / 3]][s0 % 3] == lo;
            const Vec3& nlo = corner_normal[lo_first ? s0 : s1];
            const Vec3& nhi = corner_normal[lo_first ? s1 : s0];
            // A straight (crease) edge and a boundary edge are evaluated from their lesser end in
            // position, so that the two sides of a split crease or of an attribute seam, whose
            // ends are different vertices at the same positions, get the same points bit for bit
            // (docs/pn-export.md).
            const bool reversed = (crease[i] || layout.edge_uses[i] == 1) && position_less(P[hi], P[lo]);
            const PNEdge pn = reversed ? PNEdge::build(P[hi], P[lo], nhi, nlo, bool(crease[i])) : PNEdge::build(P[lo], P[hi], nlo, nhi, bool(crease[i]));
            for (std::size_t k = 1; k < N; ++k) {
                const double t = double(reversed ? N - k : k) / double(N);
                const std::size_t o = nv + i * per_edge + (k - 1);
                out.positions[o] = pn.position(t);
                out.normals[o] = nonzero(pn.normal(t));
            }
        }
    });

    const auto local_triangles = grid_triangles(N);
    // Every patch is evaluated at the same interior points, in the order they are written.
    std::vector<PNTriangle::Weights> interior;
    interior.reserve(per_face);
    for (std::size_t j = 1; j < N; ++j)
        for (std::size_t i = 1; i + j < N; ++i) interior.push_back(PNTriangle::Weights::at(double(i) / double(N), double(j) / double(N)));
    const std::size_t face_slab = slab_of(N * N);
    const auto patches_done = [&] { checkpoint(faces_done, face_slab, nf); };
    parallel_ranges_in_slabs(nf, threads, 128, face_slab, patches_done, [&](std::size_t b, std::size_t e) {
        std::vector<std::uint32_t> grid((N + 1) * (N + 2) / 2);
        for (std::size_t fi = b; fi < e; ++fi) {
            const Triangle& t = base.triangles[faces[fi]];
            const Vec3* cn = &corner_normal[3 * fi];
            const PNTriangle pn = PNTriangle::build(P[t[0]], P[t[1]], P[t[2]], cn[0], cn[1], cn[2], layout.straight(fi));
            // Grid point (i, j): u = i/N toward corner 2, v = j/N toward corner 3.
            auto slot = [&](std::size_t i, std::size_t j) -> std::uint32_t& { return grid[grid_point(N, i, j)]; };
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
            const PNTriangle::Weights* k = interior.data();
            for (std::size_t j = 1; j < N; ++j)
                for (std::size_t i = 1; i + j < N; ++i, ++o, ++k) {
                    out.positions[o] = pn.position(*k);
                    out.normals[o] = nonzero(pn.normal(*k));
                    slot(i, j) = std::uint32_t(o);
                }
            Triangle* tri = out.triangles.data() + fi * N * N;
            for (const auto& l : local_triangles) *tri++ = {grid[l[0]], grid[l[1]], grid[l[2]]};
        }
    });
    tessellate_attributes(base, layout, N, threads, [&] { report_progress(progress, 1.0, "tessellation"); }, out);
}

}  // namespace pnsimp
