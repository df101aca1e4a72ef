// The error-bounded search (internal; docs/method.md#the-error-bound): the longest prefix of an
// engine run whose output, placed and measured, is within SimplifyOptions::max_error.
#pragma once
#include "pipeline/candidates.h"

namespace pnsimp {

/// `start`: the engine's input with its normals; `run`: the engine's run to its target, with its
/// log. Measures real outputs, placed and fitted: the run's end first, then toward the input on a
/// power law of the error in the faces, until one is within; then bisection of the bracket
/// (error_bound.cpp says how), the input itself if nothing was within. The result is
/// within the bound, and an output of the same run one collapse further, or with at most 2 % fewer
/// faces, is not, unless the target stopped the engine first. A probe is measured at a few
/// samples first, and in full only where those hold the bound and the search would end on it,
/// then only until it breaks the bound (measure/measure_within.h). With flat patches the other
/// order is tried on the chosen prefix.
/// Returns the placed base, and its measured error in `error`; the search's figures go into
/// `report`.
Candidate error_bounded_search(const TriangleMesh& start, CollapseResult& run, const RunContext& ctx,
                               SimplifyReport& report, DistanceReport& error);

}  // namespace pnsimp
