// One tile of a tiled collapse (internal; docs/method.md#tiles): what it starts from, how it
// runs and what it leaves. A tile holds everything its run reads, so that it can run in another
// process from a file (collapse/tile_files.h) as well as on a thread of this one.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "collapse/engine.h"
#include "collapse/pn_cost.h"
#include "collapse/qem_cost.h"

namespace pnsimp {

/// One tile of the input: its faces, and its vertices in increasing input index (so a local edge
/// a < b is an input edge a < b too).
struct Tile {
    TriangleMesh mesh;
    std::vector<Vec3> normals;
    std::vector<std::uint32_t> vertex, face;  ///< local → input index
    BigVector<char> frozen;                   ///< shared with another tile
    /// Faces with two frozen corners: each of their edges has a frozen end, so no collapse of the
    /// tile removes them.
    std::size_t band = 0;
};

/// How a tile runs: its cost model and its stop.
struct TileSettings {
    bool pn = false;  ///< the PN metric (pn_cost), else flat QEM (qem_cost); no feature weights
    QemCostConfig qem;
    PnCostConfig pn_cost;
    std::size_t face_target = 0;  ///< as far as legal at 0
    double max_normal_change_deg = 60;
};

/// What a tile's run leaves, in input indices: its alive vertices (increasing) with their state,
/// its alive faces (increasing) and, for the PN metric, its alive edges with their quadrics.
struct TileResult {
    std::vector<std::uint32_t> vertex;
    std::vector<Vec3> pos, normal, region;
    std::vector<Quadric> quadric;
    std::vector<char> locked;
    std::vector<std::uint32_t> face;
    std::vector<Triangle> tri;
    std::vector<EdgePair> edge;
    std::vector<Quadric> edge_quadric;
    EngineStats stats;
};

/// Runs `tile` on one thread to settings.face_target. `progress` as EngineConfig's.
TileResult run_tile(Tile tile, const TileSettings& settings, const std::function<bool(double)>& progress = {});

}  // namespace pnsimp
