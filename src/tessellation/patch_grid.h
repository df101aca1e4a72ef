// The barycentric grid of one patch tessellated at factor N (docs/method.md#tessellation), shared by the tessellator
// and the fit so that the fit works on exactly the triangles the tessellation writes: point
// (i, j), i + j ≤ N, at u = i/N toward corner 1 and v = j/N toward corner 2, numbered row by row
// (rows of N + 1 − j points); N² triangles, row by row, each "up" triangle before its "down" one.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pnsimp {

inline std::size_t grid_point(std::size_t N, std::size_t i, std::size_t j) { return j * (N + 1) - j * (j - 1) / 2 + i; }

inline std::vector<std::array<std::uint32_t, 3>> grid_triangles(std::size_t N) {
    std::vector<std::array<std::uint32_t, 3>> tri;
    tri.reserve(N * N);
    const auto at = [N](std::size_t i, std::size_t j) { return std::uint32_t(grid_point(N, i, j)); };
    for (std::size_t j = 0; j < N; ++j)
        for (std::size_t i = 0; i + j < N; ++i) {
            tri.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
            if (i + j + 1 < N) tri.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return tri;
}

}  // namespace pnsimp
