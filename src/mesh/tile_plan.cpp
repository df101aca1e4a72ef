// Spatial tiles of a mesh's faces: median splits along the longest side.
#include "mesh/tile_plan.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace pnsimp {

std::size_t tile_count(std::size_t faces, std::size_t faces_per_tile) {
    if (faces_per_tile == 0 || faces < 2 * faces_per_tile) return 1;
    std::size_t t = 2;
    while (t * faces_per_tile < faces) t *= 2;
    return t;
}

TilePlan plan_tiles(const TriangleMesh& mesh, std::size_t tiles) {
    const std::size_t nf = mesh.triangles.size();
    std::vector<std::array<float, 3>> centroid(nf);
    for (std::size_t f = 0; f < nf; ++f) {
        const Triangle& t = mesh.triangles[f];
        const Vec3 c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) * (1.0 / 3.0);
        for (int k = 0; k < 3; ++k) centroid[f][std::size_t(k)] = std::isfinite(c[k]) ? float(c[k]) : 0.0f;
    }
    TilePlan plan;
    plan.faces.resize(nf);
    std::iota(plan.faces.begin(), plan.faces.end(), 0u);
    plan.start.assign(1, 0);
    // Halves at the median, by (coordinate, face index): a total order, so the split is the same
    // whatever nth_element's implementation does with equal coordinates.
    const auto split = [&](auto& self, std::size_t lo, std::size_t hi, std::size_t n) -> void {
        if (n <= 1 || hi - lo < 2) {
            for (std::size_t k = 0; k < n; ++k) plan.start.push_back(std::uint32_t(k + 1 == n ? hi : lo));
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
        self(self, lo, mid, n / 2);
        self(self, mid, hi, n - n / 2);
    };
    split(split, 0, nf, std::max<std::size_t>(1, tiles));
    return plan;
}

}  // namespace pnsimp
