// Creases as split vertices (SPEC §7, internal): how a PN base mesh stores its creases in any
// mesh format, as real-time assets store hard edges.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pnsimp/triangle_mesh.h"

namespace pnsimp {

/// Splits every vertex of `mesh` that lies on one of the `creases` (vertex pairs, each an
/// interior edge of two faces) into one copy per sector (the faces around it between crease
/// edges), at bit-identical positions. Every copy gets its sector's angle-weighted face normal;
/// the first sector keeps the vertex's index, the others are appended. A vertex with a single
/// sector (the loose end of a crease) is left as it is. `mesh` must carry normals. Returns the
/// number of vertices added.
std::size_t split_creases(TriangleMesh& mesh, const std::vector<std::array<std::uint32_t, 2>>& creases);

}  // namespace pnsimp
