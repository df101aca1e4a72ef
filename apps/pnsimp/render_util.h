// Helpers shared by pnsimp render and pnsimp figure.
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"
#include "pnsimp/render.h"

namespace pnsimp::cli {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Error(InvalidArgument) unless the path ends in .png (any case).
void require_png(const std::string& path);
/// "WxH" with 16..8192 pixels a side.
std::array<int, 2> parse_size(const std::string& s);
/// white, black, grey or #rrggbb.
std::array<std::uint8_t, 3> parse_color(const std::string& s);
View parse_view(const std::string& s);
/// A mesh as read, with angle-weighted normals where the file has none.
TriangleMesh load(const std::string& path);
/// Each face split linearly into s² triangles (unindexed; normals interpolated if any): points to
/// colour a flat mesh's face interiors by their own distance, not only at its vertices.
TriangleMesh subdivide_flat(const TriangleMesh& m, int s);
/// Each vertex's distance to `ref`, in % of `diagonal`.
std::vector<float> vertex_error_percent(const TriangleMesh& m, const SurfaceIndex& ref, double diagonal);
float max_of(const std::vector<float>& v);

}  // namespace pnsimp::cli
