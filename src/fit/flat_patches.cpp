// Flat patches where the original is flat (docs/method.md#flat-patches; see flat_patches.h).
#include "fit/flat_patches.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "fit/surface_check.h"
#include "mesh/creases.h"
#include "pnsimp/errors.h"
#include "pnsimp/pn_surface.h"
#include "tessellation/pn_layout.h"
#include "util/parallel_ranges.h"

namespace pnsimp {

FlatPatchReport flatten_patches(TriangleMesh& base, const TriangleMesh& original, const SurfaceIndex& index,
                                const FlatPatchOptions& o) {
    if (!base.has_normals()) throw Error(ErrorKind::InvalidArgument, "flatten_patches: the base mesh has no normals");
    if (!(o.ratio >= 0) || !(o.coplanar_angle >= 0))
        throw Error(ErrorKind::InvalidArgument, "flatten_patches: ratio and coplanar angle must be ≥ 0");
    FlatPatchReport r;
    const PNLayout L = pn_layout(base, 0.0);
    const std::size_t nf = L.faces.size();
    if (nf == 0) return r;
    const auto& P = base.positions;

    // Per face: is its flat triangle much closer to the original than its patch (grid at N = 4)?
    constexpr int N = 4;
    const double diagonal = bounding_box(original.positions).diagonal();
    const double tiny = 15 * (1e-7 * diagonal) * (1e-7 * diagonal);  // 15 grid points at 1e-7 of the diagonal
    std::vector<char> flat(nf, 0);
    std::vector<Vec3> unit_normal(nf);
    parallel_ranges(nf, o.threads, 64, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const Triangle& t = base.triangles[L.faces[i]];
            const Vec3 n = cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]);
            if (!(squared_norm(n) > 0)) continue;
            unit_normal[i] = normalized(n);
            const Vec3* cn = &L.corner_normal[3 * i];
            const PNTriangle pn = PNTriangle::build(P[t[0]], P[t[1]], P[t[2]], cn[0], cn[1], cn[2], L.straight(i));
            double curved = 0, planar = 0;
            for (int j = 0; j <= N; ++j)
                for (int k = 0; j + k <= N; ++k) {
                    const double u = double(k) / N, v = double(j) / N;
                    const Vec3 c = pn.position(u, v);
                    const Vec3 f = P[t[0]] + u * (P[t[1]] - P[t[0]]) + v * (P[t[2]] - P[t[0]]);
                    curved += squared_norm(index.closest(c).point - c);
                    planar += squared_norm(index.closest(f).point - f);
                }
            // A patch within a hair of the original (a plane's own PN surface) stays as it is.
            flat[i] = planar < o.ratio * curved && curved > tiny;
        }
    });
    std::size_t count = 0;
    for (char f : flat) count += std::size_t(f);
    if (count == 0) return r;

    // The edges a flat face shares with a curved one, or with a flat one in another plane.
    std::vector<std::array<std::uint32_t, 2>> creases;
    const double min_dot = std::cos(o.coplanar_angle);
    for (std::size_t e = 0; e < L.edges.size(); ++e) {
        if (L.edge_uses[e] != 2 || L.edge_slot_b[e] == UINT32_MAX) continue;
        const std::size_t fa = L.edge_slot_a[e] / 3, fb = L.edge_slot_b[e] / 3;
        if (!flat[fa] && !flat[fb]) continue;
        if (flat[fa] && flat[fb] && dot(unit_normal[fa], unit_normal[fb]) >= min_dot) continue;
        creases.push_back({std::uint32_t(L.edges[e] >> 32), std::uint32_t(L.edges[e])});
    }

    TriangleMesh before = base;
    r.rms_before = o.rms_before ? *o.rms_before : pn_surface_rms(base, original, index, N, 0.0, o.check, o.threads);
    r.copies = split_creases(base, creases);
    // split_creases gives a sector on a crease its faces' angle-weighted normal, and leaves a
    // vertex inside one plane of flat faces alone: a flat face's corners take the mean normal of
    // the flat faces at them (one plane within coplanar_angle), a curved face's corners the
    // normal their vertex had (placed or fitted).
    std::vector<Vec3> plane_sum(base.positions.size(), Vec3{0, 0, 0});
    for (std::size_t i = 0; i < nf; ++i)
        if (flat[i])
            for (std::uint32_t v : base.triangles[L.faces[i]]) plane_sum[v] += unit_normal[i];
    for (std::size_t i = 0; i < nf; ++i) {
        const std::uint32_t f = L.faces[i];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t now = base.triangles[f][k], was = before.triangles[f][k];
            base.normals[now] = flat[i] ? normalized(plane_sum[now]) : before.normals[was];
        }
    }
    r.rms_after = pn_surface_rms(base, original, index, N, 0.0, o.check, o.threads);
    if (r.rms_after < r.rms_before) {
        r.faces = count;
        r.kept = true;
    } else {
        base = std::move(before);
        r.copies = 0;
    }
    return r;
}

}  // namespace pnsimp
