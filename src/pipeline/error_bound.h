// The error-bounded search (internal; docs/method.md#the-error-bound): the longest prefix of an
// engine run whose output, placed and measured, is within SimplifyOptions::max_error.
#pragma once
#include "pipeline/candidates.h"

namespace pnsimp {

/// `start`: the engine's input with its normals; `run`: the engine's run to its target, with its
/// log. Measures real outputs: the run's end first, then galloping down from it by 1, 2, 4, ...
/// collapses (a loose bound ends within a few probes), the input itself if nothing was within,
/// then bisection: the result is one collapse short of breaking the bound, unless the target
/// stopped the engine first. A probe beyond the bound is measured only until its first samples
/// beyond it (measure/measure_within.h). With flat patches the other
/// order is tried on the chosen prefix. Returns the placed base, and its measured error in
/// `error`; the search's figures go into `report`.
Candidate error_bounded_search(const TriangleMesh& start, CollapseResult& run, const RunContext& ctx,
                               SimplifyReport& report, DistanceReport& error);

}  // namespace pnsimp
