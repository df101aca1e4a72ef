// Attribute deviation between two surfaces (docs/method.md#attributes): the texture coordinate
// or colour of each area sample against the one at its closest point on the other surface.
#include <algorithm>
#include <cmath>

#include "mesh/triangle_geometry.h"
#include "pnsimp/errors.h"
#include "pnsimp/measure.h"
#include "util/parallel_ranges.h"

namespace pnsimp {
namespace {

// Barycentric weights of point x on triangle f (clamped inside it).
std::array<double, 3> weights(const TriangleMesh& m, std::uint32_t f, const Vec3& x) {
    const Triangle& t = m.triangles[f];
    return clamped_barycentric(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], x);
}

template <class T>
std::array<double, 4> at(const std::vector<T>& values, const TriangleMesh& m, std::uint32_t f, const Vec3& x) {
    const auto w = weights(m, f, x);
    std::array<double, 4> r{};
    for (int k = 0; k < 3; ++k)
        for (std::size_t j = 0; j < values[0].size(); ++j) r[j] += w[std::size_t(k)] * double(values[m.triangles[f][std::size_t(k)]][j]);
    return r;
}

struct Direction {
    std::vector<double> uv, color;  // one deviation per sample
};

Direction one_way(const TriangleMesh& from, const TriangleMesh& to, const SurfaceIndex& index, std::size_t samples,
                  std::uint64_t seed, int threads, bool uv, bool color) {
    const SurfaceSamples s = sample_surface(from, samples, 0, seed);
    Direction d;
    if (uv) d.uv.resize(s.area.size());
    if (color) d.color.resize(s.area.size());
    parallel_ranges(s.area.size(), threads, 256, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i) {
            const SurfaceIndex::Hit h = index.closest(s.area[i]);
            auto dev = [&](const auto& va, const auto& vb, std::size_t n) {
                const auto a = at(va, from, s.area_face[i], s.area[i]), b = at(vb, to, h.face, h.point);
                double q = 0;
                for (std::size_t j = 0; j < n; ++j) q += (a[j] - b[j]) * (a[j] - b[j]);
                return std::sqrt(q);
            };
            if (uv) d.uv[i] = dev(from.uvs, to.uvs, 2);
            if (color) d.color[i] = dev(from.colors, to.colors, 4);
        }
    });
    return d;
}

AttributeDeviation::Figures summary(std::vector<double> ab, std::vector<double> ba) {
    AttributeDeviation::Figures f;
    auto mean = [](const std::vector<double>& v, bool square) {
        double s = 0;
        for (double x : v) s += square ? x * x : x;
        return v.empty() ? 0.0 : s / double(v.size());
    };
    f.mean = 0.5 * (mean(ab, false) + mean(ba, false));
    f.rms = std::sqrt(0.5 * (mean(ab, true) + mean(ba, true)));
    std::vector<double> all = std::move(ab);
    all.insert(all.end(), ba.begin(), ba.end());
    if (all.empty()) return f;
    f.max = *std::max_element(all.begin(), all.end());
    const std::size_t k = std::min(all.size() - 1, std::size_t(0.9 * double(all.size())));
    std::nth_element(all.begin(), all.begin() + std::ptrdiff_t(k), all.end());
    f.p90 = all[k];
    return f;
}

}  // namespace

AttributeDeviation measure_attribute_deviation(const TriangleMesh& a, const TriangleMesh& b, const MeasureOptions& o) {
    AttributeDeviation r;
    r.uv = !a.uvs.empty() && !b.uvs.empty();
    r.color = !a.colors.empty() && !b.colors.empty();
    if (!r.uv && !r.color) return r;
    const std::size_t n = o.samples ? o.samples : default_sample_count(a.num_faces(), b.num_faces());
    const SurfaceIndex ia = SurfaceIndex::borrowing(a), ib = SurfaceIndex::borrowing(b);
    Direction ab = one_way(a, b, ib, n, o.seed, o.threads, r.uv, r.color);
    Direction ba = one_way(b, a, ia, n, o.seed + 0x9E37, o.threads, r.uv, r.color);
    r.samples = n;
    if (r.uv) r.uv_figures = summary(std::move(ab.uv), std::move(ba.uv));
    if (r.color) r.color_figures = summary(std::move(ab.color), std::move(ba.color));
    return r;
}

}  // namespace pnsimp
