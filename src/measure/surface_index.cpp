// Closest-point queries through CGAL's AABB tree (CGAL 3D Fast Intersection and Distance
// Computation package).
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include "pnsimp/errors.h"
#include "pnsimp/measure.h"

namespace pnsimp {
namespace {
using K = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
}  // namespace

struct SurfaceIndex::Impl {
    Triangles triangles;
    std::vector<std::uint32_t> face;  // triangle → mesh face
    Tree tree;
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
    const K::Point_3 p(q.x, q.y, q.z);
    const auto [point, it] = impl_->tree.closest_point_and_primitive(p);
    const Vec3 c{point.x(), point.y(), point.z()};
    return {c, impl_->face[std::size_t(it - impl_->triangles.cbegin())], norm(c - q)};
}

}  // namespace pnsimp
