// Closest-point queries through CGAL's AABB tree (CGAL 3D Fast Intersection and Distance
// Computation package). The tree is CGAL's (without its k-d tree of hints); the query walks it
// nearest box first (CGAL's traversal_with_priority) with the squared radius kept as a number, and
// projects onto a triangle by its Voronoi regions (Ericson, Real-Time Collision Detection, §5.1.5)
// instead of the kernel's general projection: the same closest point, about twice as fast.
#include <CGAL/AABB_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Simple_cartesian.h>

#include <boost/iterator/counting_iterator.hpp>
#include <boost/property_map/property_map.hpp>
#include <limits>
#include <utility>

#include "mesh/triangle_geometry.h"
#include "pnsimp/errors.h"
#include "pnsimp/measure.h"

namespace pnsimp {
namespace {
using K = CGAL::Simple_cartesian<double>;

// The index's own copy of the surface, compact: positions and the triangles with area. A
// primitive of the tree is only a triangle's slot (4 bytes); the tree reads the triangle and its
// reference point (first corner, as CGAL's triangle primitive) through these maps, shared by all
// primitives. (CGAL's triangle primitive stores an iterator to a stored Triangle_3: 80 bytes
// per triangle against 16 here.)
struct Surface {
    std::vector<Vec3> pos;
    std::vector<Triangle> tri;
};
template <class Value>  // a readable property map from a triangle's slot, by value
struct SlotMap {
    using key_type = std::uint32_t;
    using value_type = Value;
    using reference = Value;
    using category = boost::readable_property_map_tag;
    const Surface* s = nullptr;
};
struct TriangleOf : SlotMap<K::Triangle_3> {
    friend K::Triangle_3 get(const TriangleOf& m, std::uint32_t slot) {
        const Triangle& t = m.s->tri[slot];
        const Vec3 &a = m.s->pos[t[0]], &b = m.s->pos[t[1]], &c = m.s->pos[t[2]];
        return {K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z), K::Point_3(c.x, c.y, c.z)};
    }
};
struct FirstCornerOf : SlotMap<K::Point_3> {
    friend K::Point_3 get(const FirstCornerOf& m, std::uint32_t slot) {
        const Vec3& a = m.s->pos[m.s->tri[slot][0]];
        return {a.x, a.y, a.z};
    }
};
using Primitive = CGAL::AABB_primitive<std::uint32_t, TriangleOf, FirstCornerOf, CGAL::Tag_true, CGAL::Tag_false>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

// Traversal traits for AABB_tree::traversal_with_priority: the closest triangle so far and its
// squared distance; a box is entered only if it can hold a triangle as close. The answer is the
// least (squared distance, triangle index) over all triangles, so it does not depend on the start
// or on the order of the walk (but for a box whose distance rounds above a triangle's inside it):
// the start only bounds the search, slightly widened so that the triangle of a start point on the
// surface is not cut off by rounding.
class Nearest {
public:
    using Priority = double;
    Nearest(const Surface& s, const Vec3& q, double bound) : s_(&s), q_(q), bound_(bound) {}

    static constexpr bool go_further() { return true; }
    void intersection(const K::Point_3&, const Primitive& pr) {
        const Triangle& t = s_->tri[pr.id()];
        const Vec3 c = closest_on_triangle(q_, s_->pos[t[0]], s_->pos[t[1]], s_->pos[t[2]]);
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
    std::uint32_t triangle() const { return triangle_; }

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
    const Surface* s_;
    Vec3 q_, point_;
    double bound_, best_ = 0;
    bool found_ = false;
    std::uint32_t triangle_ = 0;
};

}  // namespace

struct SurfaceIndex::Impl {
    Surface surface;
    std::vector<std::uint32_t> face;  // triangle slot → mesh face
    std::size_t faces = 0;            // of the mesh given
    Tree tree;

    // The closest point within squared distance `bound`; the whole tree if nothing lies that close.
    Hit search(const Vec3& q, double bound) const {
        Nearest walk(surface, q, bound);
        tree.traversal_with_priority(K::Point_3(q.x, q.y, q.z), walk);
        if (!walk.found()) {
            walk = Nearest(surface, q, std::numeric_limits<double>::infinity());
            tree.traversal_with_priority(K::Point_3(q.x, q.y, q.z), walk);
        }
        return {walk.point(), face[walk.triangle()], norm(walk.point() - q)};
    }
};

SurfaceIndex::SurfaceIndex(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
    auto& I = *impl_;
    I.faces = mesh.num_faces();
    I.surface.pos = mesh.positions;
    I.surface.tri.reserve(mesh.triangles.size());
    I.face.reserve(mesh.triangles.size());
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        const Triangle& t = mesh.triangles[f];
        const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
        if (squared_norm(cross(b - a, c - a)) == 0) continue;
        I.surface.tri.push_back(t);
        I.face.push_back(std::uint32_t(f));
    }
    if (I.surface.tri.empty()) throw Error(ErrorKind::InvalidMesh, "measure: the mesh has no triangle with positive area");
    // The maps point into the Impl, which stays where it is when the index is moved.
    const auto slots = std::uint32_t(I.surface.tri.size());
    I.tree.insert(boost::counting_iterator<std::uint32_t>(0), boost::counting_iterator<std::uint32_t>(slots),
                  TriangleOf{{&I.surface}}, FirstCornerOf{{&I.surface}});
    I.tree.build();
    // No k-d tree of hints: the nearest-first walk finds a close triangle by itself, and the
    // k-d tree cost ~150 bytes per triangle, more than the AABB tree and its triangles together.
    I.tree.do_not_accelerate_distance_queries();
}

SurfaceIndex::~SurfaceIndex() = default;
std::size_t SurfaceIndex::num_faces() const { return impl_->faces; }
SurfaceIndex::SurfaceIndex(SurfaceIndex&&) noexcept = default;
SurfaceIndex& SurfaceIndex::operator=(SurfaceIndex&&) noexcept = default;

SurfaceIndex::Hit SurfaceIndex::closest(const Vec3& q) const {
    // Nearest box first over the whole tree: the first leaves it reaches bound the rest.
    return impl_->search(q, std::numeric_limits<double>::infinity());
}

SurfaceIndex::Hit SurfaceIndex::closest(const Vec3& q, const Vec3& near) const {
    if (!is_finite(near)) return closest(q);
    // Within a little more than the distance to `near`, a point on (or within rounding of) the
    // surface.
    return impl_->search(q, squared_norm(near - q) * (1 + 1e-9) + 1e-300);
}

}  // namespace pnsimp
