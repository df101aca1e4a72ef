// Spatial tiles of a mesh's faces (internal): the collapses' tiles (docs/method.md#tiles) and the
// closest-point index's parts cut a mesh the same way, by median splits of the face centroids.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pnsimp/mesh.h"

namespace pnsimp {

/// How many tiles a run on `faces` faces is cut into: the power of two nearest above
/// faces / faces_per_tile, and 1 (no tiles) below two tiles' worth or with faces_per_tile 0. It
/// depends on the input alone, so the output does not depend on the thread count.
std::size_t tile_count(std::size_t faces, std::size_t faces_per_tile);

/// The faces of each tile: split at the median of their centroids along the longest side of
/// their bounding box, then each half again, `tiles` (a power of two) in all, on `threads`
/// threads (≤ 0: all cores); the plan does not depend on them.
struct TilePlan {
    std::vector<std::uint32_t> start;  ///< tile t's faces are faces[start[t] .. start[t + 1])
    std::vector<std::uint32_t> faces;  ///< face indices, in mesh order within each tile
    std::size_t tiles() const { return start.size() - 1; }
};
TilePlan plan_tiles(const TriangleMesh& mesh, std::size_t tiles, int threads = 0);

}  // namespace pnsimp
