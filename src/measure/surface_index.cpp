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
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <thread>

#include "mesh/triangle_geometry.h"
#include "pnsimp/errors.h"
#include "pnsimp/measure.h"

namespace pnsimp {
namespace {

// The surface the tree is over: positions and the triangles with area, the mesh's own arrays or
// the index's copies of them.
struct Surface {
    const Vec3* pos = nullptr;
    const Triangle* tri = nullptr;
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
    const Surface& s = *static_cast<const Surface*>(a->geometryUserPtr);
    const Triangle& t = s.tri[a->primID];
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
    const Surface* surface = nullptr;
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
    const std::uint32_t id = args->primID;
    const Triangle& t = Q.surface->tri[id];
    const Vec3 c = closest_on_triangle(Q.q, Q.surface->pos[t[0]], Q.surface->pos[t[1]], Q.surface->pos[t[2]]);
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
    std::thread::id caller = std::this_thread::get_id();
    std::atomic<bool> cancelled{false};
    std::exception_ptr thrown;

    static bool call(void* ptr, double fraction) {
        auto& M = *static_cast<BuildMonitor*>(ptr);
        if (M.cancelled.load(std::memory_order_relaxed)) return false;
        if (std::this_thread::get_id() != M.caller) return true;
        try {
            if ((*M.progress)(std::clamp(fraction, 0.0, 1.0))) return true;
        } catch (...) {
            M.thrown = std::current_exception();
        }
        M.cancelled = true;
        return false;
    }
};

}  // namespace

struct SurfaceIndex::Impl {
    Surface surface;
    std::vector<Vec3> own_pos;          // the copies, unless borrowed
    std::vector<Triangle> own_tri;
    std::vector<std::uint32_t> face;  // triangle slot → mesh face; empty: the same
    std::size_t faces = 0;            // of the mesh given
    RTCDevice device = nullptr;       // one per index: no state shared between indexes
    RTCScene scene = nullptr;

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    // The closest point within squared distance `bound`; the whole surface if nothing lies that close.
    Hit search(const Vec3& q, double bound) const {
        Query Q;
        Q.surface = &surface;
        Q.q = q;
        Q.bound = bound;
        RTCPointQuery p;
        p.x = float(q.x), p.y = float(q.y), p.z = float(q.z), p.time = 0;
        Q.slack = norm(q - Vec3{p.x, p.y, p.z}) + 1e-6 * (std::abs(q.x) + std::abs(q.y) + std::abs(q.z));
        p.radius = std::isfinite(bound) ? Q.radius(bound) : std::numeric_limits<float>::infinity();
        RTCPointQueryContext context;
        rtcInitPointQueryContext(&context);
        rtcPointQuery(scene, &p, &context, visit, &Q);
        if (!Q.found) {
            Q.bound = std::numeric_limits<double>::infinity();
            p.radius = std::numeric_limits<float>::infinity();
            rtcPointQuery(scene, &p, &context, visit, &Q);
        }
        return {Q.point, face.empty() ? Q.triangle : face[Q.triangle], norm(Q.point - q)};
    }
};

SurfaceIndex::SurfaceIndex(const TriangleMesh& mesh, const std::function<bool(double)>& progress, Tree tree)
    : SurfaceIndex(mesh, progress, tree, false) {}

SurfaceIndex SurfaceIndex::borrowing(const TriangleMesh& mesh, const std::function<bool(double)>& progress, Tree tree) {
    return SurfaceIndex(mesh, progress, tree, true);
}

SurfaceIndex::SurfaceIndex(const TriangleMesh& mesh, const std::function<bool(double)>& progress, Tree tree, bool borrow)
    : impl_(std::make_unique<Impl>()) {
    auto& I = *impl_;
    I.faces = mesh.num_faces();
    const auto has_area = [&](const Triangle& t) {
        const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
        return squared_norm(cross(b - a, c - a)) != 0;
    };
    std::size_t with_area = 0;
    for (const Triangle& t : mesh.triangles) with_area += has_area(t);
    if (with_area == 0) throw Error(ErrorKind::InvalidMesh, "measure: the mesh has no triangle with positive area");
    if (borrow) {
        I.surface.pos = mesh.positions.data();
    } else {
        I.own_pos = mesh.positions;
        I.surface.pos = I.own_pos.data();
    }
    if (borrow && with_area == mesh.triangles.size()) {
        I.surface.tri = mesh.triangles.data();
    } else {
        I.own_tri.reserve(with_area);
        I.face.reserve(with_area);
        for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
            if (has_area(mesh.triangles[f])) {
                I.own_tri.push_back(mesh.triangles[f]);
                I.face.push_back(std::uint32_t(f));
            }
        I.surface.tri = I.own_tri.data();
    }
    for (const Vec3& p : mesh.positions)
        if (!(std::abs(p.x) < 1e38 && std::abs(p.y) < 1e38 && std::abs(p.z) < 1e38))
            throw Error(ErrorKind::InvalidMesh, "measure: a coordinate is beyond float range (the index's boxes are float)");
    I.device = rtcNewDevice(nullptr);
    if (!I.device) embree_failed(nullptr, "creating a device");
    I.scene = rtcNewScene(I.device);
    if (!I.scene) embree_failed(I.device, "creating a scene");
    // Queries dominate: the better tree pays, unless memory is short. For this user geometry the
    // Morton build keeps about a third of the high-quality build's memory, and needs about half
    // of its peak while building (docs/performance.md#memory-on-large-inputs).
    rtcSetSceneBuildQuality(I.scene, tree == Tree::Fast ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_LOW);
    // A smaller tree (the default run's peak is in its fit, where this tree is the largest part), at
    // the same query speed on this machine (docs/performance.md, "A compact closest-point tree").
    rtcSetSceneFlags(I.scene, RTC_SCENE_FLAG_COMPACT);
    RTCGeometry g = rtcNewGeometry(I.device, RTC_GEOMETRY_TYPE_USER);
    if (!g) embree_failed(I.device, "creating the geometry");
    rtcSetGeometryUserPrimitiveCount(g, unsigned(with_area));
    // The Impl stays where it is when the index is moved: the pointer stays valid.
    rtcSetGeometryUserData(g, &I.surface);
    rtcSetGeometryBoundsFunction(g, triangle_bounds, nullptr);
    rtcSetGeometryPointQueryFunction(g, visit);
    rtcCommitGeometry(g);
    rtcAttachGeometry(I.scene, g);
    rtcReleaseGeometry(g);
    BuildMonitor monitor(progress);
    if (progress) rtcSetSceneProgressMonitorFunction(I.scene, BuildMonitor::call, &monitor);
    rtcCommitScene(I.scene);
    if (monitor.thrown) std::rethrow_exception(monitor.thrown);
    if (monitor.cancelled) throw Error(ErrorKind::Cancelled, "closest-point index build cancelled");
    if (rtcGetDeviceError(I.device) != RTC_ERROR_NONE) embree_failed(I.device, "building the tree");
    if (progress) rtcSetSceneProgressMonitorFunction(I.scene, nullptr, nullptr);  // the monitor is local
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
