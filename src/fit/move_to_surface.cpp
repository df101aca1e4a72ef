// Placement of a base on the input (see move_to_surface.h).
#include "fit/move_to_surface.h"

#include <algorithm>

#include "mesh/topology.h"

namespace pnsimp {

std::size_t move_to_surface(TriangleMesh& base, const TriangleMesh& input, const SurfaceIndex& index,
                            const std::vector<Vec3>& input_normals, bool move, const HeldPoints* held) {
    const std::size_t nv = base.num_vertices();
    std::vector<Vec3> target(nv), normal(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        const SurfaceIndex::Hit h = index.closest(base.positions[i]);
        const Triangle& t = input.triangles[h.face];
        const Vec3 &a = input.positions[t[0]], &b = input.positions[t[1]], &c = input.positions[t[2]];
        const Vec3 n = cross(b - a, c - a);
        const double nn = squared_norm(n);
        // Barycentric coordinates of the closest point (inside or on its triangle).
        const double wa = nn > 0 ? std::max(0.0, dot(cross(b - h.point, c - h.point), n) / nn) : 1.0 / 3;
        const double wb = nn > 0 ? std::max(0.0, dot(cross(c - h.point, a - h.point), n) / nn) : 1.0 / 3;
        const double wc = std::max(0.0, 1.0 - wa - wb);
        Vec3 s = normalized(wa * input_normals[t[0]] + wb * input_normals[t[1]] + wc * input_normals[t[2]]);
        if (squared_norm(s) == 0) s = normalized(n);
        target[i] = h.point;
        normal[i] = s;
    }
    if (!move) {
        for (std::size_t i = 0; i < nv; ++i) base.normals[i] = normal[i];
        return 0;
    }
    const VertexFaces vf = vertex_faces(base.triangles, nv, /*skip_degenerate=*/false);
    std::size_t refused = 0;
    for (std::size_t i = 0; i < nv; ++i) {  // in index order: deterministic
        const Vec3 old = base.positions[i];
        bool ok = !(held && held->holds(old));
        for (std::uint32_t k = vf.begin(i); k < vf.end(i); ++k) {
            const Triangle& t = base.triangles[vf.faces[k]];
            auto at = [&](std::uint32_t v) { return v == i ? target[i] : base.positions[v]; };
            const Vec3 before = cross(base.positions[t[1]] - base.positions[t[0]], base.positions[t[2]] - base.positions[t[0]]);
            const Vec3 after = cross(at(t[1]) - at(t[0]), at(t[2]) - at(t[0]));
            if (!(dot(before, after) > 0)) ok = false;
        }
        if (ok) base.positions[i] = target[i];
        else if (!(held && held->holds(old))) {
            base.positions[i] = old;
            ++refused;
        }
        base.normals[i] = normal[i];
    }
    return refused;
}

}  // namespace pnsimp
