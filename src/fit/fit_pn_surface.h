// pnsimp — least-squares fit of a base mesh's PN surface to the original (beyond the paper, docs/method.md#the-fit).
//
// The PN surface of a base mesh is fixed by its positions and normals. fit_pn_surface moves the
// normals (and, optionally, the positions) so that the tessellated PN surface lies as close as
// possible to the original: Levenberg–Marquardt on point-to-plane distances of points of the PN
// patches (the barycentric grid at `sample_factor`) to their closest points on the original, and
// of points of the original to their closest points on the tessellated PN surface (both
// directions of the distance), alternating footpoint projection and a sparse solve (CHOLMOD's
// supernodal Cholesky). A step is kept
// only if the sum of squared true distances falls. At the end the symmetric RMS distance of
// the tessellated surface to the original is measured before and after, and the fit is undone
// if it did not fall: the fit never makes that figure worse.
#pragma once
#include <optional>

#include "fit/held_points.h"
#include "pnsimp/measure.h"
#include "pnsimp/mesh.h"

namespace pnsimp {

struct FitOptions {
    bool positions = false;       ///< also move positions (never of boundary vertices, nor of crease vertices unless below)
    /// With `positions`, a point on one crease line (two crease edges) moves too, its copies (a
    /// crease split into sectors) as one; a corner where creases meet, a crease's loose end and
    /// the welded surface's boundary stay. Its normals do not move (an angle-rule crease's sector
    /// normals follow its faces). Off: every copy of a split point is held like a boundary.
    bool crease_positions = false;
    /// With `positions`: vertices at these points stay where they are (attribute seams).
    const HeldPoints* held = nullptr;
    /// A vertex whose updated normal points against one of its faces, while its faces are
    /// fine, takes its faces' area-weighted normal instead of losing its whole update (off:
    /// the update is undone).
    bool mend_normals = false;
    int iterations = 6;           ///< Levenberg–Marquardt steps tried at most
    int sample_factor = 4;        ///< points per patch: the barycentric grid at this factor
    double crease_angle_deg = 0;  ///< the crease rule of the tessellation the surface is for (0 = off)
    int check_factor = 4;         ///< the final check measures the tessellation at this factor
    /// The final check's measurement (run on `threads` threads); samples 0 = 20 per face of the
    /// larger of the original and the tessellation, at least 20,000 and at most 100,000 per direction.
    /// Its progress callback is asked before each step too (a cancel stops the fit).
    MeasureOptions check;
    /// β of a prior β·A_v·ℓ_v²·|n_v − n0_v|² that holds each normal near its starting one (A_v:
    /// a third of the area around v, ℓ_v²: its faces' mean squared side; a tilt θ moves the patch
    /// by about θℓ/6). 0 = pure distance fit, the default: the distance-optimal normals tilt a few
    /// degrees from a smooth surface's exact ones, and holding them costs distance
    /// (docs/measurements.md, "The fit").
    double normal_prior = 0;
    /// Bases with more faces are left as they are (FitReport::skipped): memory and time grow with
    /// the base (about 2 KB per face with positions, and up to reverse_samples points of ~90 bytes
    /// each), and patches that small gain little.
    std::size_t max_faces = 60000;
    /// Whether a base of `faces` faces is fitted (else FitReport::skipped).
    bool fits(std::size_t faces) const { return faces <= max_faces; }
    /// The other direction of the distance: at most this many points of the original per base
    /// face (three quadrature points on each of its faces, every k-th face, each for a third of
    /// the face's area) pulled toward their closest
    /// points on the PN surface tessellated at check_factor. 0 = only the surface's own points.
    int reverse_samples = 20;
    /// The Hausdorff pass (W; 0 = off): the points furthest from the other surface, in both
    /// directions, weigh up to W times more (1 + W (d / d_max)⁴ for the patches' grid points;
    /// the original's vertices beyond d_max / 2 join the reverse samples), and the result is
    /// kept only if the check's maximum falls and its RMS rises by at most `tail_rms_rise`.
    double tail_weight = 0;
    double tail_rms_rise = 0.01;
    /// With the tail, a maximum to reach (model units; 0 = none): a result whose maximum falls to
    /// at most `tail_goal` is also kept if its RMS is at most `tail_goal_rms` (model units),
    /// however far it rose (SimplifyOptions::hausdorff_pass with the QEM trial: flat QEM's own
    /// maximum, and 1.25x the lowest RMS of the trial's candidates).
    double tail_goal = 0, tail_goal_rms = 0;
    /// The final check of `base` as given (its rms and max), if the caller has it already (a
    /// second fit of the same base): not measured again. Unset: measured.
    std::optional<DistanceReport> start;
    int threads = 0;              ///< 0 = all cores; the result does not depend on it
};

struct FitReport {
    double rms_before = 0, rms_after = 0;  ///< the final check's symmetric RMS, model units
    double max_before = 0, max_after = 0;  ///< its maximum
    int steps = 0, steps_accepted = 0;
    std::size_t free_normals = 0, free_positions = 0;
    std::size_t reverted = 0;  ///< vertex updates undone: a normal against a face, or a face flipped
    std::size_t mended = 0;    ///< normals replaced by their faces' (FitOptions::mend_normals)
    bool kept = false;         ///< false: the check found no gain and the input base was restored
    bool skipped = false;      ///< the base has more than max_faces faces: not fitted
    double seconds = 0;
};

/// Fits `base` (with unit normals, modified in place) to `original`, whose closest-point index
/// is `original_index`. Normals of vertices on a crease are not used by the PN surface (their
/// corners take sector normals) and are left alone; a normal update that would point against
/// one of the vertex's faces, or a position update that would turn a face by more than 45° from
/// where the fit found it, is undone.
/// Throws Error(InvalidArgument) if base has no normals or the options are out of range.
FitReport fit_pn_surface(TriangleMesh& base, const TriangleMesh& original, const SurfaceIndex& original_index,
                         const FitOptions& options = {});

/// The same, building the original's index.
FitReport fit_pn_surface(TriangleMesh& base, const TriangleMesh& original, const FitOptions& options = {});

}  // namespace pnsimp
