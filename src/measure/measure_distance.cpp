// Metro-style sampled distance (Cignoni, Rocchini, Scopigno, "Metro: measuring error on
// simplified surfaces", CGF 1998; docs/method.md#measuring-the-output).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <utility>

#include "pnsimp/errors.h"
#include "util/parallel_ranges.h"
#include "util/progress_check.h"
#include "pnsimp/measure.h"
#include "measure/measure_within.h"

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

// Metro's samples of one surface, produced in order a chunk at a time, so that a measurement
// holds a chunk of them rather than all (10 per face of a large input: 36 bytes each). One
// SplitMix stream: the area samples take three numbers each, then the edge samples two.
// Area- and length-uniform: stratified targets along the cumulative face areas and side lengths
// (every face side is an edge candidate, an interior edge twice: no bias in the maximum). The
// targets only grow, so the sums are kept running as the stream walks the faces rather than
// stored (32 bytes per face, beside the input's index, for every measurement of the input);
// they are the same sums, added in the same order.
class SampleStream {
public:
    SampleStream(const TriangleMesh& from, std::size_t n_area, std::size_t n_edge, std::uint64_t seed)
        : m_(from), n_area_(n_area), n_edge_(n_edge), area_rng_{seed * 0x2545F4914F6CDD1Dull + 1} {
        for (std::size_t f = 0; f < from.num_faces(); ++f) {
            total_area_ += face_area(f);
            for (std::size_t k = 0; k < 3; ++k) total_length_ += side_length(3 * f + k);
        }
        if (!(total_area_ > 0)) throw Error(ErrorKind::InvalidMesh, "measure: the sampled mesh has no area");
        area_at_ = face_area(0);
        length_at_ = side_length(0);
        // The edge samples continue the stream where the area samples end (a SplitMix state
        // advances by one constant per number).
        edge_rng_.s = area_rng_.s + 3 * std::uint64_t(n_area) * 0x9E3779B97F4A7C15ull;
    }

    // The next area samples, up to `max`, into pts (and their faces into face, if given).
    std::size_t area(Vec3* pts, std::uint32_t* face, std::size_t max) {
        std::size_t k = 0;
        for (; k < max && i_area_ < n_area_; ++k, ++i_area_) {
            const double target = (double(i_area_) + area_rng_.uniform()) / double(n_area_) * total_area_;
            while (f_ + 1 < m_.num_faces() && area_at_ < target) area_at_ += face_area(++f_);
            double r1 = area_rng_.uniform(), r2 = area_rng_.uniform();
            if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
            const Triangle& t = m_.triangles[f_];
            const Vec3 &a = m_.positions[t[0]], &b = m_.positions[t[1]], &c = m_.positions[t[2]];
            pts[k] = a + r1 * (b - a) + r2 * (c - a);
            if (face) face[k] = std::uint32_t(f_);
        }
        return k;
    }
    // The next edge samples, up to `max`.
    std::size_t edge(Vec3* pts, std::size_t max) {
        std::size_t k = 0;
        for (; k < max && i_edge_ < n_edge_; ++k, ++i_edge_) {
            const double target = (double(i_edge_) + edge_rng_.uniform()) / double(n_edge_) * total_length_;
            while (e_ + 1 < 3 * m_.num_faces() && length_at_ < target) length_at_ += side_length(++e_);
            const Triangle& t = m_.triangles[e_ / 3];
            const Vec3& u = m_.positions[t[e_ % 3]];
            const Vec3& v = m_.positions[t[(e_ + 1) % 3]];
            pts[k] = u + edge_rng_.uniform() * (v - u);
        }
        return k;
    }

private:
    double face_area(std::size_t f) const {
        const Triangle& t = m_.triangles[f];
        const Vec3 &a = m_.positions[t[0]], &b = m_.positions[t[1]], &c = m_.positions[t[2]];
        return 0.5 * norm(cross(b - a, c - a));
    }
    // Side e % 3 of face e / 3: from its corner e % 3 to the next.
    double side_length(std::size_t e) const {
        const Triangle& t = m_.triangles[e / 3];
        return norm(m_.positions[t[(e + 1) % 3]] - m_.positions[t[e % 3]]);
    }

    const TriangleMesh& m_;
    std::size_t n_area_, n_edge_;
    SplitMix area_rng_, edge_rng_{0};
    double total_area_ = 0, total_length_ = 0;
    double area_at_ = 0, length_at_ = 0;  // the sums through face f_ and side e_
    std::size_t i_area_ = 0, i_edge_ = 0, f_ = 0, e_ = 0;
};

