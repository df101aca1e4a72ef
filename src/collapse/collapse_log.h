// The record of an engine run (internal): every collapse in order, enough to rebuild the mesh
// after any prefix of them without running the costs again (the error-bounded search).
#pragma once
#include <cstdint>
#include <vector>

#include "collapse/collapse_mesh.h"

namespace pnsimp {

/// One collapse as run: `gone` merged into `keep`, which moved to position with normal.
struct CollapseRecord {
    std::uint32_t keep, gone;
    Vec3 position, normal;
};
/// About 56 bytes a collapse, a fifth of the engine's memory on a large mesh: kept only when a
/// replay needs it.
using CollapseLog = std::vector<CollapseRecord>;

/// The mesh after the first k collapses of `log` applied to `start` (the engine's input, with its
/// normals): the mesh the engine's extract() gave at that point. With `creases`: also maps those
/// edges of `start` (the engine's input_creases()) to the result's indices into `creases_out` (an
/// edge whose ends merged is gone), as extract_creases() does.
TriangleMesh replay(const TriangleMesh& start, const CollapseLog& log, std::size_t k,
                    const std::vector<EdgePair>* creases = nullptr, std::vector<EdgePair>* creases_out = nullptr);

}  // namespace pnsimp
