// Robust quadric minimisation (see quadric.h).
#include "quadric/quadric.h"

#include <cmath>

namespace pnsimp {

Vec3 minimize_quadric(const Quadric& q, const Vec3& r, double relative_cutoff) {
    // Fast path, all but a few per cent of the calls: no eigenvalue can fall below the cutoff, so
    // the truncated solution is the plain solve v = -A⁻¹ b (cofactors). For SPD A with trace t,
    // determinant D and sum of principal 2×2 minors m = λ1λ2 + λ1λ3 + λ2λ3 ≥ λmid λmax:
    // λmax ≤ t and λmin = D / (λmid λmax) ≥ D / m, so D ≥ cutoff · m · t gives λmin ≥ cutoff · λmax.
    // (The bound 4D / t³ used before is loose by λmax / λmid: on a fine smooth mesh, whose planes
    // are nearly parallel, it sent most calls to the eigen-solver, a quarter of QEM's time.)
    // Condition numbers up to 1 / cutoff cost the cofactor solve about as many digits as the
    // eigen-solver loses on its small eigenvalues.
    {
        const double c00 = q.a11 * q.a22 - q.a12 * q.a12, c01 = q.a02 * q.a12 - q.a01 * q.a22,
                     c02 = q.a01 * q.a12 - q.a02 * q.a11, c11 = q.a00 * q.a22 - q.a02 * q.a02,
                     c12 = q.a01 * q.a02 - q.a00 * q.a12, c22 = q.a00 * q.a11 - q.a01 * q.a01;
        const double det = q.a00 * c00 + q.a01 * c01 + q.a02 * c02;
        const double t = q.a00 + q.a11 + q.a22, m = c00 + c11 + c22;
        if (t > 0 && det > 0 && det >= relative_cutoff * m * t) {
            const double s = -1.0 / det;
            const Vec3 v{s * (c00 * q.b0 + c01 * q.b1 + c02 * q.b2), s * (c01 * q.b0 + c11 * q.b1 + c12 * q.b2),
                         s * (c02 * q.b0 + c12 * q.b1 + c22 * q.b2)};
            if (std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)) return v;
        }
    }
    const Eigen::Matrix3d A = q.A();
    const Eigen::Vector3d ref(r.x, r.y, r.z);
    const Eigen::Vector3d rhs = -q.b() - A * ref;
    // The iterative solver, not computeDirect: its eigenvectors stay accurate when eigenvalues
    // nearly coincide (flat and straight neighbourhoods), where the cutoff matters.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
    const Eigen::Vector3d& ev = es.eigenvalues();  // ascending
    const double top = ev(2);
    if (!(top > 0)) return r;
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
        if (ev(k) < relative_cutoff * top) continue;
        const Eigen::Vector3d u = es.eigenvectors().col(k);
        d += u * (u.dot(rhs) / ev(k));
    }
    const Eigen::Vector3d v = ref + d;
    if (!v.allFinite()) return r;
    return {v(0), v(1), v(2)};
}

}  // namespace pnsimp
