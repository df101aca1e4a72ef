// The paper's PN quadrics: Wu, Zheng, Yang, Cai, APSIPA 2010, eq. 1–5, as in docs/method.md#the-pn-metric.
#include "quadric/pn_quadrics.h"

#include "pnsimp/pn_surface.h"

namespace pnsimp {

std::array<Quadric, 4> pn_subtriangle_quadrics(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& n0,
                                               const Vec3& n1, const Vec3& n2) {
    const auto s = pn_four_way_split(p0, p1, p2, n0, n1, n2);
    return {Quadric::triangle(s[0][0], s[0][1], s[0][2]), Quadric::triangle(s[1][0], s[1][1], s[1][2]),
            Quadric::triangle(s[2][0], s[2][1], s[2][2]), Quadric::triangle(s[3][0], s[3][1], s[3][2])};
}

Quadric pn_midpoint_transfer(const Quadric& q, const Vec3& p, const Vec3& np, const Vec3& n) {
    const Eigen::Vector3d N(n.x, n.y, n.z), NP(np.x, np.y, np.z), P(p.x, p.y, p.z);
    // docs/method.md#the-pn-metric: A_p = ½ I + ⅛ n nᵀ − ⅛ n_p n_pᵀ (symmetric), c_p = ½ p − ⅛ (n·p) n + ⅛ (n_p·p) n_p
    const Eigen::Matrix3d A = 0.5 * Eigen::Matrix3d::Identity() + 0.125 * N * N.transpose() - 0.125 * NP * NP.transpose();
    const Eigen::Vector3d c = 0.5 * P - 0.125 * N.dot(P) * N + 0.125 * NP.dot(P) * NP;
    // Q = [B b; bᵀ d]  ⇒  Mᵀ Q M = [Aᵀ B A, Aᵀ (B c + b); ·, cᵀ B c + 2 bᵀ c + d]
    const Eigen::Matrix3d B = q.A();
    const Eigen::Vector3d b = q.b();
    const Eigen::Vector3d Bc_b = B * c + b;
    return Quadric::from(A * B * A, A * Bc_b, c.dot(B * c) + 2.0 * b.dot(c) + q.c);
}

Quadric pn_edge_end_quadric(const Vec3& v1, const Vec3& v2) {
    Quadric q;
    q.a00 = q.a11 = q.a22 = 2.0;
    const Vec3 s = v1 + v2;
    q.b0 = -s.x;
    q.b1 = -s.y;
    q.b2 = -s.z;
    q.c = squared_norm(v1) + squared_norm(v2);
    return q;
}

}  // namespace pnsimp
