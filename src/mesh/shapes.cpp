// Generated shapes for tests, benchmarks and the demo.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include "pnsimp/errors.h"
#include "pnsimp/mesh.h"

namespace pnsimp::shapes {

TriangleMesh icosphere(int level, double radius) {
    if (level < 0 || level > 10) throw Error(ErrorKind::InvalidArgument, "icosphere level must be 0..10");
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    TriangleMesh m;
    m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                   {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (Vec3& p : m.positions) p = normalized(p);
    m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                   {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                   {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (int l = 0; l < level; ++l) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
        auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            m.positions.push_back(normalized(m.positions[a] + m.positions[b]));
            const auto id = std::uint32_t(m.positions.size() - 1);
            mid.emplace(key, id);
            return id;
        };
        std::vector<Triangle> next;
        next.reserve(m.triangles.size() * 4);
        for (const Triangle& f : m.triangles) {
            const auto a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
            next.push_back({f[0], a, c});
            next.push_back({f[1], b, a});
            next.push_back({f[2], c, b});
            next.push_back({a, b, c});
        }
        m.triangles = std::move(next);
    }
    m.normals = m.positions;
    for (Vec3& p : m.positions) p *= radius;
    return m;
}

TriangleMesh cube_grid(int n, double size) {
    if (n < 1) throw Error(ErrorKind::InvalidArgument, "cube grid needs n ≥ 1");
    TriangleMesh m;
    std::map<std::tuple<int, int, int>, std::uint32_t> index;
    auto vertex = [&](int i, int j, int k) {
        auto [it, inserted] = index.emplace(std::make_tuple(i, j, k), std::uint32_t(m.positions.size()));
        if (inserted) m.positions.push_back({size * (double(i) / n - 0.5), size * (double(j) / n - 0.5), size * (double(k) / n - 0.5)});
        return it->second;
    };
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side)
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b) {
                    auto lattice = [&](int da, int db) {
                        int c[3];
                        c[axis] = side * n;
                        c[(axis + 1) % 3] = a + da;
                        c[(axis + 2) % 3] = b + db;
                        return vertex(c[0], c[1], c[2]);
                    };
                    std::uint32_t q[4] = {lattice(0, 0), lattice(1, 0), lattice(1, 1), lattice(0, 1)};
                    // (axis+1, axis+2) is right-handed with axis: counter-clockwise seen from +axis.
                    if (side == 0) std::swap(q[1], q[3]);
                    m.triangles.push_back({q[0], q[1], q[2]});
                    m.triangles.push_back({q[0], q[2], q[3]});
                }
    m.normals = angle_weighted_normals(m);
    return m;
}

TriangleMesh plane_grid(int n, double size) {
    if (n < 1) throw Error(ErrorKind::InvalidArgument, "plane grid needs n ≥ 1");
    TriangleMesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) m.positions.push_back({size * i / n, size * j / n, 0});
    auto id = [&](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    m.normals.assign(m.positions.size(), {0, 0, 1});
    return m;
}

TriangleMesh torus(int nu, int nv, double R, double r) {
    if (nu < 3 || nv < 3) throw Error(ErrorKind::InvalidArgument, "torus needs at least 3×3 segments");
    TriangleMesh m;
    const double two_pi = 2 * std::numbers::pi;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const double u = two_pi * i / nu, v = two_pi * j / nv;
            const Vec3 n{std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)};
            m.positions.push_back(Vec3{R * std::cos(u), R * std::sin(u), 0} + r * n);
            m.normals.push_back(n);
        }
    auto id = [&](int i, int j) { return std::uint32_t((i % nu) * nv + (j % nv)); };
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return m;
}

TriangleMesh dome_cylinder(int segments) {
    if (segments < 8) throw Error(ErrorKind::InvalidArgument, "dome cylinder needs at least 8 segments");
    const int s = segments, disk_rings = std::max(1, s / 8), side_rings = std::max(2, s / 3), dome_rings = std::max(2, s / 4);
    struct Ring { double r, z; };
    std::vector<Ring> rings;
    for (int k = 1; k <= disk_rings; ++k) rings.push_back({double(k) / disk_rings, 0.0});
    for (int k = 1; k <= side_rings; ++k) rings.push_back({1.0, 2.0 * k / side_rings});
    for (int k = 1; k < dome_rings; ++k) {
        const double a = 0.5 * std::numbers::pi * k / dome_rings;
        rings.push_back({std::cos(a), 2.0 + std::sin(a)});
    }
    TriangleMesh m;
    m.positions.push_back({0, 0, 0});
    for (const Ring& ring : rings)
        for (int i = 0; i < s; ++i) {
            const double a = 2 * std::numbers::pi * i / s;
            m.positions.push_back({ring.r * std::cos(a), ring.r * std::sin(a), ring.z});
        }
    m.positions.push_back({0, 0, 3});
    const auto top = std::uint32_t(m.positions.size() - 1);
    auto id = [&](std::size_t ring, int i) { return std::uint32_t(1 + ring * s + std::size_t(i % s)); };
    for (int i = 0; i < s; ++i) m.triangles.push_back({0, id(0, i + 1), id(0, i)});
    for (std::size_t k = 0; k + 1 < rings.size(); ++k)
        for (int i = 0; i < s; ++i) {
            m.triangles.push_back({id(k, i), id(k, i + 1), id(k + 1, i + 1)});
            m.triangles.push_back({id(k, i), id(k + 1, i + 1), id(k + 1, i)});
        }
    const std::size_t last = rings.size() - 1;
    for (int i = 0; i < s; ++i) m.triangles.push_back({id(last, i), id(last, i + 1), top});
    m.normals = angle_weighted_normals(m);
    return m;
}

}  // namespace pnsimp::shapes
