// Metro-style sampled distance (Cignoni, Rocchini, Scopigno, "Metro: measuring error on
// simplified surfaces", CGF 1998; SPEC §6).
#include <algorithm>
#include <cmath>

#include "pnsimp/errors.h"
#include "util/huge_page_allocator.h"
#include "util/parallel_ranges.h"
#include "pnsimp/measure.h"

namespace pnsimp {
namespace {

// SplitMix64: a small, fully specified generator, so samples are the same on every platform.
struct SplitMix {
    std::uint64_t s;
    std::uint64_t next() {
        std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

// Closest points of pts[0..n) on `to`, handed to use(i, hit). Samples come in surface order (face
// by face), so each query is searched near the previous one's closest point, in blocks of fixed
// size that start afresh (so the result does not depend on the thread count).
template <class Use>
void closest_in_order(const SurfaceIndex& to, const Vec3* pts, std::size_t n, int threads, Use&& use) {
    constexpr std::size_t kBlock = 1024;
    const std::size_t blocks = (n + kBlock - 1) / kBlock;
    parallel_ranges(blocks, threads, 4, [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) {
            const std::size_t lo = k * kBlock, hi = std::min(n, lo + kBlock);
            SurfaceIndex::Hit h = to.closest(pts[lo]);
            use(lo, h);
            for (std::size_t i = lo + 1; i < hi; ++i) {
                h = to.closest(pts[i], h.point);
                use(i, h);
            }
        }
    });
}

}  // namespace

SurfaceSamples sample_surface(const TriangleMesh& from, std::size_t n_area, std::size_t n_edge, std::uint64_t seed) {
    // Cumulative face areas and side lengths, for area- and length-uniform sampling. Every
    // face side is an edge candidate (an interior edge twice: no bias in the maximum).
    std::vector<double> area_cdf, edge_cdf;
    area_cdf.reserve(from.num_faces());
    edge_cdf.reserve(3 * from.num_faces());
    double total_area = 0, total_length = 0;
    for (const Triangle& t : from.triangles) {
        const Vec3 &a = from.positions[t[0]], &b = from.positions[t[1]], &c = from.positions[t[2]];
        total_area += 0.5 * norm(cross(b - a, c - a));
        area_cdf.push_back(total_area);
        for (int k = 0; k < 3; ++k) {
            total_length += norm(from.positions[t[std::size_t((k + 1) % 3)]] - from.positions[t[std::size_t(k)]]);
            edge_cdf.push_back(total_length);
        }
    }
    if (!(total_area > 0)) throw Error(ErrorKind::InvalidMesh, "measure: the sampled mesh has no area");
    SurfaceSamples s;
    s.area.resize(n_area);
    s.area_face.resize(n_area);
    s.edge.resize(n_edge);
    SplitMix rng{seed * 0x2545F4914F6CDD1Dull + 1};
    std::size_t f = 0;
    for (std::size_t i = 0; i < n_area; ++i) {
        const double target = (double(i) + rng.uniform()) / double(n_area) * total_area;
        while (f + 1 < area_cdf.size() && area_cdf[f] < target) ++f;
        double r1 = rng.uniform(), r2 = rng.uniform();
        if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
        const Triangle& t = from.triangles[f];
        const Vec3 &a = from.positions[t[0]], &b = from.positions[t[1]], &c = from.positions[t[2]];
        s.area[i] = a + r1 * (b - a) + r2 * (c - a);
        s.area_face[i] = std::uint32_t(f);
    }
    std::size_t e = 0;
    for (std::size_t i = 0; i < n_edge; ++i) {
        const double target = (double(i) + rng.uniform()) / double(n_edge) * total_length;
        while (e + 1 < edge_cdf.size() && edge_cdf[e] < target) ++e;
        const Triangle& t = from.triangles[e / 3];
        const Vec3& u = from.positions[t[e % 3]];
        const Vec3& v = from.positions[t[(e + 1) % 3]];
        s.edge[i] = u + rng.uniform() * (v - u);
    }
    return s;
}

OneSidedDistance one_sided_distance(const TriangleMesh& from, const SurfaceIndex& to, const MeasureOptions& o,
                                    std::vector<double>* vertex_distances) {
    const std::size_t n_area = o.samples ? o.samples : std::max<std::size_t>(1000000, 10 * from.num_faces());
    const auto n_edge = std::size_t(double(n_area) * o.edge_sample_fraction);
    SurfaceSamples samples = sample_surface(from, n_area, n_edge, o.seed);
    BigVector<double> d(n_area), de(n_edge);
    closest_in_order(to, samples.area.data(), n_area, o.threads, [&](std::size_t i, const SurfaceIndex::Hit& h) { d[i] = h.distance; });
    closest_in_order(to, samples.edge.data(), n_edge, o.threads, [&](std::size_t i, const SurfaceIndex::Hit& h) { de[i] = h.distance; });
    std::vector<char> used(from.num_vertices(), 0);
    for (const Triangle& t : from.triangles)
        for (auto v : t) used[v] = 1;
    std::vector<double> vd(from.num_vertices(), 0.0);
    parallel_ranges(from.num_vertices(), o.threads, 4096, [&](std::size_t b, std::size_t en) {
        for (std::size_t i = b; i < en; ++i)
            if (used[i]) vd[i] = to.closest(from.positions[i]).distance;
    });
    OneSidedDistance r;
    r.area_samples = n_area;
    r.edge_samples = n_edge;
    r.vertex_samples = std::size_t(std::count(used.begin(), used.end(), 1));
    double sum = 0, sum2 = 0;
    for (std::size_t i = 0; i < n_area; ++i) {
        sum += d[i];
        sum2 += d[i] * d[i];
        r.max = std::max(r.max, d[i]);
    }
    for (double x : de) r.max = std::max(r.max, x);
    for (double x : vd) r.max = std::max(r.max, x);
    r.mean = sum / double(n_area);
    r.rms = std::sqrt(sum2 / double(n_area));
    if (vertex_distances) *vertex_distances = std::move(vd);
    return r;
}

namespace {

std::uint32_t nearest_corner(const TriangleMesh& m, std::uint32_t face, const Vec3& p) {
    const Triangle& t = m.triangles[face];
    std::uint32_t best = t[0];
    for (auto v : t)
        if (squared_norm(m.positions[v] - p) < squared_norm(m.positions[best] - p)) best = v;
    return best;
}

struct Accumulator {
    double max = 0, sum = 0, sum2 = 0;
    std::size_t n = 0;
    void add_area(double d) { max = std::max(max, d); sum += d; sum2 += d * d; ++n; }
    OneSidedDistance result() const {
        OneSidedDistance r;
        r.max = max;
        r.area_samples = n;
        if (n) r.mean = sum / double(n), r.rms = std::sqrt(sum2 / double(n));
        return r;
    }
};

void combine(DistanceReport& r, const TriangleMesh& a) {
    // SPEC §6: max of the maxima; average of the two means; root of the average mean square.
    r.max = std::max(r.a_to_b.max, r.b_to_a.max);
    r.mean = 0.5 * (r.a_to_b.mean + r.b_to_a.mean);
    r.rms = std::sqrt(0.5 * (r.a_to_b.rms * r.a_to_b.rms + r.b_to_a.rms * r.b_to_a.rms));
    r.diagonal = bounding_box(a.positions).diagonal();
}

}  // namespace

DistanceReport measure_distance_in_region(const TriangleMesh& a, const TriangleMesh& b, const std::vector<char>& region,
                                          const MeasureOptions& o) {
    if (region.size() != a.num_vertices()) throw Error(ErrorKind::InvalidArgument, "measure: region needs one flag per vertex of A");
    const SurfaceIndex ia(a), ib(b);
    const std::size_t n = o.samples ? o.samples : std::max<std::size_t>(1000000, 10 * std::max(a.num_faces(), b.num_faces()));
    DistanceReport r;
    {  // A → B: the nearest corner of the sample's own face decides.
        const SurfaceSamples s = sample_surface(a, n, 0, o.seed);
        std::vector<double> d(n);
        closest_in_order(ib, s.area.data(), n, o.threads, [&](std::size_t i, const SurfaceIndex::Hit& h) { d[i] = h.distance; });
        Accumulator acc;
        for (std::size_t i = 0; i < n; ++i)
            if (region[nearest_corner(a, s.area_face[i], s.area[i])]) acc.add_area(d[i]);
        r.a_to_b = acc.result();
    }
    {  // B → A: the nearest corner of the closest face of A decides.
        const SurfaceSamples s = sample_surface(b, n, 0, o.seed + 0x9E37);
        std::vector<double> d(n);
        std::vector<char> in(n);
        closest_in_order(ia, s.area.data(), n, o.threads, [&](std::size_t i, const SurfaceIndex::Hit& h) {
            d[i] = h.distance;
            in[i] = region[nearest_corner(a, h.face, h.point)];
        });
        Accumulator acc;
        for (std::size_t i = 0; i < n; ++i)
            if (in[i]) acc.add_area(d[i]);
        r.b_to_a = acc.result();
    }
    combine(r, a);
    return r;
}

DistanceReport measure_distance(const TriangleMesh& a, const TriangleMesh& b, const MeasureOptions& o) {
    return measure_distance(a, SurfaceIndex(a), b, o);
}

DistanceReport measure_distance(const TriangleMesh& a, const SurfaceIndex& ia, const TriangleMesh& b, const MeasureOptions& o) {
    const SurfaceIndex ib(b);
    MeasureOptions oo = o;
    if (!oo.samples) oo.samples = std::max<std::size_t>(1000000, 10 * std::max(a.num_faces(), b.num_faces()));
    DistanceReport r;
    r.a_to_b = one_sided_distance(a, ib, oo);
    MeasureOptions ob = oo;
    ob.seed = oo.seed + 0x9E37;  // independent samples on B
    r.b_to_a = one_sided_distance(b, ia, ob);
    combine(r, a);
    return r;
}

}  // namespace pnsimp
