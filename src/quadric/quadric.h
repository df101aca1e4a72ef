// Symmetric 4×4 error quadrics stored as 10 doubles, their evaluation and minimisation (internal).
// A quadric Q = [A b; bᵀ c] measures v̂ᵀ Q v̂ with v̂ = (x, y, z, 1) (Garland & Heckbert 1997).
#pragma once
#include <Eigen/Dense>

#include "pnsimp/mesh.h"

namespace pnsimp {

struct Quadric {
    // A (upper triangle) | b | c
    double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0;

    /// K = (n, d)(n, d)ᵀ for the plane n·x + d = 0 (n unit), times `weight` (docs/method.md#the-four-way-split).
    static Quadric plane(const Vec3& n, double d, double weight = 1.0) {
        Quadric q;
        q.a00 = weight * n.x * n.x; q.a01 = weight * n.x * n.y; q.a02 = weight * n.x * n.z;
        q.a11 = weight * n.y * n.y; q.a12 = weight * n.y * n.z; q.a22 = weight * n.z * n.z;
        q.b0 = weight * n.x * d; q.b1 = weight * n.y * d; q.b2 = weight * n.z * d;
        q.c = weight * d * d;
        return q;
    }
    /// Plane quadric of a triangle's supporting plane; zero for a degenerate triangle.
    static Quadric triangle(const Vec3& p0, const Vec3& p1, const Vec3& p2, double weight = 1.0) {
        const Vec3 n = normalized(cross(p1 - p0, p2 - p0));
        if (squared_norm(n) == 0) return {};
        return plane(n, -dot(n, p0), weight);
    }

    Quadric& operator+=(const Quadric& o) {
        a00 += o.a00; a01 += o.a01; a02 += o.a02; a11 += o.a11; a12 += o.a12; a22 += o.a22;
        b0 += o.b0; b1 += o.b1; b2 += o.b2; c += o.c;
        return *this;
    }
    Quadric& operator*=(double s) {
        a00 *= s; a01 *= s; a02 *= s; a11 *= s; a12 *= s; a22 *= s; b0 *= s; b1 *= s; b2 *= s; c *= s;
        return *this;
    }
    friend Quadric operator+(Quadric a, const Quadric& b) { return a += b; }
    friend Quadric operator*(double s, Quadric a) { return a *= s; }

    /// v̂ᵀ Q v̂.
    double evaluate(const Vec3& v) const {
        return v.x * (a00 * v.x + 2 * (a01 * v.y + a02 * v.z + b0)) + v.y * (a11 * v.y + 2 * (a12 * v.z + b1)) +
               v.z * (a22 * v.z + 2 * b2) + c;
    }
    Eigen::Matrix3d A() const {
        Eigen::Matrix3d m;
        m << a00, a01, a02, a01, a11, a12, a02, a12, a22;
        return m;
    }
    Eigen::Vector3d b() const { return {b0, b1, b2}; }
    static Quadric from(const Eigen::Matrix3d& A, const Eigen::Vector3d& b, double c) {
        Quadric q;
        q.a00 = A(0, 0); q.a01 = A(0, 1); q.a02 = A(0, 2); q.a11 = A(1, 1); q.a12 = A(1, 2); q.a22 = A(2, 2);
        q.b0 = b(0); q.b1 = b(1); q.b2 = b(2); q.c = c;
        return q;
    }
};

/// Minimiser of v̂ᵀ Q v̂ closest to `reference`: v = r + A⁺(−b − A r), where A⁺ keeps the
/// eigen-directions whose eigenvalue is at least `relative_cutoff` × the largest (Lindstrom 2000's
/// fallback). Directions the quadric does not constrain stay at the reference point, so a flat
/// or straight neighbourhood gives a well-defined answer instead of a huge or NaN solution.
Vec3 minimize_quadric(const Quadric& q, const Vec3& reference, double relative_cutoff = 1e-7);

}  // namespace pnsimp
