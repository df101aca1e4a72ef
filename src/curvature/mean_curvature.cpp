// Mean curvature after S. Rusinkiewicz, "Estimating Curvatures and Their Derivatives on
// Triangle Meshes", 3DPVT 2004 (docs/method.md#feature-weights). Per face: least-squares fit of the shape operator
// S (dn = S dp) in the face's frame from its three edges; per vertex: S rotated into the
// vertex's tangent frame, averaged with mixed Voronoi areas (Meyer et al. 2003).
#include <Eigen/Dense>
#include <cmath>

#include "pnsimp/expert.h"
#include "util/parallel_ranges.h"

namespace pnsimp {
namespace {

struct Frame {
    Vec3 u, v;
};

// A tangent frame orthonormal to n.
Frame frame_of(const Vec3& n) {
    const Vec3 a = std::abs(n.x) < 0.6 ? Vec3{1, 0, 0} : (std::abs(n.y) < 0.6 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    const Vec3 u = normalized(cross(a, n));
    return {u, cross(n, u)};
}

// Rotates the frame (u, v) about u×v onto the plane with normal `to` (smallest rotation).
Frame rotate_onto(const Frame& f, const Vec3& to) {
    const Vec3 from = cross(f.u, f.v);
    const double c = dot(from, to);
    if (c <= -1.0 + 1e-12) return {-f.u, -f.v};
    const Vec3 perp = to - c * from;
    const Vec3 d = (from + to) / (1.0 + c);
    return {f.u - d * dot(f.u, perp), f.v - d * dot(f.v, perp)};
}

// Mixed Voronoi area of each corner of triangle (p0, p1, p2).
std::array<double, 3> corner_areas(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
    const Vec3 e[3] = {p2 - p1, p0 - p2, p1 - p0};  // edge opposite corner k
    const double area = 0.5 * norm(cross(e[0], e[1]));
    if (area <= 0) return {0, 0, 0};
    const double l2[3] = {squared_norm(e[0]), squared_norm(e[1]), squared_norm(e[2])};
    // Barycentric weights of the circumcentre, proportional to l_k² (l_i² + l_j² − l_k²).
    const double w[3] = {l2[0] * (l2[1] + l2[2] - l2[0]), l2[1] * (l2[2] + l2[0] - l2[1]),
                         l2[2] * (l2[0] + l2[1] - l2[2])};
    if (w[0] <= 0) return {0.5 * area, 0.25 * area, 0.25 * area};
    if (w[1] <= 0) return {0.25 * area, 0.5 * area, 0.25 * area};
    if (w[2] <= 0) return {0.25 * area, 0.25 * area, 0.5 * area};
    const double s = 0.5 * area / (w[0] + w[1] + w[2]);
    return {s * (w[1] + w[2]), s * (w[2] + w[0]), s * (w[0] + w[1])};
}

}  // namespace

std::vector<double> mean_curvature(const TriangleMesh& mesh, const std::vector<Vec3>& normals, int threads) {
    const std::size_t nv = mesh.positions.size();
    std::vector<Frame> vf(nv);
    for (std::size_t i = 0; i < nv; ++i) vf[i] = frame_of(normals[i]);
    // Accumulated tensor (ku, kuv, kv) in each vertex's frame, and its weight. Each face's
    // contribution to its three corners is computed on all threads, then summed in face order.
    std::vector<std::array<double, 3>> acc(nv, {0, 0, 0});
    std::vector<double> wsum(nv, 0);
    struct Corners {
        std::array<std::array<double, 4>, 3> c;  // (w ku, w kuv, w kv, w) per corner
        bool used = false;
    };
    parallel_compute_serial_consume<Corners>(
        mesh.triangles.size(), threads,
        [&](std::size_t f) {
            Corners out;
            const Triangle& t = mesh.triangles[f];
            if (is_degenerate(t)) return out;
            const Vec3 p[3] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
            const Vec3 n[3] = {normals[t[0]], normals[t[1]], normals[t[2]]};
            const Vec3 e[3] = {p[2] - p[1], p[0] - p[2], p[1] - p[0]};
            const Vec3 fn = normalized(cross(e[0], e[1]));
            if (squared_norm(fn) == 0) return out;
            const Vec3 fu = normalized(e[0]), fv = cross(fn, fu);
            // Least squares for S = [a b; b c]: for each edge, S (e·u, e·v) = (dn·u, dn·v).
            Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
            Eigen::Vector3d r = Eigen::Vector3d::Zero();
            for (int k = 0; k < 3; ++k) {
                const Vec3 dn = n[(k + 2) % 3] - n[(k + 1) % 3];  // along e[k] = p[k+2] − p[k+1]
                const double eu = dot(e[k], fu), ev = dot(e[k], fv);
                const double nu = dot(dn, fu), nv_ = dot(dn, fv);
                // rows: (eu, ev, 0)·(a, b, c) = nu ; (0, eu, ev)·(a, b, c) = nv
                M(0, 0) += eu * eu; M(0, 1) += eu * ev;
                M(1, 1) += ev * ev + eu * eu; M(1, 2) += ev * eu;
                M(2, 2) += ev * ev;
                r(0) += eu * nu; r(1) += ev * nu + eu * nv_; r(2) += ev * nv_;
            }
            M(1, 0) = M(0, 1);
            M(2, 1) = M(1, 2);
            const Eigen::Vector3d s = M.ldlt().solve(r);
            if (!s.allFinite()) return out;
            const auto areas = corner_areas(p[0], p[1], p[2]);
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = t[std::size_t(k)];
                // Express the face tensor in the vertex frame rotated into the face plane.
                const Frame r2 = rotate_onto(vf[v], fn);
                const double u1 = dot(r2.u, fu), v1 = dot(r2.u, fv), u2 = dot(r2.v, fu), v2 = dot(r2.v, fv);
                const double ku = s(0) * u1 * u1 + 2 * s(1) * u1 * v1 + s(2) * v1 * v1;
                const double kuv = s(0) * u1 * u2 + s(1) * (u1 * v2 + u2 * v1) + s(2) * v1 * v2;
                const double kv = s(0) * u2 * u2 + 2 * s(1) * u2 * v2 + s(2) * v2 * v2;
                const double w = areas[std::size_t(k)];
                out.c[std::size_t(k)] = {w * ku, w * kuv, w * kv, w};
            }
            out.used = true;
            return out;
        },
        [&](std::size_t f, const Corners& c) {
            if (!c.used) return;
            for (std::size_t k = 0; k < 3; ++k) {
                const std::uint32_t v = mesh.triangles[f][k];
                acc[v][0] += c.c[k][0];
                acc[v][1] += c.c[k][1];
                acc[v][2] += c.c[k][2];
                wsum[v] += c.c[k][3];
            }
        });
    std::vector<double> H(nv, 0.0);
    for (std::size_t i = 0; i < nv; ++i)
        if (wsum[i] > 0) H[i] = 0.5 * (acc[i][0] + acc[i][2]) / wsum[i];
    return H;
}

}  // namespace pnsimp
