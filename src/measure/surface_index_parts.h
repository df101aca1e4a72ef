// The closest-point index cut into parts at a chosen size (internal; the tests' way to cut a small
// mesh into parts, which SurfaceIndex does only from 2 * 2^20 faces on).
#pragma once
#include <cstddef>

#include "pnsimp/measure.h"

namespace pnsimp {

/// An owning index over `mesh` in parts of about `part_faces` faces (at most 16 parts).
SurfaceIndex surface_index_in_parts(const TriangleMesh& mesh, std::size_t part_faces, SurfaceIndex::Tree tree);

}  // namespace pnsimp
