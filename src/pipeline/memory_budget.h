// The run's memory budget (SimplifyOptions::max_memory_mib): the estimate of a run's peak and the
// closest-point tree that keeps it within (internal; docs/performance.md#memory-on-large-inputs).
#pragma once
#include <cstddef>

#include "pipeline/config.h"
#include "pnsimp/measure.h"

namespace pnsimp {

/// The peak (MiB) of a simplify run on `faces` input faces with the input's index built as
/// `tree`, reading the input as the command line does included: an upper bound drawn from the
/// peaks measured from 100k to 16M faces.
double memory_need_mib(std::size_t faces, const Config& c, SurfaceIndex::Tree tree);

/// The tree within c.max_memory_mib (Fast where there is none), with the estimate and the choice
/// in `report`. Throws Error(InvalidArgument) where even the small tree's estimate is above it.
SurfaceIndex::Tree tree_within_budget(std::size_t faces, const Config& c, SimplifyReport& report);

}  // namespace pnsimp
