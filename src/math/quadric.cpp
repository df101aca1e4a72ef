// Robust quadric minimisation (see quadric.h).
#include "math/quadric.h"

#include <algorithm>
#include <cmath>

namespace pnsimp {

Vec3 minimize_quadric(const Quadric& q, const Vec3& r, double relative_cutoff) {
    // Fast path, most calls on curved surfaces: A is so well conditioned that no eigenvalue can
    // fall below the cutoff, and the truncated solution is the plain solve v = -A⁻¹ b (cofactors).
    // For SPD A with trace t and determinant D: λmax ≤ t and λmin ≥ D / (λmid λmax) ≥ 4D / t²,
    // so 4D / t³ ≥ 1e-4 (and ≥ the cutoff) bounds the condition number by 1e4.
    {
        const double c00 = q.a11 * q.a22 - q.a12 * q.a12, c01 = q.a02 * q.a12 - q.a01 * q.a22,
                     c02 = q.a01 * q.a12 - q.a02 * q.a11, c11 = q.a00 * q.a22 - q.a02 * q.a02,
                     c12 = q.a01 * q.a02 - q.a00 * q.a12, c22 = q.a00 * q.a11 - q.a01 * q.a01;
        const double det = q.a00 * c00 + q.a01 * c01 + q.a02 * c02;
        const double t = q.a00 + q.a11 + q.a22;
        if (t > 0 && det > 0 && 4.0 * det >= std::max(1e-4, relative_cutoff) * t * t * t) {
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