// Samples per chunk of a streamed measurement: a multiple of closest_in_order's block, so the
// blocks (and the result) are those of one pass over all samples; small enough that progress is
// reported (and a cancel seen) a few times a second.
constexpr std::size_t kChunk = std::size_t(1) << 16;

}  // namespace

SurfaceSamples sample_surface(const TriangleMesh& from, std::size_t n_area, std::size_t n_edge, std::uint64_t seed) {
    SampleStream stream(from, n_area, n_edge, seed);
    SurfaceSamples s;
    s.area.resize(n_area);
    s.area_face.resize(n_area);
    s.edge.resize(n_edge);
    stream.area(s.area.data(), s.area_face.data(), n_area);
    stream.edge(s.edge.data(), n_edge);
    return s;
}

namespace {

// Per vertex: 1 if a face uses it.
std::vector<char> used_vertices(const TriangleMesh& m) {
    std::vector<char> used(m.num_vertices(), 0);
    for (const Triangle& t : m.triangles)
        for (auto v : t) used[v] = 1;
    return used;
}

// vertex_distances of the `used` vertices, with between() after each slab of vertices (a cancel
// point).
template <class Between>
std::vector<double> vertex_distances_in_slabs(const TriangleMesh& from, const std::vector<char>& used, const SurfaceIndex& to,
                                              int threads, Between&& between) {
    std::vector<double> vd(from.num_vertices(), 0.0);
    parallel_ranges_in_slabs(from.num_vertices(), threads, 4096, kChunk, between, [&](std::size_t b, std::size_t en) {
        for (std::size_t i = b; i < en; ++i)
            if (used[i]) vd[i] = to.closest(from.positions[i]).distance;
    });
    return vd;
}

}  // namespace

std::vector<double> vertex_distances(const TriangleMesh& from, const SurfaceIndex& to, int threads) {
    return vertex_distances_in_slabs(from, used_vertices(from), to, threads, [] {});
}

namespace {

// one_sided_distance, stopped (returning nothing) as soon as a chunk of samples, or the vertices,
// hold a distance above `stop_above`: the full measurement's max would be above it too. `seen`:
// the largest distance measured, wherever it stopped.
std::optional<OneSidedDistance> one_sided_below(const TriangleMesh& from, const SurfaceIndex& to, const MeasureOptions& o,
                                                double stop_above, std::vector<double>* vertex_distances_out, double& seen) {
    const std::size_t n_area = o.samples ? o.samples : default_sample_count(from.num_faces(), to.num_faces());
    const auto n_edge = std::size_t(double(n_area) * o.edge_sample_fraction);
    SampleStream stream(from, n_area, n_edge, o.seed);
    OneSidedDistance r;
    // Summed in sample order, chunk after chunk: the sums of one pass over all samples.
    double sum = 0, sum2 = 0;
    {
        BigVector<Vec3> pts(std::min(kChunk, std::max(n_area, n_edge)));
        BigVector<double> d(pts.size());
        std::size_t done = 0;
        const double all = double(n_area + n_edge);
        for (std::size_t n; (n = stream.area(pts.data(), nullptr, kChunk)) > 0;) {
            closest_in_order(to, pts.data(), n, o.threads, [&](std::size_t i, const SurfaceIndex::Hit& h) { d[i] = h.distance; });
            for (std::size_t i = 0; i < n; ++i) {
                sum += d[i];
                sum2 += d[i] * d[i];
                r.max = std::max(r.max, d[i]);
            }
            if ((seen = r.max) > stop_above) return std::nullopt;
            report_progress(o.progress, double(done += n) / all, "measurement");
        }
        for (std::size_t n; (n = stream.edge(pts.data(), kChunk)) > 0;) {
            closest_in_order(to, pts.data(), n, o.threads, [&](std::size_t i, const SurfaceIndex::Hit& h) { d[i] = h.distance; });
            for (std::size_t i = 0; i < n; ++i) r.max = std::max(r.max, d[i]);
            if ((seen = r.max) > stop_above) return std::nullopt;
            report_progress(o.progress, double(done += n) / all, "measurement");
        }
    }
    // Progress stays at the samples' end while the vertices are measured.
    const std::vector<char> used = used_vertices(from);
    std::vector<double> vd =
        vertex_distances_in_slabs(from, used, to, o.threads, [&] { report_progress(o.progress, 1.0, "measurement"); });
    r.area_samples = n_area;
    r.edge_samples = n_edge;
    r.vertex_samples = std::size_t(std::count(used.begin(), used.end(), 1));
    for (double x : vd) r.max = std::max(r.max, x);
    if ((seen = r.max) > stop_above) return std::nullopt;
    r.mean = sum / double(n_area);
    r.rms = std::sqrt(sum2 / double(n_area));
    if (vertex_distances_out) *vertex_distances_out = std::move(vd);
    return r;
}

}  // namespace

