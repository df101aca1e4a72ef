// Point-and-triangle geometry shared by the closest-point index, the measurement and the
// attribute transfer (internal).
#pragma once
#include <algorithm>
#include <array>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// Whether face t of `mesh` has positive area (its corners are not on one line).
inline bool has_area(const TriangleMesh& mesh, const Triangle& t) {
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    return squared_norm(cross(b - a, c - a)) != 0;
}

/// The point of triangle abc closest to p, by the Voronoi region of p: a corner, a side or the
/// interior (Ericson, Real-Time Collision Detection, 5.1.5). The triangle must have positive area.
inline Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    const double s = 1 / (va + vb + vc);
    return a + (vb * s) * ab + (vc * s) * ac;
}

/// Barycentric weights of x's projection on the plane of abc, clamped into the triangle (each
/// ≥ 0, summing to 1); a triangle without area gives a third each.
inline std::array<double, 3> clamped_barycentric(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& x) {
    const Vec3 e0 = b - a, e1 = c - a, e2 = x - a;
    const double d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1), d20 = dot(e2, e0), d21 = dot(e2, e1);
    const double den = d00 * d11 - d01 * d01;
    if (!(den > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
    const double wb = std::clamp((d11 * d20 - d01 * d21) / den, 0.0, 1.0);
    const double wc = std::clamp((d00 * d21 - d01 * d20) / den, 0.0, 1.0 - wb);
    return {1.0 - wb - wc, wb, wc};
}

}  // namespace pnsimp
