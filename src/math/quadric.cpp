// Robust quadric minimisation (see quadric.h).
#include "math/quadric.h"

namespace pnsimp {

Vec3 minimize_quadric(const Quadric& q, const Vec3& r, double relative_cutoff) {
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
