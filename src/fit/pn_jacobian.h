// Derivatives of a point of a PN patch (Vlachos et al. 2001, docs/method.md#the-fit) with respect to its
// corners' positions and normals, for the fit. With barycentric weights a_i of the corners,
//   b(a) = Σ_i (a_i³ − a0a1a2) P_i + Σ_{i≠j} (3 a_i² a_j + 1.5 a0a1a2) c_ij,
// c_ij = (2P_i + P_j − w_ij N_i)/3, w_ij = (P_j − P_i)·N_i (c_ij = (2P_i + P_j)/3 on a straight
// edge), since b111 = E + (E − V)/2 puts 1/4 of B111 on each edge control point and −1/6 on each
// corner. For a direction n the functions give the gradients of n·b(a).
#pragma once
#include <array>

#include "pnsimp/mesh.h"

namespace pnsimp {

struct PNPointGradient {
    std::array<Vec3, 3> d_position;  ///< ∂(n·b)/∂P_i
    std::array<Vec3, 3> d_normal;    ///< ∂(n·b)/∂N_i (unnormalized N_i)
};

/// a: barycentric weights of corners 0, 1, 2; straight[k]: edge (k, k+1) is straight.
inline PNPointGradient pn_point_gradient(const std::array<Vec3, 3>& P, const std::array<Vec3, 3>& N,
                                         const std::array<bool, 3>& straight, const std::array<double, 3>& a,
                                         const Vec3& n) {
    PNPointGradient g;
    const double abc = a[0] * a[1] * a[2];
    for (int i = 0; i < 3; ++i) {
        g.d_position[std::size_t(i)] = (a[std::size_t(i)] * a[std::size_t(i)] * a[std::size_t(i)] - abc) * n;
        g.d_normal[std::size_t(i)] = Vec3{};
    }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            if (i == j) continue;
            const std::size_t si = std::size_t(i), sj = std::size_t(j);
            const bool flat = straight[std::size_t((j == (i + 1) % 3) ? i : j)];
            const double beta = 3 * a[si] * a[si] * a[sj] + 1.5 * abc;  // weight of c_ij
            if (flat) {
                g.d_position[si] += beta * (2.0 / 3.0) * n;
                g.d_position[sj] += beta * (1.0 / 3.0) * n;
                continue;
            }
            const Vec3& Ni = N[si];
            const double nN = dot(n, Ni), w = dot(P[sj] - P[si], Ni);
            // ∂c_ij/∂P_i = (2I + N_i N_iᵀ)/3, ∂c_ij/∂P_j = (I − N_i N_iᵀ)/3, ∂c_ij/∂N_i = −(N_i e_ijᵀ + w_ij I)/3
            g.d_position[si] += (beta / 3.0) * (2.0 * n + nN * Ni);
            g.d_position[sj] += (beta / 3.0) * (n - nN * Ni);
            g.d_normal[si] -= (beta / 3.0) * (nN * (P[sj] - P[si]) + w * n);
        }
    return g;
}

}  // namespace pnsimp
