// The run's memory budget (SimplifyOptions::max_memory_mib): the estimate of a run's peak and the
// leaner ways that keep it within (internal; docs/performance.md#memory-on-large-inputs).
#pragma once
#include <cstddef>

#include "pipeline/config.h"
#include "pnsimp/measure.h"

namespace pnsimp {

/// What decides a run's memory besides its size and tree: whether its engines run whole (no
/// tiles: creases, attribute seams, feature weights, an error bound), and whether a candidate's
/// whole engine may run beside the input's index (Quality::Best's candidates, the adaptive
/// default's where its gate opens).
struct RunShape {
    bool whole = false, candidates = false;
};
RunShape run_shape(const TriangleMesh& input, const Config& c);

/// The peak (MiB) of a simplify run on `faces` input faces with the input's index built as
/// `tree`, reading the input as the command line does included: an upper bound drawn from the
/// peaks measured from 100k to 16M faces.
double memory_need_mib(std::size_t faces, const Config& c, SurfaceIndex::Tree tree, RunShape shape);

/// The leanest way the budget needs, in this order: the fast tree, the small tree, then (the
/// adaptive default only, whose candidates are a default and not a request) the small tree
/// without its candidates. Where there is no budget: the fast tree with candidates.
struct MemoryPlan {
    SurfaceIndex::Tree tree = SurfaceIndex::Tree::Fast;
    bool candidates = true;
};
/// This machine's physical memory (MiB; 0 where the system does not say).
double machine_memory_mib();

/// The plan within c.max_memory_mib, or without one within `machine_mib` (the machine's memory),
/// with the estimate and the choice in `report` wherever a budget decided (none where the fastest
/// way fits the machine). Throws Error(InvalidArgument) where even the leanest way's estimate is
/// above the budget.
MemoryPlan plan_within_budget(const TriangleMesh& input, const Config& c, SimplifyReport& report,
                              double machine_mib = machine_memory_mib());

}  // namespace pnsimp
