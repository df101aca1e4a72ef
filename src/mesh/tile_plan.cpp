// Spatial tiles of a mesh's faces: median splits along the longest side.
#include "mesh/tile_plan.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include "util/parallel_ranges.h"

namespace pnsimp {
namespace {

// Ranges of this many faces or more split their halves on two cores (below, a split takes under
// a few milliseconds).
constexpr std::size_t kParallelSplit = std::size_t(1) << 18;

}  // namespace

std::size_t tile_count(std::size_t faces, std::size_t faces_per_tile) {
    if (faces_per_tile == 0 || faces < 2 * faces_per_tile) return 1;
    std::size_t t = 2;
    while (t * faces_per_tile < faces) t *= 2;
    return t;
}

TilePlan plan_tiles(const TriangleMesh& mesh, std::size_t tiles, int threads) {
    const std::size_t nf = mesh.triangles.size();
    std::vector<std::array<float, 3>> centroid(nf);
    parallel_ranges(nf, threads, 1 << 16, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t f = lo; f < hi; ++f) {
            const Triangle& t = mesh.triangles[f];
            const Vec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) * (1.0 / 3.0);
            for (int k = 0; k < 3; ++k) centroid[f][std::size_t(k)] = std::isfinite(c[k]) ? float(c[k]) : 0.0f;
        }
    });
    tiles = std::max<std::size_t>(1, tiles);
    TilePlan plan;
    plan.faces.resize(nf);
    std::iota(plan.faces.begin(), plan.faces.end(), 0u);
    plan.start.assign(tiles + 1, 0);
    // Halves at the median, by (coordinate, face index): a total order, so the split is the same
    // whatever nth_element's implementation does with equal coordinates. The halves of a large
    // range split on two cores: each sees only its own faces, so the plan is the same either way.
    // Tiles first .. first + n - 1 are faces [lo, hi).
    const auto split = [&](auto& self, std::size_t lo, std::size_t hi, std::size_t first, std::size_t n) -> void {
        if (n <= 1 || hi - lo < 2) {
            for (std::size_t k = 0; k < n; ++k) plan.start[first + k + 1] = std::uint32_t(k + 1 == n ? hi : lo);
            std::sort(plan.faces.begin() + std::ptrdiff_t(lo), plan.faces.begin() + std::ptrdiff_t(hi));
            return;
        }
        std::array<float, 3> a = centroid[plan.faces[lo]], b = a;
        for (std::size_t i = lo; i < hi; ++i)
            for (std::size_t k = 0; k < 3; ++k) {
                a[k] = std::min(a[k], centroid[plan.faces[i]][k]);
                b[k] = std::max(b[k], centroid[plan.faces[i]][k]);
            }
        std::size_t axis = 0;
        for (std::size_t k = 1; k < 3; ++k)
            if (b[k] - a[k] > b[axis] - a[axis]) axis = k;
        const std::size_t mid = lo + (hi - lo) / 2;
        std::nth_element(plan.faces.begin() + std::ptrdiff_t(lo), plan.faces.begin() + std::ptrdiff_t(mid),
                         plan.faces.begin() + std::ptrdiff_t(hi), [&](std::uint32_t x, std::uint32_t y) {
                             const float cx = centroid[x][axis], cy = centroid[y][axis];
                             return cx < cy || (cx == cy && x < y);
                         });
        const auto left = [&] { self(self, lo, mid, first, n / 2); };
        const auto right = [&] { self(self, mid, hi, first + n / 2, n - n / 2); };
        if (threads != 1 && hi - lo >= kParallelSplit) {
            tbb::parallel_invoke(left, right);
        } else {
            left();
            right();
        }
    };
    tbb::task_arena arena(threads <= 0 ? tbb::task_arena::automatic : threads);
    arena.execute([&] { split(split, 0, nf, 0, tiles); });
    return plan;
}

}  // namespace pnsimp
