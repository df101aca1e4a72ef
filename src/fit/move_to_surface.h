// Placement of a base on the input (internal; docs/method.md#placement-on-the-input): each
// vertex moves to its closest point on the input and takes the input's smoothed normal there.
#pragma once
#include <cstddef>
#include <vector>

#include "fit/held_points.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"

namespace pnsimp {

/// Moves each vertex of `base` to its closest point on `input` (whose index is `index`) and gives
/// it the barycentric blend of `input_normals` there (the face's normal where that blend
/// vanishes). A move that would turn a face around the vertex by 90° or more, or leave it without
/// area, is not made (the vertex keeps its place and still gets the normal). Vertices are taken
/// in index order, each against the positions its predecessors reached. With `move` false only
/// the normals are set; vertices at `held` points keep their place too. Returns how many moves
/// were refused.
std::size_t move_to_surface(TriangleMesh& base, const TriangleMesh& input, const SurfaceIndex& index,
                            const std::vector<Vec3>& input_normals, bool move = true, const HeldPoints* held = nullptr);

}  // namespace pnsimp
