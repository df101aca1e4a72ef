// Per-vertex topology flags shared by `info` and the simplifier (internal).
#pragma once
#include <vector>

#include "pnsimp/triangle_mesh.h"

namespace pnsimp {

/// 1 for a vertex whose non-degenerate incident triangles do not form one edge-connected fan.
std::vector<char> non_manifold_vertex_flags(const TriangleMesh& mesh);

}  // namespace pnsimp
