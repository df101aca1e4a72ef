// The paper's PN quadrics (paper eq. 1–5, docs/method.md#the-pn-metric), internal.
#pragma once
#include <array>

#include "quadric/quadric.h"

namespace pnsimp {

/// Plane quadrics of the four sub-triangles of one face's PN patch (docs/method.md#the-four-way-split):
/// [0..2] the corner triangles at corners 0, 1, 2, [3] the centre triangle.
std::array<Quadric, 4> pn_subtriangle_quadrics(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& n0,
                                               const Vec3& n1, const Vec3& n2);

/// Paper eq. 3: M_pᵀ Q M_p, the quadric in the new vertex position v of the distance
/// of the new edge midpoint ū_p(v) = A_p v + c_p to the planes in Q, where
/// A_p = ½ I + ⅛ n nᵀ − ⅛ n_p n_pᵀ and c_p = ½ p − ⅛ (n·p) n + ⅛ (n_p·p) n_p.
Quadric pn_midpoint_transfer(const Quadric& q, const Vec3& p, const Vec3& np, const Vec3& n);

/// Paper eq. 4–5: Q_e with v̂ᵀ Q_e v̂ = |v − v1|² + |v − v2|².
Quadric pn_edge_end_quadric(const Vec3& v1, const Vec3& v2);

}  // namespace pnsimp
