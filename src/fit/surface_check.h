// The check that the fit and the flat patches pass before they keep a change: the symmetric RMS
// distance of the PN surface, tessellated, to the original (docs/method.md#measuring-the-output).
#pragma once
#include <algorithm>

#include "pnsimp/measure.h"
#include "pnsimp/pn_surface.h"

namespace pnsimp {

/// The check's samples per direction where `check.samples` is 0: 20 per face of the larger of the
/// original and the measured mesh, at least 20,000 and at most 100,000.
inline std::size_t check_samples(std::size_t original_faces, std::size_t measured_faces) {
    return std::clamp<std::size_t>(20 * std::max(original_faces, measured_faces), 20000, 100000);
}

/// `check.samples` 0: check_samples of the original and the tessellation.
inline DistanceReport pn_surface_error(const TriangleMesh& base, const TriangleMesh& original,
                                       const SurfaceIndex& original_index, int factor, double crease_angle_deg,
                                       MeasureOptions check, int threads) {
    const TriangleMesh tess = tessellate(base, factor, threads, crease_angle_deg);
    check.threads = threads;  // the caller's thread budget covers the check too
    if (check.samples == 0)
        check.samples = check_samples(original.num_faces(), tess.num_faces());
    return measure_distance(original, original_index, tess, check);
}

/// The check's symmetric RMS (pn_surface_error's).
inline double pn_surface_rms(const TriangleMesh& base, const TriangleMesh& original, const SurfaceIndex& original_index,
                             int factor, double crease_angle_deg, MeasureOptions check, int threads) {
    return pn_surface_error(base, original, original_index, factor, crease_angle_deg, check, threads).rms;
}

}  // namespace pnsimp
