// Whether a measured distance is within a bound, decided early (internal): the error-bounded
// search asks this of outputs that are mostly far beyond its bound.
#pragma once
#include <optional>

#include "pnsimp/measure.h"

namespace pnsimp {

/// measure_distance(a, ia, b, o) if its max is at most `bound`, else nothing. The answer comes as
/// soon as a chunk of samples (about 65,000), or one direction's vertices, holds a distance above
/// the bound, since the full measurement's max would be above it too: an output far beyond the
/// bound costs a chunk, not all of its samples. The decision, and a report returned, are those of
/// the full measurement bit for bit. `max_seen` (if given) is the largest distance measured: the
/// report's max, or where it stopped early one above the bound (a lower bound of the full max).
std::optional<DistanceReport> measure_distance_within(const TriangleMesh& a, const SurfaceIndex& ia, const TriangleMesh& b,
                                                      const MeasureOptions& o, double bound, double* max_seen = nullptr);

}  // namespace pnsimp
