// Closest-point queries through Embree's BVH (Intel Embree 3, rtcPointQuery) over the mesh's
// triangles as user primitives. Embree walks its tree and culls by a sphere; every triangle it
// hands over is projected here in double precision by its Voronoi regions (Ericson, Real-Time
// Collision Detection, §5.1.5). Embree's boxes and radius are float: the boxes are rounded
// outward and the radius up by more than the float query point's and Embree's own rounding, so
// the culling never drops a triangle that could be the closest. The answer is therefore the least
// (squared distance, triangle index) over all triangles, exactly as a walk over every triangle
// would give it, whatever the tree's shape (which may depend on the build's threads).
// Measured against CGAL's AABB tree on the same queries (docs/performance.md, "Closest points"):
// the same answers, 1.7-2.3x faster.
#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <thread>

#include "mesh/tile_plan.h"
#include "mesh/triangle_geometry.h"
#include "measure/surface_index_parts.h"
#include "pnsimp/errors.h"
#include "pnsimp/measure.h"

namespace pnsimp {
namespace {

// Inputs of more than two parts' worth are cut into spatial parts (the collapses' tile plan), each
// with its own tree, built one after the other: a build needs several times its tree's memory
// while it runs, so the peak is the finished trees plus one part's build, not a build over the
// whole input (docs/performance.md#memory-on-large-inputs). A query walks the parts nearest
// first and stops at the first whose box lies beyond its sphere. At most kMaxParts, so that
// ordering them costs little beside a walk.
constexpr std::size_t kPartFaces = std::size_t(1) << 20;
constexpr std::size_t kMaxParts = 16;

// One part of the surface: the triangles with area of mesh faces ids[0 .. count) (faces
// 0 .. count when ids is null), over positions and triangles that are the mesh's own arrays or
// the index's copies of them, and its tree.
struct Part {
    const Vec3* pos = nullptr;
    const Triangle* tri = nullptr;
    const std::uint32_t* ids = nullptr;
    std::size_t count = 0;
    RTCScene scene = nullptr;
    unsigned geometry_id = 0;
    RTCBounds box{};
    std::uint32_t face(std::uint32_t prim) const { return ids ? ids[prim] : prim; }
};

float round_down(double x) {
    const float f = float(x);
    return double(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float round_up(double x) {
    const float f = float(x);
    return double(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

void triangle_bounds(const RTCBoundsFunctionArguments* a) {
    const Part& s = *static_cast<const Part*>(a->geometryUserPtr);
    const Triangle& t = s.tri[s.face(a->primID)];
    const Vec3 &p = s.pos[t[0]], &q = s.pos[t[1]], &r = s.pos[t[2]];
    RTCBounds& b = *a->bounds_o;
    b.lower_x = round_down(std::min({p.x, q.x, r.x}));
    b.lower_y = round_down(std::min({p.y, q.y, r.y}));
    b.lower_z = round_down(std::min({p.z, q.z, r.z}));
    b.upper_x = round_up(std::max({p.x, q.x, r.x}));
    b.upper_y = round_up(std::max({p.y, q.y, r.y}));
    b.upper_z = round_up(std::max({p.z, q.z, r.z}));
}

// One query: the best triangle so far, and the float radius that keeps every triangle that could
// still beat it.
struct Query {
    const Part* part = nullptr;  // the one being walked
    Vec3 q;
    double slack = 0;  // the float query point's distance from q, plus a margin for Embree's rounding
    double bound = 0;  // squared: triangles further than this are not wanted
    bool found = false;
    double best = 0;
    std::uint32_t triangle = 0;
    Vec3 point;

    float radius(double squared) const { return round_up((std::sqrt(squared) + slack) * (1 + 1e-6)); }
};

bool visit(RTCPointQueryFunctionArguments* args) {
    Query& Q = *static_cast<Query*>(args->userPtr);
    const Part& P = *Q.part;
    const std::uint32_t id = P.face(args->primID);  // ties go to the first mesh face, whichever part has it
    const Triangle& t = P.tri[id];
    const Vec3 c = closest_on_triangle(Q.q, P.pos[t[0]], P.pos[t[1]], P.pos[t[2]]);
    const double d = squared_norm(c - Q.q);
    if (d > Q.bound || (Q.found && (d > Q.best || (d == Q.best && id > Q.triangle)))) return false;
    Q.found = true, Q.best = Q.bound = d, Q.point = c, Q.triangle = id;
    const float r = Q.radius(d);
    if (r >= args->query->radius) return false;
    args->query->radius = r;
    return true;  // the sphere shrank
}

[[noreturn]] void embree_failed(RTCDevice device, const char* what) {
    const RTCError e = device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN;
    if (e == RTC_ERROR_OUT_OF_MEMORY) throw std::bad_alloc();
    throw Error(ErrorKind::InvalidMesh, std::string("measure: closest-point index: ") + what + " failed (Embree error " +
                                            std::to_string(int(e)) + ")");
}

// Embree calls its progress monitor from whichever of its threads is building; the user's
// callback runs only on the constructor's thread (a Python callback sees Ctrl-C only on the main
// thread), the others just pass a cancel on. An exception the callback throws cannot cross
// Embree's C frames: it is kept and rethrown after the build.
struct BuildMonitor {
    explicit BuildMonitor(const std::function<bool(double)>& p) : progress(&p) {}
    const std::function<bool(double)>* progress;
    double done = 0, share = 1;  // the parts built before this one, and this one's, of the whole
    std::thread::id caller = std::this_thread::get_id();
    std::atomic<bool> cancelled{false};
    std::exception_ptr thrown;

    static bool call(void* ptr, double fraction) {
        auto& M = *static_cast<BuildMonitor*>(ptr);
        if (M.cancelled.load(std::memory_order_relaxed)) return false;
        if (std::this_thread::get_id() != M.caller) return true;
        try {
            if ((*M.progress)(M.done + M.share * std::clamp(fraction, 0.0, 1.0))) return true;
        } catch (...) {
            M.thrown = std::current_exception();
        }
        M.cancelled = true;
        return false;
    }
};

}  // namespace

struct SurfaceIndex::Impl {
    std::vector<Vec3> own_pos;  // the copies, unless borrowed
    std::vector<Triangle> own_tri;
    std::vector<std::uint32_t> ids;  // the parts' faces, part after part; empty: one part of every face
    std::vector<Part> parts;
    std::size_t faces = 0;       // of the mesh given
    const TriangleMesh* followed = nullptr;  // following(): the mesh, and its faces with area when built
    std::vector<std::uint32_t> area_ids;
    RTCDevice device = nullptr;  // one per index: no state shared between indexes

    ~Impl() {
        for (Part& p : parts)
            if (p.scene) rtcReleaseScene(p.scene);
        if (device) rtcReleaseDevice(device);
    }

    // The closest point within squared distance `bound`; the whole surface if nothing lies that close.
    Hit search(const Vec3& q, double bound) const {
        Query Q;
        Q.q = q;
        Q.bound = bound;
        RTCPointQuery p;
        p.x = float(q.x), p.y = float(q.y), p.z = float(q.z), p.time = 0;
        Q.slack = norm(q - Vec3{p.x, p.y, p.z}) + 1e-6 * (std::abs(q.x) + std::abs(q.y) + std::abs(q.z));
        RTCPointQueryContext context;
        rtcInitPointQueryContext(&context);
        const auto walk = [&](const Part& part) {
            Q.part = &part;
            p.radius = std::isfinite(Q.bound) ? Q.radius(Q.bound) : std::numeric_limits<float>::infinity();
            rtcPointQuery(part.scene, &p, &context, visit, &Q);
        };
        const auto walk_all = [&] {
            if (parts.size() == 1) return walk(parts[0]);
            std::array<std::pair<double, std::uint32_t>, kMaxParts> order;
            for (std::uint32_t k = 0; k < parts.size(); ++k) {
                const RTCBounds& b = parts[k].box;
                const double dx = std::max({double(b.lower_x) - p.x, 0.0, double(p.x) - b.upper_x});
                const double dy = std::max({double(b.lower_y) - p.y, 0.0, double(p.y) - b.upper_y});
                const double dz = std::max({double(b.lower_z) - p.z, 0.0, double(p.z) - b.upper_z});
                order[k] = {std::sqrt(dx * dx + dy * dy + dz * dz), k};
            }
            std::sort(order.begin(), order.begin() + std::ptrdiff_t(parts.size()));
            for (std::size_t i = 0; i < parts.size(); ++i) {
                // Every triangle of a part lies in its box, so beyond the sphere Embree would
                // cull it whole; so would it every part after it.
                if (std::isfinite(Q.bound) && order[i].first > Q.radius(Q.bound)) break;
                walk(parts[order[i].second]);
            }
        };
        walk_all();
        if (!Q.found) {
            Q.bound = std::numeric_limits<double>::infinity();
            walk_all();
        }
        return {Q.point, Q.triangle, norm(Q.point - q)};
    }
};

SurfaceIndex::SurfaceIndex(const TriangleMesh& mesh, const std::function<bool(double)>& progress, Tree tree)
    : SurfaceIndex(mesh, progress, tree, false, kPartFaces, false) {}

SurfaceIndex SurfaceIndex::borrowing(const TriangleMesh& mesh, const std::function<bool(double)>& progress, Tree tree) {
    return SurfaceIndex(mesh, progress, tree, true, kPartFaces, false);
}

SurfaceIndex surface_index_in_parts(const TriangleMesh& mesh, std::size_t part_faces, SurfaceIndex::Tree tree) {
    return SurfaceIndex(mesh, {}, tree, false, part_faces, false);
}

namespace {

std::size_t count_with_area(const TriangleMesh& mesh) {
    std::size_t n = 0;
    for (const Triangle& t : mesh.triangles) n += has_area(mesh, t);
    return n;
}

// The faces with area (`with_area` of them), increasing; empty when every face has area.
std::vector<std::uint32_t> faces_with_area(const TriangleMesh& mesh, std::size_t with_area) {
    std::vector<std::uint32_t> ids;
    if (with_area == mesh.triangles.size()) return ids;
    ids.reserve(with_area);
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        if (has_area(mesh, mesh.triangles[f])) ids.push_back(std::uint32_t(f));
    return ids;
}

// Whether the faces with area are exactly `ids` (empty: every face, and there is one), in one
// pass and without listing them.
bool faces_with_area_are(const TriangleMesh& mesh, const std::vector<std::uint32_t>& ids) {
    if (ids.empty()) {
        for (const Triangle& t : mesh.triangles)
            if (!has_area(mesh, t)) return false;
        return !mesh.triangles.empty();
    }
    std::size_t k = 0;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
        if (has_area(mesh, mesh.triangles[f]) && (k == ids.size() || ids[k++] != f)) return false;
    return k == ids.size();
}

void check_float_range(const TriangleMesh& mesh) {
    for (const Vec3& p : mesh.positions)
        if (!(std::abs(p.x) < 1e38 && std::abs(p.y) < 1e38 && std::abs(p.z) < 1e38))
            throw Error(ErrorKind::InvalidMesh, "measure: a coordinate is beyond float range (the index's boxes are float)");
}

// Commits part P's scene (its first build, or a refit) and reads its box back.
void commit(RTCDevice device, Part& P, BuildMonitor& monitor, const std::function<bool(double)>& progress) {
    if (progress) rtcSetSceneProgressMonitorFunction(P.scene, BuildMonitor::call, &monitor);
    rtcCommitScene(P.scene);
    if (monitor.thrown) std::rethrow_exception(monitor.thrown);
    if (monitor.cancelled) throw Error(ErrorKind::Cancelled, "closest-point index build cancelled");
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) embree_failed(device, "building the tree");
    if (progress) rtcSetSceneProgressMonitorFunction(P.scene, nullptr, nullptr);  // the monitor is local
    rtcGetSceneBounds(P.scene, &P.box);
}

}  // namespace

SurfaceIndex::SurfaceIndex(const TriangleMesh& mesh, const std::function<bool(double)>& progress, Tree tree, bool borrow,
                           std::size_t part_faces, bool follows)
    : impl_(std::make_unique<Impl>()) {
    auto& I = *impl_;
    I.faces = mesh.num_faces();
    const std::size_t with_area = count_with_area(mesh);
    if (with_area == 0) throw Error(ErrorKind::InvalidMesh, "measure: the mesh has no triangle with positive area");
    check_float_range(mesh);
    if (!borrow) I.own_pos = mesh.positions, I.own_tri = mesh.triangles;
    const Vec3* pos = borrow ? mesh.positions.data() : I.own_pos.data();
    const Triangle* tri = borrow ? mesh.triangles.data() : I.own_tri.data();
    // The parts' faces: those with area, tile by tile.
    const std::size_t nparts = tile_count(with_area, std::max(part_faces, (with_area + kMaxParts - 1) / kMaxParts));
    std::vector<std::uint32_t> start = {0, std::uint32_t(with_area)};
    if (nparts > 1) {
        TilePlan plan = plan_tiles(mesh, nparts);
        std::size_t kept = 0;
        for (std::size_t t = 0; t < plan.tiles(); ++t) {
            const std::uint32_t b = plan.start[t], e = plan.start[t + 1];
            plan.start[t] = std::uint32_t(kept);
            for (std::uint32_t i = b; i < e; ++i)
                if (has_area(mesh, mesh.triangles[plan.faces[i]])) plan.faces[kept++] = plan.faces[i];
        }
        plan.start.back() = std::uint32_t(kept);
        plan.faces.resize(kept);
        plan.faces.shrink_to_fit();
        I.ids = std::move(plan.faces);
        start = std::move(plan.start);
    } else {
        I.ids = faces_with_area(mesh, with_area);
    }
    if (follows) {
        I.followed = &mesh;
        I.area_ids = nparts > 1 ? faces_with_area(mesh, with_area) : I.ids;
    }
    I.device = rtcNewDevice(nullptr);
    if (!I.device) embree_failed(nullptr, "creating a device");
    // The parts' addresses are their trees' user data: the vector is not resized after this.
    I.parts.resize(start.size() - 1);
    BuildMonitor monitor(progress);
    for (std::size_t k = 0; k < I.parts.size(); ++k) {
        Part& P = I.parts[k];
        P.pos = pos, P.tri = tri, P.count = start[k + 1] - start[k];
        P.ids = I.ids.empty() ? nullptr : I.ids.data() + start[k];
        P.scene = rtcNewScene(I.device);
        if (!P.scene) embree_failed(I.device, "creating a scene");
        // Queries dominate: the better tree pays, unless memory is short. For this user geometry
        // the Morton build keeps about a third of the high-quality build's memory, and needs
        // about half of its peak while building (docs/performance.md#memory-on-large-inputs).
        // A tree that follows moving points is Embree's two-level one, whose per-geometry tree
        // can be refitted (Embree takes a geometry's own build quality only in that mode).
        rtcSetSceneBuildQuality(P.scene, tree == Tree::Fast && !follows ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_LOW);
        // A smaller tree (the default run's peak is in its fit, where this tree is the largest
        // part), at the same query speed on this machine (docs/performance.md, "A compact
        // closest-point tree"). A following tree is also dynamic, which Embree's refit needs to
        // be quicker than a new build (docs/performance.md#a-tree-that-follows-the-fit).
        rtcSetSceneFlags(P.scene, follows ? RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_COMPACT : RTC_SCENE_FLAG_COMPACT);
        RTCGeometry g = rtcNewGeometry(I.device, RTC_GEOMETRY_TYPE_USER);
        if (!g) embree_failed(I.device, "creating the geometry");
        if (follows) rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_REFIT);
        rtcSetGeometryUserPrimitiveCount(g, unsigned(P.count));
        rtcSetGeometryUserData(g, &P);
        rtcSetGeometryBoundsFunction(g, triangle_bounds, nullptr);
        rtcSetGeometryPointQueryFunction(g, visit);
        rtcCommitGeometry(g);
        P.geometry_id = rtcAttachGeometry(P.scene, g);
        rtcReleaseGeometry(g);
        monitor.done = double(start[k]) / double(with_area), monitor.share = double(P.count) / double(with_area);
        commit(I.device, P, monitor, progress);
    }
}

SurfaceIndex SurfaceIndex::following(const TriangleMesh& mesh, const std::function<bool(double)>& progress) {
    return SurfaceIndex(mesh, progress, Tree::Fast, true, kPartFaces, true);
}

void SurfaceIndex::refit(const std::function<bool(double)>& progress) {
    auto& I = *impl_;
    if (!I.followed) throw Error(ErrorKind::InvalidArgument, "measure: refit() is for an index made by SurfaceIndex::following()");
    const TriangleMesh& mesh = *I.followed;
    const bool same_arrays = mesh.num_faces() == I.faces && !I.parts.empty() && I.parts[0].pos == mesh.positions.data() &&
                             I.parts[0].tri == mesh.triangles.data();
    // The tree holds the faces with area: where that set changed, or the arrays moved, it is
    // built again (and the parts' plan with it).
    if (!same_arrays || !faces_with_area_are(mesh, I.area_ids)) {
        *this = following(mesh, progress);
        return;
    }
    check_float_range(mesh);
    BuildMonitor monitor(progress);
    for (std::size_t k = 0; k < I.parts.size(); ++k) {
        Part& P = I.parts[k];
        rtcCommitGeometry(rtcGetGeometry(P.scene, P.geometry_id));
        monitor.done = double(k) / double(I.parts.size()), monitor.share = 1.0 / double(I.parts.size());
        commit(I.device, P, monitor, progress);
    }
}

SurfaceIndex::~SurfaceIndex() = default;
std::size_t SurfaceIndex::num_faces() const { return impl_->faces; }
SurfaceIndex::SurfaceIndex(SurfaceIndex&&) noexcept = default;
SurfaceIndex& SurfaceIndex::operator=(SurfaceIndex&&) noexcept = default;

SurfaceIndex::Hit SurfaceIndex::closest(const Vec3& q) const {
    return impl_->search(q, std::numeric_limits<double>::infinity());
}

SurfaceIndex::Hit SurfaceIndex::closest(const Vec3& q, const Vec3& near) const {
    if (!is_finite(near)) return closest(q);
    // Within a little more than the distance to `near`, a point on (or within rounding of) the
    // surface.
    return impl_->search(q, squared_norm(near - q) * (1 + 1e-9) + 1e-300);
}

}  // namespace pnsimp
