// Closest-point queries through CGAL's AABB tree (CGAL 3D Fast Intersection and Distance
// Computation package). The tree and its k-d tree of hints are CGAL's; the query walks the tree
// nearest box first (CGAL's traversal_with_priority) with the squared radius kept as a number, and
// projects onto a triangle by its Voronoi regions (Ericson, Real-Time Collision Detection, §5.1.5)
// instead of the kernel's general projection: the same closest point, about twice as fast.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <limits>
#include <utility>

#include "pnsimp/errors.h"
#include "pnsimp/measure.h"

namespace pnsimp {
namespace {
using K = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Vec3 vec(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }

// The point of triangle abc closest to p, by the Voronoi region of p: a corner, a side or the
// interior. The triangle has positive area (the index leaves the others out).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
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

// Traversal traits for AABB_tree::traversal_with_priority: the closest triangle so far and its
// squared distance; a box is entered only if it can hold a triangle as close. The answer is the
// least (squared distance, triangle index) over all triangles, so it does not depend on the start
// or on the order of the walk (but for a box whose distance rounds above a triangle's inside it):
// the start only bounds the search, slightly widened so that the triangle of a start point on the
// surface is not cut off by rounding.
class Nearest {
public:
    using Priority = double;
    Nearest(const Vec3& q, double bound) : q_(q), bound_(bound) {}

    static constexpr bool go_further() { return true; }
    void intersection(const K::Point_3&, const Primitive& pr) {
        const K::Triangle_3& t = *pr.id();
        const Vec3 c = closest_on_triangle(q_, vec(t[0]), vec(t[1]), vec(t[2]));
        const double d = squared_norm(c - q_);
        if (d > bound_ || (found_ && (d > best_ || (d == best_ && pr.id() > triangle_)))) return;
        found_ = true, best_ = bound_ = d, point_ = c, triangle_ = pr.id();
    }
    template <class Node>
    bool do_intersect(const K::Point_3&, const Node& n) const {
        return box_distance(n.bbox()) <= bound_;
    }
    template <class Node>
    std::pair<bool, Priority> do_intersect_with_priority(const K::Point_3&, const Node& n) const {
        const double d = box_distance(n.bbox());
        return {d <= bound_, -d};  // the nearer box first
    }

    bool found() const { return found_; }
    const Vec3& point() const { return point_; }
    Triangles::const_iterator triangle() const { return triangle_; }

private:
    double box_distance(const CGAL::Bbox_3& b) const {
        double d = 0;
        for (int k = 0; k < 3; ++k) {
            const double lo = b.min(k), hi = b.max(k), x = q_[k];
            if (x < lo) d += (lo - x) * (lo - x);
            else if (x > hi) d += (x - hi) * (x - hi);
        }
        return d;
    }
    Vec3 q_, point_;
    double bound_, best_ = 0;
    bool found_ = false;
    Triangles::const_iterator triangle_{};
};

}  // namespace

struct SurfaceIndex::Impl {
    Triangles triangles;
    std::vector<std::uint32_t> face;              // triangle → mesh face
    Tree tree;

    // The closest point, searched within a little more than the distance to `start`, a point on
    // (or within rounding of) the surface; the whole tree if nothing lies that close.
    Hit search(const Vec3& q, const Vec3& start) const {
        const double r2 = squared_norm(start - q);
        Nearest walk(q, r2 * (1 + 1e-9) + 1e-300);
        tree.traversal_with_priority(K::Point_3(q.x, q.y, q.z), walk);
        if (!walk.found()) {
            walk = Nearest(q, std::numeric_limits<double>::infinity());
            tree.traversal_with_priority(K::Point_3(q.x, q.y, q.z), walk);
        }
        return {walk.point(), face[std::size_t(walk.triangle() - triangles.cbegin())], norm(walk.point() - q)};
    }
};

SurfaceIndex::SurfaceIndex(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
    auto& I = *impl_;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        const Triangle& t = mesh.triangles[f];
        const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
        if (squared_norm(cross(b - a, c - a)) == 0) continue;
        I.triangles.emplace_back(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z), K::Point_3(c.x, c.y, c.z));
        I.face.push_back(std::uint32_t(f));
    }
    if (I.triangles.empty()) throw Error(ErrorKind::InvalidMesh, "measure: the mesh has no triangle with positive area");
    I.tree.insert(I.triangles.cbegin(), I.triangles.cend());
    I.tree.build();
    I.tree.accelerate_distance_queries();
}

SurfaceIndex::~SurfaceIndex() = default;
SurfaceIndex::SurfaceIndex(SurfaceIndex&&) noexcept = default;
SurfaceIndex& SurfaceIndex::operator=(SurfaceIndex&&) noexcept = default;

SurfaceIndex::Hit SurfaceIndex::closest(const Vec3& q) const {
    // Start from the nearest triangle corner of CGAL's k-d tree.
    return impl_->search(q, vec(impl_->tree.best_hint(K::Point_3(q.x, q.y, q.z)).first));
}

SurfaceIndex::Hit SurfaceIndex::closest(const Vec3& q, const Vec3& near) const {
    if (!is_finite(near)) return closest(q);
    return impl_->search(q, near);
}

}  // namespace pnsimp
