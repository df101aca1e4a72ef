// Tiled collapses (internal; docs/method.md#tiles). A large input is cut into spatial tiles of
// about kFacesPerTile faces. Each tile runs the engine on its own, with its vertices that other
// tiles share frozen (neither removed nor kept by a collapse), so that no tile changes anything
// another tile sees: the tiles run at the same time, on as many threads as asked, and each one's
// working set is a tile's rather than the whole mesh's. The stitched result then runs once more,
// to the target, from the quadrics the tiles summed, with the cuts open again.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "collapse/engine.h"
#include "mesh/tile_plan.h"

namespace pnsimp {

/// Whether collapse_qem / collapse_pn cut a run into tiles: an input of two tiles' worth or more,
/// run without creases, seams, attributes or a collapse log (which need the whole mesh at once).
/// collapse_pn also runs whole with feature weights: they gather the target's faces where the
/// features are, more unevenly than a tile's share allows (the dragon at 1 %: 14 % more RMS in
/// tiles, docs/method.md#tiles).
bool runs_in_tiles(const TriangleMesh& mesh, const CreaseRules& creases, const EngineConfig& config);

/// collapse_qem and collapse_pn in tiles (their contract; runs_in_tiles() must hold, and for the
/// PN metric there are no feature weights).
CollapseResult collapse_qem_in_tiles(const TriangleMesh& mesh, std::vector<Vec3> normals, const EngineConfig& config,
                                     const QemCostConfig& cost, TriangleMesh* release);
CollapseResult collapse_pn_in_tiles(const TriangleMesh& mesh, std::vector<Vec3> normals, const EngineConfig& config,
                                    const PnCostConfig& cost, TriangleMesh* release);

}  // namespace pnsimp