OneSidedDistance one_sided_distance(const TriangleMesh& from, const SurfaceIndex& to, const MeasureOptions& o,
                                    std::vector<double>* vertex_distances_out) {
    double seen = 0;
    return *one_sided_below(from, to, o, std::numeric_limits<double>::infinity(), vertex_distances_out, seen);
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
    // docs/method.md#measuring-the-output: max of the maxima; average of the two means; root of the average mean square.
    r.max = std::max(r.a_to_b.max, r.b_to_a.max);
    r.mean = 0.5 * (r.a_to_b.mean + r.b_to_a.mean);
    r.rms = std::sqrt(0.5 * (r.a_to_b.rms * r.a_to_b.rms + r.b_to_a.rms * r.b_to_a.rms));
    r.diagonal = bounding_box(a.positions).diagonal();
}

}  // namespace

DistanceReport measure_distance_in_region(const TriangleMesh& a, const TriangleMesh& b, const std::vector<char>& region,
                                          const MeasureOptions& o) {
    if (region.size() != a.num_vertices()) throw Error(ErrorKind::InvalidArgument, "measure: region needs one flag per vertex of A");
    const SurfaceIndex ia = SurfaceIndex::borrowing(a, progress_held_at(o.progress, 0.0)),
                       ib = SurfaceIndex::borrowing(b, progress_held_at(o.progress, 0.0));
    const std::size_t n = o.samples ? o.samples : default_sample_count(a.num_faces(), b.num_faces());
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
    const SurfaceIndex ia = SurfaceIndex::borrowing(a, progress_held_at(o.progress, 0.0));  // a tree takes seconds on millions of faces
    return measure_distance(a, ia, b, o);
}

namespace {

// The options of the two directions: the same sample count, independent samples on B, and
// progress over both, the first direction measured in the first half.
std::pair<MeasureOptions, MeasureOptions> direction_options(const TriangleMesh& a, const TriangleMesh& b, const MeasureOptions& o,
                                                            bool b_first) {
    MeasureOptions oa = o;
    if (!oa.samples) oa.samples = default_sample_count(a.num_faces(), b.num_faces());
    MeasureOptions ob = oa;
    ob.seed = oa.seed + 0x9E37;
    if (o.progress) {
        const auto first = [&o](double f) { return o.progress(0.5 * f); };
        const auto second = [&o](double f) { return o.progress(0.5 + 0.5 * f); };
        oa.progress = b_first ? std::function<bool(double)>(second) : std::function<bool(double)>(first);
        ob.progress = b_first ? std::function<bool(double)>(first) : std::function<bool(double)>(second);
    }
    return {oa, ob};
}

}  // namespace

DistanceReport measure_distance(const TriangleMesh& a, const SurfaceIndex& ia, const TriangleMesh& b, const MeasureOptions& o) {
    const SurfaceIndex ib = SurfaceIndex::borrowing(b, progress_held_at(o.progress, 0.0));
    const auto [oa, ob] = direction_options(a, b, o, false);
    DistanceReport r;
    r.a_to_b = one_sided_distance(a, ib, oa);
    r.b_to_a = one_sided_distance(b, ia, ob);
    combine(r, a);
    return r;
}

std::optional<DistanceReport> measure_distance_within(const TriangleMesh& a, const SurfaceIndex& ia, const TriangleMesh& b,
                                                      const MeasureOptions& o, double bound, double* max_seen) {
    const SurfaceIndex ib = SurfaceIndex::borrowing(b, progress_held_at(o.progress, 0.0));
    // B's samples against A's index first: when B is a coarse output and A the dense input, that
    // direction is the cheap one (A's tree culls well), and it is as likely to break the bound.
    const auto [oa, ob] = direction_options(a, b, o, true);
    DistanceReport r;
    double seen_ba = 0, seen_ab = 0;
    auto ba = one_sided_below(b, ia, ob, bound, nullptr, seen_ba);
    if (max_seen) *max_seen = seen_ba;
    if (!ba) return std::nullopt;
    auto ab = one_sided_below(a, ib, oa, bound, nullptr, seen_ab);
    if (max_seen) *max_seen = std::max(seen_ba, seen_ab);
    if (!ab) return std::nullopt;
    r.a_to_b = *ab;
    r.b_to_a = *ba;
    combine(r, a);
    return r;
}

}  // namespace pnsimp
